// drillsweep report: draws the pictures and tables of a result folder from
// the JSON embedded in the page. Plain JavaScript, no library, no network.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("data").textContent);
  const M = D.meta;
  const NS = "http://www.w3.org/2000/svg";
  const root = document.getElementById("report");
  const tipBox = document.getElementById("tip");

  // ---- tables ---------------------------------------------------------
  const T = {};
  for (const [name, t] of Object.entries(D.tables)) {
    const cols = {}, types = {}, order = [];
    for (const c of t.columns) {
      let v = c.v;
      if (c.type === "s") v = v.map((k) => (k === null ? null : c.dict[k]));
      else if (c.type === "b") v = v.map((b) => (b === null ? null : b === 1));
      cols[c.name] = v;
      types[c.name] = c.type;
      order.push(c.name);
    }
    T[name] = { name, file: t.file, rows: t.rows, of: t.of, cols, types, order };
  }

  // ---- helpers ----------------------------------------------------------
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") e.textContent = v;
      else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const k of kids) if (k !== null && k !== undefined) e.append(k);
    return e;
  }
  function svg(tag, attrs, parent) {
    const e = document.createElementNS(NS, tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (parent) parent.append(e);
    return e;
  }
  function fmt(v) {
    if (v === null || v === undefined) return "";
    if (typeof v === "boolean") return v ? "true" : "false";
    if (typeof v === "number") {
      if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
      const a = Math.abs(v);
      return a !== 0 && (a < 1e-3 || a >= 1e7) ? v.toExponential(6) : String(Number(v.toPrecision(7)));
    }
    return String(v);
  }
  const regimeOf = {}, classOf = {};
  for (const [n, c, l] of M.palette.regimes) regimeOf[n] = { color: c, label: l };
  for (const [n, c, l] of M.palette.classes) classOf[n] = { color: c, label: l };
  const regimeColor = (r) => (regimeOf[r] ? regimeOf[r].color : M.palette.failed);
  const classColor = (c) => (classOf[c] ? classOf[c].color : M.palette.failed);
  const FAMILY = { steady_rotation: "#333333", cycle: "#00963c", torus: "#e08a00", doubled: "#a028aa" };
  const familyColor = (f) => FAMILY[f] || "#1e5adc";

  function showTip(ev, rows) {
    tipBox.replaceChildren(kv(rows));
    tipBox.hidden = false;
    const x = Math.min(ev.clientX + 14, window.innerWidth - tipBox.offsetWidth - 8);
    const y = Math.min(ev.clientY + 14, window.innerHeight - tipBox.offsetHeight - 8);
    tipBox.style.left = x + "px";
    tipBox.style.top = y + "px";
  }
  function hideTip() { tipBox.hidden = true; }
  function kv(rows) {
    const t = el("table", { class: "kv" });
    for (const [k, v] of rows) t.append(el("tr", {}, el("td", { text: k }), el("td", { text: fmt(v) })));
    return t;
  }
  function kvOf(cls, rows) { const t = kv(rows); t.classList.add(cls); return t; }
  function rowPairs(t, i, names) {
    return (names || t.order).filter((n) => n in t.cols).map((n) => [n, t.cols[n][i]]);
  }
  function lowerBound(a, x) {
    let lo = 0, hi = a.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (a[m] < x) lo = m + 1; else hi = m; }
    return lo;
  }
  function nearestIndex(sorted, x) {
    const i = lowerBound(sorted, x);
    if (i <= 0) return 0;
    if (i >= sorted.length) return sorted.length - 1;
    return x - sorted[i - 1] <= sorted[i] - x ? i - 1 : i;
  }
  function extent(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) if (v !== null && Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
    if (lo === Infinity) return [0, 1];
    if (lo === hi) return [lo - 0.5 * (Math.abs(lo) || 1), hi + 0.5 * (Math.abs(hi) || 1)];
    return [lo, hi];
  }
  function pad([a, b], f) { const d = (b - a) * f; return [a - d, b + d]; }
  function scale(d0, d1, r0, r1) {
    const s = (v) => r0 + ((v - d0) / (d1 - d0)) * (r1 - r0);
    s.inv = (p) => d0 + ((p - r0) / (r1 - r0)) * (d1 - d0);
    s.domain = [d0, d1];
    s.ticks = (n) => {
      const span = Math.abs(d1 - d0), raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
      const step = [1, 2, 5, 10].map((m) => m * p).find((s2) => s2 >= raw) || raw;
      const lo = Math.min(d0, d1), hi = Math.max(d0, d1), out = [];
      for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
      return out;
    };
    return s;
  }

  // A chart: an SVG with a plot area, axes, a hover layer.
  function frame(w, h, m) {
    const s = svg("svg", { class: "chart", viewBox: `0 0 ${w} ${h}`, width: w, height: h });
    const box = { x0: m.l, x1: w - m.r, y0: m.t, y1: h - m.b };
    return { s, box, w, h };
  }
  function axes(f, xs, ys, xl, yl) {
    const { s, box } = f;
    const g = svg("g", { class: "grid" }, s), a = svg("g", { class: "axis" }, s);
    for (const t of xs.ticks(8)) {
      const x = xs(t);
      svg("line", { x1: x, x2: x, y1: box.y0, y2: box.y1 }, g);
      svg("line", { x1: x, x2: x, y1: box.y1, y2: box.y1 + 4 }, a);
      svg("text", { x, y: box.y1 + 15, "text-anchor": "middle", class: "xtick" }, a).textContent = fmt(t);
    }
    for (const t of ys.ticks(6)) {
      const y = ys(t);
      svg("line", { x1: box.x0, x2: box.x1, y1: y, y2: y }, g);
      svg("line", { x1: box.x0 - 4, x2: box.x0, y1: y, y2: y }, a);
      svg("text", { x: box.x0 - 6, y: y + 4, "text-anchor": "end", class: "ytick" }, a).textContent = fmt(t);
    }
    svg("rect", { x: box.x0, y: box.y0, width: box.x1 - box.x0, height: box.y1 - box.y0, fill: "none", stroke: "#555" }, a);
    svg("text", { x: (box.x0 + box.x1) / 2, y: f.h - 4, "text-anchor": "middle" }, a).textContent = xl;
    svg("text", { x: 12, y: (box.y0 + box.y1) / 2, "text-anchor": "middle", transform: `rotate(-90 12 ${(box.y0 + box.y1) / 2})` }, a).textContent = yl;
  }
  // A layer that shows only what falls in the plot area (a nested SVG
  // viewport in the same coordinates).
  function clipped(parent, box) {
    const w = box.x1 - box.x0, h = box.y1 - box.y0;
    return svg("svg", { x: box.x0, y: box.y0, width: w, height: h, viewBox: `${box.x0} ${box.y0} ${w} ${h}`, overflow: "hidden" }, parent);
  }
  function legend(items) {
    const l = el("div", { class: "legend" });
    for (const [color, label, style] of items) {
      l.append(el("span", {}, el("span", { class: "sw", style: `background:${color};${style || ""}` }), label));
    }
    return l;
  }
  function pointer(f, ev) {
    const r = f.s.getBoundingClientRect();
    return [((ev.clientX - r.left) / r.width) * f.w, ((ev.clientY - r.top) / r.height) * f.h];
  }

  // Zoom along one axis of a chart: drag across it, or give the range;
  // double-click or Reset returns to the whole.
  function zoomer(card, f, axis, full, unit, draw) {
    let dom = full.slice();
    const lo = el("input", { type: "number", step: "any", "data-zoom": "from" });
    const hi = el("input", { type: "number", step: "any", "data-zoom": "to" });
    const set = (a, b) => {
      if (!(b > a)) return;
      dom = [a, b];
      lo.value = fmt(a); hi.value = fmt(b);
      f.s.dataset.domain = `${a},${b}`;
      draw(dom);
    };
    const ctl = el("div", { class: "controls" }, `Zoom on ${unit}: from `, lo, " to ", hi,
      el("button", { type: "button", "data-zoom": "apply", onclick: () => set(Number(lo.value), Number(hi.value)) }, "Apply"),
      el("button", { type: "button", "data-zoom": "reset", onclick: () => set(full[0], full[1]) }, "Reset"),
      el("span", { text: " (or drag across the plot; double-click resets)" }));
    card.append(ctl);
    let start = null, band = null, dragged = false;
    // A drag ends in a click on the plot: it zooms, it does not select.
    f.s.addEventListener("click", (ev) => { if (dragged) { dragged = false; ev.stopImmediatePropagation(); } }, true);
    const coord = (ev) => pointer(f, ev)[axis === "x" ? 0 : 1];
    f.s.addEventListener("mousedown", (ev) => {
      start = coord(ev);
      band = svg("rect", { class: "sel" }, f.s);
    });
    window.addEventListener("mousemove", (ev) => {
      if (start === null) return;
      const c = coord(ev), a = Math.min(start, c), b = Math.max(start, c), { box } = f;
      if (axis === "x") Object.entries({ x: a, width: b - a, y: box.y0, height: box.y1 - box.y0 }).forEach(([k, v]) => band.setAttribute(k, v));
      else Object.entries({ y: a, height: b - a, x: box.x0, width: box.x1 - box.x0 }).forEach(([k, v]) => band.setAttribute(k, v));
    });
    window.addEventListener("mouseup", (ev) => {
      if (start === null) return;
      const c = coord(ev), s0 = start;
      start = null;
      band.remove();
      if (Math.abs(c - s0) < 4) return;
      dragged = true;
      const sc = f.scale(axis), a = sc.inv(s0), b = sc.inv(c);
      set(Math.min(a, b), Math.max(a, b));
    });
    f.s.addEventListener("dblclick", () => set(full[0], full[1]));
    set(full[0], full[1]);
  }

  // A chart zoomed along one axis: `fixed` is the other axis's scale, and
  // `paint(layer, xs, ys, d0, d1)` draws the marks of the range [d0, d1]
  // after the axes. f.scale(axis) is the zoomed scale, for the handlers.
  function zoomable(card, f, axis, full, unit, fixed, labels, paint) {
    const layer = svg("g", {}, f.s);
    let zs = null;
    f.scale = (a) => (a === axis ? zs : fixed);
    Object.assign(f.s.dataset, { left: f.box.x0, right: f.box.x1, width: f.w, top: f.box.y0, bottom: f.box.y1, height: f.h });
    zoomer(card, f, axis, full, unit, ([d0, d1]) => {
      zs = axis === "x" ? scale(d0, d1, f.box.x0, f.box.x1) : scale(d0, d1, f.box.y0, f.box.y1);
      const [xs, ys] = axis === "x" ? [zs, fixed] : [fixed, zs];
      layer.replaceChildren();
      axes({ s: layer, box: f.box, w: f.w, h: f.h }, xs, ys, labels[0], labels[1]);
      paint(layer, xs, ys, d0, d1);
    });
  }

  // ---- the selected row -------------------------------------------------
  const details = el("aside", { id: "details" }, el("h2", { text: "Selected" }),
    el("p", { text: "Click a cell, a bar, a depth or a table row to see it here." }));
  function commandFor(t, i) {
    const c = t.cols, q = (n) => fmt(c[n][i]);
    if (t.name === "cases") {
      const id = q("case_id");
      return `drillsweep simulate --depth-m ${q("depth_m")} --rpm ${q("omega_mr_rpm")} --wob-n ${q("f_b_n")} --kc-n-per-m ${q("k_c_n_per_m")} --plot-dir ${M.folder || "DIR"}/cases/${id}`;
    }
    if (t.name === "operating" || t.name === "envelope") {
      const env = D.tables.envelope ? T.envelope : null;
      const r = env ? extent(env.cols.rpm_from.concat(env.cols.rpm_to)) : [20, 200];
      return `drillsweep envelope --depth-m ${q("depth_m")} --wob-klbf ${q("f_b_klbf")} --kc-n-per-m ${q("k_c_n_per_m")} --rpm ${fmt(r[0])}:${fmt(r[1])}`;
    }
    return null;
  }
  function select(name, i, extra) {
    const t = T[name];
    details.dataset.table = name;
    details.dataset.row = i;
    details.replaceChildren(el("h2", { text: `${t.file}, row ${i}` }), kv(rowPairs(t, i)));
    const cmd = commandFor(t, i);
    if (cmd) {
      details.append(el("h3", { text: "Run it again" }), el("pre", { class: "cmd", text: cmd }));
      if (M.set && M.set.length) details.append(el("p", { text: `with the run's --set ${M.set.join(" --set ")}` }));
    }
    if (name === "cases") {
      const id = String(t.cols.case_id[i]);
      const pic = M.case_pictures[id];
      if (pic) details.append(el("h3", { text: "Trajectory" }), el("img", { src: pic, alt: `case ${id}` }));
      else details.append(el("p", { text: `No trajectory picture in the folder for case ${id} (the command above writes cases/${id}/case.svg; run report again to show it).` }));
      if (T.attractors) {
        const a = T.attractors, rows = [];
        for (let j = 0; j < a.rows; j++) if (a.cols.case_id[j] === t.cols.case_id[i]) rows.push(j);
        if (rows.length) {
          details.append(el("h3", { text: `Attractors of case ${id}` }));
          for (const j of rows) details.append(kvOf("attractor", rowPairs(a, j, ["attractor_id", "regime", "kind", "basin_fraction", "period_s", "x_max_max_m", "stick_fraction", "bounce_fraction", "reached_from_rest"])));
        }
      }
    }
    if (extra) details.append(extra);
    for (const tr of document.querySelectorAll("tr.selected")) tr.classList.remove("selected");
    const tr = document.querySelector(`table.data[data-table="${name}"] tr[data-row="${i}"]`);
    if (tr) tr.classList.add("selected");
  }

  // ---- the envelope along a well -----------------------------------------
  function envelopeWell(card) {
    const op = T.operating, env = T.envelope, c = op.cols, e = env.cols;
    const key = (d, w, k) => `${d}|${w}|${k}`;
    const byKey = new Map();
    for (let j = 0; j < env.rows; j++) {
      const k = key(e.depth_m[j], e.f_b_klbf[j], e.k_c_n_per_m[j]);
      if (!byKey.has(k)) byKey.set(k, []);
      byKey.get(k).push(j);
    }
    const order = [...Array(op.rows).keys()].filter((i) => c.depth_m[i] !== null).sort((a, b) => c.depth_m[a] - c.depth_m[b]);
    if (!order.length) { card.append(el("p", { text: "No sample has a depth." })); return; }
    const depth = order.map((i) => c.depth_m[i]);
    const top = order.map((i, n) => (c.from_m && c.from_m[i] !== null ? c.from_m[i] : n > 0 ? (depth[n - 1] + depth[n]) / 2 : depth[n]));
    const bot = order.map((i, n) => (c.to_m && c.to_m[i] !== null ? c.to_m[i] : n + 1 < depth.length ? (depth[n] + depth[n + 1]) / 2 : depth[n]));
    const ivs = order.map((i) => byKey.get(key(c.depth_m[i], c.f_b_klbf[i], c.k_c_n_per_m[i])) || []);
    const rpm = pad(extent(e.rpm_from.concat(e.rpm_to, c.rig_rpm)), 0.01);
    const f = frame(960, 640, { l: 70, r: 16, t: 10, b: 36 });
    f.s.dataset.chart = "envelope_well";
    card.append(legend(M.palette.classes.map(([n, col, l]) => [col, l]).concat([["#000", "rig's logged rpm", "height:2px;"]])));
    card.append(f.s);
    const paint = (layer, xs, ys, d0, d1) => {
      const clip = clipped(layer, f.box);
      const runs = [];
      let open = new Map();
      const first = Math.max(0, lowerBound(bot, d0) - 1), last = Math.min(order.length, lowerBound(top, d1) + 1);
      for (let n = first; n < last; n++) {
        const y0 = Math.round(ys(Math.max(top[n], d0)) * 2) / 2, y1 = Math.round(ys(Math.min(bot[n], d1)) * 2) / 2;
        if (y1 <= y0) continue;
        const next = new Map();
        for (const j of ivs[n]) {
          const x0 = Math.round(xs(e.rpm_from[j]) * 2) / 2, x1 = Math.round(xs(e.rpm_to[j]) * 2) / 2, cl = e.class[j];
          const k = `${cl}|${x0}|${x1}`;
          let r = open.get(k);
          if (r && Math.abs(r.y1 - y0) <= 1) r.y1 = y1;
          else { r = { x0, x1, y0, y1, cl }; runs.push(r); }
          next.set(k, r);
        }
        open = next;
      }
      const paths = new Map();
      for (const r of runs) paths.set(r.cl, (paths.get(r.cl) || "") + `M${r.x0} ${r.y0}H${r.x1}V${r.y1}H${r.x0}Z`);
      for (const [cl, d] of paths) svg("path", { d, fill: classColor(cl), "data-class": cl }, clip);
      let trace = "";
      for (let n = first; n < last; n++) {
        const v = c.rig_rpm[order[n]];
        if (v === null) continue;
        trace += `${trace ? "L" : "M"}${xs(v).toFixed(1)} ${ys(depth[n]).toFixed(1)}`;
      }
      svg("path", { d: trace, fill: "none", stroke: "#000", "stroke-width": 1.2, "data-trace": "rig_rpm" }, clip);
      f.hoverLine = svg("line", { class: "hover", x1: f.box.x0, x2: f.box.x1, visibility: "hidden" }, layer);
    };
    const at = (ev) => {
      const [, y] = pointer(f, ev);
      if (y < f.box.y0 || y > f.box.y1) return -1;
      return nearestIndex(depth, f.scale("y").inv(y));
    };
    const advice = (n) => {
      const i = order[n];
      return [["depth_m", c.depth_m[i]], ["WOB, klbf", c.f_b_klbf[i]], ["rig rpm", c.rig_rpm[i]], ["class at the rig's rpm", c.class[i]],
        ["safe margin, rpm", c.safe_margin_rpm[i]], ["smooth only up at, rpm", c.smooth_rpm_up[i]], ["smooth only down at, rpm", c.smooth_rpm_down[i]],
        ["smooth only below WOB, klbf", c.smooth_wob_down_klbf[i]], ["method", c.method[i]]]
        .concat(ivs[n].map((j) => [`${fmt(e.rpm_from[j])}-${fmt(e.rpm_to[j])} rpm`, e.class[j]]));
    };
    f.s.addEventListener("mousemove", (ev) => {
      const n = at(ev);
      if (n < 0) { hideTip(); return; }
      const y = f.scale("y")(depth[n]);
      f.hoverLine.setAttribute("y1", y); f.hoverLine.setAttribute("y2", y); f.hoverLine.setAttribute("visibility", "visible");
      showTip(ev, advice(n));
    });
    f.s.addEventListener("mouseleave", hideTip);
    f.s.addEventListener("click", (ev) => {
      const n = at(ev);
      if (n < 0) return;
      const list = el("div", {}, el("h3", { text: "Its envelope (envelope.parquet)" }));
      for (const j of ivs[n]) list.append(kv(rowPairs(env, j, ["rpm_from", "rpm_to", "class", "bound_from", "bound_to", "check_rpm", "check_agrees", "method"])));
      select("operating", order[n], list);
    });
    zoomable(card, f, "y", [top[0], bot[bot.length - 1]], "depth, m", scale(rpm[0], rpm[1], f.box.x0, f.box.x1),
      ["rotary speed, rpm", "depth, m (down)"], paint);
  }

  // ---- the envelope at given depths and WOBs ------------------------------
  function envelopePairs(card) {
    const env = T.envelope, e = env.cols;
    const depths = [...new Set(e.depth_m.filter((d) => d !== null))].sort((a, b) => a - b);
    const rpm = pad(extent(e.rpm_from.concat(e.rpm_to)), 0.01);
    card.append(legend(M.palette.classes.map(([n, col, l]) => [col, l])));
    for (const d of depths) {
      const rows = [...Array(env.rows).keys()].filter((j) => e.depth_m[j] === d);
      const wobs = [...new Set(rows.map((j) => e.f_b_klbf[j]))].sort((a, b) => a - b);
      const f = frame(960, 60 + 26 * wobs.length, { l: 70, r: 16, t: 24, b: 36 });
      f.s.dataset.chart = "envelope_pairs";
      const xs = scale(rpm[0], rpm[1], f.box.x0, f.box.x1);
      const ys = scale(-0.5, wobs.length - 0.5, f.box.y1, f.box.y0);
      axes(f, xs, { ...scale(0, 1, 0, 1), ticks: () => [] }, "rotary speed, rpm", "WOB, klbf");
      svg("text", { x: f.box.x0, y: 16 }, f.s).textContent = `depth ${fmt(d)} m`;
      wobs.forEach((w, k) => { svg("text", { x: f.box.x0 - 6, y: ys(k) + 4, "text-anchor": "end" }, f.s).textContent = fmt(w); });
      for (const j of rows) {
        const k = wobs.indexOf(e.f_b_klbf[j]);
        const r = svg("rect", { class: "bar", x: xs(e.rpm_from[j]), width: Math.max(0.5, xs(e.rpm_to[j]) - xs(e.rpm_from[j])), y: ys(k) - 10, height: 20, fill: classColor(e.class[j]), "data-row": j }, f.s);
        r.addEventListener("mousemove", (ev) => showTip(ev, rowPairs(env, j, ["depth_m", "f_b_klbf", "rpm_from", "rpm_to", "class", "bound_from", "bound_to", "check_rpm", "check_regimes", "check_agrees", "error"])));
        r.addEventListener("mouseleave", hideTip);
        r.addEventListener("click", () => select("envelope", j));
        if (e.check_rpm[j] !== null) svg("circle", { cx: xs(e.check_rpm[j]), cy: ys(k), r: 3, fill: e.check_agrees[j] ? "#000" : "#fff", stroke: "#000", "pointer-events": "none" }, f.s);
      }
      card.append(f.s);
    }
    card.append(el("p", { text: "Dots: the census check of each interval (black: it agrees, white: it does not)." }));
  }

  // ---- the bifurcation diagram over depth ----------------------------------
  function depthDiagram(card) {
    const cs = T.cases, c = cs.cols, mx = T.maxima.cols;
    const rowOf = new Map();
    for (let i = 0; i < cs.rows; i++) rowOf.set(c.case_id[i], i);
    const dirs = [...new Set(c.direction)].filter((d) => d !== null);
    const xmm = mx.x_max_m.map((v) => (v === null ? null : v * 1e3));
    const xr = extent(c.depth_m), yr = pad(extent(xmm), 0.04);
    const colorOf = (i) => {
      const r = c.status[i] === "error" ? null : c.regime[i];
      return r === "unsettled" && c.persistent_regime && c.persistent_regime[i] ? [regimeColor(c.persistent_regime[i]), 0.45] : [regimeColor(r), 1];
    };
    card.append(legend(M.palette.regimes.map(([n, col, l]) => [col, l]).concat([[M.palette.failed, "failed"]])));
    for (const dir of dirs.length ? dirs : [null]) {
      const f = frame(960, 330, { l: 70, r: 16, t: 22, b: 36 });
      f.s.dataset.chart = "depth";
      f.s.dataset.direction = dir || "";
      card.append(f.s);
      const ids = [...Array(cs.rows).keys()].filter((i) => c.direction[i] === dir && c.depth_m[i] !== null).sort((a, b) => c.depth_m[a] - c.depth_m[b]);
      const dep = ids.map((i) => c.depth_m[i]);
      const ys = scale(yr[0], yr[1], f.box.y1, f.box.y0);
      const paint = (layer, xs, ys, d0, d1) => {
        svg("text", { x: f.box.x0, y: 15 }, layer).textContent = dir ? `${dir} continuation` : "";
        const paths = new Map(), seen = new Set();
        for (let j = 0; j < xmm.length; j++) {
          const i = rowOf.get(mx.case_id[j]);
          if (i === undefined || c.direction[i] !== dir || xmm[j] === null) continue;
          const d = c.depth_m[i];
          if (d < d0 || d > d1) continue;
          const px = Math.round(xs(d)), py = Math.round(ys(xmm[j]));
          const [col, op] = colorOf(i), k = `${col}${op}`;
          if (seen.has(`${k}|${px}|${py}`)) continue;
          seen.add(`${k}|${px}|${py}`);
          paths.set(k, [col, op, (paths.has(k) ? paths.get(k)[2] : "") + `M${px - 1} ${py - 1}h2v2h-2Z`]);
        }
        for (const [col, op, d] of paths.values()) svg("path", { d, fill: col, "fill-opacity": op }, layer);
        if (c.label) {
          for (const i of ids) {
            const l = c.label[i];
            if (l === null || c.depth_m[i] < d0 || c.depth_m[i] > d1) continue;
            svg("rect", { x: xs(c.depth_m[i]) - 1, y: f.box.y0 - 8, width: 2, height: 6, fill: regimeColor(l) }, layer);
          }
        }
        f.hoverLine = svg("line", { class: "hover", y1: f.box.y0, y2: f.box.y1, visibility: "hidden" }, layer);
      };
      const at = (ev) => {
        const [x] = pointer(f, ev);
        if (x < f.box.x0 || x > f.box.x1 || !ids.length) return -1;
        return ids[nearestIndex(dep, f.scale("x").inv(x))];
      };
      f.s.addEventListener("mousemove", (ev) => {
        const i = at(ev);
        if (i < 0) { hideTip(); return; }
        const x = f.scale("x")(c.depth_m[i]);
        f.hoverLine.setAttribute("x1", x); f.hoverLine.setAttribute("x2", x); f.hoverLine.setAttribute("visibility", "visible");
        showTip(ev, rowPairs(cs, i, ["case_id", "depth_m", "direction", "regime", "persistent_regime", "persistent_s", "label", "omega_mr_rpm", "f_b_n", "k_c_n_per_m", "x_max_min_m", "x_max_max_m", "stick_fraction", "ssi", "error"]));
      });
      f.s.addEventListener("mouseleave", hideTip);
      f.s.addEventListener("click", (ev) => { const i = at(ev); if (i >= 0) select("cases", i); });
      zoomable(card, f, "x", xr, "depth, m", ys, ["depth, m", "x maxima, mm"], paint);
    }
    if (c.label && c.label.some((l) => l !== null)) card.append(el("p", { text: "Ticks above each panel: the rig's reported regime (labels), in the regime's colour." }));
  }

  // ---- a regime map -------------------------------------------------------
  function regimeMap(card, ch) {
    const cs = T.cases, c = cs.cols;
    const axesCols = ch.axes.filter((a) => a in c);
    const xa = axesCols[0], ya = axesCols[1], facets = axesCols.slice(2);
    const colorOf = (i) => {
      if (ch.color === "census_class") return [ch.values[i] === null ? M.palette.failed : classColor(ch.values[i]), 1];
      const r = c.status[i] === "error" ? null : c.regime[i];
      return r === "unsettled" && c.persistent_regime && c.persistent_regime[i] ? [regimeColor(c.persistent_regime[i]), 0.45] : [regimeColor(r), 1];
    };
    card.append(ch.color === "census_class"
      ? legend(M.palette.classes.map(([, col, l]) => [col, l]))
      : legend(M.palette.regimes.map(([, col, l]) => [col, l]).concat([[M.palette.regimes[1][1], "persisted to the cap (lighter)", "opacity:0.45"], [M.palette.failed, "failed"]])));
    const chosen = {};
    const ctl = el("div", { class: "controls" });
    for (const fa of facets) {
      const vals = [...new Set(c[fa])].sort((a, b) => a - b);
      chosen[fa] = vals[0];
      const s = el("select", { "data-facet": fa, onchange: () => { chosen[fa] = Number(s.value); draw(); } });
      for (const v of vals) s.append(el("option", { value: v, text: fmt(v) }));
      ctl.append(`${fa}: `, s);
    }
    if (facets.length) card.append(ctl);
    const holder = el("div");
    card.append(holder);
    const draw = () => {
      const rows = [...Array(cs.rows).keys()].filter((i) => facets.every((fa) => c[fa][i] === chosen[fa]));
      const xv = (i) => (xa ? c[xa][i] : 0), yv = (i) => (ya ? c[ya][i] : 0);
      const xr = extent(rows.map(xv)), yr = extent(rows.map(yv));
      // Each case's cell reaches half-way to its neighbours in its row and column.
      const half = (i, val, same, other) => {
        const line = rows.filter((j) => same(j) === same(i)).map(other).sort((a, b) => a - b);
        const k = line.indexOf(val), lo = k > 0 ? (val - line[k - 1]) / 2 : null, hi = k + 1 < line.length ? (line[k + 1] - val) / 2 : null;
        const d = lo ?? hi ?? 0.5 * (xr[1] - xr[0] || 1);
        return [lo ?? hi ?? d, hi ?? lo ?? d];
      };
      const cells = rows.map((i) => {
        const [xl, xh] = half(i, xv(i), yv, xv), [yl, yh] = half(i, yv(i), xv, yv);
        return { i, x0: xv(i) - xl, x1: xv(i) + xh, y0: yv(i) - yl, y1: yv(i) + yh };
      });
      const f = frame(960, 520, { l: 80, r: 16, t: 10, b: 40 });
      f.s.dataset.chart = ch.color === "census_class" ? "census_map" : "map";
      const xs = scale(Math.min(...cells.map((q) => q.x0)), Math.max(...cells.map((q) => q.x1)), f.box.x0, f.box.x1);
      const ys = scale(Math.min(...cells.map((q) => q.y0)), Math.max(...cells.map((q) => q.y1)), f.box.y1, f.box.y0);
      axes(f, xa ? xs : { ...xs, ticks: () => [] }, ya ? ys : { ...ys, ticks: () => [] }, xa || "", ya || "");
      cells.sort((a, b) => (b.x1 - b.x0) * (b.y1 - b.y0) - (a.x1 - a.x0) * (a.y1 - a.y0));
      for (const q of cells) {
        const [col, op] = colorOf(q.i);
        const r = svg("rect", { class: "cell", x: xs(q.x0), y: ys(q.y1), width: Math.max(0.5, xs(q.x1) - xs(q.x0)), height: Math.max(0.5, ys(q.y0) - ys(q.y1)), fill: col, "fill-opacity": op, stroke: "#fff", "stroke-width": 0.5, "data-case-id": c.case_id[q.i], "data-row": q.i }, f.s);
        const names = ["case_id"].concat(axesCols, ["regime", "persistent_regime", "persistent_s", "attractor_kind", "stick_fraction", "bounce_fraction", "ssi", "error"]);
        r.addEventListener("mousemove", (ev) => {
          const extra = ch.color === "census_class" ? [["census class", ch.values[q.i]]] : [];
          showTip(ev, extra.concat(rowPairs(cs, q.i, names)));
        });
        r.addEventListener("mouseleave", hideTip);
        r.addEventListener("click", () => select("cases", q.i));
      }
      holder.replaceChildren(f.s);
    };
    draw();
  }

  // ---- continuation branches and curves --------------------------------------
  function lines(card, t, xcol, ycol, group, styleOf, labels, pointsTable) {
    const c = t.cols;
    const xr = pad(extent(c[xcol]), 0.02), yr = pad(extent(c[ycol]), 0.05);
    const f = frame(960, 480, { l: 80, r: 16, t: 10, b: 40 });
    f.s.dataset.chart = t.name;
    card.append(f.s);
    const ys = scale(yr[0], yr[1], f.box.y1, f.box.y0);
    let pts = [];
    const paint = (layer, xs) => {
      const clip = clipped(layer, f.box);
      pts = [];
      let prev = null, d = "", style = null;
      const flush = () => { if (d) svg("path", { d, fill: "none", ...style }, clip); d = ""; };
      for (let i = 0; i < t.rows; i++) {
        if (c[xcol][i] === null || c[ycol][i] === null) { prev = null; continue; }
        const x = xs(c[xcol][i]), y = ys(c[ycol][i]), g = group(i), st = styleOf(i), sk = JSON.stringify(st);
        if (prev && prev.g === g && prev.sk === sk) d += `L${x.toFixed(1)} ${y.toFixed(1)}`;
        else {
          flush();
          style = st;
          d = prev && prev.g === g ? `M${prev.x.toFixed(1)} ${prev.y.toFixed(1)}L${x.toFixed(1)} ${y.toFixed(1)}` : `M${x.toFixed(1)} ${y.toFixed(1)}`;
        }
        prev = { g, sk, x, y };
        pts.push([x, y, t.name, i]);
      }
      flush();
      if (pointsTable) {
        const p = pointsTable.cols;
        for (let i = 0; i < pointsTable.rows; i++) {
          if (p[xcol][i] === null || p[ycol][i] === null) continue;
          const x = xs(p[xcol][i]), y = ys(p[ycol][i]);
          svg("circle", { cx: x, cy: y, r: 4, fill: "#fff", stroke: "#c00", "stroke-width": 1.5, "data-point": p.kind[i] }, clip);
          svg("text", { x: x + 5, y: y - 5, fill: "#c00" }, clip).textContent = p.kind[i];
          pts.push([x, y, pointsTable.name, i]);
        }
      }
    };
    const nearest = (ev) => {
      const [mx, my] = pointer(f, ev);
      let best = null, bd = 100;
      for (const q of pts) { const dd = (q[0] - mx) ** 2 + (q[1] - my) ** 2; if (dd < bd) { bd = dd; best = q; } }
      return best;
    };
    f.s.addEventListener("mousemove", (ev) => {
      const q = nearest(ev);
      if (!q) { hideTip(); return; }
      const tt = T[q[2]];
      showTip(ev, rowPairs(tt, q[3], ["branch_id", "curve", "family", "kind", xcol, ycol, "param_value", "second_value", "period_s", "x_max_m", "stable", "max_multiplier", "rotation_number", "branch_end"]));
    });
    f.s.addEventListener("mouseleave", hideTip);
    f.s.addEventListener("click", (ev) => { const q = nearest(ev); if (q) select(q[2], q[3]); });
    zoomable(card, f, "x", xr, labels[0], ys, labels, paint);
  }
  function branches(card) {
    const b = T.branches, c = b.cols;
    const xcol = c.param && c.param[0] && c.param[0] in c ? c.param[0] : "param_value";
    const fams = [...new Set(c.family)];
    card.append(legend(fams.map((fa) => [familyColor(fa), fa])));
    b.cols.x_max_mm = c.x_max_m.map((v) => (v === null ? null : v * 1e3));
    lines(card, b, xcol, "x_max_mm", (i) => `${c.branch_id[i]}|${c.second_value[i]}`,
      (i) => ({ stroke: familyColor(c.family[i]), "stroke-width": 1.6, "stroke-dasharray": c.stable[i] ? "" : "5 3" }),
      [xcol, "x maxima, mm"], T.points ? withMm(T.points) : null);
  }
  function withMm(p) { p.cols.x_max_mm = p.cols.x_max_m.map((v) => (v === null ? null : v * 1e3)); return p; }
  function curves(card) {
    const t = T.curves, c = t.cols;
    const kinds = [...new Set(c.kind)];
    const palette = ["#c62828", "#1565c0", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f"];
    const col = (k) => palette[kinds.indexOf(k) % palette.length];
    card.append(legend(kinds.map((k) => [col(k), k])));
    lines(card, t, "param_value", "second_value", (i) => `${c.curve[i]}|${c.branch_id[i]}`,
      (i) => ({ stroke: col(c.kind[i]), "stroke-width": 1.6 }), [c.param[0] || "param_value", c.second_param[0] || "second_value"], null);
  }

  // ---- tables -------------------------------------------------------------
  function tableView(t) {
    const card = el("section", { class: "card wide", "data-view": t.name });
    card.append(el("h2", {}, `${t.name} `, el("a", { href: t.file, text: t.file }), ` (${t.rows} rows, ${t.order.length} columns)`));
    if (t.of > t.rows) {
      card.append(el("p", { "data-thinned": t.of, text: `The file has ${t.of} rows; the page holds ${t.rows} of them: of each case's maxima, one per thousandth of the range of all (what the diagram can show). The file, linked, has every one.` }));
    }
    const filter = el("input", { type: "search", size: 60, "data-filter": t.name, placeholder: "filter: text, or column<v, column>v, column=v, column~text (space: and)" });
    const info = el("span");
    const prev = el("button", { type: "button", text: "previous" }), next = el("button", { type: "button", text: "next" });
    card.append(el("div", { class: "controls" }, filter, prev, next, info));
    const wrap = el("div", { class: "tablewrap" });
    card.append(wrap);
    let rows = [...Array(t.rows).keys()], sortCol = null, sortDir = 1, page = 0;
    const PAGE = 100;
    const test = (tok) => {
      const m = /^([A-Za-z_0-9]+)(<=|>=|<|>|=|~)(.*)$/.exec(tok);
      if (m && m[1] in t.cols) {
        const col = t.cols[m[1]], num = Number(m[3]), s = m[3].toLowerCase();
        return (i) => {
          const v = col[i];
          if (v === null) return false;
          switch (m[2]) {
            case "<": return v < num;
            case ">": return v > num;
            case "<=": return v <= num;
            case ">=": return v >= num;
            case "=": return typeof v === "number" ? v === num : String(v).toLowerCase() === s;
            default: return String(v).toLowerCase().includes(s);
          }
        };
      }
      const s = tok.toLowerCase();
      return (i) => t.order.some((n) => t.cols[n][i] !== null && String(fmt(t.cols[n][i])).toLowerCase().includes(s));
    };
    const render = () => {
      const tab = el("table", { class: "data", "data-table": t.name });
      const head = el("tr");
      for (const n of t.order) {
        head.append(el("th", { "data-col": n, onclick: () => { sortDir = sortCol === n ? -sortDir : 1; sortCol = n; apply(); } }, n + (sortCol === n ? (sortDir > 0 ? " ▲" : " ▼") : "")));
      }
      tab.append(el("thead", {}, head));
      const body = el("tbody");
      for (const i of rows.slice(page * PAGE, (page + 1) * PAGE)) {
        const tr = el("tr", { "data-row": i, onclick: () => select(t.name, i) });
        if (details.dataset.table === t.name && details.dataset.row === String(i)) tr.classList.add("selected");
        for (const n of t.order) tr.append(el("td", { text: fmt(t.cols[n][i]) }));
        body.append(tr);
      }
      tab.append(body);
      wrap.replaceChildren(tab);
      const pages = Math.max(1, Math.ceil(rows.length / PAGE));
      info.textContent = `${rows.length} of ${t.rows} rows, page ${page + 1} of ${pages}`;
      info.dataset.matching = rows.length;
      prev.disabled = page === 0;
      next.disabled = page + 1 >= pages;
    };
    const apply = () => {
      const tests = filter.value.trim().split(/\s+/).filter(Boolean).map(test);
      rows = [...Array(t.rows).keys()].filter((i) => tests.every((f) => f(i)));
      if (sortCol) {
        const col = t.cols[sortCol];
        rows.sort((a, b) => {
          const x = col[a], y = col[b];
          if (x === y) return a - b;
          if (x === null) return 1;
          if (y === null) return -1;
          return (x < y ? -1 : 1) * sortDir;
        });
      }
      page = 0;
      render();
    };
    filter.addEventListener("input", apply);
    prev.addEventListener("click", () => { page--; render(); });
    next.addEventListener("click", () => { page++; render(); });
    render();
    return card;
  }

  // ---- the page ---------------------------------------------------------------
  const summary = el("section", { class: "card wide words", "data-view": "manifest" }, el("h2", { text: "What was run" }));
  for (const w of M.words) summary.append(el("p", { text: w }));
  if (M.failures.length) {
    summary.append(el("h3", { class: "fail", text: "Failures" }));
    const ul = el("ul", { class: "fail" });
    for (const f of M.failures) ul.append(el("li", { text: `${f.count} rows of ${f.table}.parquet: ${f.message}` }));
    summary.append(ul);
  } else summary.append(el("p", { text: "No row of any table carries an error." }));
  const params = el("details", {}, el("summary", { text: `Parameters (${M.parameters.length})${M.set && M.set.length ? `, with --set ${M.set.join(", ")}` : ""}` }), kv(M.parameters));
  summary.append(params);
  const links = el("p", {}, "Files: ");
  for (const f of M.manifest_files.concat(M.pictures)) links.append(el("a", { href: f, text: f }), " ");
  summary.append(links);
  root.append(summary, details);
  const draw = { envelope_well: envelopeWell, envelope_pairs: envelopePairs, depth: depthDiagram, map: regimeMap, branches, curves };
  for (const ch of M.charts) {
    const card = el("section", { class: "card wide", "data-view": ch.kind }, el("h2", { text: ch.title }));
    root.append(card);
    try {
      draw[ch.kind](card, ch);
    } catch (err) {
      card.append(el("p", { class: "fail", text: `This picture could not be drawn: ${err}` }));
      throw err;
    }
  }
  for (const t of Object.values(T)) root.append(tableView(t));
  document.body.dataset.ready = "true";
})();
