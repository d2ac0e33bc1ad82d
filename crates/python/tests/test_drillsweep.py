"""Tests of the Python package against the command line it mirrors.

The command line is found at $DRILLSWEEP_BIN (CI sets it), else at
$CARGO_TARGET_DIR/release/drillsweep or target/release/drillsweep; a test
that needs it fails, never skips, when it is missing.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import polars as pl
import pytest
from polars.testing import assert_frame_equal

import drillsweep

ROOT = Path(__file__).resolve().parents[3]

PAPER_POINTS = [  # depth m, rpm, klbf, k_c N/m (docs/verification.md)
    (1500, 163.1, 4.395, 6e6),
    (1800, 171.0, 4.29, 1.09e7),
    (1600, 176.4, 4.96, 1.83e7),
    (1580, 176.4, 4.96, 1.83e8),
]


def cli_bin() -> str:
    for b in (
        os.environ.get("DRILLSWEEP_BIN"),
        os.path.join(os.environ.get("CARGO_TARGET_DIR", ""), "release", "drillsweep"),
        str(ROOT / "target" / "release" / "drillsweep"),
    ):
        if b and os.access(b, os.X_OK):
            return b
    raise AssertionError("no drillsweep binary: build it (cargo build --release) or set DRILLSWEEP_BIN")


def cli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([cli_bin(), *args], cwd=cwd, capture_output=True, text=True)


def without_wall(v: dict) -> dict:
    v = json.loads(json.dumps(v))
    v["solver"].pop("wall_ms")
    v["solver"].pop("rotation_ms")
    return v


@pytest.mark.parametrize("depth,rpm,klbf,kc", PAPER_POINTS)
def test_simulate_equals_cli_json_on_paper_points(depth, rpm, klbf, kc):
    got = drillsweep.simulate(depth_m=depth, rpm=rpm, wob_klbf=klbf, kc_n_per_m=kc)
    p = cli("simulate", "--depth-m", str(depth), "--rpm", str(rpm), "--wob-klbf", str(klbf),
            "--kc-n-per-m", str(kc), "--json", "--no-plot")
    assert p.returncode == 0, p.stderr
    want = json.loads(p.stdout)
    # Same keys, same values (the runs are deterministic), wall time aside.
    assert without_wall(got) == without_wall(want)


def test_simulate_census_equals_cli():
    kw = dict(depth_m=1800, rpm=110, wob_klbf=10, kc_n_per_m=1.09e7, census=4, census_seed=7)
    got = drillsweep.simulate(**kw)
    p = cli("simulate", "--depth-m", "1800", "--rpm", "110", "--wob-klbf", "10",
            "--kc-n-per-m", "1.09e7", "--census", "4", "--census-seed", "7", "--json", "--no-plot")
    assert p.returncode == 0, p.stderr
    want = json.loads(p.stdout)
    assert without_wall(got) == without_wall(want)
    assert len(got["census"]["attractors"]) >= 2  # stick-slip and smooth rotation coexist here


def test_set_and_field_units_mean_what_the_cli_means():
    a = drillsweep.simulate(rpm=60, wob_klbf=10, set={"mu_e": 0.9, "laws.friction": "printed"},
                            window="fixed", duration_s=40, transient_s=20)
    b = drillsweep.simulate(omega_rad_s=60 * 2 * 3.141592653589793 / 60, wob_n=10 * 4448.2216152605,
                            set=["bit_rock.mu_e=0.9", "laws.friction=printed"],
                            window="fixed", duration_s=40, transient_s=20)
    assert a["params"]["bit_rock"]["mu_e"] == 0.9
    assert abs(a["bit_speed_mean_rad_s"] - b["bit_speed_mean_rad_s"]) <= 1e-9 * abs(a["bit_speed_mean_rad_s"])


def test_trajectory_equals_cli_file(tmp_path):
    df = drillsweep.trajectory(rpm=40, wob_klbf=15, duration_s=60, transient_s=30)
    f = tmp_path / "traj.parquet"
    p = cli("simulate", "--rpm", "40", "--wob-klbf", "15", "--duration-s", "60", "--transient-s", "30",
            "--trajectory", str(f), "--no-plot")
    assert p.returncode == 0, p.stderr
    assert_frame_equal(df, pl.read_parquet(f))
    assert df.columns == ["t_s", "x_m", "v_m_s", "phi_rad", "phi_dot_rad_s", "phi_mr_rad", "wob_n", "tob_n_m"]
    assert df["t_s"][0] == 0.0 and abs(df["t_s"][-1] - 60.0) < 0.006


def frames_equal_but_wall(a: pl.DataFrame, b: pl.DataFrame):
    drop = [c for c in ("wall_ms",) if c in a.columns]
    assert_frame_equal(a.drop(drop), b.drop(drop))


def test_grid_equals_cli_tables(tmp_path):
    r = drillsweep.grid(rpm=(60, 200, 6), wob_klbf=(4, 12, 3), kc_n_per_m=1.09e7, depth_m=1800,
                        census=2, threads=2, progress=False)
    out = tmp_path / "g"
    p = cli("grid", "--rpm", "60:200:6", "--wob-klbf", "4:12:3", "--kc-n-per-m", "1.09e7",
            "--depth-m", "1800", "--census", "2", "--threads", "2", "--out", str(out), "--quiet", "--no-plot")
    assert p.returncode == 0, p.stderr
    assert r.cases.height == 18
    frames_equal_but_wall(r.cases, pl.read_parquet(out / "cases.parquet"))
    frames_equal_but_wall(r.maxima, pl.read_parquet(out / "maxima.parquet"))
    frames_equal_but_wall(r.attractors, pl.read_parquet(out / "attractors.parquet"))
    # The same rows on one thread.
    one = drillsweep.grid(rpm=(60, 200, 6), wob_klbf=(4, 12, 3), kc_n_per_m=1.09e7, depth_m=1800,
                          census=2, threads=1, progress=False)
    frames_equal_but_wall(one.cases, r.cases)


def test_refined_grid_equals_cli(tmp_path):
    r = drillsweep.grid(rpm=(40, 200, 5), wob_klbf=[4, 8, 12], duration_s=20, transient_s=10,
                        refine=2, progress=False)
    out = tmp_path / "r"
    p = cli("grid", "--rpm", "40:200:5", "--wob-klbf", "4,8,12", "--duration-s", "20", "--transient-s", "10",
            "--refine", "2", "--out", str(out), "--quiet", "--no-plot")
    assert p.returncode == 0, p.stderr
    assert r.cases["refine_level"].max() == 2
    frames_equal_but_wall(r.cases, pl.read_parquet(out / "cases.parquet"))
    frames_equal_but_wall(r.maxima, pl.read_parquet(out / "maxima.parquet"))


def test_main_job_equals_cli_run_and_writes_a_plottable_folder(tmp_path):
    spec = ROOT / "sweeps" / "reservoir-section.toml"
    r = drillsweep.run(spec, progress=False)
    out = tmp_path / "cli"
    p = cli("run", str(spec), "--out", str(out), "--quiet", "--no-plot")
    assert p.returncode == 0, p.stderr
    frames_equal_but_wall(r.cases, pl.read_parquet(out / "cases.parquet"))
    frames_equal_but_wall(r.maxima, pl.read_parquet(out / "maxima.parquet"))
    assert_frame_equal(r.envelope, pl.read_parquet(out / "envelope.parquet"))
    assert_frame_equal(r.operating, pl.read_parquet(out / "operating.parquet"))
    assert r.manifest["spec"] == json.loads((out / "manifest.json").read_text())["spec"]
    mine = tmp_path / "py"
    files = r.write(mine, plot=True)
    assert (mine / "bifurcation.png").stat().st_size > 0 and any(f.endswith("envelope.png") for f in files)
    q = cli("plot", str(mine))
    assert q.returncode == 0, q.stderr
    with pytest.raises(ValueError, match="already holds results"):
        r.write(mine)


def test_continuation_equals_cli_continue(tmp_path):
    r = drillsweep.continuation(param="rpm", from_=20, to=200, depth_m=1800, wob_klbf=10,
                                kc_n_per_m=1.09e7, set={"s0_m": 0})
    out = tmp_path / "c"
    p = cli("continue", "--param", "rpm", "--from", "20", "--to", "200", "--depth-m", "1800",
            "--wob-klbf", "10", "--kc-n-per-m", "1.09e7", "--set", "s0_m=0", "--out", str(out), "--no-plot")
    assert p.returncode == 0, p.stderr
    assert_frame_equal(r.branches, pl.read_parquet(out / "branches.parquet"))
    assert_frame_equal(r.points, pl.read_parquet(out / "points.parquet"))
    hopf = r.points.filter(pl.col("kind") == "hopf")["param_value"]
    # The Hopf point of the project's own test (docs/continuation.md).
    assert hopf.len() == 1 and abs(hopf[0] - 33.127297) < 1e-5
    r.write(tmp_path / "py", plot=True)
    assert (tmp_path / "py" / "branches.parquet").exists()
    # The same continuation as a spec (sweeps/continue-shale-1800m.toml).
    spec = drillsweep.run(ROOT / "sweeps" / "continue-shale-1800m.toml", progress=False)
    assert spec.points.filter(pl.col("kind") == "hopf").height == 1


def test_a_regime_that_lasts_the_whole_cap_is_reported():
    """The README's example: from rest at 1800 m, 120 rpm, 10 klbf the bit
    stick-slips for the whole cap without settling on an attractor."""
    s = drillsweep.simulate(depth_m=1800, rpm=120, wob_klbf=10, kc_n_per_m=1.09e7)
    assert s["regime"] == "unsettled"
    assert s["persistent_regime"] == "stick_slip"
    assert s["persistent_s"] >= 2000


def test_flag_names_name_parameters():
    """One vocabulary: the CLI's flag names, without dashes, name a
    continued parameter, a second parameter and a --set key alike."""
    r = drillsweep.continuation(param="kc_n_per_m", from_=1.0e7, to=1.2e7, depth_m=1800, rpm=120,
                                wob_klbf=10, set={"s0_m": 0}, max_points=4, threads=1)
    assert set(r.branches["param"].to_list()) == {"k_c_n_per_m"}
    s = drillsweep.simulate(window="fixed", duration_s=1, transient_s=0, set={"kc_n_per_m": 2e7})
    assert s["params"]["formation"]["k_c_n_per_m"] == 2e7


def test_envelope_equals_cli_envelope(tmp_path):
    r = drillsweep.envelope(depth_m=1800, wob_klbf=[6, 10], kc_n_per_m=1.09e7, rpm=(20, 200),
                            check_starts=2)
    out = tmp_path / "e"
    p = cli("envelope", "--depth-m", "1800", "--wob-klbf", "6,10", "--kc-n-per-m", "1.09e7",
            "--rpm", "20:200", "--check-starts", "2", "--out", str(out), "--no-plot")
    assert p.returncode == 0, p.stderr
    assert_frame_equal(r.envelope, pl.read_parquet(out / "envelope.parquet"))
    assert set(r.envelope["class"].unique()) <= {"smooth_only", "bistable", "stick_slip_only", "bit_bounce",
                                                 "stick_slip_and_bit_bounce", "unsettled"}
    # At given depths the stick-slip edge is where the lobed model's tori
    # end (default "auto"): 92.13 and 132.21 rpm (docs/envelope.md).
    ends = r.envelope.filter(pl.col("bound_to") == "torus_end").sort("f_b_klbf")["rpm_to"].to_list()
    assert [round(e, 1) for e in ends] == [92.1, 132.2], r.envelope


def test_envelope_at_every_sample_of_a_well_equals_cli(tmp_path):
    spec = ROOT / "sweeps" / "reservoir-section.toml"
    r = drillsweep.envelope(well=spec, check_starts=0, verify_samples=3)
    out = tmp_path / "w"
    p = cli("envelope", "--well", str(spec), "--check-starts", "0", "--verify-samples", "3",
            "--out", str(out), "--no-plot")
    assert p.returncode == 0, p.stderr
    for t in ("envelope", "operating", "verify"):
        assert_frame_equal(getattr(r, t), pl.read_parquet(out / f"{t}.parquet"))
    assert r.operating.height == 1361 and set(r.operating["method"].unique()) == {"tracked"}
    assert r.verify["same_intervals"].all() and r.verify["max_edge_diff_rpm"].max() < 0.05
    with pytest.raises(ValueError, match="method"):
        drillsweep.envelope(well=spec, method="fast")
    with pytest.raises(ValueError, match="stick_slip_edge"):
        drillsweep.envelope(well=spec, stick_slip_edge="lobes")
    # The lobed edge is computed only where the rig's speed lies within 25 %
    # below the flat fold: on the sample well nowhere (the rig runs at
    # 163-176 rpm, the flat folds lie at 74-82 rpm), so the same tables.
    lobed = drillsweep.envelope(well=spec, check_starts=0, stick_slip_edge="runs")
    for t in ("envelope", "operating"):
        assert_frame_equal(getattr(lobed, t), getattr(r, t))


# One refusal of each class the command line's e2e tests check, with the
# field its message names.
REFUSALS = [
    (lambda: drillsweep.simulate(rpm=-5), "omega_mr_rad_s"),
    (lambda: drillsweep.simulate(depth_m=float("nan")), "depth_m"),
    (lambda: drillsweep.simulate(window="sometimes"), "--window"),
    (lambda: drillsweep.simulate(start="sideways"), "--start"),
    (lambda: drillsweep.simulate(method="euler"), "--method"),
    (lambda: drillsweep.simulate(census=10**9), "--census"),
    (lambda: drillsweep.simulate(census=-1), "--census"),
    (lambda: drillsweep.simulate(window="fixed", max_duration_s=100), "--max-duration-s"),
    (lambda: drillsweep.simulate(duration_s=10, transient_s=20), "transient"),
    (lambda: drillsweep.simulate(set={"nope": 1}), "nope"),
    (lambda: drillsweep.simulate(set=["mu_e"]), "mu_e"),
    (lambda: drillsweep.simulate(set={"mu_e": "high"}), "mu_e"),
    (lambda: drillsweep.simulate(rpm=60, omega_rad_s=6), "--omega-rad-s"),
    (lambda: drillsweep.simulate(wob_klbf="ten"), "--wob-klbf"),
    (lambda: drillsweep.trajectory(record_dt_s=0), "--record-dt-s"),
    (lambda: drillsweep.grid(rpm="abc", progress=False), "omega_mr_rpm"),
    (lambda: drillsweep.grid(rpm=(40, 200), progress=False), "rpm"),
    (lambda: drillsweep.grid(rpm=[], progress=False), "rpm"),
    (lambda: drillsweep.grid(rpm=(1, 200, 10**6), wob_klbf=(1, 20, 10**3), progress=False), "cases"),
    (lambda: drillsweep.grid(axes={"nope": [1, 2]}, progress=False), "nope"),
    (lambda: drillsweep.grid(rpm=60, threads=10**6, progress=False), "--threads"),
    (lambda: drillsweep.run(ROOT / "sweeps" / "continue-shale-1800m.toml", census=4, progress=False),
     "continuation spec"),
    (lambda: drillsweep.run(ROOT / "sweeps" / "reservoir-section.toml", step_m=-5, progress=False), "step"),
    (lambda: drillsweep.continuation(param="nope", from_=20, to=200), "--param"),
    (lambda: drillsweep.continuation(param="rpm", from_=20, to=200, second=("wob_klbf",)), "second"),
    (lambda: drillsweep.continuation(param="rpm", from_=20, to=200, start="sideways"), "--start"),
    (lambda: drillsweep.envelope(depth_m=1800), "--wob-klbf"),
    (lambda: drillsweep.envelope(depth_m=1800, wob_klbf=10, rpm=(200,)), "rpm"),
    (lambda: drillsweep.envelope(depth_m=1800, wob_klbf=10, check_starts=-1), "--check-starts"),
    # Nothing given is dropped: what a call cannot use is refused naming it.
    (lambda: drillsweep.envelope(depth_m=1800, wob_klbf=10, at_depth_m=1500), "--at-depth-m"),
    (lambda: drillsweep.envelope(well=ROOT / "sweeps" / "reservoir-section.toml", kc_n_per_m=1e7),
     "--kc-n-per-m"),
    (lambda: drillsweep.continuation(param="depth_m", from_=1470, to=1480, rpm=120,
                                     well=ROOT / "sweeps" / "reservoir-section.toml"), "--rpm"),
    # Negative counts reach the flag's own check.
    (lambda: drillsweep.grid(rpm=60, refine=-1, progress=False), "--refine"),
    (lambda: drillsweep.grid(rpm=60, max_cases=-1, progress=False), "--max-cases"),
    (lambda: drillsweep.simulate(max_duration_s=1e-9), "--max-duration-s 1e-9"),
]


@pytest.mark.parametrize("call,field", REFUSALS)
def test_bad_input_raises_value_error_naming_the_field(call, field):
    with pytest.raises(ValueError) as e:
        call()
    assert field in str(e.value)


def test_unreadable_files_raise_os_error(tmp_path):
    with pytest.raises(OSError, match="nope.toml"):
        drillsweep.run(tmp_path / "nope.toml", progress=False)
    with pytest.raises(OSError):
        drillsweep.simulate(params=tmp_path / "missing.toml")


def test_bad_spec_raises_value_error_naming_file_and_field(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('name = "bad"\n[grid]\nomega_mr_rpm = "fast"\n')
    with pytest.raises(ValueError, match="bad.toml"):
        drillsweep.run(f, progress=False)
    # A two-value range given three is refused, not cut to two.
    wells = ROOT / "sweeps" / "wells"
    text = (ROOT / "sweeps" / "reservoir-section.toml").read_text()
    text = text.replace("rpm = [20.0, 200.0]", "rpm = [20.0, 100.0, 200.0]").replace('"wells/', f'"{wells}/')
    f.write_text(text)
    with pytest.raises(ValueError, match="expected two values"):
        drillsweep.run(f, progress=False)


def engine_threads() -> list:
    """The engine's threads alive in this process (its workers are named
    drillsweep-N, the thread that waits on them drillsweep-run)."""
    names = []
    for t in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{t}/comm") as f:
                names.append(f.read().strip())
        except FileNotFoundError:  # ended while listed
            pass
    return [n for n in names if n.startswith("drillsweep")]


@pytest.fixture
def python_handles_sigint():
    """Python's own Ctrl-C handler for the test: a process started in the
    background by a shell without job control inherits SIGINT ignored, and
    Python then leaves it ignored (no KeyboardInterrupt at all)."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_interrupts_a_grid_and_leaves_no_thread(python_handles_sigint):
    seen = []
    # A grid that takes far longer than the test (a 16-start census of 400
    # cells); SIGINT is sent once the first case is done, a point the run
    # creates (its progress report), not a guessed time.
    sent = []
    # Threads other tests left (Dask's client keeps one): the call must add
    # none.
    before = threading.active_count()

    def progress(done, planned, finished):
        seen.extend(engine_threads())
        if done >= 1 and not sent:
            sent.append(done)
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        drillsweep._drillsweep.grid(
            ["--rpm", "40:200:20", "--wob-klbf", "2:20:20", "--kc-n-per-m", "1.09e7",
             "--depth-m", "1800", "--census", "16", "--threads", "2"],
            progress,
        )
    # How soon control returns is measured by scripts/bench-python.py, not
    # here: a test does not time the machine.
    # The engine ran on its named threads (two workers and the waiting one)...
    assert {"drillsweep-0", "drillsweep-1", "drillsweep-run"} <= set(seen)
    # ...which were joined before the call returned (the kernel may list a
    # joined thread a moment longer while it reaps it: waited for, up to 10 s).
    deadline = time.monotonic() + 10
    while engine_threads() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert engine_threads() == []
    assert threading.active_count() <= before


def test_progress_callback_counts_every_case():
    seen = []
    drillsweep._drillsweep.grid(["--rpm", "60,120", "--wob-klbf", "4,8,12", "--threads", "2"],
                                lambda d, n, f: seen.append((d, n, f)))
    assert seen[-1] == (6, 6, True)


def test_shards_written_and_merged_equal_one_run(tmp_path):
    kw = dict(rpm=(60, 140, 5), wob_klbf=[6, 10], depth_m=1800, kc_n_per_m=1.09e7, window="fixed",
              duration_s=20, transient_s=10, progress=False, name="sharded")
    whole = drillsweep.grid(**kw)
    folders = []
    for k in range(3):
        r = drillsweep.grid(shard=(k, 3), **kw)
        assert r.manifest["shard"] == {"index": k, "count": 3}
        assert r.manifest["cases"]["total_in_sweep"] == 10
        folders.append(tmp_path / f"shard-{k}-of-3")
        r.write(folders[-1])
    assert sum(drillsweep.load(f).cases.height for f in folders) == 10
    # Not all shards: refused unless partial.
    with pytest.raises(ValueError, match="missing"):
        drillsweep.merge(folders[:2], out=tmp_path / "part")
    m = drillsweep.merge(folders, out=tmp_path / "merged")
    assert m.manifest["status"] == "complete"
    for t in ("cases", "maxima"):
        assert_frame_equal(getattr(m, t).drop("wall_ms", strict=False),
                           getattr(whole, t).drop("wall_ms", strict=False))
    # The merged folder is the command line's: a CLI shard merges with them.
    p = cli("merge", *map(str, folders), "--out", str(tmp_path / "cli"), "--no-plot")
    assert p.returncode == 0, p.stderr
    assert_frame_equal(pl.read_parquet(tmp_path / "cli" / "cases.parquet").drop("wall_ms"),
                       whole.cases.drop("wall_ms"))
    for bad in [(3, 3), (-1, 2), (0.5, 2), (1,), "0/2"]:
        with pytest.raises(ValueError, match="shard"):
            drillsweep.grid(shard=bad, **kw)


def test_envelope_shards_merged_equal_one_run(tmp_path):
    # The flat cycles' edge: the tori take minutes at 14 klbf, and shards
    # are what this checks.
    kw = dict(depth_m=1800, wob_klbf=[6, 10, 14], kc_n_per_m=1.09e7, rpm=(20, 200), check_starts=0,
              stick_slip_edge="flat_cycles")
    whole = drillsweep.envelope(**kw)
    folders = [tmp_path / f"e-{k}" for k in range(2)]
    for k, f in enumerate(folders):
        r = drillsweep.envelope(shard=(k, 2), out=f, **kw)
        assert r.manifest["shard"] == {"index": k, "count": 2}
    m = drillsweep.merge(folders, out=tmp_path / "merged")
    assert_frame_equal(m.envelope, whole.envelope)
    with pytest.raises(ValueError, match="out="):
        drillsweep.envelope(shard=(0, 2), **kw)


def test_report_is_the_commands_page(tmp_path):
    """drillsweep.report writes the page `drillsweep report` writes, from
    the same tables; a folder that is not a result is a ValueError."""
    r = drillsweep.grid(rpm=(60, 140, 3), wob_klbf=[6, 10], depth_m=1800, kc_n_per_m=1.09e7,
                        window="fixed", duration_s=20, transient_s=10, progress=False, name="paged")
    files = r.write(tmp_path / "g", plot=True)
    page = tmp_path / "g" / "report.html"
    assert os.fspath(page) in files
    assert drillsweep.report(tmp_path / "g") == os.fspath(page)
    ours = page.read_text()
    p = cli("report", str(tmp_path / "g"))
    assert p.returncode == 0, p.stderr
    assert page.read_text() == ours
    assert '"rows":6' in ours and "Grid `paged`" in ours
    with pytest.raises(ValueError, match="no such folder"):
        drillsweep.report(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="not a drillsweep result folder"):
        drillsweep.report(tmp_path / "empty")
