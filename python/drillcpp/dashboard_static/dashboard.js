// drillcpp dashboard: polls /data?since=SEQ&f=REV every POLL_MS and redraws (docs/DASHBOARD.md).
// The server sends SI; the page shows RPM, kN m and MPa.
"use strict";
(function () {
  const POLL_MS = 250;          // 4 polls a second at most (one at a time: a slow answer delays the next)
  const TIMEOUT_MS = 3000;      // a poll not answered by then counts as the server lost
  const MAX_POINTS = 9000;      // points kept per series in the page (the server's ring + history fit)
  const RPM = 60 / (2 * Math.PI), KNM = 1e-3, MPA = 1e-6;
  const CONFIG = { displayModeBar: false, responsive: true };
  const state = { seq: 0, frames: 0, store: null, formation: null, formationRev: -1, errors: 0 };
  window.drillcppDashboard = state;

  // Plots: traces by key of the server's points; band: <key>_lo/<key>_hi drawn as a shaded interval.
  const PLOTS = [
    { id: "plot-rpm", title: "Speed [RPM] against t [s]", scale: RPM, traces: [
      { key: "rpm_meas", name: "surface, measured", color: "#1d2330" },
      { key: "rpm_model", name: "surface, model", color: "#2f7ed8", dash: "dot" },
      { key: "rpm_bit", name: "bit, estimated", color: "#d0312d", band: true } ] },
    { id: "plot-torque", title: "Torque [kN m] against t [s]", scale: KNM, traces: [
      { key: "tq_meas", name: "surface, measured", color: "#1d2330" },
      { key: "tq_model", name: "surface, model", color: "#2f7ed8", dash: "dot" },
      { key: "tob", name: "on bit, estimated", color: "#d0312d", band: true } ] },
    { id: "plot-mu", title: "Side friction mu against t [s] (shaded: its interval, when given)", scale: 1, traces: [
      { key: "mu_s", name: "mu static", color: "#8e44ad", band: true },
      { key: "mu_k", name: "mu kinetic", color: "#16a085", band: true } ] },
    { id: "plot-eps", title: "Rock specific energy eps [MPa] against t [s]", scale: MPA, traces: [
      { key: "eps", name: "eps = a1 / (pi a^2)", color: "#c0392b", band: true } ] },
  ];
  const BAND_FILL = { "#d0312d": "rgba(208,49,45,0.18)", "#8e44ad": "rgba(142,68,173,0.18)",
                      "#16a085": "rgba(22,160,133,0.18)", "#c0392b": "rgba(192,57,43,0.18)" };

  function scaled(a, s) { return a.map(v => (v === null ? null : v * s)); }

  function layout(title, extra) {
    return Object.assign({ title: { text: title, font: { size: 13 } }, margin: { l: 50, r: 10, t: 30, b: 30 },
      showlegend: true, legend: { orientation: "h", y: -0.15, font: { size: 10 } },
      xaxis: {}, datarevision: state.frames, uirevision: "keep" }, extra || {});
  }

  function traces(p, st) {
    const out = [];
    for (const tr of p.traces) {
      if (tr.band) {
        const fill = BAND_FILL[tr.color] || "rgba(0,0,0,0.15)";
        out.push({ x: st.t, y: scaled(st[tr.key + "_lo"], p.scale), mode: "lines", line: { width: 0 },
                   showlegend: false, hoverinfo: "skip", name: tr.name + " lo" });
        out.push({ x: st.t, y: scaled(st[tr.key + "_hi"], p.scale), mode: "lines", line: { width: 0 },
                   fill: "tonexty", fillcolor: fill, name: tr.name + " interval", hoverinfo: "skip",
                   showlegend: false });
      }
      out.push({ x: st.t, y: scaled(st[tr.key], p.scale), mode: "lines", name: tr.name,
                 line: { color: tr.color, width: 1.5, dash: tr.dash || "solid" } });
    }
    return out;
  }

  function formationTraces(st, f) {
    const out = [{ x: scaled(st.eps, MPA), y: st.depth, mode: "markers", name: "eps, each estimate",
                   marker: { size: 3, color: "rgba(192,57,43,0.35)" } }];
    if (f) {
      out.push({ x: scaled(f.eps_Pa, MPA), y: f.depth_m, mode: "lines+markers", name: "eps per bin (tuned, ok)",
                 line: { color: "#c0392b", width: 2 }, error_x: { type: "data", array: scaled(f.eps_std_Pa, MPA),
                 visible: true } });
      out.push({ x: scaled(f.mse_Pa, MPA), y: f.depth_m, mode: "lines+markers", name: "Teale MSE per bin",
                 line: { color: "#7f8c8d", width: 1.5, dash: "dot" } });
    }
    return out;
  }

  function merge(msg) {
    const pts = msg.points, keys = Object.keys(pts);
    if (msg.reset || !state.store) {
      state.store = {};
      for (const k of keys) state.store[k] = msg.history[k].concat(pts[k]);
    } else {
      for (const k of keys) Array.prototype.push.apply(state.store[k], pts[k]);
    }
    const extra = state.store.t.length - MAX_POINTS;
    if (extra > 0) for (const k of keys) state.store[k].splice(0, extra);
    state.seq = msg.seq;
    if (msg.formation !== undefined) state.formation = msg.formation;  // sent only when it changed
    state.formationRev = msg.formation_rev;
  }

  function fmt(v, s, digits) {
    return v === null || v === undefined ? "-" : (v * s).toFixed(digits);
  }

  function showStatus(st) {
    const badge = document.getElementById("badge");
    badge.className = "badge " + st.badge;
    badge.textContent = st.badge;
    badge.dataset.badge = st.badge;
    const why = [];
    if (st.observer_health) why.push("observer: " + st.observer_health);
    why.push("feed: " + st.feed);
    badge.title = why.join("; ");
    let feed = st.feed;
    if (st.age_s !== null && st.feed !== "ended") feed += " (" + st.age_s.toFixed(1) + " s ago)";
    if (st.ended) feed += ": " + st.ended;
    document.getElementById("feed").textContent = feed;
    document.getElementById("phase").textContent = st.phase || "-";
    document.getElementById("rig-state").textContent = st.rig_state;
    document.getElementById("flags").textContent = st.flags.length ? st.flags.join(", ") : "none";
    document.getElementById("meta").textContent = (st.meta.case || "") + " | " + (st.meta.source || "");
    const v = st.values;
    const set = (id, text) => { document.getElementById(id).textContent = text; };
    set("v-rpm_bit", fmt(v.rpm_bit, RPM, 1));
    set("v-tob", fmt(v.tob, KNM, 2));
    set("v-rpm", fmt(v.rpm_meas, RPM, 1) + " / " + fmt(v.rpm_model, RPM, 1));
    set("v-tq", fmt(v.tq_meas, KNM, 2) + " / " + fmt(v.tq_model, KNM, 2));
    set("v-mu_s", fmt(v.mu_s, 1, 3));
    set("v-mu_k", fmt(v.mu_k, 1, 3));
    set("v-eps", fmt(v.eps, MPA, 1));
    set("v-depth", fmt(v.depth, 1, 2));
    const scales = { rpm_bit: [RPM, 1], tob: [KNM, 2], mu_s: [1, 3], mu_k: [1, 3], eps: [MPA, 1] };
    for (const k in scales) {
      const [s, d] = scales[k];
      const lo = v[k + "_lo"], hi = v[k + "_hi"];
      set("i-" + k, !st.intervals.includes(k) ? "no interval" : lo === null && hi === null ? "interval: none yet"
          : "interval " + fmt(lo, s, d) + " to " + fmt(hi, s, d));
    }
    const n = state.store ? state.store.t.length : 0;
    const pts = document.getElementById("points");
    pts.textContent = String(n);
    pts.dataset.count = String(n);
  }

  // One plot per turn of the event loop (polls and the status run between them), the formation
  // log (slow to draw, slow to change) at most every FORMATION_MS.
  const FORMATION_MS = 2000, MAX_MARKERS = 1500;
  const dirty = new Set();
  let drawing = false, formationAt = -1e9;

  function drawPlot(id) {
    const st = state.store;
    const p = PLOTS.find(q => q.id === id);
    if (p) return Plotly.react(p.id, traces(p, st), layout(p.title), CONFIG);
    const k = Math.max(1, Math.ceil(st.t.length / MAX_MARKERS));  // every k-th estimate as a marker
    const thin = { eps: st.eps.filter((_, i) => i % k === 0), depth: st.depth.filter((_, i) => i % k === 0) };
    Plotly.react("plot-formation", formationTraces(thin, state.formation),
                 layout("Formation log (bins of " + (state.formation ? state.formation.bin_m + " m" : "-") + ")",
                        { yaxis: { title: { text: "bit depth [m]" }, autorange: "reversed" },
                          xaxis: { title: { text: "eps and MSE [MPa], log scale" }, type: "log" } }), CONFIG);
  }

  function drawNext() {
    const id = dirty.values().next().value;
    if (id === undefined) { drawing = false; return; }
    dirty.delete(id);
    const t0 = performance.now();
    drawPlot(id);
    state.drawMs = performance.now() - t0;
    setTimeout(drawNext, 0);
  }

  function draw() {
    for (const p of PLOTS) dirty.add(p.id);
    const now = performance.now();
    if (now - formationAt >= FORMATION_MS) { dirty.add("plot-formation"); formationAt = now; }
    if (!drawing) { drawing = true; setTimeout(drawNext, 0); }
  }

  function lostServer(why) {
    const badge = document.getElementById("badge");
    badge.className = "badge lost";
    badge.textContent = "lost";
    badge.dataset.badge = "lost";
    document.getElementById("feed").textContent = "dashboard server unreachable (" + why + ")";
  }

  async function poll() {
    const started = performance.now();
    const ctl = new AbortController();
    const timer = setTimeout(() => ctl.abort(), TIMEOUT_MS);
    try {
      const r = await fetch("/data?since=" + state.seq + "&f=" + state.formationRev,
                            { cache: "no-store", signal: ctl.signal });
      if (!r.ok) throw new Error("HTTP " + r.status);
      const msg = await r.json();
      const grew = msg.reset || msg.points.t.length > 0;
      merge(msg);
      state.frames += 1;
      state.errors = 0;
      if (grew || state.frames === 1) draw();
      showStatus(msg.status);
    } catch (e) {
      state.errors += 1;
      lostServer(e.name === "AbortError" ? "no answer in " + TIMEOUT_MS / 1000 + " s" : String(e.message || e));
    } finally {
      clearTimeout(timer);
      setTimeout(poll, Math.max(0, POLL_MS - (performance.now() - started)));  // a poll every POLL_MS
    }
  }
  poll();
})();
