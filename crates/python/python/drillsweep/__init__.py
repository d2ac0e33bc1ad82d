"""drillsweep: drill-string vibration analysis (stick-slip, bit-bounce) from Python.

The engine of the ``drillsweep`` command line, called directly: the same
vocabulary, units, defaults and checks as its flags (``rpm``, ``wob_klbf``,
``kc_n_per_m``, ``depth_m``; ``set={"mu_e": 0.8}`` as ``--set mu_e=0.8``),
tables back as polars DataFrames with the columns of ``docs/tables.md``.

    >>> import drillsweep
    >>> s = drillsweep.simulate(depth_m=1800, rpm=120, wob_klbf=10, kc_n_per_m=1.09e7)
    >>> s["regime"], s["persistent_regime"]
    ('unsettled', 'stick_slip')

Bad input raises ``ValueError`` with the command line's message (the flag
named), unreadable files ``OSError``, a case the integrator cannot finish
``RuntimeError``. The GIL is released while the engine runs; Ctrl-C stops a
sweep at its next case and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import polars as pl

from . import _drillsweep

__version__ = _drillsweep.__version__

__all__ = ["simulate", "trajectory", "grid", "run", "continuation", "envelope", "merge", "load", "report", "Result",
           "__version__"]

Number = Union[int, float]
#: An axis: one value, a list of values, or ``(start, stop, count)``.
Axis = Union[Number, Sequence[Number], Tuple[Number, Number, int]]
#: Parameter overrides: ``{"mu_e": 0.8}`` or ``["mu_e=0.8"]``.
Sets = Union[Mapping[str, Any], Sequence[str], None]


def _number(name: str, v: Any) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{name}={v!r}: expected a number")
    return repr(v) if isinstance(v, float) else str(v)


def _axis(name: str, v: Any) -> str:
    """An axis as the command line writes it: ``a:b:n`` for a tuple of
    three, ``a,b,c`` for a list, ``a`` for one number."""
    if isinstance(v, tuple):
        if len(v) != 3:
            raise ValueError(f"{name}={v!r}: expected (start, stop, count), a list or a number")
        return ":".join(_number(name, x) for x in v)
    if isinstance(v, (list, range)) or (hasattr(v, "__iter__") and not isinstance(v, str)):
        vals = list(v)
        if not vals:
            raise ValueError(f"{name}=[]: expected at least one value")
        return ",".join(_number(name, x) for x in vals)
    if isinstance(v, str):
        return v
    return _number(name, v)


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _sets(sets: Sets) -> List[str]:
    if sets is None:
        return []
    if isinstance(sets, str):
        sets = [sets]
    if isinstance(sets, Mapping):
        items = [f"{k}={_set_value(v)}" for k, v in sets.items()]
    else:
        items = [str(s) for s in sets]
    out: List[str] = []
    for s in items:
        out += ["--set", s]
    return out


def _set_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _shard(shard: Optional[Tuple[int, int]]) -> List[str]:
    """``--shard K/N`` of ``shard=(k, n)``."""
    if shard is None:
        return []
    ok = (isinstance(shard, (tuple, list)) and len(shard) == 2
          and all(isinstance(x, int) and not isinstance(x, bool) for x in shard)
          and 0 <= shard[0] < shard[1])
    if not ok:
        raise ValueError(f"shard={shard!r}: expected (k, n), whole numbers with 0 <= k < n")
    return ["--shard", f"{shard[0]}/{shard[1]}"]


def _args(
    scalars: Mapping[str, Any] = {},
    axes: Mapping[str, Any] = {},
    flags: Mapping[str, bool] = {},
    sets: Sets = None,
) -> List[str]:
    out: List[str] = []
    for k, v in scalars.items():
        if v is None:
            continue
        if isinstance(v, (str, os.PathLike)):
            out += [_flag(k), os.fspath(v)]
        else:
            out += [_flag(k), _number(k, v)]
    for k, v in axes.items():
        if v is not None:
            out += [_flag(k), _axis(k, v)]
    for k, on in flags.items():
        if on:
            out.append(_flag(k))
    return out + _sets(sets)


#: The operating point's keywords (CaseFlags) and the simulation's (SimFlags).
_CASE_KEYS = ("depth_m", "rpm", "omega_rad_s", "wob_klbf", "wob_n", "wob_kkgf", "kc_n_per_m")
_SIM_KEYS = ("params", "window", "duration_s", "transient_s", "max_duration_s", "settle_tolerance",
             "start", "census", "census_seed", "method", "rtol")


def _case_flags(kw: Mapping[str, Any]) -> List[str]:
    """The flags of the operating-point keywords in ``kw`` (a call's locals)."""
    return _args(scalars={k: kw[k] for k in _CASE_KEYS if k in kw})


def _sim_flags(kw: Mapping[str, Any]) -> List[str]:
    """The flags of the simulation keywords in ``kw``, and its ``set``."""
    return _args(scalars={k: kw[k] for k in _SIM_KEYS if k in kw}, sets=kw.get("set"))


def simulate(
    *,
    depth_m: Optional[float] = None,
    rpm: Optional[float] = None,
    omega_rad_s: Optional[float] = None,
    wob_klbf: Optional[float] = None,
    wob_n: Optional[float] = None,
    wob_kkgf: Optional[float] = None,
    kc_n_per_m: Optional[float] = None,
    params: Optional[Union[str, os.PathLike]] = None,
    set: Sets = None,
    window: Optional[str] = None,
    duration_s: Optional[float] = None,
    transient_s: Optional[float] = None,
    max_duration_s: Optional[float] = None,
    settle_tolerance: Optional[float] = None,
    start: Optional[str] = None,
    census: Optional[int] = None,
    census_seed: Optional[int] = None,
    method: Optional[str] = None,
    rtol: Optional[float] = None,
) -> Dict[str, Any]:
    """Simulates one case; returns the keys of ``drillsweep simulate --json``.

    Operating point (unset: the parameter file's, else the defaults):
    ``depth_m`` (bit depth, m), ``rpm`` or ``omega_rad_s`` (rotary-table
    speed), ``wob_klbf``, ``wob_n`` or ``wob_kkgf`` (nominal weight on bit),
    ``kc_n_per_m`` (rock contact stiffness, N/m).

    ``params``: a parameter file (TOML); ``set``: overrides by dotted path or
    unique name, ``{"mu_e": 0.8, "laws.friction": "printed"}``.
    ``window``: ``"settled"`` (default: until the motion settles on its
    attractor) or ``"fixed"`` (``duration_s``, default 200, of which
    ``transient_s``, default 150, discarded). ``start``: ``"rest"`` or
    ``"rotating"``. ``census``: N random starts besides rest, rotating and
    pick-up, with ``census_seed``. ``method``: ``"auto"``, ``"rodas4"``,
    ``"dopri5"`` or ``"dop853"``; ``rtol``: the integrator's tolerance.
    """
    kw = dict(locals())
    return json.loads(_drillsweep.simulate(_case_flags(kw) + _sim_flags(kw)))


def trajectory(
    *,
    depth_m: Optional[float] = None,
    rpm: Optional[float] = None,
    omega_rad_s: Optional[float] = None,
    wob_klbf: Optional[float] = None,
    wob_n: Optional[float] = None,
    wob_kkgf: Optional[float] = None,
    kc_n_per_m: Optional[float] = None,
    params: Optional[Union[str, os.PathLike]] = None,
    set: Sets = None,
    window: Optional[str] = None,
    duration_s: Optional[float] = None,
    transient_s: Optional[float] = None,
    max_duration_s: Optional[float] = None,
    settle_tolerance: Optional[float] = None,
    start: Optional[str] = None,
    method: Optional[str] = None,
    rtol: Optional[float] = None,
    record_dt_s: float = 0.005,
) -> pl.DataFrame:
    """The time history of one case from t = 0, every ``record_dt_s``
    seconds: the columns of ``drillsweep simulate --trajectory``
    (``t_s, x_m, v_m_s, phi_rad, phi_dot_rad_s, phi_mr_rad, wob_n, tob_n_m``).
    The arguments are those of :func:`simulate`."""
    kw = dict(locals())
    args = _case_flags(kw) + _sim_flags(kw) + ["--record-dt-s", _number("record_dt_s", record_dt_s)]
    _, df = _drillsweep.trajectory(args)
    return df


class Result:
    """The tables of a run, as its result folder holds them.

    A sweep has ``cases`` and ``maxima`` (``attractors`` with a census,
    ``envelope`` and ``operating`` with an ``[envelope]``); a continuation
    ``branches``, ``points`` (and ``curves`` with a second parameter); an
    envelope ``envelope`` (``operating`` along a well, ``verify`` with ``verify_samples``). Each is a polars
    DataFrame with the columns of ``docs/tables.md``, or None where the run
    has no such table; ``tables`` holds them all by name. ``manifest`` is
    the dict of ``manifest.json``. :meth:`write` makes the result folder.
    """

    _NAMES = ("cases", "maxima", "attractors", "envelope", "operating", "verify", "branches", "points", "curves")

    def __init__(self, native: Any) -> None:
        self._native = native
        self.name: str = native.name
        self.tables: Dict[str, pl.DataFrame] = dict(native.tables)
        self.documents: Dict[str, Dict[str, Any]] = {k: json.loads(v) for k, v in native.documents}
        self.manifest: Dict[str, Any] = self.documents["manifest.json"]
        self.cases: Optional[pl.DataFrame] = self.tables.get("cases")
        self.maxima: Optional[pl.DataFrame] = self.tables.get("maxima")
        self.attractors: Optional[pl.DataFrame] = self.tables.get("attractors")
        self.envelope: Optional[pl.DataFrame] = self.tables.get("envelope")
        self.operating: Optional[pl.DataFrame] = self.tables.get("operating")
        self.verify: Optional[pl.DataFrame] = self.tables.get("verify")
        self.branches: Optional[pl.DataFrame] = self.tables.get("branches")
        self.points: Optional[pl.DataFrame] = self.tables.get("points")
        self.curves: Optional[pl.DataFrame] = self.tables.get("curves")

    def write(
        self, out: Union[str, os.PathLike], *, force: bool = False, plot: bool = False,
        units: str = "si",
    ) -> List[str]:
        """Writes the result folder ``out`` (its tables and JSON documents,
        readable by ``drillsweep plot`` and the notebook); refused where it
        holds results unless ``force``. With ``plot``, draws the plots in
        ``units`` (``"si"`` or ``"field"``) and returns their paths."""
        files = self._native.write(os.fspath(out), bool(force), units if plot else None)
        return [os.fspath(f) for f in files]

    def __repr__(self) -> str:
        shapes = ", ".join(f"{k} {v.height} rows" for k, v in self.tables.items())
        return f"<drillsweep.Result {self.name!r}: {shapes}>"


def _progress_bar(enabled: bool) -> Optional[Callable[[int, int, bool], None]]:
    """A progress callback: tqdm (its notebook widget where it can) when
    installed, else one line on stderr."""
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm  # type: ignore
    except ImportError:
        tqdm = None
    state: Dict[str, Any] = {}

    def report(done: int, planned: int, finished: bool) -> None:
        if tqdm is not None:
            bar = state.get("bar")
            if bar is None and planned:
                bar = state["bar"] = tqdm(total=planned, unit="case")
            if bar is not None:
                bar.update(done - bar.n)
                if finished:
                    bar.close()
        elif planned:
            end = "\n" if finished else ""
            sys.stderr.write(f"\r{done}/{planned} cases{end}")
            sys.stderr.flush()

    return report


def grid(
    *,
    rpm: Optional[Axis] = None,
    omega_rad_s: Optional[Axis] = None,
    wob_klbf: Optional[Axis] = None,
    wob_n: Optional[Axis] = None,
    wob_kkgf: Optional[Axis] = None,
    kc_n_per_m: Optional[Axis] = None,
    depth_m: Optional[Axis] = None,
    axes: Optional[Mapping[str, Axis]] = None,
    name: str = "grid",
    max_cases: Optional[int] = None,
    refine: Optional[int] = None,
    params: Optional[Union[str, os.PathLike]] = None,
    set: Sets = None,
    window: Optional[str] = None,
    duration_s: Optional[float] = None,
    transient_s: Optional[float] = None,
    max_duration_s: Optional[float] = None,
    settle_tolerance: Optional[float] = None,
    start: Optional[str] = None,
    census: Optional[int] = None,
    census_seed: Optional[int] = None,
    method: Optional[str] = None,
    rtol: Optional[float] = None,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    progress: bool = True,
) -> Result:
    """A grid of cases, as ``drillsweep grid``: every combination of the
    axes given. Each axis is a number, a list, or ``(start, stop, count)``:
    ``rpm=(40, 200, 17)``, ``wob_klbf=[4, 8, 12]``; ``axes`` adds any other
    parameter, ``{"bit_rock.mu_e": (0.4, 0.9, 6)}``. ``refine``: split every
    cell of the first two axes whose corners disagree, that many times
    (rows of level L have ``refine_level == L``). ``threads``: workers
    (None or 0: all cores). ``shard=(k, n)``: only shard k of n (0-based),
    the cases ``grid --shard k/n`` runs; write each with :meth:`Result.write`
    and join them with :func:`merge`. ``progress``: a progress bar (tqdm if
    installed). The other arguments are those of :func:`simulate`."""
    kw = dict(locals())
    args = _args(
        scalars=dict(name=name, max_cases=max_cases, refine=refine, threads=threads),
        axes={k: kw[k] for k in _CASE_KEYS},
    ) + _sim_flags(kw) + _shard(shard)
    for k, v in (axes or {}).items():
        args += ["--axis", f"{k}={_axis(k, v)}"]
    return Result(_drillsweep.grid(args, _progress_bar(progress)))


def run(
    spec: Union[str, os.PathLike],
    *,
    set: Sets = None,
    from_m: Optional[float] = None,
    to_m: Optional[float] = None,
    step_m: Optional[float] = None,
    census: Optional[int] = None,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    progress: bool = True,
) -> Result:
    """Runs a sweep spec (TOML), as ``drillsweep run SPEC``: its cases and,
    for a depth sweep with an ``[envelope]``, its envelope. ``from_m``,
    ``to_m``, ``step_m`` change a depth sweep's range; ``census`` its
    census (0: none); ``shard=(k, n)`` as in :func:`grid` (a shard takes no
    ``[envelope]``)."""
    args = [os.fspath(spec)] + _args(
        scalars=dict(from_m=from_m, to_m=to_m, step_m=step_m, census=census, threads=threads),
        sets=set,
    ) + _shard(shard)
    return Result(_drillsweep.run(args, _progress_bar(progress)))


def continuation(
    *,
    param: str,
    from_: float,
    to: float,
    depth_m: Optional[float] = None,
    rpm: Optional[float] = None,
    omega_rad_s: Optional[float] = None,
    wob_klbf: Optional[float] = None,
    wob_n: Optional[float] = None,
    wob_kkgf: Optional[float] = None,
    kc_n_per_m: Optional[float] = None,
    params: Optional[Union[str, os.PathLike]] = None,
    set: Sets = None,
    second: Optional[Tuple[str, Axis]] = None,
    well: Optional[Union[str, os.PathLike]] = None,
    start: Optional[str] = None,
    max_points: Optional[int] = None,
    rtol: Optional[float] = None,
    name: str = "continue",
    threads: Optional[int] = None,
) -> Result:
    """Numerical continuation, as ``drillsweep continue``: steady rotation
    and the stick-slip cycle family followed in ``param`` (``"rpm"``,
    ``"wob_klbf"``, ``"depth_m"``, ``"kc_n_per_m"`` or a parameter path)
    from ``from_`` to ``to`` (``from`` is a Python keyword), with their
    special points (Hopf, fold, Neimark-Sacker, period doubling, grazing,
    onset of sticking). ``second=("wob_klbf", (2, 20, 10))`` repeats it along
    a second parameter and adds the two-parameter ``curves``; ``well`` follows
    a depth sweep's well instead. ``start``: ``"steady-rotation"`` (default:
    with it the cycle family from each Hopf point on it and the orbit of
    twice the surface period, family ``period_2``, from each period
    doubling) or ``"cycle"`` (the cycle a run from rest settles on at
    ``from_``).
    Returns a :class:`Result` with ``branches`` and ``points`` (docs/continuation.md).
    The cycle family needs ``set={"s0_m": 0}`` (an autonomous system)."""
    args = _case_flags(dict(locals())) + _args(
        scalars=dict(param=param, to=to, params=params, well=well, start=start,
                     max_points=max_points, rtol=rtol, name=name, threads=threads),
        sets=set,
    ) + ["--from", _number("from_", from_)]
    if second is not None:
        if not (isinstance(second, tuple) and len(second) == 2 and isinstance(second[0], str)):
            raise ValueError(f"second={second!r}: expected (name, values), e.g. ('wob_klbf', (2, 20, 10))")
        args += ["--second", f"{second[0]}={_axis('second', second[1])}"]
    return Result(_drillsweep.continuation(args))


def envelope(
    *,
    depth_m: Optional[Axis] = None,
    wob_klbf: Optional[Axis] = None,
    well: Optional[Union[str, os.PathLike]] = None,
    every_m: Optional[float] = None,
    per_stretch: bool = False,
    at_depth_m: Optional[float] = None,
    method: Optional[str] = None,
    verify_samples: Optional[int] = None,
    node_depth_step_m: Optional[float] = None,
    node_wob_step_klbf: Optional[float] = None,
    node_kc_step: Optional[float] = None,
    node_refine_levels: Optional[int] = None,
    rpm: Optional[Tuple[float, float]] = None,
    kc_n_per_m: Optional[float] = None,
    params: Optional[Union[str, os.PathLike]] = None,
    set: Sets = None,
    check_starts: Optional[int] = None,
    stick_slip_edge: Optional[str] = None,
    name: str = "envelope",
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    resume: bool = False,
) -> Result:
    """The safe operating envelope, as ``drillsweep envelope``: at each depth
    and WOB (``depth_m``, ``wob_klbf``: numbers, lists or ``(start, stop,
    count)``), or along a depth sweep's ``well`` (a spec): at every logged
    depth, interpolated between nodes (``method="tracked"``, the default;
    ``"full"`` computes each), or ``per_stretch=True``, ``every_m`` to
    sample it, ``at_depth_m`` with ``wob_klbf`` for the (rpm, WOB) map at one
    depth of it. The rotary-speed range ``rpm=(A, B)`` (default (20, 200),
    along a well up to 10 % above the rig's fastest speed) is cut into
    intervals of ``smooth_only``, ``bistable``, ``stick_slip_only``,
    ``bit_bounce``..., each checked by a census of ``check_starts`` random
    starts (default 8; at every sample: at the ``verify_samples`` samples
    computed in full as well). The stick-slip edge comes from the lobed
    model's own stick-slip tori (``stick_slip_edge="torus"``; ``bound_to``
    then says ``torus_end``, or ``run_end`` where they show no end and
    runs of the lobed model do), from runs of the lobed model alone
    (``"runs"``, ``run_end``), or from the flat cycles' fold
    (``"flat_cycles"``, fast); the default ``"auto"`` takes the tori at
    given depths and the flat cycles along a well's log. A tracked
    envelope takes ``"torus"`` or ``"runs"`` at the samples whose rig speed
    lies within 25 % below the flat fold.
    ``node_refine_levels=N`` halves the tracked envelope's cells N times
    where their nodes differ in shape (``--node-refine-levels``). ``shard=(k, n)`` computes shard
    k of n as ``envelope --shard k/n`` and writes it to the folder ``out``
    (``resume=True`` continues a killed one there); :func:`merge` joins
    them. Returns a :class:`Result` with ``envelope``
    (``operating`` along a well, ``verify`` with ``verify_samples``),
    docs/envelope.md."""
    if rpm is not None and not (isinstance(rpm, (tuple, list)) and len(rpm) == 2):
        raise ValueError(f"rpm={rpm!r}: expected (A, B), the range searched in rpm")
    if method is not None and method not in ("tracked", "full"):
        raise ValueError(f"method={method!r}: expected 'tracked' or 'full'")
    if stick_slip_edge is not None and stick_slip_edge not in ("auto", "flat_cycles", "torus", "runs"):
        raise ValueError(f"stick_slip_edge={stick_slip_edge!r}: expected 'auto', 'flat_cycles', 'torus' or 'runs'")
    args = _args(
        scalars=dict(well=well, every_m=every_m, at_depth_m=at_depth_m, kc_n_per_m=kc_n_per_m, params=params,
                     check_starts=check_starts, name=name, threads=threads, method=method,
                     verify_samples=verify_samples, node_depth_step_m=node_depth_step_m,
                     node_wob_step_klbf=node_wob_step_klbf, node_kc_step=node_kc_step,
                     node_refine_levels=node_refine_levels),
        axes=dict(depth_m=depth_m, wob_klbf=wob_klbf),
        flags=dict(per_stretch=per_stretch),
        sets=set,
    )
    if rpm is not None:
        args += ["--rpm", f"{_number('rpm', rpm[0])}:{_number('rpm', rpm[1])}"]
    if stick_slip_edge is not None:
        args += ["--stick-slip-edge", stick_slip_edge.replace("_", "-")]
    if shard is not None and out is None:
        raise ValueError("shard: an envelope's shard is written to its folder; give out=")
    if out is not None:
        args += ["--out", os.fspath(out)]
    if resume:
        args.append("--resume")
    return Result(_drillsweep.envelope(args + _shard(shard)))


def merge(
    folders: Sequence[Union[str, os.PathLike]],
    *,
    out: Union[str, os.PathLike],
    partial: bool = False,
    force: bool = False,
) -> Result:
    """Merges shard folders (each a :meth:`Result.write` of a
    ``shard=(k, n)`` run, or of ``drillsweep grid --shard``) into ``out``, as
    ``drillsweep merge``: the same checks (one spec, no case twice, every
    shard there unless ``partial``, ``out`` free unless ``force``), and the
    merged folder's tables back."""
    if isinstance(folders, (str, os.PathLike)):
        raise ValueError("folders: expected a list of shard folders, not one path")
    return Result(_drillsweep.merge([os.fspath(f) for f in folders], os.fspath(out), bool(partial),
                                    bool(force)))


def load(folder: Union[str, os.PathLike]) -> Result:
    """The tables and documents of a result folder (a run's, a shard's, a
    merge's)."""
    return Result(_drillsweep.load(os.fspath(folder)))


def report(folder: Union[str, os.PathLike]) -> str:
    """Writes ``folder/report.html``, as ``drillsweep report``: one page,
    opened from its file with no server or network, with the run in words,
    its pictures to hover, click and zoom, and its tables to sort and filter
    (docs/report.md). Returns its path; ``ValueError`` for a folder that is
    not a result."""
    return os.fspath(_drillsweep.report(os.fspath(folder)))
