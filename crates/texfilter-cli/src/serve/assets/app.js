// texfilter explorer: the page's state lives in its URL; every frame is rendered by the
// server (/api/render) with the command line's pipeline. Sections: state and URL, controls,
// camera, requests (newest wins, preview while dragging), reference and metrics, split
// view and magnifier, uploads, camera paths, downloads. Why this file is long: the page is
// one script so that it needs no build step and no module loader; the sections keep it
// navigable.
"use strict";

const $ = (id) => document.getElementById(id);

// Filter families and the clamps each accepts (the CLI's names: aniso16, ewa8, feline4...).
const FAMILIES = {
  "nearest": null, "bilinear": null, "nearest-mip-nearest": null,
  "bilinear-mip-nearest": null, "nearest-mip-linear": null, "trilinear": null,
  "aniso": [2, 4, 8, 16], "ewa": [1, 2, 4, 8, 16, 32, 64], "ewa-pbrt": [1, 2, 4, 8, 16, 32, 64],
  "feline": [1, 2, 4, 8, 16],
};

/// A filter's CLI name from its family and clamp ("ewa" + 16 is "ewa", as the CLI writes it).
function filterName(family, clamp) {
  const clamps = FAMILIES[family];
  if (!clamps) return family;
  if ((family === "ewa" || family === "ewa-pbrt") && clamp === 16) return family;
  return family + clamp;
}

/// The family and clamp of a CLI filter name.
function splitFilter(name) {
  if (FAMILIES[name] === null) return [name, 16];
  const m = /^(aniso|ewa-pbrt|ewa-gaussian|ewa|feline)(\d*)$/.exec(name);
  if (m && m[1] === "ewa-gaussian") m[1] = "ewa"; // the same filter's other name
  if (!m) return ["trilinear", 16];
  return [m[1], m[2] ? Number(m[2]) : 16];
}

const DEFAULTS = {
  scene: "grazing-plane", texture: "", size: "512x512", filter: "trilinear", view: "color",
  split: "0", filter_b: "ewa", divider: "0.5", lod_bias: "0", derivatives: "quad",
  lod_formula: "length", mip_level: "", color: "srgb", spp: "1", pixel_filter: "box",
  mip_filter_kernel: "box", ref_spp: "512", eye: "", target: "", fov: "",
  magnifier: "0", zoom: "8", path: "orbit",
};

const PRESETS = [
  ["Point sampling (256×256)", { size: "256x256", filter: "nearest" }],
  ["Supersampled reference (256×256, 512 spp)", { size: "256x256", view: "reference", ref_spp: "512" }],
  ["High-res point sampling (1280×1280)", { size: "1280x1280", filter: "nearest" }],
  ["Magnification: nearest | bilinear", { filter: "nearest", split: "1", filter_b: "bilinear",
    eye: "0,0.3,-2", target: "0,0,-2.2", fov: "12", magnifier: "1" }],
  ["Mipmap level, rounded", { view: "mip-level" }],
  ["Mipmap level, continuous", { view: "mip-level-continuous" }],
  ["Point sampling | trilinear", { size: "256x256", filter: "nearest", split: "1", filter_b: "trilinear" }],
  ["Trilinear at grazing angles | EWA", { filter: "trilinear", split: "1", filter_b: "ewa" }],
  ["Trilinear | anisotropic 16×", { filter: "trilinear", split: "1", filter_b: "aniso16" }],
  ["No filtering | anisotropic 16×", { filter: "nearest", split: "1", filter_b: "aniso16" }],
  ["Cost of EWA (texels per pixel)", { filter: "ewa", view: "cost" }],
  ["FLIP error of trilinear", { filter: "trilinear", view: "flip" }],
  ["LOD bias −1: sharper, aliased", { filter: "trilinear", lod_bias: "-1" }],
  ["LOD formula max-abs on the rotated plane", { scene: "rotated-plane", view: "mip-level-continuous", lod_formula: "max-abs" }],
  ["Everything at level 0 (no filtering)", { filter: "trilinear", mip_level: "0" }],
  ["Everything at level 2 (downsampled 4×)", { filter: "trilinear", mip_level: "2" }],
  ["Everything at level 4 (downsampled 16×)", { filter: "trilinear", mip_level: "4" }],
  ["Why max? D from the min direction", { filter: "trilinear", lod_formula: "min" }],
  ["Why max? D from the mean of both", { filter: "trilinear", lod_formula: "mean" }],
  ["Homework shape", { scene: "homework", filter: "trilinear", size: "512x512" }],
];

const state = { ...DEFAULTS };
let info = null;          // /api/info
let scenes = {};          // id -> scene info (camera, size)
const clientId = Math.random().toString(36).slice(2, 10);

// What tests and the benchmark read.
window.explorer = { state, roundTrips: [], frames: 0, metrics: {}, reference: null, errors: [] };

// ---------- state and URL ----------

function readUrl() {
  const q = new URLSearchParams(location.search);
  for (const k of Object.keys(DEFAULTS)) if (q.has(k)) state[k] = q.get(k);
}

/// The URL after a camera move (a key, a drag step, the wheel): written once the camera
/// has rested for URL_REST_MS, not per step. Chromium's history.replaceState costs about
/// 20 ms of CPU a call, measured in headless chromium on 2 cores, where it took 11 ms of a
/// 42 ms trilinear round trip while the server rendered beside it.
const URL_REST_MS = 200;
let urlTimer = null;
function writeUrlSoon() {
  clearTimeout(urlTimer);
  urlTimer = setTimeout(writeUrl, URL_REST_MS);
}

function writeUrl() {
  clearTimeout(urlTimer);
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state)) if (v !== DEFAULTS[k] && v !== "") q.set(k, v);
  history.replaceState(null, "", q.toString() ? "?" + q : location.pathname);
}

function camera() {
  const sc = scenes[state.scene];
  if (!sc || !sc.camera) return null;
  const parse = (s, d) => (s ? s.split(",").map(Number) : d.slice());
  return {
    eye: parse(state.eye, sc.camera.eye),
    target: parse(state.target, sc.camera.target),
    fov: state.fov ? Number(state.fov) : sc.camera.fov,
  };
}

function setCamera(c) {
  const f = (v) => v.map((x) => +x.toFixed(5)).join(",");
  state.eye = f(c.eye);
  state.target = f(c.target);
  state.fov = String(+c.fov.toFixed(3));
}

/// The render query of one pane ("a" or "b") at `size`.
function params(pane, size) {
  const q = new URLSearchParams();
  const keep = ["scene", "texture", "view", "lod_bias", "derivatives", "lod_formula", "mip_level", "color",
    "spp", "pixel_filter", "mip_filter_kernel", "ref_spp"];
  for (const k of keep) if (state[k] !== "") q.set(k, state[k]);
  q.set("filter", pane === "b" ? state.filter_b : state.filter);
  q.set("size", size);
  const c = camera();
  if (c) {
    q.set("eye", c.eye.join(","));
    q.set("target", c.target.join(","));
    q.set("fov", String(c.fov));
  }
  return q;
}

// ---------- controls ----------

function fillSelect(sel, values, labels) {
  sel.innerHTML = "";
  values.forEach((v, i) => {
    const o = document.createElement("option");
    o.value = String(v);
    o.textContent = labels ? labels[i] : String(v);
    sel.appendChild(o);
  });
}

function fillClamp(sel, family, clamp) {
  const clamps = FAMILIES[family];
  sel.disabled = !clamps;
  fillSelect(sel, clamps || [1], clamps ? null : ["—"]);
  if (clamps) sel.value = String(clamps.includes(clamp) ? clamp : Math.min(16, clamps[clamps.length - 1]));
}

function syncControls() {
  $("scene").value = state.scene;
  $("texture").value = state.texture;
  if (![...$("size").options].some((o) => o.value === state.size)) {
    const o = document.createElement("option");
    o.textContent = state.size;
    $("size").appendChild(o);
  }
  $("size").value = state.size;
  for (const [pane, fam, cl] of [["filter", "family", "clamp"], ["filter_b", "family-b", "clamp-b"]]) {
    const [family, clamp] = splitFilter(state[pane]);
    $(fam).value = family;
    fillClamp($(cl), family, clamp);
  }
  $("split").checked = state.split === "1";
  $("view").value = state.view;
  $("lod-bias").value = state.lod_bias;
  $("lod-bias-value").textContent = state.lod_bias;
  $("derivatives").value = state.derivatives;
  $("lod-formula").value = state.lod_formula;
  $("mip-level").value = state.mip_level;
  $("color").value = state.color;
  $("spp").value = state.spp;
  $("pixel-filter").value = state.pixel_filter;
  $("mip-kernel").value = state.mip_filter_kernel;
  $("ref-spp").value = state.ref_spp;
  $("magnifier").checked = state.magnifier === "1";
  $("zoom").value = state.zoom;
  $("path").value = state.path;
  const hasCamera = !!camera();
  for (const id of ["reset-camera", "play", "path"]) $(id).disabled = !hasCamera;
  layout();
}

function bindControls() {
  const on = (id, key, map) => $(id).addEventListener("change", (e) => {
    state[key] = map ? map(e.target) : e.target.value;
    changed();
  });
  on("scene", "scene");
  $("scene").addEventListener("change", () => { state.eye = state.target = state.fov = ""; changed(); });
  on("texture", "texture");
  on("size", "size");
  for (const [pane, fam, cl] of [["filter", "family", "clamp"], ["filter_b", "family-b", "clamp-b"]]) {
    const update = () => {
      const family = $(fam).value;
      fillClamp($(cl), family, Number($(cl).value));
      state[pane] = filterName(family, Number($(cl).value));
      changed();
    };
    $(fam).addEventListener("change", update);
    $(cl).addEventListener("change", update);
  }
  on("split", "split", (t) => (t.checked ? "1" : "0"));
  on("view", "view");
  $("lod-bias").addEventListener("input", (e) => {
    state.lod_bias = e.target.value;
    $("lod-bias-value").textContent = state.lod_bias;
    changed("preview");
  });
  $("lod-bias").addEventListener("change", () => changed());
  on("derivatives", "derivatives");
  on("lod-formula", "lod_formula");
  on("mip-level", "mip_level");
  on("color", "color");
  on("spp", "spp");
  on("pixel-filter", "pixel_filter");
  on("mip-kernel", "mip_filter_kernel");
  on("ref-spp", "ref_spp");
  on("magnifier", "magnifier", (t) => (t.checked ? "1" : "0"));
  on("zoom", "zoom");
  on("path", "path");
  $("preset").addEventListener("change", (e) => {
    const p = PRESETS[Number(e.target.value)];
    if (!p) return;
    Object.assign(state, DEFAULTS, p[1]);
    changed();
  });
  $("reset-camera").addEventListener("click", () => { state.eye = state.target = state.fov = ""; changed(); });
  $("play").addEventListener("click", playPath);
  $("download-image").addEventListener("click", downloadImage);
  $("download-metrics").addEventListener("click", downloadMetrics);
  $("upload-mesh").addEventListener("change", (e) => upload(e.target.files, "mesh"));
  $("upload-texture").addEventListener("change", (e) => upload(e.target.files, "texture"));
}

/// After any state change: URL, controls, a new frame. A discrete change aborts what is in
/// flight; a preview (a slider being dragged) waits for it, replacing the pending request.
function changed(kind) {
  explorer.inputTime = performance.now();
  writeUrl();
  syncControls();
  requestFrames(kind || "full", kind !== "preview");
}

// ---------- camera ----------

const sub = (a, b) => a.map((x, i) => x - b[i]);
const add = (a, b) => a.map((x, i) => x + b[i]);

/// Orbits the eye about the target: yaw about the vertical axis, pitch toward grazing;
/// `scale` multiplies the distance (dolly).
function moveCamera(yaw, pitch, scale) {
  const c = camera();
  if (!c) return false;
  const o = sub(c.eye, c.target);
  let r = Math.hypot(o[0], o[1], o[2]);
  let az = Math.atan2(o[0], o[2]);
  let el = Math.asin(Math.max(-1, Math.min(1, o[1] / r)));
  az += yaw;
  el = Math.max(-1.5, Math.min(1.5, el + pitch));
  r = Math.max(0.05, Math.min(1000, r * scale));
  c.eye = add(c.target, [r * Math.cos(el) * Math.sin(az), r * Math.sin(el), r * Math.cos(el) * Math.cos(az)]);
  setCamera(c);
  return true;
}

function bindCamera() {
  const vp = $("viewport");
  let drag = null;
  vp.addEventListener("pointerdown", (e) => {
    if (e.target === $("divider")) return;
    vp.focus();
    drag = { x: e.clientX, y: e.clientY };
    vp.setPointerCapture(e.pointerId);
    vp.classList.add("dragging");
  });
  vp.addEventListener("pointermove", (e) => {
    magnify(e);
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag = { x: e.clientX, y: e.clientY };
    explorer.inputTime = performance.now();
    if (moveCamera(-dx * 0.005, dy * 0.003, 1)) { writeUrlSoon(); requestFrames("preview", false); }
  });
  const end = () => {
    if (!drag) return;
    drag = null;
    vp.classList.remove("dragging");
    writeUrl();
    explorer.inputTime = performance.now();
    requestFrames("full", true);
  };
  vp.addEventListener("pointerup", end);
  vp.addEventListener("pointercancel", end);
  vp.addEventListener("pointerleave", () => { $("lens").style.display = "none"; });
  let wheelTimer = null;
  vp.addEventListener("wheel", (e) => {
    e.preventDefault();
    explorer.inputTime = performance.now();
    if (!moveCamera(0, 0, Math.exp(e.deltaY * 0.001))) return;
    writeUrlSoon();
    requestFrames("preview", false);
    clearTimeout(wheelTimer);
    wheelTimer = setTimeout(() => requestFrames("full", true), 200);
  }, { passive: false });
  vp.addEventListener("keydown", (e) => {
    const step = 0.035;
    const moves = {
      ArrowLeft: [step, 0, 1], ArrowRight: [-step, 0, 1], ArrowUp: [0, -step, 1], ArrowDown: [0, step, 1],
      "+": [0, 0, 0.9], "=": [0, 0, 0.9], "-": [0, 0, 1 / 0.9], w: [0, 0, 0.9], s: [0, 0, 1 / 0.9],
    };
    if (e.key === "r") { state.eye = state.target = state.fov = ""; changed(); e.preventDefault(); return; }
    const m = moves[e.key];
    if (!m) return;
    e.preventDefault();
    explorer.inputTime = performance.now();
    if (moveCamera(...m)) { writeUrlSoon(); requestFrames("full", true); }
  });
}

// ---------- requests: newest wins, preview while moving ----------

const NEEDS_REFERENCE = ["error", "flip", "reference"];
let retryAfterReference = false;

const panes = {
  a: { img: () => $("view-a"), seq: 0, inFlight: null, pending: null, url: null, shown: null },
  b: { img: () => $("view-b"), seq: 0, inFlight: null, pending: null, url: null, shown: null },
};

/// Asks for new frames of the visible panes. `cancel`: abort what is in flight (a
/// discrete change); otherwise (dragging) at most one request is in flight per pane and
/// only the newest waiting state is sent when it returns: intermediate states are dropped.
function requestFrames(kind, cancel) {
  const [w, h] = state.size.split("x").map(Number);
  const f = kind === "preview" ? 4 : 1;
  const size = `${Math.max(16, Math.round(w / f))}x${Math.max(16, Math.round(h / f))}`;
  const names = state.split === "1" ? ["a", "b"] : ["a"];
  for (const name of names) {
    const p = panes[name];
    const query = params(name, size);
    // The error views need the reference of the exact view: while moving, show colour.
    if (kind === "preview" && NEEDS_REFERENCE.includes(state.view)) query.set("view", "color");
    const job = { query, kind, input: explorer.inputTime ?? performance.now() };
    if (cancel && p.inFlight) { p.inFlight.controller.abort(); p.inFlight = null; }
    if (p.inFlight) { p.pending = job; continue; }
    send(name, job);
  }
  if (kind === "full") scheduleReference();
}

async function send(name, job) {
  const p = panes[name];
  p.seq += 1;
  job.query.set("client", `${clientId}-${name}`);
  job.query.set("seq", String(p.seq));
  const controller = new AbortController();
  const flight = { controller, job };
  p.inFlight = flight;
  try {
    const r = await fetch("/api/render?" + job.query, { signal: controller.signal });
    if (r.ok) {
      const blob = await r.blob();
      job.received = performance.now();
      await show(name, blob, job, r.headers);
    } else {
      const body = await r.json().catch(() => ({ error: r.statusText }));
      if (r.status === 409 && body.reference) { retryAfterReference = true; waitForReference(body.reference); }
      else if (r.status !== 409) showError(`render: ${body.error}`);
    }
  } catch (e) {
    if (e.name !== "AbortError") showError(`render: ${e.message}`);
  } finally {
    if (p.inFlight === flight) {
      p.inFlight = null;
      if (p.pending) { const next = p.pending; p.pending = null; send(name, next); }
    }
  }
}

/// Puts a frame on screen and records the round trip (input to pixels shown).
async function show(name, blob, job, headers) {
  const p = panes[name];
  const url = URL.createObjectURL(blob);
  const img = p.img();
  const loaded = new Promise((res, rej) => { img.onload = res; img.onerror = rej; });
  img.src = url;
  await loaded;
  job.loaded = performance.now();
  await new Promise((res) => requestAnimationFrame(() => res()));
  if (p.url) URL.revokeObjectURL(p.url);
  p.url = url;
  p.shown = { blob, query: job.query, kind: job.kind };
  const [w, h] = state.size.split("x").map(Number);
  img.style.width = `${w}px`;
  img.style.height = `${h}px`;
  const ms = performance.now() - job.input;
  explorer.frames += 1;
  explorer.roundTrips.push({ pane: name, filter: job.query.get("filter"), size: job.query.get("size"),
    view: job.query.get("view"), kind: job.kind, ms, renderMs: Number(headers.get("x-render-ms")),
    receivedMs: job.received - job.input, loadedMs: job.loaded - job.input });
  if (explorer.roundTrips.length > 1000) explorer.roundTrips.shift();
  $(`rt-${name}`).textContent = ms.toFixed(0);
  $(`ms-${name}`).textContent = Number(headers.get("x-render-ms")).toFixed(1);
  $(`texels-${name}`).textContent = Number(headers.get("x-texels-per-pixel")).toFixed(2);
  $(`label-${name}`).textContent = job.query.get("filter") + (job.kind === "preview" ? " (preview)" : "");
  $(`head-${name}`).textContent = job.query.get("filter");
  if (name === "a") {
    const legend = headers.get("x-legend");
    $("legend").hidden = !legend;
    $("legend").textContent = legend ? `dark → yellow: ${legend}` : "";
  }
  hideError();
  status(`${job.query.get("filter")} ${job.query.get("size")} ${job.query.get("view")}: ${ms.toFixed(0)} ms`);
  layout();
}

// ---------- reference and metrics ----------

let referenceTimer = null;
let referenceToken = 0;

function scheduleReference() {
  clearTimeout(referenceTimer);
  const token = ++referenceToken;
  for (const n of ["a", "b"]) for (const k of ["psnr", "flip"]) $(`${k}-${n}`).textContent = "…";
  referenceTimer = setTimeout(() => pollReference(token), 500);
}

async function pollReference(token) {
  if (token !== referenceToken) return;
  const q = params("a", state.size);
  try {
    const r = await fetch("/api/reference?" + q);
    const body = await r.json();
    if (token !== referenceToken) return;
    if (!r.ok) { showError(`reference: ${body.error}`); return; }
    explorer.reference = body.reference;
    const ref = body.reference;
    $("reference-progress").value = ref.progress;
    $("reference-state").textContent = `reference (${body.spp} spp, ${body.pixel_filter}): ${ref.state}` +
      (ref.state === "running" ? ` ${(100 * ref.progress).toFixed(0)} %` : "");
    if (ref.state === "ready") {
      await fetchMetrics(token);
      if (retryAfterReference) {
        retryAfterReference = false;
        requestFrames("full", true);
      }
    } else {
      referenceTimer = setTimeout(() => pollReference(token), 400);
    }
  } catch (e) {
    showError(`reference: ${e.message}`);
  }
}

/// A render answered 409 because the reference is not ready: show progress, retry later.
function waitForReference(ref) {
  $("reference-state").textContent = `reference: ${ref.state} ${(100 * ref.progress).toFixed(0)} % (this view needs it)`;
  status("waiting for the reference…");
}

async function fetchMetrics(token) {
  const names = state.split === "1" ? ["a", "b"] : ["a"];
  for (const name of names) {
    const r = await fetch("/api/metrics?" + params(name, state.size));
    const body = await r.json();
    if (token !== referenceToken) return;
    if (!r.ok) continue;
    explorer.metrics[name] = body;
    $(`psnr-${name}`).textContent = body.errors.psnr_covered.toFixed(2);
    $(`flip-${name}`).textContent = body.errors.flip_covered.toFixed(4);
    $(`texels-${name}`).textContent = body.texels_per_pixel.toFixed(2);
    $(`ms-${name}`).textContent = body.render_ms.toFixed(1);
  }
  explorer.metricsReady = true;
}

// ---------- split view and magnifier ----------

function layout() {
  const vp = $("viewport");
  vp.classList.toggle("split", state.split === "1");
  $("numbers").classList.toggle("single", state.split !== "1");
  const img = $("view-a");
  const w = img.getBoundingClientRect().width || 512;
  const d = Number(state.divider);
  $("divider").style.left = `${d * w}px`;
  $("view-b").style.clipPath = `inset(0 0 0 ${d * 100}%)`;
}

function bindDivider() {
  const div = $("divider");
  let moving = false;
  div.addEventListener("pointerdown", (e) => { moving = true; div.setPointerCapture(e.pointerId); e.stopPropagation(); });
  div.addEventListener("pointermove", (e) => {
    if (!moving) return;
    const r = $("view-a").getBoundingClientRect();
    state.divider = String(Math.max(0, Math.min(1, (e.clientX - r.left) / r.width)).toFixed(3));
    layout();
  });
  div.addEventListener("pointerup", () => { moving = false; writeUrl(); });
}

/// The lens: the pixels under the cursor, enlarged `zoom` times without smoothing.
function magnify(e) {
  const lens = $("lens");
  if (state.magnifier !== "1") { lens.style.display = "none"; return; }
  const r = $("view-a").getBoundingClientRect();
  const fx = (e.clientX - r.left) / r.width, fy = (e.clientY - r.top) / r.height;
  if (fx < 0 || fy < 0 || fx > 1 || fy > 1) { lens.style.display = "none"; return; }
  const right = state.split === "1" && fx >= Number(state.divider);
  const img = right ? $("view-b") : $("view-a");
  if (!img.naturalWidth) return;
  const zoom = Number(state.zoom);
  const ctx = lens.getContext("2d");
  ctx.imageSmoothingEnabled = false;
  const scale = img.naturalWidth / r.width;
  const sw = lens.width / zoom;
  const sx = fx * img.naturalWidth - sw / 2 * scale, sy = fy * img.naturalHeight - sw / 2 * scale;
  ctx.fillStyle = "#000";
  ctx.fillRect(0, 0, lens.width, lens.height);
  ctx.drawImage(img, sx, sy, sw * scale, sw * scale, 0, 0, lens.width, lens.height);
  lens.style.display = "block";
  lens.style.left = `${e.clientX - r.left - lens.width / 2}px`;
  lens.style.top = `${e.clientY - r.top - lens.height / 2}px`;
  explorer.lensShown = { x: fx, y: fy, right, zoom };
}

// ---------- uploads ----------

async function upload(files, kind) {
  if (!files || !files.length) return;
  const limit = info.limits.max_upload_bytes;
  const total = [...files].reduce((s, f) => s + f.size, 0);
  if (total > limit) {
    showError(`upload too large: ${(total / 1048576).toFixed(1)} MiB; this server accepts at most ${limit / 1048576} MiB per upload`);
    return;
  }
  const form = new FormData();
  for (const f of files) form.append("file", f, f.name);
  status(`uploading ${files.length} file(s)…`);
  try {
    const r = await fetch("/api/upload", { method: "POST", body: form });
    const body = await r.json().catch(() => ({ error: r.statusText }));
    if (!r.ok) { showError(`upload: ${body.error}`); return; }
    if (body.kind === "scene") {
      scenes[body.scene.id] = body.scene;
      addOption($("scene"), body.scene.id, `${body.scene.id} (${body.scene.name}, ${body.scene.triangles} triangles)`);
      state.scene = body.scene.id;
      state.eye = state.target = state.fov = "";
    } else {
      addOption($("texture"), body.id, `${body.id} (${body.name}, ${body.size[0]}×${body.size[1]})`);
      state.texture = body.id;
    }
    changed();
  } catch (e) {
    showError(`upload: ${e.message}`);
  }
}

function addOption(sel, value, label) {
  const o = document.createElement("option");
  o.value = value;
  o.textContent = label;
  sel.appendChild(o);
}

// ---------- camera paths ----------

async function playPath() {
  const q = params("a", state.size);
  q.set("path", state.path);
  q.set("frames", "24");
  const r = await fetch("/api/camera-path?" + q);
  const body = await r.json();
  if (!r.ok) { showError(`camera path: ${body.error}`); return; }
  const start = camera();
  const frames = body.cameras.concat(body.cameras.slice().reverse());
  $("play").disabled = true;
  for (const c of frames) {
    setCamera(c);
    explorer.inputTime = performance.now();
    requestFrames("full", false);
    await waitIdle();
  }
  setCamera(start);
  $("play").disabled = false;
  changed();
}

/// Resolves when no pane has a request in flight or waiting.
function waitIdle() {
  return new Promise((res) => {
    const check = () => (Object.values(panes).some((p) => p.inFlight || p.pending) ? setTimeout(check, 10) : res());
    check();
  });
}

// ---------- downloads and messages ----------

function save(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function downloadImage() {
  const s = panes.a.shown;
  if (s) save(s.blob, `texfilter-${state.scene}-${state.filter}-${state.view}-${state.size}.png`);
}

function downloadMetrics() {
  const record = {
    link: location.href,
    settings: Object.fromEntries(params("a", state.size)),
    metrics: explorer.metrics,
    reference: explorer.reference,
    round_trips_ms: explorer.roundTrips.slice(-20).map((r) => r.ms),
  };
  save(new Blob([JSON.stringify(record, null, 2)], { type: "application/json" }),
    `texfilter-${state.scene}-${state.filter}-metrics.json`);
}

function status(text) { $("status").textContent = text; }
function showError(text) { explorer.errors.push(text); $("error").textContent = text; $("error").hidden = false; }
function hideError() { $("error").hidden = true; }

// ---------- start ----------

async function start() {
  const r = await fetch("/api/info");
  info = await r.json();
  for (const s of info.scenes) scenes[s.id] = s;
  fillSelect($("scene"), info.scenes.map((s) => s.id));
  fillSelect($("family"), Object.keys(FAMILIES));
  fillSelect($("family-b"), Object.keys(FAMILIES));
  fillSelect($("path"), info.camera_paths);
  PRESETS.forEach(([name], i) => addOption($("preset"), String(i), name));
  readUrl();
  if (!scenes[state.scene]) state.scene = DEFAULTS.scene;
  bindControls();
  bindCamera();
  bindDivider();
  syncControls();
  explorer.inputTime = performance.now();
  requestFrames("full", true);
  explorer.ready = true;
}

start().catch((e) => showError(`cannot start: ${e.message}`));
