// planar_redundant studio: the arm's plane as an editor; every edit is planned again by POST /api/plan.
// Plane coordinates are metres (e1 right, e2 up); the SVG is drawn in pixels through `view`.
"use strict";

const SVGNS = "http://www.w3.org/2000/svg";
const PAPER_CIRCLE_WEIGHTS = [0.7, 0.1, 0.1, 0.1];
const $ = (id) => document.getElementById(id);

const studio = {
  robot: null,
  scene: null,          // {path: {shape, points, times}, obstacles: [...], options: {...}}
  plan: null,           // the last good answer of /api/plan?view=1: {plan, view, plan_id}
  planScene: null,      // the scene document that plan answers (while stale, not the scene edited)
  stale: false,
  error: null,          // the last error answer (its body)
  selected: null,       // {kind: "obstacle"|"via", index}
  time: 0,
  playing: false,
  client: Math.random().toString(36).slice(2),
  requested: 0,         // sequence of the latest plan request
  drawn: 0,             // sequence of the plan (or error) last drawn
  releasedAt: null,     // performance.now() of the last drag release (or edit) awaiting its drawing
  latencies: [],        // [ms] from a release to the drawing of its plan
  plans: 0,
  dragging: false,
  meshcat: null,
  frames3d: null,
};
window.studio = studio;

// -- geometry -------------------------------------------------------------------------------------
const view = { x0: 0, y0: 0, k: 1 };

function fitView() {
  const svg = $("editor");
  const w = svg.clientWidth || 600, h = svg.clientHeight || 400;
  const r = studio.robot.reach, R = (r.outer === null ? 2 : r.outer) * 1.08;
  const [bx, by] = r.base;
  view.k = Math.min(w, h) / (2 * R);
  view.x0 = bx - w / (2 * view.k);
  view.y0 = by + h / (2 * view.k);
}
const sx = (x) => (x - view.x0) * view.k;
const sy = (y) => (view.y0 - y) * view.k;
function toPlane(evt) {
  const rect = $("editor").getBoundingClientRect();
  return [view.x0 + (evt.clientX - rect.left) / view.k, view.y0 - (evt.clientY - rect.top) / view.k];
}
function screenOf(p) {
  const rect = $("editor").getBoundingClientRect();
  return [rect.left + sx(p[0]), rect.top + sy(p[1])];
}

function linspace(n) { const s = []; for (let i = 0; i < n; i++) s.push(n === 1 ? 0 : i / (n - 1)); return s; }

// The via points of the editor's shape, as pr.paths.line / pr.paths.circle make them.
function shapePoints(shape) {
  const n = Math.max(2, Math.round(shape.n)), d = shape.duration;
  if (shape.kind === "line") {
    const s = linspace(n), a = shape.start, b = shape.end;
    return { points: s.map((u) => [(1 - u) * a[0] + u * b[0], (1 - u) * a[1] + u * b[1]]), times: s.map((u) => d * u) };
  }
  if (shape.kind === "circle") {
    const arcs = Math.max(3, n) - 1, c = shape.center, r = shape.radius, pts = [], times = [];
    for (let k = 0; k <= arcs; k++) {
      const a = (2 * Math.PI * k) / arcs;
      pts.push(k === arcs ? pts[0].slice() : [c[0] + r * Math.cos(a), c[1] + r * Math.sin(a)]);
      times.push((d * k) / arcs);
    }
    return { points: pts, times };
  }
  // free via points: times by arc length, as pr.paths.from_points
  const pts = shape.points, len = [0];
  for (let i = 1; i < pts.length; i++) len.push(len[i - 1] + Math.hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]));
  const total = len[len.length - 1] || 1;
  return { points: pts.map((p) => p.slice()), times: len.map((l) => (d * l) / total) };
}

// -- the scene ------------------------------------------------------------------------------------
function readOptions() {
  const o = { method: $("method").value, seed: Math.max(0, Math.round(Number($("seed").value) || 0)) };
  const num = (id) => ($(id).value.trim() === "" ? null : Number($(id).value));
  const clearance = num("clearance"), velocity = num("velocity"), acceleration = num("acceleration");
  if (clearance !== null) o.clearance = clearance;
  if (velocity !== null) o.velocity = velocity;
  if (acceleration !== null) o.acceleration = acceleration;
  const dev = $("deviation").value.trim().toLowerCase();
  o.deviation = dev === "auto" || dev === "" ? "auto" : dev === "none" ? null : Number(dev);
  if (studio.scene && studio.scene.path.shape.kind === "circle") o.weights = PAPER_CIRCLE_WEIGHTS;
  return o;
}

function writeOptions(o) {
  $("method").value = o.method || "gps+smooth";
  $("seed").value = o.seed ?? 0;
  $("clearance").value = o.clearance ?? "";
  $("velocity").value = typeof o.velocity === "number" ? o.velocity : "";
  $("acceleration").value = typeof o.acceleration === "number" ? o.acceleration : "";
  $("deviation").value = o.deviation === null ? "none" : o.deviation === undefined ? "auto" : String(o.deviation);
}

function sceneDocument() {
  const shape = studio.scene.path.shape, { points, times } = shapePoints(shape);
  return {
    format: "planar_redundant.scene/1",
    path: { points, times, shape },
    obstacles: studio.scene.obstacles.map((o) => JSON.parse(JSON.stringify(o))),
    options: readOptions(),
  };
}

function loadScene(doc) {
  const path = doc.path || {};
  let shape = path.shape;
  if (!shape || !["line", "circle", "free"].includes(shape.kind)) {
    const pts = path.points || [];
    const d = path.times && path.times.length ? path.times[path.times.length - 1] : path.duration || 5;
    shape = { kind: "free", points: pts, n: pts.length, duration: d };
  }
  if (shape.kind === "free" && !shape.points) shape.points = path.points;
  studio.scene = { path: { shape }, obstacles: (doc.obstacles || []).map((o) => JSON.parse(JSON.stringify(o))) };
  writeOptions(doc.options || {});
  syncPathControls();
  studio.selected = null;
}

function syncPathControls() {
  const shape = studio.scene.path.shape;
  $("path-kind").value = shape.kind;
  $("path-n").value = shape.kind === "free" ? shape.points.length : shape.n;
  $("path-n").disabled = shape.kind === "free";
  $("path-duration").value = shape.duration;
}

function setPathKind(kind) {
  const old = studio.scene.path.shape, { points } = shapePoints(old);
  const n = old.n || 20, duration = old.duration || 5;
  const r = studio.robot.reach, base = r.base, outer = r.outer === null ? 1 : r.outer;
  const mid = r.inner + 0.6 * (outer - r.inner);
  if (kind === "line") studio.scene.path.shape = { kind, start: points[0], end: points[points.length - 1], n, duration };
  else if (kind === "circle") {
    const c = [base[0] + 0.5 * (mid + r.inner) * Math.cos(1.3), base[1] + 0.5 * (mid + r.inner) * Math.sin(1.3)];
    studio.scene.path.shape = { kind, center: c, radius: 0.2 * (outer - r.inner), n, duration };
  } else studio.scene.path.shape = { kind, points: points.map((p) => p.slice()), n: points.length, duration };
  syncPathControls();
}

// -- planning -------------------------------------------------------------------------------------
let debounce = null;
let inFlight = null;

function schedulePlan(delay) {
  clearTimeout(debounce);
  debounce = setTimeout(requestPlan, delay);
}

async function requestPlan() {
  const sequence = ++studio.requested;
  if (inFlight) inFlight.abort(); // the server cancels the older plan of this page too (X-Studio-Client)
  const controller = new AbortController();
  inFlight = controller;
  const started = performance.now();
  studio.timing = { sent: started, released: studio.releasedAt };
  setStatus("planning ...");
  let response, body;
  const scene = JSON.stringify(sceneDocument()); // what this request plans (a copy: a drag edits the scene in place)
  try {
    response = await fetch("/api/plan?view=1", {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-Studio-Client": studio.client },
      body: scene,
      signal: controller.signal,
    });
    studio.timing.answered = performance.now();
    body = await response.json();
    studio.timing.parsed = performance.now();
  } catch (err) {
    if (err.name === "AbortError") return;
    if (sequence === studio.requested) showError({ error: `the studio server cannot be reached (${err.message})` }, sequence);
    return;
  }
  if (sequence !== studio.requested) return; // a newer edit is being planned
  inFlight = null;
  if (response.status === 499) return;
  if (response.status === 503) { setStatus("warming up the planner ..."); schedulePlan(500); return; }
  if (response.ok) {
    studio.plan = body;
    studio.planScene = JSON.parse(scene);
    studio.stale = false;
    studio.error = null;
    studio.plans += 1;
    studio.time = Math.min(studio.time, body.plan.motion ? duration() : duration());
    drawAll(false);
    // The 3D view follows once the plane is painted: software WebGL (a browser without a GPU) takes
    // a frame or more to render, which must not delay the editor.
    finishDrawing(sequence, started, () => request3d(body.plan_id, sequence));
  } else {
    showError(body, sequence);
    finishDrawing(sequence, started);
  }
}

function finishDrawing(sequence, started, then) {
  // After the browser has painted the new drawing.
  requestAnimationFrame(() => setTimeout(() => {
    const now = performance.now();
    studio.timing.drawn = now;
    if (studio.releasedAt !== null && sequence === studio.requested) {
      studio.latencies.push(now - studio.releasedAt);
      studio.releasedAt = null;
    }
    studio.drawn = sequence;
    document.body.dataset.drawn = String(sequence);
    setStatus(`${studio.error ? "error" : "planned"} in ${(now - started).toFixed(0)} ms`);
    if (then) then();
  }, 0));
}

function showError(body, sequence) {
  studio.error = body;
  studio.stale = studio.plan !== null;
  drawAll();
}

function setStatus(text) { $("status").textContent = text; }

async function request3d(planId, sequence) {
  if (!studio.meshcat) return;
  try {
    const response = await fetch("/api/view3d", {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-Studio-Client": studio.client },
      body: JSON.stringify({ plan_id: planId }),
    });
    if (!response.ok || sequence !== studio.requested) return;
    const data = await response.json();
    if (sequence !== studio.requested) return;
    const root = studio.robot.meshcat.root;
    studio.meshcat.handle_command({ type: "delete", path: root + "/paths" });
    studio.meshcat.handle_command({ type: "delete", path: root + "/obstacles" });
    for (const c of data.commands) studio.meshcat.handle_command_bytearray(unpack(c));
    studio.frames3d = data;
    pose3d();
  } catch (err) { /* the 2D editor keeps working without the 3D view */ }
}

// meshcat sizes its canvas from the window; the studio's 3D pane is part of it.
function fit3d() {
  const pane = $("meshcat");
  if (studio.meshcat && studio.meshcat.set_3d_pane_size) studio.meshcat.set_3d_pane_size(pane.clientWidth, pane.clientHeight);
}

function unpack(b64) {
  const s = atob(b64), out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

function pose3d() {
  const f = studio.frames3d;
  if (!f || !studio.meshcat) return;
  const t = f.t, k = nearest(t, studio.time), root = studio.robot.meshcat.root;
  const names = studio.robot.meshcat.nodes;
  f.frames[k].forEach((m, i) => studio.meshcat.handle_command({ type: "set_transform", path: `${root}/${names[i]}`, matrix: new Float32Array(m) }));
}

function nearest(t, value) {
  let lo = 0, hi = t.length - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (t[mid] <= value) lo = mid; else hi = mid; }
  return value - t[lo] <= t[hi] - value ? lo : hi;
}

function duration() { const v = studio.plan && studio.plan.view; return v ? v.t[v.t.length - 1] : 0; }

// -- drawing --------------------------------------------------------------------------------------
function el(name, attrs, parent) {
  const e = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}
const poly = (pts) => pts.map((p) => `${sx(p[0]).toFixed(1)},${sy(p[1]).toFixed(1)}`).join(" ");

function drawAll(with3d = true) {
  drawEditor();
  drawHeadline();
  drawPlots();
  drawError();
  if (with3d) pose3d();
}

function drawEditor() {
  const svg = $("editor");
  fitView();
  svg.replaceChildren();
  const r = studio.robot.reach, [bx, by] = r.base;
  const outer = (r.outer === null ? 2 : r.outer) * view.k, inner = r.inner * view.k;
  const cx = sx(bx), cy = sy(by);
  el("path", { class: "annulus", d: `M ${cx - outer} ${cy} a ${outer} ${outer} 0 1 0 ${2 * outer} 0 a ${outer} ${outer} 0 1 0 ${-2 * outer} 0 Z` +
    (inner > 0 ? ` M ${cx - inner} ${cy} a ${inner} ${inner} 0 1 0 ${2 * inner} 0 a ${inner} ${inner} 0 1 0 ${-2 * inner} 0 Z` : "") }, svg);
  el("line", { class: "axis", x1: 0, y1: cy, x2: svg.clientWidth, y2: cy }, svg);
  el("line", { class: "axis", x1: cx, y1: 0, x2: cx, y2: svg.clientHeight }, svg);
  const bad = studio.error ? studio.error : {};
  const clearance = Number($("clearance").value) || 0;
  // obstacles
  studio.scene.obstacles.forEach((o, i) => {
    const cls = "obstacle" + (studio.selected && studio.selected.kind === "obstacle" && studio.selected.index === i ? " selected" : "") +
      (bad.obstacle === i ? " bad" : "");
    let shapeEl;
    if (o.type === "circle") {
      shapeEl = el("circle", { class: cls, cx: sx(o.center[0]), cy: sy(o.center[1]), r: o.radius * view.k, "data-obstacle": i }, svg);
      if (clearance > 0) el("circle", { class: "clearance-ring", cx: sx(o.center[0]), cy: sy(o.center[1]), r: (o.radius + clearance) * view.k }, svg);
    } else {
      shapeEl = el("polygon", { class: cls, points: poly(o.vertices), "data-obstacle": i }, svg);
    }
    shapeEl.addEventListener("pointerdown", (e) => startDrag(e, { kind: "obstacle", index: i }));
  });
  // the plan: traced tip path and the arm at the current time
  const g = el("g", { class: studio.stale ? "stale" : "" }, svg);
  if (studio.plan) {
    const v = studio.plan.view, tip = v.arm.map((a) => a[a.length - 1]);
    el("polyline", { class: "traced", points: poly(tip) }, g);
    const arm = v.arm[nearest(v.t, studio.time)];
    el("polyline", { class: "arm", points: poly(arm), id: "arm" }, g);
    arm.slice(0, -1).forEach((p) => el("circle", { class: "joint", cx: sx(p[0]), cy: sy(p[1]), r: 4 }, g));
    if (studio.stale) el("text", { class: "stale-label", x: 10, y: svg.clientHeight - 10 }, g).textContent = "stale: the last good plan";
  }
  // the desired path and its via points
  const shape = studio.scene.path.shape, { points } = shapePoints(shape);
  el("polyline", { class: "desired", points: poly(points) }, svg);
  const badVia = new Set(bad.via_points || []);
  points.forEach((p, i) => {
    const c = el("circle", { class: "via" + (badVia.has(i) ? " bad" : ""), cx: sx(p[0]), cy: sy(p[1]), r: shape.kind === "free" ? 5 : 2.5, "data-via": i }, svg);
    if (shape.kind === "free") {
      c.classList.add("handle");
      c.addEventListener("pointerdown", (e) => startDrag(e, { kind: "via", index: i }));
    }
  });
  // handles
  const handle = (p, target, name) => {
    const h = el("circle", { class: "handle", cx: sx(p[0]), cy: sy(p[1]), r: 7, "data-handle": name }, svg);
    if (target.kind === "vertex") { h.dataset.obstacle = target.index; h.dataset.vertex = target.vertex; }
    h.addEventListener("pointerdown", (e) => startDrag(e, target));
  };
  if (shape.kind === "line") {
    handle(shape.start, { kind: "line-start" }, "start");
    handle(shape.end, { kind: "line-end" }, "end");
  } else if (shape.kind === "circle") {
    handle(shape.center, { kind: "circle-center" }, "center");
    handle([shape.center[0] + shape.radius, shape.center[1]], { kind: "circle-radius" }, "radius");
  }
  studio.scene.obstacles.forEach((o, i) => {
    if (o.type === "circle") handle([o.center[0] + o.radius, o.center[1]], { kind: "obstacle-radius", index: i }, `obstacle-${i}-radius`);
    else o.vertices.forEach((p, j) => handle(p, { kind: "vertex", index: i, vertex: j }, `obstacle-${i}-vertex-${j}`));
  });
}

function fmt(v, digits = 3) { return v === null || v === undefined ? "-" : typeof v === "number" ? v.toPrecision(digits) : String(v); }

function drawHeadline() {
  const h = $("headline");
  if (!studio.plan) { h.textContent = studio.error ? "no plan yet" : "planning ..."; return; }
  const p = studio.plan.plan, mc = p.min_clearance;
  const clearance = mc ? mc.distance : null;
  h.className = studio.stale ? "stale" : "";
  h.innerHTML = "";
  const line = (label, value, id) => { const s = document.createElement("div"); s.id = id; s.textContent = `${label.padEnd(15)} ${value}`; h.appendChild(s); };
  line("success", p.success ? "yes" : `no: ${p.message}`, "h-success");
  line("E_e [m]", fmt(p.terms.E_e), "h-ee");
  line("D_j", fmt(p.terms.D_j, 4), "h-dj");
  line("min clearance", clearance === null ? "- (no obstacles)" : `${clearance.toFixed(4)} m${mc.link ? ` (${mc.link} - ${mc.other})` : ""}`, "h-clearance");
  line("duration [s]", duration().toFixed(3), "h-duration");
  const stages = p.stages.reduce((s, st) => s + st.wall_time, 0);
  line("planning", `${(stages * 1e3).toFixed(0)} ms (${p.method})${studio.stale ? "  STALE" : ""}`, "h-time");
  h.dataset.clearance = clearance === null ? "" : String(clearance);
  h.dataset.success = String(p.success);
}

function drawPlot(svg, t, series, limits, cursor) {
  svg.replaceChildren();
  const w = svg.clientWidth || 300, hgt = svg.clientHeight || 100, pad = 18;
  const finite = series.flat().filter((v) => v !== null && Number.isFinite(v));
  const lim = (limits || []).filter((v) => v !== null && Number.isFinite(v));
  if (!finite.length) return;
  let lo = Math.min(0, ...finite), hi = Math.max(...finite, ...lim);
  if (hi <= lo) hi = lo + 1;
  const T = t[t.length - 1] || 1;
  const X = (v) => pad + ((w - 2 * pad) * v) / T, Y = (v) => hgt - pad + ((2 * pad - hgt) * (v - lo)) / (hi - lo);
  const colours = ["#d9541a", "#0072bc", "#77ab30", "#7d2e8f", "#edb020"];
  series.forEach((s, j) => {
    const pts = s.map((v, i) => (v === null ? null : `${X(t[i]).toFixed(1)},${Y(v).toFixed(1)}`)).filter((p) => p).join(" ");
    el("polyline", { class: "profile", points: pts, stroke: colours[j % colours.length] }, svg);
  });
  lim.forEach((v) => el("line", { class: "limit", x1: pad, x2: w - pad, y1: Y(v), y2: Y(v) }, svg));
  el("line", { class: "cursor", x1: X(cursor), x2: X(cursor), y1: pad / 2, y2: hgt - pad / 2 }, svg);
  const label = (text, x, y) => { const e = el("text", { x, y, "font-size": 10, fill: "#666" }, svg); e.textContent = text; };
  label(hi.toPrecision(3), 2, pad);
  label(`${T.toFixed(2)} s`, w - pad - 30, hgt - 4);
}

function drawPlots() {
  if (!studio.plan) return;
  const v = studio.plan.view, n = v.speed[0].length;
  const speeds = [...Array(n).keys()].map((j) => v.speed.map((row) => row[j]));
  const limits = v.velocity_limits ? [...new Set(v.velocity_limits.filter((x) => x !== null))] : [];
  drawPlot($("plot-speed"), v.t, speeds, limits, studio.time);
  const clearance = Number($("clearance").value) || 0;
  if (v.clearance) drawPlot($("plot-clearance"), v.t, [v.clearance], [clearance], studio.time);
  else $("plot-clearance").replaceChildren();
}

function drawError() {
  const box = $("error");
  if (!studio.error) { box.className = "hidden"; box.textContent = ""; return; }
  box.className = "";
  box.textContent = studio.error.error + (studio.plan ? "  (showing the last good plan, stale)" : "");
}

// -- editing --------------------------------------------------------------------------------------
let drag = null;

function startDrag(evt, target) {
  if (evt.button !== 0) return;
  evt.preventDefault();
  evt.stopPropagation();
  drag = { target, last: toPlane(evt), moved: false };
  studio.dragging = true;
  if (target.kind === "obstacle" || target.kind === "via") studio.selected = { kind: target.kind, index: target.index };
  $("editor").setPointerCapture(evt.pointerId);
}

function moveDrag(evt) {
  if (!drag) return;
  const p = toPlane(evt), dx = p[0] - drag.last[0], dy = p[1] - drag.last[1];
  drag.last = p;
  drag.moved = true;
  const t = drag.target, shape = studio.scene.path.shape;
  const shift = (q) => [q[0] + dx, q[1] + dy];
  if (t.kind === "line-start") shape.start = p;
  else if (t.kind === "line-end") shape.end = p;
  else if (t.kind === "circle-center") shape.center = shift(shape.center);
  else if (t.kind === "circle-radius") shape.radius = Math.max(1e-3, Math.hypot(p[0] - shape.center[0], p[1] - shape.center[1]));
  else if (t.kind === "via") shape.points[t.index] = p;
  else if (t.kind === "obstacle") {
    const o = studio.scene.obstacles[t.index];
    if (o.type === "circle") o.center = shift(o.center); else o.vertices = o.vertices.map(shift);
  } else if (t.kind === "obstacle-radius") {
    const o = studio.scene.obstacles[t.index];
    o.radius = Math.max(1e-3, Math.hypot(p[0] - o.center[0], p[1] - o.center[1]));
  } else if (t.kind === "vertex") studio.scene.obstacles[t.index].vertices[t.vertex] = p;
  drawEditor();
  schedulePlan(80); // replanning while dragging, debounced
}

function endDrag(evt) {
  if (!drag) return;
  const moved = drag.moved;
  drag = null;
  studio.dragging = false;
  // A press without a move only selects: the drawing is kept (a redraw would replace the element
  // under the pointer and the browser would not see a double-click on it).
  if (moved) edited(); else markSelection();
}

function markSelection() {
  const s = studio.selected;
  document.querySelectorAll("#editor .obstacle").forEach((e) =>
    e.classList.toggle("selected", !!s && s.kind === "obstacle" && Number(e.dataset.obstacle) === s.index));
}

function edited() {
  studio.releasedAt = performance.now();
  clearTimeout(debounce);
  requestPlan(); // sent first, drawn while the server plans
  drawEditor();
}

function deleteObstacle(i) { studio.scene.obstacles.splice(i, 1); studio.selected = null; edited(); }
function deleteVia(i) {
  const shape = studio.scene.path.shape;
  if (shape.kind !== "free" || shape.points.length <= 2) return;
  shape.points.splice(i, 1);
  studio.selected = null;
  syncPathControls();
  edited();
}

// A polygon's vertex: removed (a polygon keeps at least 3), or inserted on the edge nearest to p.
function deleteVertex(i, j) {
  const v = studio.scene.obstacles[i].vertices;
  if (v.length <= 3) return;
  v.splice(j, 1);
  edited();
}
function insertVertex(i, p) {
  const v = studio.scene.obstacles[i].vertices;
  let best = 0, bestDistance = Infinity;
  for (let j = 0; j < v.length; j++) {
    const a = v[j], b = v[(j + 1) % v.length], ab = [b[0] - a[0], b[1] - a[1]];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1] || 1)));
    const d = Math.hypot(a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1]);
    if (d < bestDistance) { bestDistance = d; best = j; }
  }
  v.splice(best + 1, 0, p);
  edited();
}

function addObstacle(type) {
  const r = studio.robot.reach, outer = r.outer === null ? 1 : r.outer, base = r.base;
  const c = [base[0] - 0.55 * outer, base[1] + 0.45 * outer], s = 0.08 * outer;
  studio.scene.obstacles.push(type === "circle" ? { type: "circle", center: c, radius: s }
    : { type: "polygon", vertices: [[c[0] - s, c[1] - s], [c[0] + s, c[1] - s], [c[0], c[1] + s]] });
  studio.selected = { kind: "obstacle", index: studio.scene.obstacles.length - 1 };
  edited();
}

function download(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

async function downloadTrajectory(kind) {
  if (!studio.plan) return;
  const response = await fetch(`/api/trajectory?format=${kind}`, {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(studio.plan.plan),
  });
  if (!response.ok) { showError(await response.json(), studio.requested); return; }
  download(`trajectory.${kind}`, await response.text(), kind === "csv" ? "text/csv" : "application/json");
}

// -- time -----------------------------------------------------------------------------------------
function setTime(t) {
  studio.time = Math.max(0, Math.min(duration(), t));
  $("time").value = String(Math.round((1000 * studio.time) / (duration() || 1)));
  $("time-readout").textContent = `${studio.time.toFixed(2)} s`;
  drawEditor();
  drawPlots();
  pose3d();
}

let lastTick = null;
function tick(now) {
  if (!studio.playing) { lastTick = null; return; }
  if (lastTick !== null) {
    let t = studio.time + (now - lastTick) / 1000;
    if (t > duration()) t = 0;
    setTime(t);
  }
  lastTick = now;
  requestAnimationFrame(tick);
}

// -- start ----------------------------------------------------------------------------------------
async function start() {
  studio.robot = await (await fetch("/api/robot")).json();
  $("robot-name").textContent = `${studio.robot.name}: ${studio.robot.joints.length} joints, reach ${studio.robot.reach.inner.toFixed(3)}-${fmt(studio.robot.reach.outer, 4)} m`;
  for (const m of studio.robot.methods) el("option", {}, $("method")).outerHTML = `<option value="${m}">${m}</option>`;
  try {
    studio.meshcat = new MeshCat.Viewer($("meshcat"));
    fit3d();
    for (const c of studio.robot.meshcat.commands) studio.meshcat.handle_command_bytearray(unpack(c));
  } catch (err) { studio.meshcat = null; $("meshcat").textContent = `3D view unavailable: ${err.message}`; }
  loadScene(studio.robot.default_scene);
  const svg = $("editor");
  svg.addEventListener("pointermove", moveDrag);
  svg.addEventListener("pointerup", endDrag);
  svg.addEventListener("pointercancel", endDrag);
  // One double-click handler for the whole editor: after a press, the pointer is captured by the
  // editor, so the double-click is found by what lies under the pointer (topmost first).
  svg.addEventListener("dblclick", (e) => {
    const hit = document.elementsFromPoint(e.clientX, e.clientY).find((x) => x.dataset && (x.dataset.vertex !== undefined || x.dataset.via !== undefined || x.dataset.obstacle !== undefined));
    if (hit && hit.dataset.vertex !== undefined) { deleteVertex(Number(hit.dataset.obstacle), Number(hit.dataset.vertex)); return; }
    if (hit && hit.dataset.via !== undefined) { if (studio.scene.path.shape.kind === "free") deleteVia(Number(hit.dataset.via)); return; }
    if (hit && hit.dataset.obstacle !== undefined) {
      const i = Number(hit.dataset.obstacle);
      if (e.shiftKey && studio.scene.obstacles[i].type === "polygon") insertVertex(i, toPlane(e)); else deleteObstacle(i);
      return;
    }
    const shape = studio.scene.path.shape;
    if (shape.kind !== "free") return;
    shape.points.push(toPlane(e));
    syncPathControls();
    edited();
  });
  window.addEventListener("resize", () => { fit3d(); drawAll(); });
  document.addEventListener("keydown", (e) => {
    if ((e.key === "Delete" || e.key === "Backspace") && studio.selected && e.target === document.body) $("delete").click();
  });
  $("delete").addEventListener("click", () => {
    const s = studio.selected;
    if (!s) return;
    if (s.kind === "obstacle") deleteObstacle(s.index); else deleteVia(s.index);
  });
  $("add-circle").addEventListener("click", () => addObstacle("circle"));
  $("add-polygon").addEventListener("click", () => addObstacle("polygon"));
  $("path-kind").addEventListener("change", (e) => { setPathKind(e.target.value); edited(); });
  $("path-n").addEventListener("change", (e) => { studio.scene.path.shape.n = Math.max(2, Math.min(400, Math.round(Number(e.target.value) || 2))); edited(); });
  $("path-duration").addEventListener("change", (e) => { const d = Number(e.target.value); if (d > 0) studio.scene.path.shape.duration = d; edited(); });
  for (const id of ["method", "seed", "clearance", "deviation", "velocity", "acceleration"]) $(id).addEventListener("change", edited);
  $("save-scene").addEventListener("click", () => download("scene.json", JSON.stringify(sceneDocument(), null, 1) + "\n", "application/json"));
  $("load-scene").addEventListener("change", async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    try { loadScene(JSON.parse(await file.text())); } catch (err) { showError({ error: `${file.name}: not a scene JSON file (${err.message})` }); return; }
    e.target.value = "";
    edited();
  });
  $("download-plan").addEventListener("click", () => studio.plan && download("plan.json", JSON.stringify(studio.plan.plan, null, 1), "application/json"));
  $("download-csv").addEventListener("click", () => downloadTrajectory("csv"));
  $("download-json").addEventListener("click", () => downloadTrajectory("json"));
  $("time").addEventListener("input", (e) => { studio.playing = false; $("play").textContent = "play"; setTime((Number(e.target.value) / 1000) * duration()); });
  $("play").addEventListener("click", () => {
    studio.playing = !studio.playing;
    $("play").textContent = studio.playing ? "pause" : "play";
    if (studio.playing) requestAnimationFrame(tick);
  });
  drawAll();
  requestPlan();
}

start();
