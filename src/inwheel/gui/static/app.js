// inwheel studio: the page. It keeps the design (its TOML-shaped mapping) and sends it whole
// with every request; the server answers with the library's numbers, drawn here with Plotly.
"use strict";

const $ = (s, el = document) => el.querySelector(s);
const $$ = (s, el = document) => Array.from(el.querySelectorAll(s));
const S = {
  form: null, info: null, design: null, optimize: null, file: null,
  last: null, seq: 0, inflight: null, pending: null, drawnSeq: 0, drawing: false, toDraw: null,
  latencies: [], timings: [], run: null, poll: null, spring: null,
};
window.inwheel = S;  // for the browser tests: latencies, the last analysis

async function api(path, body, raw) {
  const opt = body === undefined ? {} : {
    method: "POST",
    headers: {"Content-Type": raw ? "text/plain" : "application/json"},
    body: raw ? body : JSON.stringify(body)};
  const r = await fetch(path, opt);
  const ct = r.headers.get("content-type") || "";
  if (!ct.includes("json")) {
    if (!r.ok) return {error: `server answered ${r.status}`};
    return {blob: await r.blob(), name: (r.headers.get("content-disposition") || "")
      .replace(/.*filename="([^"]+)".*/, "$1")};
  }
  return r.json();
}

function fmt(v, d = 4) {
  if (v === null || v === undefined) return "—";
  if (typeof v !== "number") return String(v);
  if (v === 0) return "0";
  const a = Math.abs(v);
  return a >= 1e5 || a < 1e-3 ? v.toExponential(d - 1) : Number(v.toPrecision(d)).toString();
}
function banner(text, err) {
  const b = $("#banner");
  b.hidden = !text; b.textContent = text || ""; b.className = "banner" + (err ? " err" : "");
}
function msg(sel, text, err) { const el = $(sel); el.textContent = text || ""; el.className = "msg" + (err ? " err" : ""); }

// ---------------------------------------------------------------------------------------
// tabs
$$("#tabs button").forEach(b => b.onclick = () => {
  $$("#tabs button").forEach(x => x.classList.toggle("active", x === b));
  $$(".view").forEach(v => v.hidden = v.id !== "view-" + b.dataset.view);
  const v = b.dataset.view;
  if (v === "optimize") { buildVars(); refreshRuns(); }
  if (v === "compare") buildCompareChoices();
  window.dispatchEvent(new Event("resize"));
});

// ---------------------------------------------------------------------------------------
// the design: nested mapping helpers
function getPath(obj, key) {
  let o = obj;
  for (const p of key.split(".")) { if (o == null) return undefined; o = o[p]; }
  return o;
}
function setPath(obj, key, value) {
  const parts = key.split(".");
  let o = obj;
  for (const p of parts.slice(0, -1)) { if (typeof o[p] !== "object" || o[p] === null) o[p] = {}; o = o[p]; }
  const last = parts[parts.length - 1];
  if (value === undefined) delete o[last]; else o[last] = value;
}

// ---------------------------------------------------------------------------------------
// the form, built from the schema
function buildForm() {
  const form = $("#design-form");
  form.innerHTML = "";
  for (const g of S.form.groups) {
    const fs = document.createElement("fieldset");
    fs.dataset.table = g.table;
    fs.innerHTML = g.optional
      ? `<legend><label><input type="checkbox" data-table-on="${g.table}"> [${g.title}]</label> <span class="hint">(optional)</span></legend>`
      : `<legend>[${g.title}]</legend>`;
    for (const f of g.fields) fs.appendChild(fieldRow(f));
    form.appendChild(fs);
    if (g.optional) $("[data-table-on]", fs).addEventListener("change", e => {
      if (e.target.checked) setPath(S.design, g.table, {shape: "layer"});
      else setPath(S.design, g.table, undefined);
      fillForm(); requestAnalysis("rest");
    });
  }
}
function treadGroup() { return S.form.groups.find(g => g.table === "tread"); }
function treadShow() {
  // the [tread] rows the chosen shape uses (the others are hidden: a field of another shape
  // is an error in a design file)
  const g = treadGroup(), fs = $('fieldset[data-table="tread"]');
  if (!g || !fs) return;
  const t = S.design && S.design.tread;
  $("[data-table-on]", fs).checked = !!t;
  const used = t ? new Set([...g.needs[t.shape || "layer"], ...g.optional_fields, "shape"]) : new Set();
  for (const f of g.fields) $(`.field[data-key="${f.key}"]`, fs).hidden = !used.has(f.name);
}

function fieldRow(f) {
  const row = document.createElement("div");
  row.className = "field";
  row.dataset.key = f.key;
  const thesis = f.aliases.length ? `<span class="thesis" title="thesis name">${f.aliases.join(", ")}</span>` : "";
  const rng = f.range ? ` title="valid: ${f.range}"` : "";
  let input;
  if (f.kind === "choice") {
    input = `<select data-k="${f.key}">${f.optional ? '<option value=""></option>' : ""}${f.choices.map(c => `<option>${c}</option>`).join("")}</select>`;
  } else if (f.kind === "bool") {
    input = `<input type="checkbox" data-k="${f.key}">`;
  } else if (f.kind === "points") {
    input = `<input type="hidden" data-k="${f.key}"><table class="grid points"></table><button type="button" class="pt-add">add point</button>`;
  } else if (f.kind === "float" || f.kind === "int" || f.kind === "height") {
    const step = f.kind === "int" ? 1 : "any";
    input = `<input type="${f.kind === "height" ? "text" : "number"}" step="${step}" data-k="${f.key}"${rng}>` +
      (f.kind === "int" ? "" : `<input type="range" data-slider="${f.key}" step="any">`);
  } else {
    input = `<input type="text" data-k="${f.key}"${rng}>`;
  }
  row.innerHTML = `<label class="name" for="">${f.name} ${thesis}</label>` +
    `<span class="inputs">${input}<span class="unit">${f.unit || ""}</span></span>` +
    `<span class="err"></span>`;
  const main = $("[data-k]", row);
  if (f.kind === "points") {
    $(".pt-add", row).onclick = () => { const pts = readPoints(row); const a = pts[pts.length - 1] || [0, 0]; pts.push([a[0], a[1]]); drawPoints(row, pts); onField(f, main, false, performance.now()); };
    return row;
  }
  main.addEventListener(main.tagName === "SELECT" || main.type === "checkbox" ? "change" : "change",
    () => onField(f, main, false, performance.now()));
  if (main.type === "text" || main.type === "number")
    main.addEventListener("keydown", e => { if (e.key === "Enter") onField(f, main, false, performance.now()); });
  const slider = $("[data-slider]", row);
  if (slider) {
    slider.addEventListener("input", e => {
      main.value = slider.value;
      onField(f, main, $("#live").checked, performance.now());
    });
    slider.addEventListener("change", () => { main.value = slider.value; onField(f, main, false, performance.now()); });
  }
  return row;
}

function readField(f, el) {
  // the value of one input as the file holds it; throws a message for what is not a value
  if (f.kind === "bool") return el.checked;
  if (f.kind === "points") {
    const pts = readPoints(el.closest(".field"));
    for (const p of pts) if (!p.every(isFinite)) throw "every point needs x and y (mm), numbers";
    return pts.length ? pts : undefined;
  }
  const t = el.value.trim();
  if (t === "") {
    if (f.required) throw "is required" + (f.range ? ` (${f.range})` : "");
    return undefined;
  }
  if (f.kind === "choice" || f.kind === "str") return t;
  if (f.kind === "height") return isNaN(Number(t)) ? t : Number(t);
  if (f.kind === "float" || f.kind === "int") {
    const v = Number(t);
    if (!isFinite(v)) throw `must be a number${f.range ? " " + f.range : ""}, got '${t}'`;
    return v;
  }
  try { return JSON.parse(t); } catch (e) { throw `must be a list, e.g. [[10, 20]], got '${t}'`; }
}

function fillForm() {
  for (const g of S.form.groups) for (const f of g.fields) {
    const row = $(`.field[data-key="${f.key}"]`);
    const el = $("[data-k]", row);
    let v = getPath(S.design, f.key);
    if (f.key.startsWith("material.") && f.key !== "material.name" && v === undefined) v = "";
    if (f.kind === "bool") el.checked = !!v;
    else if (f.kind === "points") drawPoints(row, v || []);
    else if (f.kind === "list") el.value = v === undefined ? "" : JSON.stringify(v);
    else el.value = v === undefined || v === null ? "" : v;
    const slider = $("[data-slider]", row);
    if (slider) setSliderRange(f, slider, typeof v === "number" ? v : Number(el.value));
    fieldError(f.key, "");
  }
  treadShow();
}

// spoke.via: interior keypoints (x, y) mm, rim → hub, a row each
function readPoints(row) {
  return $$("tr[data-i]", row).map(tr => $$("input", tr).map(i => i.value.trim() === "" ? NaN : Number(i.value)));
}
function drawPoints(row, pts) {
  const f = S.form.groups.flatMap(g => g.fields).find(x => x.key === row.dataset.key);
  const tb = $("table.points", row);
  tb.innerHTML = (pts.length ? "<tr><th>#</th><th>x (mm)</th><th>y (mm)</th><th></th></tr>" : "<tr><td class='hint'>none (the dominating point from offset and length_fraction)</td></tr>") +
    pts.map((p, i) => `<tr data-i="${i}"><td>${i}</td><td><input value="${p[0]}"></td><td><input value="${p[1]}"></td><td><button type="button" class="pt-del">×</button></td></tr>`).join("");
  const main = $("[data-k]", row);
  $$("input", tb).forEach(el => el.addEventListener("change", () => onField(f, main, false, performance.now())));
  $$(".pt-del", tb).forEach((b, i) => b.onclick = () => { const q = readPoints(row); q.splice(i, 1); drawPoints(row, q); onField(f, main, false, performance.now()); });
}

function setSliderRange(f, slider, v) {
  if (!isFinite(v)) { slider.disabled = true; return; }
  slider.disabled = false;
  let span = Math.max(Math.abs(v) * 0.5, f.unit === "degrees" ? 30 : 0.05);
  let lo = v - span, hi = v + span;
  if (f.lower !== null) lo = Math.max(lo, f.lower);
  if (f.upper !== null) hi = Math.min(hi, f.upper);
  slider.min = lo; slider.max = hi; slider.step = (hi - lo) / 400; slider.value = v;
}

function fieldError(key, text) {
  const row = $(`.field[data-key="${CSS.escape(key)}"]`);
  if (!row) return false;
  row.classList.toggle("invalid", !!text);
  $(".err", row).textContent = text || "";
  return true;
}
function clearErrors() { $$(".field.invalid").forEach(r => { r.classList.remove("invalid"); $(".err", r).textContent = ""; }); }

function onField(f, el, live, t0) {
  let v;
  try { v = readField(f, el); } catch (m) { fieldError(f.key, m); return; }
  if (f.key.startsWith("tread.") && !S.design.tread) S.design.tread = {};
  setPath(S.design, f.key, v);
  if (f.key === "tread.shape") {  // a new shape keeps only the fields it uses (as the file reader does)
    const g = treadGroup(), used = new Set([...g.needs[v || "layer"], ...g.optional_fields, "shape"]);
    for (const k of Object.keys(S.design.tread)) if (!used.has(k)) delete S.design.tread[k];
    fillForm();
  }
  requestAnalysis(live ? "live" : "rest", t0, f.key);
}

// ---------------------------------------------------------------------------------------
// analysis. Three kinds of request:
//   live: a slider moves — the live mesh, the load angles only (the force–travel curve and
//         the torsion solves are shown as pending);
//   fill: the slider has stood still FILL_MS — the same mesh, everything (fills the pending);
//   rest: a value entered or a slider released — the design's own mesh, everything.
// Latest wins: one request in flight; of those made meanwhile only the newest is sent next
// (a fill in flight is abandoned for a newer request). The next request goes out before the
// answer just received is drawn, so the server solves while the browser draws.
const FILL_MS = 300;
function requestAnalysis(kind, t0, field) {
  clearTimeout(S.fillTimer);
  if (field) S.lastField = field;
  const req = {seq: ++S.seq, kind, live: kind !== "rest", t0: t0 || performance.now(), field: field || (kind === "fill" && S.lastField) || null,
               design: JSON.parse(JSON.stringify(S.design))};
  if (S.inflight) {
    if (S.inflight.kind !== "fill") { S.pending = req; return; }
    S.inflight.aborted = true; S.inflight.ctrl.abort();  // stale: its numbers are not wanted
  }
  sendAnalysis(req);
}

async function sendAnalysis(req) {
  S.inflight = req;
  req.ctrl = new AbortController();
  let r;
  const tSend = performance.now();
  try {
    const resp = await fetch("/api/analyze", {method: "POST", headers: {"Content-Type": "application/json"}, signal: req.ctrl.signal,
      body: JSON.stringify({design: req.design, live: req.live, quick: req.kind === "live", have_outlines: S.outlinesKey || null})});
    r = await resp.json();
    const st = /total;dur=([0-9.]+)/.exec(resp.headers.get("Server-Timing") || "");
    req.handler_ms = st ? Number(st[1]) : null;
  } catch (e) { r = {error: "the server did not answer (" + e + ")"}; }
  if (req.aborted) return;  // a newer request took its place
  S.inflight = null;
  req.fetch_ms = performance.now() - tSend;
  req.wait_ms = tSend - req.t0;
  const next = S.pending; S.pending = null;
  if (next) sendAnalysis(next);
  if (r.error) {
    S.errorSeq = req.seq;
    clearErrors();
    const text = r.field && r.error.startsWith(r.field + ": ") ? r.error.slice(r.field.length + 2) : r.error;
    // a message that names no field (the geometry as a whole) goes beside the field just changed
    if (r.field ? fieldError(r.field, text) : req.field && fieldError(req.field, text)) banner("");
    else banner(r.error, true);
    $("#status").textContent = "last valid picture kept";
    $("#status").className = "msg err";
    S.drawnSeq = Math.max(S.drawnSeq, req.seq);
  } else queueDraw(r, req);
}

// drawing: one at a time, the newest answer first (an older one still waiting is dropped)
function queueDraw(r, req) {
  if (!S.toDraw || S.toDraw.req.seq < req.seq) S.toDraw = {r, req};
  if (!S.drawing) drawLoop();
}
async function drawLoop() {
  S.drawing = true;
  try {
    while (S.toDraw) {
      const {r, req} = S.toDraw;
      S.toDraw = null;
      if (req.seq < S.drawnSeq) continue;
      await drawAnalysis(r, req);
    }
  } finally { S.drawing = false; }
}
const paint = () => new Promise(res => requestAnimationFrame(() => setTimeout(res, 0)));

const TURBO = "Jet";
const NBANDS = 16;
const JET = [[0, [0, 0, 131]], [0.125, [0, 60, 170]], [0.375, [5, 255, 255]], [0.625, [255, 255, 0]],
             [0.875, [250, 0, 0]], [1, [128, 0, 0]]];  // plotly.js's "Jet", for the bands
function jet(t) {
  for (let i = 1; i < JET.length; i++) if (t <= JET[i][0]) {
    const [t0, a] = JET[i - 1], [t1, b] = JET[i], f = (t - t0) / (t1 - t0);
    return `rgb(${a.map((v, j) => Math.round(v + f * (b[j] - v))).join(",")})`;
  }
  return "rgb(128,0,0)";
}

// the colour scale's top: max(peak, S_D) rounded up to a step of a 1-2-…-9 ladder, so that
// it stays put while a slider moves (and the picture can be updated without a full redraw)
const LADDER = [1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2, 2.2, 2.5, 2.8, 3, 3.5, 4, 4.5, 5, 6, 7, 8, 9, 10];
function niceCeil(v) {
  if (!(v > 0)) return 1;
  const e = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of LADDER) if (m * e >= v * (1 - 1e-12)) return m * e;
  return 10 * e;
}
function stressScale(pic, design_stress) {
  let vmax = design_stress || 0;
  pic.stress_MPa.forEach(row => row.forEach(v => { if (v > vmax) vmax = v; }));
  return niceCeil(vmax);
}

// the wheel's traces; each has a "sig" where its data follows from a few numbers (the
// bodies' circles, the undeformed outlines, the colour bar): a trace whose sig is unchanged
// is not sent to Plotly again
function wheelTraces(pic, design_stress, opts = {}) {
  const circle = (r, cx = 0, cy = 0) => {
    const x = [], y = [];
    for (let i = 0; i <= 120; i++) { const t = 2 * Math.PI * i / 120; x.push(cx + r * Math.cos(t)); y.push(cy + r * Math.sin(t)); }
    return {x, y};
  };
  const join = (polys, close) => {
    const x = [], y = [];
    for (const p of polys) { for (const q of p) { x.push(q[0]); y.push(q[1]); } if (close) { x.push(p[0][0]); y.push(p[0][1]); } x.push(null); y.push(null); }
    return {x, y};
  };
  const traces = [];
  const circles = (rs) => { const x = [], y = []; for (const r of rs) { const c = circle(r); x.push(...c.x, null); y.push(...c.y, null); } return {x, y}; };
  // the hub and rim bodies (solid) and the keypoint circles (dotted): two traces
  traces.push({...circles([pic.hub_body_radius, pic.rim_body_radius]), sig: `b${pic.hub_body_radius},${pic.rim_body_radius}`,
    mode: "lines", line: {color: "#8a93a0", width: 1}, hoverinfo: "skip", showlegend: false});
  traces.push({...circles([pic.hub_radius, pic.rim_radius]), sig: `k${pic.hub_radius},${pic.rim_radius}`,
    mode: "lines", line: {color: "#8a93a0", width: 1, dash: "dot"}, hoverinfo: "skip", showlegend: false});
  const und = join(pic.outlines, true);
  traces.push({...und, sig: pic.outlines_key || null, mode: "lines", name: "undeformed", line: {color: "#b8c0cc", width: 1}, hoverinfo: "skip"});
  // springs coloured by stress: each segment (mean of its two stations) in one of NBANDS
  // colour bands, one line trace per band (a few SVG paths redraw far faster than a marker
  // per station), and one invisible point that carries the colour bar
  const vmax = opts.vmax || stressScale(pic, design_stress);
  const bands = Array.from({length: NBANDS}, () => ({x: [], y: []}));
  pic.deformed.forEach((p, k) => {
    const sig = pic.stress_MPa[k];
    let cur = -1;
    for (let j = 0; j + 1 < p.length; j++) {
      const b = Math.min(NBANDS - 1, Math.floor(0.5 * (sig[j] + sig[j + 1]) / vmax * NBANDS));
      const B = bands[b];
      if (b !== cur) { if (cur >= 0) { bands[cur].x.push(null); bands[cur].y.push(null); } B.x.push(p[j][0]); B.y.push(p[j][1]); cur = b; }
      B.x.push(p[j + 1][0]); B.y.push(p[j + 1][1]);
    }
    if (cur >= 0) { bands[cur].x.push(null); bands[cur].y.push(null); }
  });
  bands.forEach((B, b) => { if (!B.x.length) { B.x.push(null); B.y.push(null); } });
  // the deformed centrelines are these bands (the first carries the legend's entry)
  bands.forEach((B, b) => traces.push({...B, mode: "lines", showlegend: b === 0, legendgroup: "deformed", hoverinfo: "skip",
    name: b === 0 ? "deformed, coloured by stress" : `stress ${fmt(b * vmax / NBANDS, 3)}–${fmt((b + 1) * vmax / NBANDS, 3)} MPa`,
    line: {color: jet((b + 0.5) / NBANDS), width: opts.small ? 2 : 3}}));
  traces.push({x: [null], y: [null], sig: `cb${vmax}`, mode: "markers", showlegend: false, hoverinfo: "skip",
    marker: {color: [0], colorscale: TURBO, cmin: 0, cmax: vmax, showscale: !opts.small,
             colorbar: {title: {text: "MPa"}, len: 0.8, thickness: 12}}});
  const hc = circle(pic.hub_body_radius, pic.hub_center_mm[0], pic.hub_center_mm[1]);
  traces.push({...hc, mode: "lines", name: "hub, displaced", line: {color: "crimson", width: 1, dash: "dash"}, hoverinfo: "skip"});
  const pk = pic.peak_first_angle;
  traces.push({x: [pk.xy_mm[0]], y: [pk.xy_mm[1]], mode: "markers+text", name: "peak stress",
    marker: {symbol: "star", size: opts.small ? 10 : 14, color: "black"}, text: [fmt(pk.stress_MPa, 3) + " MPa"],
    textposition: "top right", hovertemplate: `peak ${fmt(pk.stress_MPa)} MPa, spring ${pk.spoke}, s ${fmt(pk.s_mm)} mm<extra></extra>`});
  return traces;
}

function plainTraces(traces) { traces.forEach(t => delete t.sig); return traces; }  // Plotly's attributes only

function wheelLayout(title, pic, small) {
  const r = pic.rim_body_radius * 1.08;
  const a = pic.load_angle_deg * Math.PI / 180;
  return {title: {text: title, font: {size: small ? 12 : 14}}, margin: {l: 40, r: 10, t: 36, b: 34},
    xaxis: {range: [-r, r], title: small ? undefined : {text: "x (mm)"}, zeroline: false},
    yaxis: {range: [-r, r], scaleanchor: "x", scaleratio: 1, title: small ? undefined : {text: "y (mm)"}, zeroline: false},
    showlegend: !small, legend: {x: 0, y: 1, bgcolor: "rgba(255,255,255,0.6)", font: {size: 10}},
    annotations: [{x: 0.6 * pic.hub_radius * Math.cos(a), y: 0.6 * pic.hub_radius * Math.sin(a), ax: 0, ay: 0,
      axref: "x", ayref: "y", xref: "x", yref: "y", showarrow: true, arrowhead: 2, arrowcolor: "crimson", arrowwidth: 2, text: ""}],
    uirevision: "wheel"};
}

// the wheel into a plot: a full Plotly.react when the frame changes (title, axes, load
// arrow, colour scale), else Plotly.animate (no transition, no redraw) of the traces whose
// data changed: the axes, legend and colour bar stay as drawn. Returns the path taken.
async function drawWheel(el, pic, design_stress, title, hold) {
  // hold (a slider being dragged): the colour scale drawn stays unless the stress outgrows it
  let vmax = stressScale(pic, design_stress);
  if (hold && el._vmax && vmax < el._vmax) vmax = el._vmax;
  el._vmax = vmax;
  const traces = wheelTraces(pic, design_stress, {vmax});
  const layout = wheelLayout(title, pic, false);
  const key = JSON.stringify(layout) + `|${vmax}|${traces.length}`;
  const sigs = traces.map(t => t.sig || null);
  if (el._wheelKey === key && el.data && el.data.length === traces.length) {
    const idx = traces.map((t, i) => i).filter(i => !sigs[i] || sigs[i] !== el._wheelSigs[i]);
    const data = idx.map(i => { const t = traces[i]; const d = {x: t.x, y: t.y}; if (t.text) { d.text = t.text; d.hovertemplate = t.hovertemplate; } return d; });
    await Plotly.animate(el, {data, traces: idx}, {transition: {duration: 0}, frame: {duration: 0, redraw: false}, mode: "immediate"});
    el._wheelSigs = sigs;
    return "animate";
  }
  await Plotly.react(el, plainTraces(traces), layout, PCONF);
  el._wheelKey = key; el._wheelSigs = sigs;
  return "react";
}
const PCONF = {displaylogo: false, responsive: true};

const OUTLINES = new Map();  // outlines the page has, by their key (the server omits them then)
async function drawAnalysis(r, req) {
  const pic = r.picture;
  if (pic.outlines) {
    OUTLINES.set(pic.outlines_key, pic.outlines);
    if (OUTLINES.size > 8) OUTLINES.delete(OUTLINES.keys().next().value);
    S.outlinesKey = pic.outlines_key;
  } else pic.outlines = OUTLINES.get(pic.outlines_key) || [];
  const title = `${r.design}: ${fmt(r.load.value)} ${r.load.type === "force" ? "N" : "mm"}, true scale, hub ${r.hub_rotation}`;
  const tPlot = performance.now();
  const path = await drawWheel($("#wheel-plot"), pic, r.design_stress_MPa, title, req.kind === "live");
  const tDrawn = performance.now();
  if (req.seq > (S.errorSeq || 0)) { clearErrors(); banner(""); }
  S.last = r; S.lastDesign = req.design;
  drawResults(r);
  await paint();  // the picture is on the screen
  const ms = performance.now() - req.t0;
  S.drawnSeq = Math.max(S.drawnSeq, req.seq);
  S.lastLatency = ms;
  if (req.kind === "live") {
    S.latencies.push(ms);
    S.timings.push({total_ms: ms, drawn_ms: tDrawn - req.t0, wait_ms: req.wait_ms, fetch_ms: req.fetch_ms,
                    server_ms: r.server_ms, handler_ms: req.handler_ms, plot_ms: tDrawn - tPlot, paint_ms: performance.now() - tDrawn, path});
  }
  const mesh = `beam solver, ${r.elements_per_spring} elements per spring`;
  $("#status").className = "msg";
  if (r.pending.length) {
    $("#side").classList.add("stale");
    $("#status").textContent = `${mesh}, load angles only (${fmt(r.server_ms, 3)} ms on the server); the force–travel curve and the torsion follow when the slider stops`;
    // (unless a newer request was made meanwhile: a release, another field, another design)
    if (req.seq === S.seq) S.fillTimer = setTimeout(() => { if (!S.inflight && !S.pending && req.seq === S.seq) requestAnalysis("fill"); }, FILL_MS);
  } else {
    $("#status").textContent = `${mesh}, analysed in ${fmt(r.server_ms, 3)} ms on the server`;
    drawSide(r);
  }
}

function drawSide(r) {
  const pic = r.picture;
  $("#side").classList.remove("stale");
  Plotly.react($("#curve-plot"), [{x: r.force_travel.travel_mm, y: r.force_travel.force_N, mode: "lines+markers", name: "force–travel"}],
    {title: {text: "force–travel (first load angle)", font: {size: 13}}, margin: {l: 50, r: 10, t: 30, b: 40},
     xaxis: {title: {text: "hub travel along the load (mm)"}}, yaxis: {title: {text: "force (N)"}}}, PCONF);
  const kt = [{x: r.angles_deg, y: r.stiffness_N_per_mm, mode: "lines+markers", name: "K"}];
  if (r.target_stiffness_N_per_mm) kt.push({x: [r.angles_deg[0], r.angles_deg[r.angles_deg.length - 1]], y: [r.target_stiffness_N_per_mm, r.target_stiffness_N_per_mm], mode: "lines", name: "target", line: {dash: "dash", color: "crimson"}});
  Plotly.react($("#k-plot"), kt, {title: {text: `K per load angle (fluctuation ${fmt(100 * r.fluctuation, 3)} %)`, font: {size: 13}},
    margin: {l: 50, r: 10, t: 30, b: 40}, xaxis: {title: {text: "load angle (deg)"}}, yaxis: {title: {text: "K (N/mm)"}}, showlegend: false}, PCONF);
  const st = pic.stress_MPa.map((row, k) => ({x: pic.s_mm, y: row, mode: "lines", name: `spring ${k}`}));
  Plotly.react($("#stress-plot"), st, {title: {text: "stress along each spring (first angle)", font: {size: 13}},
    margin: {l: 50, r: 10, t: 30, b: 40}, xaxis: {title: {text: "s from the rim keypoint (mm)"}}, yaxis: {title: {text: "stress (MPa)"}}, showlegend: false}, PCONF);
}

const PENDING = `<span class="pending">pending…</span>`;
function drawResults(r) {
  const loc = r.max_stress_location;
  const pend = k => r.pending.includes(k);
  const tor = r.torsional_stiffness_N_mm_per_rad;
  const ft = r.force_travel;
  const rows = [
    ["K per load angle (N/mm)", r.stiffness_N_per_mm.map(v => fmt(v, 5)).join(", ")],
    ["load angles (deg)", r.angles_deg.map(v => fmt(v, 3)).join(", ")],
    ["K mean (N/mm)", fmt(r.mean_stiffness_N_per_mm, 5), "k-mean"],
    ["K target (N/mm)", fmt(r.target_stiffness_N_per_mm)],
    ["fluctuation (%)", fmt(100 * r.fluctuation, 4)],
    ["peak stress (MPa)", fmt(r.max_stress_MPa, 5), "peak"],
    ["  where", `spring ${loc.spoke}, s = ${fmt(loc.s_mm)} mm from the rim keypoint, load angle ${fmt(loc.angle_deg)}°`],
    ["design stress (MPa)", fmt(r.design_stress_MPa)],
    ["travel (mm)", r.travel_mm.map(v => fmt(v)).join(", ")],
    ["hub rotation (deg)", r.hub_rotation_deg.map(v => fmt(v)).join(", ") + ` (${r.hub_rotation})`],
    ["torsional stiffness ccw / cw (N·mm/rad)", pend("torsional_stiffness_N_mm_per_rad") ? PENDING : `${fmt(tor.ccw)} / ${fmt(tor.cw)}`, "torsion"],
    [pend("force_travel") ? "stress at the maximum load (MPa)" : `stress at max load ${fmt(ft.force_N[ft.force_N.length - 1])} ${r.load.type === "force" ? "N" : "mm"} (MPa)`,
     pend("max_load_stress_MPa") ? PENDING : fmt(r.max_load_stress_MPa), "max-load-stress"],
    ["stored energy (mJ)", fmt(r.stored_energy_mJ)],
    ["spring mass (g)", fmt(r.spring_mass_g)],
  ];
  const t = r.tread;
  if (t) {
    rows.push([`tread (${t.shape}${t.material ? ", " + t.material : ""}): deflection (mm)`, fmt(t.deflection_mm)]);
    rows.push(["K on a flat plate, mean (N/mm)", fmt(t.mean_plate_stiffness_N_per_mm, 5), "k-plate"]);
    rows.push(["tread secant / tangent stiffness (N/mm)", `${fmt(t.secant_stiffness_N_per_mm)} / ${fmt(t.tangent_stiffness_N_per_mm)}`]);
    if (t.contact_half_length_mm !== null) rows.push(["contact half-length (mm)", fmt(t.contact_half_length_mm)]);
    if (t.notes.length) rows.push(["tread notes", t.notes.join("; ")]);
  }
  const warn = pend("warnings") ? `<tr><td colspan=2 class="msg">warnings (the force–travel curve to the maximum load): ${PENDING}</td></tr>`
    : r.warnings.length ? `<tr><td colspan=2 class="msg err">${r.warnings.join("<br>")}</td></tr>` : "";
  $("#results").innerHTML = rows.map(([k, v, id]) => `<tr><th>${k}</th><td class="v"${id ? ` id="${id}"` : ""}>${v}</td></tr>`).join("") + warn;
}

// ---------------------------------------------------------------------------------------
// open, upload, download, save
async function openDesign(source, name) {
  const r = await api("/api/open", {source, name});
  loaded(r, "#open-msg");
}
function loaded(r, where) {
  if (r.error) { msg(where, r.error, true); return false; }
  msg(where, r.file ? `opened ${r.file}` : "uploaded");
  S.design = r.design; S.optimize = r.optimize; S.file = r.file;
  $("#save-name").value = (r.design.name || "design") + ".toml";
  fillForm(); S.varsBuiltFor = null;
  requestAnalysis("rest");
  return true;
}
$("#open-example").onclick = () => openDesign("example", $("#example-select").value);
$("#open-folder").onclick = () => openDesign("folder", $("#folder-select").value);
$("#upload").onchange = async e => {
  const f = e.target.files[0];
  if (!f) return;
  if (f.size > S.info.max_upload_bytes) { msg("#open-msg", `${f.name}: too large (${f.size} bytes; the limit is ${S.info.max_upload_bytes / 1024} KiB)`, true); return; }
  const text = await f.text();
  const r = await api("/api/upload?name=" + encodeURIComponent(f.name), text, true);
  if (r.error) r.error = `${f.name}: ${r.error}`;
  loaded(r, "#open-msg");
};
$$(".dl").forEach(b => b.onclick = async () => {
  msg("#dl-msg", `writing ${b.dataset.fmt}…`);
  const r = await api("/api/export/" + b.dataset.fmt, {design: S.design});
  if (r.error) { msg("#dl-msg", r.error, true); return; }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(r.blob); a.download = r.name;
  document.body.appendChild(a); a.click(); a.remove();
  msg("#dl-msg", `downloaded ${r.name}`);
});
$("#save").onclick = async () => {
  const r = await api("/api/save", {design: S.design, optimize: S.optimize, name: $("#save-name").value, overwrite: $("#save-overwrite").checked});
  if (r.error) msg("#dl-msg", r.error, true); else { msg("#dl-msg", `saved ${r.saved}`); refreshFiles(); }
};

async function refreshFiles() {
  const f = await api("/api/files");
  S.files = f;
  const opts = (arr, sel) => arr.map(n => `<option${n === sel ? " selected" : ""}>${n}</option>`).join("");
  $("#example-select").innerHTML = opts(f.examples, "handtruck_fixed.toml");
  $("#folder-select").innerHTML = opts(f.designs);
  $("#spring-select").innerHTML = opts(f.examples.filter(n => n.includes("spring")));
  renderRunList(f.runs);
  return f;
}

// ---------------------------------------------------------------------------------------
// optimize
function buildVars() {
  if (!S.design || S.varsBuiltFor === S.design) return;
  S.varsBuiltFor = S.design;
  const given = (S.optimize && S.optimize.variables) || {};
  const rows = S.form.variables.map(v => {
    let cur = getPath(S.design, v.field);
    if (typeof cur === "string") cur = getPath(S.design, "spoke.heights." + cur);
    const b = given[v.name];
    const lo = b ? b[0] : (typeof cur === "number" ? +(cur * 0.7).toPrecision(3) : "");
    const hi = b ? b[1] : (typeof cur === "number" ? +(v.name === "L_R" ? Math.min(0.95, cur * 1.3) : cur * 1.3).toPrecision(3) : "");
    return `<tr data-var="${v.name}"><td><input type="checkbox"${b ? " checked" : ""}></td><td class="thesis">${v.name}</td>` +
      `<td>${v.field}</td><td>${cur === undefined ? "" : fmt(cur)}</td><td><input class="lo" value="${lo}"></td><td><input class="hi" value="${hi}"></td></tr>`;
  });
  $("#vars").innerHTML = "<tr><th></th><th>thesis</th><th>field</th><th>now</th><th>lower</th><th>upper</th></tr>" + rows.join("");
  buildOptForm();
  let base = (S.design.name || "design").replace(/[^A-Za-z0-9._-]+/g, "_");
  const taken = new Set(((S.files && S.files.runs) || []).map(r => r.run));
  let name = `${base}.run.db`, k = 2;
  while (taken.has(name)) name = `${base}.run${k++}.db`;
  $("#opt-run").value = name;
  checkOptimize();
}

// the [optimize] table's keys, in three groups, built from the schema; then the chosen
// algorithm's own options ([optimize.options]: empty = the algorithm's default)
const OPT_GROUPS = [["algorithm and budget", ["algorithm", "seed", "budget", "wall_s", "target_cost", "stop_when_reached"]],
                    ["targets and cost", ["objective", "target_stiffness", "design_stress", "stiffness_tolerance", "C", "penalty", "penalty_weight"]],
                    ["search", ["elements", "angles", "strict_bounds"]]];
function optInput(f, v, dataAttr) {
  const val = v === undefined || v === null ? "" : (Array.isArray(v) ? JSON.stringify(v) : v);
  if (f.kind === "choice") return `<select ${dataAttr}>${f.optional || f.default !== undefined ? `<option value="">${f.default !== undefined ? "(default " + f.default + ")" : ""}</option>` : ""}${f.choices.map(c => `<option${c === val ? " selected" : ""}>${c}</option>`).join("")}</select>`;
  if (f.kind === "bool" && f.default === undefined) return `<input type="checkbox" ${dataAttr}${v ? " checked" : ""}>`;
  if (f.kind === "bool") return `<select ${dataAttr}><option value="">(default ${f.default})</option>${["true", "false"].map(c => `<option${String(v) === c ? " selected" : ""}>${c}</option>`).join("")}</select>`;
  return `<input ${dataAttr} value='${val}' placeholder="${f.default !== undefined && f.default !== "" ? "default " + f.default : ""}" title="${f.range || f.help || ""}">`;
}
function optRow(key, label, input, unit, help) {
  return `<div class="field" data-okey="${key}"><label class="name" title="${help || ""}">${label}</label><span class="inputs">${input}<span class="unit">${unit || ""}</span></span><span class="err"></span></div>`;
}
function buildOptForm() {
  const o = S.optimize || {};
  const by = Object.fromEntries(S.form.optimize.map(f => [f.name, f]));
  const budgetTable = o.budget && typeof o.budget === "object" ? o.budget : {};
  let html = "";
  for (const [title, names] of OPT_GROUPS) {
    html += `<fieldset><legend>${title}</legend>`;
    for (const n of names) {
      const f = by[n];
      if (!f) continue;
      let v = n in budgetTable ? budgetTable[n] : o[n];
      if (n === "budget" && typeof o.budget === "object") v = budgetTable.evaluations;
      if (v === undefined && n === "budget" && !budgetTable.wall_s) v = 60;
      if (v === undefined && n === "algorithm") v = "cmaes";
      if (v === undefined && n === "objective") v = "thesis";
      if (v === undefined && n === "elements") v = S.info.live_elements;
      if (v === undefined && n === "target_stiffness") v = getPath(S.design, "load.target_stiffness");
      if (v === undefined && n === "design_stress") v = getPath(S.design, "load.design_stress");
      if (v === undefined && n === "strict_bounds") v = true;
      const ff = f.kind === "choice" ? {...f, optional: false} : f;
      if (n === "budget" && v === undefined) v = "";
      html += optRow(`optimize.${n}`, n, optInput(ff, v, `data-o="${n}"`), f.unit, f.range);
    }
    html += "</fieldset>";
  }
  html += `<fieldset id="opt-options"><legend>algorithm options [optimize.options]</legend><div id="opt-options-rows"></div></fieldset>`;
  $("#opt-form").innerHTML = html;
  buildAlgoOptions(o.options || {});
  $('#opt-form [data-o="algorithm"]').addEventListener("change", () => { buildAlgoOptions({}); checkOptimize(); });
  $$("#opt-form [data-o], #opt-workers").forEach(el => el.addEventListener("change", () => checkOptimize()));
  $$("#vars input").forEach(el => el.addEventListener("change", () => checkOptimize()));
}
function buildAlgoOptions(given) {
  const algo = $('#opt-form [data-o="algorithm"]').value;
  const opts = S.form.algorithm_options[algo] || [];
  $("#opt-options legend").textContent = `${algo} options [optimize.options] (empty: the default)`;
  $("#opt-options-rows").innerHTML = opts.map(f => optRow(f.key, f.name, optInput(f, given[f.name], `data-opt="${f.name}" data-kind="${f.kind}"`), f.unit, f.help)).join("");
  $$("#opt-options-rows [data-opt]").forEach(el => el.addEventListener("change", () => checkOptimize()));
}

function optimizeTable() {
  // the [optimize] table as the file holds it; a value that is not one throws {field, text}
  const variables = {};
  $$("#vars tr[data-var]").forEach(tr => {
    if ($("input[type=checkbox]", tr).checked)
      variables[tr.dataset.var] = [Number($(".lo", tr).value), Number($(".hi", tr).value)];
  });
  const o = {variables};
  $$("#opt-form [data-o]").forEach(el => {
    if (el.type === "checkbox") { o[el.dataset.o] = el.checked; return; }
    const t = el.value.trim();
    if (t === "") return;
    o[el.dataset.o] = el.tagName === "SELECT" || isNaN(Number(t)) ? t : Number(t);
  });
  if (o.budget === undefined && o.wall_s !== undefined) {  // a wall-time-only budget: a table
    o.budget = {wall_s: o.wall_s}; delete o.wall_s;
    for (const k of ["target_cost", "stop_when_reached"]) if (k in o) { o.budget[k] = o[k]; delete o[k]; }
  }
  const options = {};
  $$("#opt-options-rows [data-opt]").forEach(el => {
    const t = el.value.trim(), k = el.dataset.opt, kind = el.dataset.kind;
    if (t === "") return;
    if (kind === "bool") options[k] = t === "true";
    else if (kind === "list") { try { options[k] = JSON.parse(t); } catch (e) { options[k] = isNaN(Number(t)) ? t : Number(t); } }
    else options[k] = kind === "choice" || isNaN(Number(t)) ? t : Number(t);
  });
  if (Object.keys(options).length) o.options = options;
  if (S.optimize && S.optimize.ties) o.ties = S.optimize.ties;  // the design's own (not edited here)
  return o;
}

function optError(r) {
  // the message beside its field (a key of [optimize], an option, a variable, workers), and
  // in the line under the buttons
  $$("#opt-form .field, #vars tr").forEach(x => { x.classList.remove("invalid"); const e = $(".err", x); if (e) e.textContent = ""; });
  if (!r || !r.error) return;
  let f = r.field || "";
  const text = f && r.error.startsWith(f + ": ") ? r.error.slice(f.length + 2) : r.error;
  if (f.startsWith("optimize.budget.")) f = "optimize." + f.slice(16);
  let row = $(`[data-okey="${CSS.escape(f)}"]`);
  if (!row && f.startsWith("optimize.variables.")) {
    const v = f.slice(19);
    row = $(`#vars tr[data-var="${CSS.escape(v)}"]`);
    if (row) { row.classList.add("invalid"); $("#var-err").textContent = `${v}: ${text}`; }
    return;
  }
  if (f === "workers") row = $("#workers-row");
  if (row) { row.classList.add("invalid"); $(".err", row).textContent = text; }
}
async function checkOptimize() {
  if (!S.design) return null;
  $("#var-err").textContent = "";
  const seq = S.optCheckSeq = (S.optCheckSeq || 0) + 1;
  const r = await api("/api/optimize/check", {design: S.design, optimize: optimizeTable(), workers: Number($("#opt-workers").value)});
  if (seq !== S.optCheckSeq) return r;
  optError(r);
  if (r.error) msg("#opt-msg", r.error, true);
  else msg("#opt-msg", `checked as inwheel optimize checks it: ${r.algorithm}, ${r.variables.join(", ")}` + (r.warnings.length ? ` — ${r.warnings.join("; ")}` : ""));
  return r;
}

$("#opt-start").onclick = async () => {
  optError(null);
  const r = await api("/api/optimize/start", {design: S.design, optimize: optimizeTable(), run: $("#opt-run").value, workers: Number($("#opt-workers").value)});
  if (r.error) { optError(r); msg("#opt-msg", r.error, true); return; }
  msg("#opt-msg", `started ${r.run} (design written to ${r.design_file})`);
  S.optimize = optimizeTable();
  watchRun(r.run);
  refreshRuns();
};
$("#opt-stop").onclick = async () => {
  if (!S.run) return;
  const r = await api("/api/optimize/stop", {run: S.run});
  msg("#opt-msg", r.error || `stopping ${S.run}…`, !!r.error);
};
$("#opt-resume").onclick = async () => {
  if (!S.run) { msg("#opt-msg", "choose a run in the list first", true); return; }
  const b = $("#opt-resume-budget").value;
  const r = await api("/api/optimize/resume", {run: S.run, budget: b || null, workers: Number($("#opt-workers").value)});
  msg("#opt-msg", r.error || `resumed ${r.run}`, !!r.error);
  if (!r.error) watchRun(r.run);
};
$("#runs-refresh").onclick = () => refreshRuns();
async function refreshRuns() { const f = await api("/api/files"); S.files = f; renderRunList(f.runs); }
function renderRunList(runs) {
  $("#run-list").innerHTML = runs.map(r => `<li data-run="${r.run}" class="${r.run === S.run ? "sel" : ""}">${r.run}${r.running ? " (running)" : ""}</li>`).join("") || "<li>(none yet)</li>";
  $$("#run-list li[data-run]").forEach(li => li.onclick = () => watchRun(li.dataset.run));
}

function watchRun(name) {
  S.run = name;
  $$("#run-list li").forEach(li => li.classList.toggle("sel", li.dataset.run === name));
  if (S.poll) clearTimeout(S.poll);
  pollRun();
}
async function pollRun() {
  const name = S.run;
  const r = await api("/api/runs/" + encodeURIComponent(name));
  if (name !== S.run) return;
  if (r.error) {  // e.g. the store is being created this instant: try again a few times
    $("#opt-progress").textContent = r.error;
    S.pollErrors = (S.pollErrors || 0) + 1;
    if (S.pollErrors < 10) S.poll = setTimeout(pollRun, 1000);
    return;
  }
  S.pollErrors = 0;
  S.runStatus = r;
  drawRun(r);
  if (r.running || r.evaluations === 0 && r.exit_code === undefined) S.poll = setTimeout(pollRun, 700);
  else refreshRuns();
}
function dur(s) { return s === undefined || s === null ? "—" : s < 60 ? `${s.toFixed(1)} s` : `${Math.floor(s / 60)} min ${String(Math.floor(s % 60)).padStart(2, "0")} s`; }
function drawRun(r) {
  const c = r.chosen;
  const state = r.running ? "running" : (r.stopped || "not started");
  let line = `${r.run}: ${state} — ${r.evaluations}${r.budget ? "/" + r.budget : ""} evaluations`;
  if (c) line += `, best cost ${fmt(c.cost)} (evaluation ${c.evaluation}): K ${fmt(c.mean_stiffness_N_per_mm)} N/mm, S ${fmt(c.max_stress_MPa)} MPa${c.reached ? ", targets met" : ""}`;
  if (r.running) line += `, ${dur(r.elapsed_s)}, ETA ${dur(r.eta_s)}`;
  else if (r.wall_s !== undefined) line += `, ${dur(r.wall_s)}`;
  if (r.message) line += ` — ${r.message}`;
  $("#opt-progress").textContent = line;
  $("#opt-progress").dataset.evaluations = r.evaluations;
  $("#opt-progress").dataset.running = r.running ? "1" : "0";
  if (!r.history) return;
  const h = r.history, best = [];
  let b = Infinity;
  for (const v of h.cost) { if (v !== null && v < b) b = v; best.push(b === Infinity ? null : b); }
  const ok = h.index.map((_, i) => h.status[i] === "ok");
  const sel = (arr) => arr.map((v, i) => ok[i] ? v : null);
  Plotly.react($("#conv-plot"), [
    {x: h.index, y: h.cost, mode: "markers", name: "cost", marker: {size: 4, color: "#8aa"}},
    {x: h.index, y: best, mode: "lines", name: "best cost", line: {color: "#23395d"}},
    {x: h.index, y: sel(h.mean_stiffness_N_per_mm), mode: "markers", name: "K mean (N/mm)", xaxis: "x2", yaxis: "y2", marker: {size: 4}},
    {x: h.index, y: sel(h.max_stress_MPa), mode: "markers", name: "S (MPa)", xaxis: "x3", yaxis: "y3", marker: {size: 4, color: "#c55"}},
  ], {title: {text: "convergence", font: {size: 13}}, grid: {rows: 3, columns: 1, pattern: "independent"}, margin: {l: 56, r: 10, t: 30, b: 36},
      yaxis: {type: "log", title: {text: "cost"}}, yaxis2: {title: {text: "K (N/mm)"}}, yaxis3: {title: {text: "S (MPa)"}}, xaxis3: {title: {text: "evaluation"}},
      shapes: [r.target_stiffness_N_per_mm && {type: "line", xref: "x2 domain", yref: "y2", x0: 0, x1: 1, y0: r.target_stiffness_N_per_mm, y1: r.target_stiffness_N_per_mm, line: {dash: "dash", color: "crimson"}},
               r.design_stress_MPa && {type: "line", xref: "x3 domain", yref: "y3", x0: 0, x1: 1, y0: r.design_stress_MPa, y1: r.design_stress_MPa, line: {dash: "dash", color: "crimson"}}].filter(Boolean),
      showlegend: false}, PCONF);
  if (r.best) {
    const a = r.best.analysis;
    Plotly.react($("#best-plot"), plainTraces(wheelTraces(a.picture, a.design_stress_MPa)), wheelLayout(`best so far (evaluation ${c.evaluation}, ${a.elements_per_spring} elements)`, a.picture, false), PCONF);
    $("#best-table").innerHTML = Object.entries(c.x).map(([k, v]) => `<tr><th>${k}</th><td class="v">${fmt(v, 5)}</td></tr>`).join("") +
      `<tr><th>K per angle (N/mm)</th><td class="v">${a.stiffness_N_per_mm.map(v => fmt(v)).join(", ")}</td></tr>` +
      `<tr><th>peak stress (MPa)</th><td class="v">${fmt(a.max_stress_MPa)}</td></tr>`;
  }
}
$("#best-open").onclick = () => {
  const r = S.runStatus;
  if (!r || !r.best) return;
  loaded({design: r.best.design, optimize: r.best.optimize, file: null}, "#open-msg");
  $('#tabs button[data-view="design"]').click();
};

// ---------------------------------------------------------------------------------------
// spring (Castigliano)
function springPoints(sp) {
  const n = sp.points.length;
  const per = (v) => Array.isArray(v) && v.length === n ? v : typeof v === "number" ? Array(n).fill(v) : null;
  return {t: per(sp.thickness), b: per(sp.width)};
}
function buildSpringTable() {
  const sp = S.spring.spring;
  const {t, b} = springPoints(sp);
  S.springPerPoint = {t: !!t, b: !!b};
  $("#spring-points").innerHTML = "<tr><th>#</th><th>x (mm)</th><th>y (mm)</th>" + (t ? "<th>thickness t (mm)</th>" : "") + (b ? "<th>width b (mm)</th>" : "") + "</tr>" +
    sp.points.map((p, i) => `<tr><td>${i}</td><td><input data-p="${i},0" value="${p[0]}"></td><td><input data-p="${i},1" value="${p[1]}"></td>` +
      (t ? `<td><input data-t="${i}" value="${t[i]}"></td>` : "") + (b ? `<td><input data-b="${i}" value="${b[i]}"></td>` : "") + "</tr>").join("");
  const fields = [["start_slope_deg", "start slope (deg; empty: natural)"], ["end_slope_deg", "end slope (deg; empty: natural)"],
                  ["start", "start support"], ["end", "end support"]];
  let html = fields.map(([k, label]) => {
    const v = sp[k];
    const input = k === "start" || k === "end" ? `<select data-s="${k}">${["clamped", "pinned", "free"].map(c => `<option${c === v ? " selected" : ""}>${c}</option>`).join("")}</select>`
      : `<input data-s="${k}" value="${v === undefined ? "" : v}">`;
    return `<div class="field"><label class="name">${label}</label><span class="inputs">${input}</span><span class="err"></span></div>`;
  }).join("");
  if (!t) html += `<div class="field"><label class="name">thickness (TOML)</label><span class="inputs"><input data-j="thickness" value='${JSON.stringify(sp.thickness)}'></span></div>`;
  if (!b) html += `<div class="field"><label class="name">width (TOML)</label><span class="inputs"><input data-j="width" value='${JSON.stringify(sp.width)}'></span></div>`;
  html += `<div class="field"><label class="name">loads (JSON)</label><span class="inputs"><input data-j="loads" style="width:260px" value='${JSON.stringify(sp.loads || [])}'></span></div>`;
  const an = S.spring.analysis || {};
  html += `<label><input type="checkbox" data-a="axial"${an.axial ? " checked" : ""}> axial energy</label> <label><input type="checkbox" data-a="shear"${an.shear ? " checked" : ""}> shear energy</label>`;
  $("#spring-fields").innerHTML = html;
  $$("#spring-points input, #spring-fields input, #spring-fields select").forEach(el => el.onchange = () => analyzeSpring());
}
function readSpring() {
  const sp = S.spring.spring;
  $$("#spring-points [data-p]").forEach(el => { const [i, j] = el.dataset.p.split(",").map(Number); sp.points[i][j] = Number(el.value); });
  if (S.springPerPoint.t) { const t = $$("#spring-points [data-t]").map(el => Number(el.value)); sp.thickness = t.every(v => v === t[0]) ? t[0] : t; }
  if (S.springPerPoint.b) { const b = $$("#spring-points [data-b]").map(el => Number(el.value)); sp.width = b.every(v => v === b[0]) ? b[0] : b; }
  $$("#spring-fields [data-s]").forEach(el => { const t = el.value.trim(); if (t === "") delete sp[el.dataset.s]; else sp[el.dataset.s] = isNaN(Number(t)) ? t : Number(t); });
  for (const el of $$("#spring-fields [data-j]")) { try { sp[el.dataset.j] = JSON.parse(el.value); } catch (e) { throw `${el.dataset.j}: not valid JSON`; } }
  S.spring.analysis = S.spring.analysis || {};
  $$("#spring-fields [data-a]").forEach(el => S.spring.analysis[el.dataset.a] = el.checked);
}
async function analyzeSpring(shape) {
  try { readSpring(); } catch (m) { msg("#spring-msg", m, true); return; }
  const r = await api("/api/spring", {spring: S.spring, shape: shape || null});
  if (r.error) { msg("#spring-msg", (r.field ? r.field + ": " : "") + r.error.replace(r.field + ": ", ""), true); return; }
  msg("#spring-msg", shape ? `shaped the ${shape} for a uniform peak stress` : "analysed (energy method)");
  drawSpring(r);
}
function drawSpring(r) {
  const d = r.drawing;
  const outline = {x: [...d.left_mm.map(p => p[0]), ...d.right_mm.slice().reverse().map(p => p[0]), d.left_mm[0][0]],
                   y: [...d.left_mm.map(p => p[1]), ...d.right_mm.slice().reverse().map(p => p[1]), d.left_mm[0][1]]};
  const tr = [
    {...outline, mode: "lines", fill: "toself", fillcolor: "rgba(35,57,93,0.15)", line: {color: "#23395d", width: 1}, name: "spring (thickness to scale)"},
    {x: d.center_mm.map(p => p[0]), y: d.center_mm.map(p => p[1]), mode: "lines", line: {color: "#999", dash: "dot", width: 1}, name: "centreline"},
    {x: d.points_mm.map(p => p[0]), y: d.points_mm.map(p => p[1]), mode: "markers+text", text: d.points_mm.map((_, i) => String(i)), textposition: "top center", marker: {size: 9, color: "#f0b429", line: {color: "#333", width: 1}}, name: "key points"},
    {x: [r.max_stress_xy_mm[0]], y: [r.max_stress_xy_mm[1]], mode: "markers", marker: {symbol: "star", size: 14, color: "black"}, name: `peak ${fmt(r.max_stress_MPa)} MPa`},
  ];
  const ann = d.loads_xy_mm.map((p, i) => ({x: p[0], y: p[1], ax: -d.loads_f[i][0] * 30 / (Math.hypot(d.loads_f[i][0], d.loads_f[i][1]) || 1), ay: d.loads_f[i][1] * 30 / (Math.hypot(d.loads_f[i][0], d.loads_f[i][1]) || 1), showarrow: true, arrowhead: 2, arrowcolor: "crimson", text: "F"}));
  Plotly.react($("#spring-plot"), tr, {title: {text: `${r.name}: ${fmt(r.length_mm)} mm long, ${r.energy_terms}`, font: {size: 13}}, margin: {l: 50, r: 10, t: 30, b: 40},
    xaxis: {title: {text: "x (mm)"}}, yaxis: {title: {text: "y (mm)"}, scaleanchor: "x"}, annotations: ann, legend: {font: {size: 10}}}, PCONF);
  const st = r.stress;
  Plotly.react($("#spring-stress-plot"), [
    {x: st.s_mm, y: st.sigma_left_MPa, mode: "lines", name: "left fibre"},
    {x: st.s_mm, y: st.sigma_right_MPa, mode: "lines", name: "right fibre"},
    {x: st.s_mm, y: st.sigma_max_MPa, mode: "lines", name: "max |σ|", line: {color: "black", width: 2}}],
    {title: {text: "stress along the spring", font: {size: 13}}, margin: {l: 50, r: 10, t: 30, b: 40}, xaxis: {title: {text: "s (mm)"}}, yaxis: {title: {text: "stress (MPa)"}}}, PCONF);
  const C = r.compliance_3x3, U = r.compliance_3x3_units;
  const lab = ["ux", "uy", "θ"], flab = ["Fx", "Fy", "M"];
  let html = `<tr><th colspan=4>compliance at the ${r.compliance_point.label} (${r.compliance_point.xy_mm.map(v => fmt(v)).join(", ")}) mm</th></tr><tr><th></th>${flab.map(f => `<th>${f}</th>`).join("")}</tr>`;
  html += C.map((row, i) => `<tr><th>${lab[i]}</th>${row.map((v, j) => `<td class="v" title="${U ? U[i][j] : ""}">${fmt(v, 4)}</td>`).join("")}</tr>`).join("");
  const sf = r.stiffness_free || {};
  html += Object.entries(sf).map(([k, v]) => `<tr><th>${k}</th><td class="v" colspan=3>${fmt(v)}</td></tr>`).join("");
  html += `<tr><th>peak stress</th><td class="v" colspan=3 id="spring-peak">${fmt(r.max_stress_MPa)} MPa at s = ${fmt(r.max_stress_s_mm)} mm</td></tr>`;
  html += `<tr><th>end displacement</th><td class="v" colspan=3>${r.end_displacement.map(v => fmt(v)).join(", ")} (mm, mm, rad)</td></tr>`;
  html += `<tr><th>energy (N·mm)</th><td class="v" colspan=3>bending ${fmt(r.energy_Nmm.bending)}, axial ${fmt(r.energy_Nmm.axial)}, shear ${fmt(r.energy_Nmm.shear)}</td></tr>`;
  html += `<tr><th>max t·|κ|</th><td class="v" colspan=3>${fmt(r.thickness_times_curvature_max)}</td></tr>`;
  if (r.shaped) html += `<tr><th>shaped</th><td colspan=3>${JSON.stringify(r.shaped).slice(0, 300)}</td></tr>`;
  $("#spring-results").innerHTML = html;
  if (r.shaped && S.spring) {  // the shaped dimension becomes the spring's (stations)
    S.lastShaped = r.shaped;
  }
}
$("#spring-open").onclick = async () => {
  const r = await api("/api/spring/open", {source: "example", name: $("#spring-select").value});
  if (r.error) { msg("#spring-open-msg", r.error, true); return; }
  S.spring = r.spring; buildSpringTable(); analyzeSpring();
  msg("#spring-open-msg", `opened ${$("#spring-select").value}`);
};
$("#spring-upload").onchange = async e => {
  const f = e.target.files[0];
  if (!f) return;
  const r = await api("/api/spring/open", {source: "upload", text: await f.text()});
  if (r.error) { msg("#spring-open-msg", `${f.name}: ${r.error}`, true); return; }
  S.spring = r.spring; buildSpringTable(); analyzeSpring();
};
$("#sp-add").onclick = () => { readSpring(); const p = S.spring.spring.points; const a = p[p.length - 1];
  p.push([a[0] + 10, a[1]]); const sp = S.spring.spring; if (Array.isArray(sp.thickness)) sp.thickness.push(sp.thickness[sp.thickness.length - 1]);
  if (Array.isArray(sp.width)) sp.width.push(sp.width[sp.width.length - 1]); buildSpringTable(); analyzeSpring(); };
$("#sp-del").onclick = () => { readSpring(); const sp = S.spring.spring; if (sp.points.length <= 2) return; sp.points.pop();
  if (Array.isArray(sp.thickness)) sp.thickness.pop(); if (Array.isArray(sp.width)) sp.width.pop(); buildSpringTable(); analyzeSpring(); };
$("#sp-analyze").onclick = () => analyzeSpring();
$("#sp-shape-width").onclick = () => analyzeSpring("width");
$("#sp-shape-thickness").onclick = () => analyzeSpring("thickness");

// ---------------------------------------------------------------------------------------
// compare
function buildCompareChoices() {
  const f = S.files || {examples: [], designs: [], runs: []};
  const wheelEx = f.examples.filter(n => !n.includes("spring") && !n.includes("wheelchair") && !n.includes("poc"));
  const item = (source, name, checked) => `<label style="display:block"><input type="checkbox" data-src="${source}" data-name="${name}"${checked ? " checked" : ""}> ${source}: ${name}</label>`;
  $("#compare-choices").innerHTML = wheelEx.map(n => item("example", n, n === "handtruck_fixed.toml" || n === "handtruck_revolute.toml")).join("") +
    f.designs.map(n => item("folder", n)).join("") + f.runs.map(r => item("run", r.run)).join("");
}
$("#compare-go").onclick = async () => {
  const items = $$("#compare-choices input:checked").map(el => ({source: el.dataset.src, name: el.dataset.name}));
  msg("#compare-msg", "analysing…");
  const r = await api("/api/compare", {items});
  if (r.error) { msg("#compare-msg", r.error, true); return; }
  msg("#compare-msg", `${r.items.length} designs`);
  const box = $("#compare-wheels");
  box.innerHTML = r.items.map((_, i) => `<div class="wheel-card"><div id="cmp-w${i}" class="plot"></div></div>`).join("");
  const R = Math.max(...r.items.map(it => it.analysis.picture.rim_body_radius)) * 1.08;
  r.items.forEach((it, i) => {
    const a = it.analysis, lay = wheelLayout(it.label, a.picture, true);
    lay.xaxis.range = [-R, R]; lay.yaxis.range = [-R, R];
    Plotly.react(`cmp-w${i}`, plainTraces(wheelTraces(a.picture, a.design_stress_MPa, {small: true})), lay, PCONF);
  });
  $("#compare-table").innerHTML = "<tr><th>design</th><th>K mean (N/mm)</th><th>fluctuation (%)</th><th>peak stress (MPa)</th><th>stress at max load (MPa)</th><th>spring mass (g)</th><th>travel (mm)</th><th>joints</th></tr>" +
    r.items.map(it => { const a = it.analysis; return `<tr><td>${it.label}</td><td class="v">${fmt(a.mean_stiffness_N_per_mm)}</td><td class="v">${fmt(100 * a.fluctuation)}</td><td class="v">${fmt(a.max_stress_MPa)}</td><td class="v">${fmt(a.max_load_stress_MPa)}</td><td class="v">${fmt(a.spring_mass_g)}</td><td class="v">${fmt(a.travel_mm[0])}</td><td>${a.joints.rim}/${a.joints.hub}</td></tr>`; }).join("");
  const lay = (t, x, y) => ({title: {text: t, font: {size: 13}}, margin: {l: 50, r: 10, t: 30, b: 40}, xaxis: {title: {text: x}}, yaxis: {title: {text: y}}, legend: {font: {size: 10}}});
  Plotly.react($("#compare-k"), r.items.map(it => ({x: it.analysis.angles_deg, y: it.analysis.stiffness_N_per_mm, mode: "lines+markers", name: it.label})), lay("K per load angle", "load angle (deg)", "K (N/mm)"), PCONF);
  Plotly.react($("#compare-curve"), r.items.map(it => ({x: it.analysis.force_travel.travel_mm, y: it.analysis.force_travel.force_N, mode: "lines+markers", name: it.label})), lay("force–travel", "travel (mm)", "force (N)"), PCONF);
  Plotly.react($("#compare-stress"), r.items.map(it => ({x: it.analysis.angles_deg, y: it.analysis.max_stress_by_angle_MPa, mode: "lines+markers", name: it.label})), lay("peak stress per load angle", "load angle (deg)", "stress (MPa)"), PCONF);
};

// ---------------------------------------------------------------------------------------
async function main() {
  S.info = await api("/api/info");
  $("#folder").textContent = `folder ${S.info.folder}/ · inwheel ${S.info.version}`;
  $("#live-el").textContent = S.info.live_elements;
  S.form = await api("/api/form");
  buildForm();
  await refreshFiles();
  const el = $("#wheel-plot");
  await Plotly.newPlot(el, [], {margin: {t: 30}, title: {text: "open a design"}}, PCONF);
  if (S.info.initial) await openDesign("folder", S.info.initial);
  else await openDesign("example", "handtruck_fixed.toml");
  document.body.dataset.ready = "1";
}
main().catch(e => banner("the page failed to start: " + e, true));
