// gg-attitude design workbench: plain JavaScript, calls only this server's API (relative URLs).
// The page opens on a worked example (presets.json), keeps the form in the URL, shows each refusal
// next to its field and sends the API key (asked once, kept in this tab) with every request.
"use strict";

const $ = (id) => document.getElementById(id);
const DEG = Math.PI / 180;
const KEY_STORE = "gg-attitude-api-key";
const page = {
  presets: {}, info: null, spec: null, stability: null, blobs: {}, motion: null, sweepId: null, keyAsked: false,
  boom: null, sent: {},
  // request generations: an answer is shown only while its panel's generation is the one it was asked in
  gen: { analyse: 0, stability: 0, motion: 0 }, design: 0,
};

function ticket(name) {
  // a new request for a panel: answers to its older requests are dropped when they arrive
  const g = ++page.gen[name];
  return () => page.gen[name] === g;
}

function designTicket() {
  // a tool's answer is shown only while the design it was asked for is still the form's
  const v = page.design;
  return () => page.design === v;
}

// --- numbers and small helpers -------------------------------------------------------------

function numberOrNull(id) {
  const text = $(id).value.trim();
  if (text === "") return null; // the API says what is missing
  const x = Number(text);
  return Number.isFinite(x) ? x : text; // a non-number goes as text: the API names it
}

function filled(ids) {
  return ids.some((id) => $(id).value.trim() !== "");
}

function listOf(text) {
  // "1, 2, 3" -> [1, 2, 3]; a word that is not a number goes as text so that the API names it
  return text.split(/[,;\s]+/).filter((w) => w !== "").map((w) => (Number.isFinite(Number(w)) ? Number(w) : w));
}

function fmt(x, digits = 5) {
  if (x === null || x === undefined) return "–";
  if (typeof x !== "number") return String(x);
  if (x === 0) return "0";
  const a = Math.abs(x);
  return a >= 1e-3 && a < 1e6 ? Number(x.toPrecision(digits)).toString() : x.toExponential(digits - 1);
}

function cell(tr, text) {
  const td = document.createElement("td");
  td.textContent = text;
  tr.appendChild(td);
  return td;
}

function rows(table, items, columns) {
  table.tBodies[0].replaceChildren(...items.map((item) => {
    const tr = document.createElement("tr");
    for (const column of columns(item)) {
      if (column instanceof Node) tr.appendChild(document.createElement("td")).appendChild(column);
      else cell(tr, column);
    }
    return tr;
  }));
}

// --- talking to the server -----------------------------------------------------------------

class ApiError extends Error {
  constructor(message, status, errors) {
    super(message);
    this.status = status;
    this.errors = errors || [];
  }
}

class StaleAnswer extends Error {
  // an answer to a request that a newer one (or a change of the design) has replaced: never shown
  constructor() {
    super("an answer for an earlier request, dropped");
  }
}

function checkFresh(fresh) {
  if (fresh && !fresh()) throw new StaleAnswer();
}

function headers(accept, json = false) {
  const h = { Accept: accept };
  if (json) h["Content-Type"] = "application/json";
  const key = $("api-key").value.trim();
  if (key) h["X-API-Key"] = key; // only when the server has GG_API_KEYS set
  return h;
}

async function api(path, { body = undefined, accept = "application/json", what = path, fresh = null } = {}) {
  const init = { method: body === undefined ? "GET" : "POST", headers: headers(accept, body !== undefined) };
  if (body !== undefined) init.body = JSON.stringify(body);
  page.sent[path.split("?")[0]] = body; // the last body sent to each endpoint (the browser test reads it)
  let r;
  try {
    r = await fetch(path, init);
  } catch (err) {
    throw new ApiError(`${what}: could not reach the server (${err.message})`, 0, []);
  }
  checkFresh(fresh); // the answer (or refusal) of an earlier request is dropped
  if (r.ok) return r;
  // the API's error body: {"detail": "...", "errors": [{"field", "message"}]}
  let detail = `${r.status} ${r.statusText}`;
  let errors = [];
  try {
    const b = await r.json();
    if (b && b.detail) detail = typeof b.detail === "string" ? b.detail : JSON.stringify(b.detail);
    if (b && Array.isArray(b.errors)) errors = b.errors;
  } catch (e) {
    /* not JSON: keep the status line */
  }
  const s = r.status;
  if (s === 401) {
    askForKey();
    throw new ApiError(`${what}: the server needs an API key (HTTP 401; fill in Server access): ${detail}`, s, []);
  }
  if (s === 503 || s === 429) throw new ApiError(`${what}: the server is busy (HTTP ${s}), try again in a moment: ${detail}`, s, []);
  if (s === 422 || s === 413) throw new ApiError(`${what} refused the input (HTTP ${s}): ${detail}`, s, errors);
  throw new ApiError(`${what} failed (HTTP ${s}): ${detail}`, s, errors);
}

async function apiJson(path, options = {}) {
  const answer = await (await api(path, options)).json();
  checkFresh(options.fresh);
  return answer;
}

function askForKey() {
  // asked once: the key box opens and takes the focus; the key then goes with every request
  $("access").open = true;
  if (!page.keyAsked) {
    page.keyAsked = true;
    $("api-key").focus();
  }
}

async function blobInto(img, response, name, fresh = null) {
  // pictures come by fetch (the key goes with them), then show from a blob: URL
  const blob = await response.blob();
  checkFresh(fresh);
  if (page.blobs[name]) URL.revokeObjectURL(page.blobs[name]);
  const url = URL.createObjectURL(blob);
  page.blobs[name] = url;
  await new Promise((resolve, reject) => {
    img.removeAttribute("data-loaded");
    img.onload = () => {
      img.setAttribute("data-loaded", "true");
      resolve();
    };
    img.onerror = () => reject(new Error(`the picture ${img.id} could not be shown`));
    img.src = url;
  });
  return url;
}

function save(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
  document.body.dataset.download = filename;
}

// --- refusals next to their fields -----------------------------------------------------------

function clearErrors(scope = document) {
  for (const p of scope.querySelectorAll(".field-error-row, .field-error")) p.remove();
  for (const e of scope.querySelectorAll("[aria-invalid]")) e.removeAttribute("aria-invalid");
  if (scope === document) {
    $("error").textContent = "";
    $("error").hidden = true;
  }
}

function fieldHome(field, scopes) {
  // the element whose data-field names the longest prefix of the API's field path
  for (const scope of scopes) {
    let best = null;
    let bestLength = -1;
    for (const el of scope.querySelectorAll("[data-field]")) {
      for (const token of el.dataset.field.split(" ")) {
        const hit = field === token || field.startsWith(token + ".") || field.startsWith(token + "[");
        if (hit && token.length > bestLength) {
          best = el;
          bestLength = token.length;
        }
      }
    }
    if (best && !best.closest("[hidden]")) return best;
  }
  return null;
}

function showRefusal(err, scopes = [document]) {
  const messages = [];
  for (const e of err.errors || []) {
    const home = e.field ? fieldHome(e.field, scopes) : null;
    if (!home) continue;
    const p = document.createElement("p");
    p.className = "field-error";
    p.textContent = e.message;
    const inputs = home.matches("input, select") ? [home] : home.querySelectorAll("input, select");
    for (const input of inputs) input.setAttribute("aria-invalid", "true");
    const id = `err-${Math.random().toString(36).slice(2)}`;
    p.id = id;
    if (home.matches("input, select")) home.setAttribute("aria-describedby", id);
    if (home.tagName === "TR") {
      // a mass-model part: the message goes in a row of its own under the part
      const next = home.nextElementSibling;
      if (next && next.classList.contains("field-error-row") && next.textContent.includes(e.message)) continue;
      const tr = document.createElement("tr");
      tr.className = "field-error-row";
      const td = tr.appendChild(document.createElement("td"));
      td.colSpan = home.cells.length;
      td.appendChild(p);
      home.insertAdjacentElement("afterend", tr);
    } else {
      const anchor = home.matches("input, select") ? home.closest(".row, label, td") || home : home;
      const next = anchor.nextElementSibling;
      if (next && next.classList.contains("field-error") && next.textContent === e.message) continue;
      anchor.insertAdjacentElement(anchor.tagName === "TD" ? "beforeend" : "afterend", p);
    }
    messages.push(e.message);
  }
  return messages;
}

function lines(box, texts) {
  // one paragraph per message: two messages never run together
  box.replaceChildren(...[...new Set(texts)].map((t) => Object.assign(document.createElement("p"), { textContent: t })));
  box.hidden = texts.length === 0;
}

function report(errs) {
  const texts = errs.filter((e) => !(e instanceof StaleAnswer)).map((e) => e.message);
  if (texts.length) lines($("error"), texts);
}

function panelMessage(panel, texts, kind = "note") {
  // a panel's own message: why it shows no answer (or only part of one), or that its answer is out of date
  const box = $(`${panel}-message`);
  box.className = `panel-message panel-message-${kind}`;
  lines(box, Array.isArray(texts) ? texts : [texts]);
}

const RESULT_PANELS = ["stability", "motion"];
const TOOL_OUTPUTS = ["damper-out", "budget-out", "equilibria-out", "eccentric-out"];
const OUT_OF_DATE = "Out of date: the design has changed since these answers; press Analyse for the new design's.";

function designChanged(event) {
  // every answer on screen is of the previous design: drop those in flight, mark or clear the rest
  const t = event && event.target;
  if (t && (!t.closest || t.closest("#access, #boom-helper") || t.id === "preset")) return;
  page.design += 1;
  for (const name of RESULT_PANELS) {
    page.gen[name] += 1;
    $(`${name}-panel`).dataset.stale = "true";
    panelMessage(name, OUT_OF_DATE, "stale");
  }
  for (const id of TOOL_OUTPUTS) $(id).hidden = true;
  if (!$("sweep-results").hidden && !$("uncertainty-panel").dataset.stale) {
    $("uncertainty-panel").dataset.stale = "true";
    panelMessage("uncertainty", "These runs are of the design the sweep was started with; the design has changed since.", "stale");
  }
}

function clearStability() {
  page.stability = null;
  for (const id of ["summary", "eccentric-summary", "diagram-figure"]) $(id).hidden = true;
  delete $("stability-panel").dataset.stale;
  lines($("stability-message"), []);
}

function clearMotion() {
  page.motion = null;
  $("motion-chart").replaceChildren();
  delete $("motion-chart").dataset.drawn;
  $("motion-caption").textContent = "";
  delete $("motion-panel").dataset.stale;
  lines($("motion-message"), []);
}

// --- the design as request bodies ------------------------------------------------------------

function inertiaMode() {
  return document.querySelector('input[name="inertia-mode"]:checked').value;
}

function partRows() {
  return [...$("parts").tBodies[0].rows].filter((tr) => !tr.classList.contains("field-error-row"));
}

function partsValue() {
  return partRows().map((tr) => {
    const kind = tr.dataset.kind;
    const part = { kind, mass_kg: Number(tr.querySelector(".p-mass").value) };
    const pos = tr.querySelector(".p-pos").value.trim();
    if (pos) part.position_m = listOf(pos);
    const size = tr.querySelector(".p-size");
    const sizes = size ? listOf(size.value) : [];
    if (kind === "box") part.size_m = sizes;
    if (kind === "cylinder") [part.radius_m, part.length_m] = sizes;
    if (kind === "rod") [part.length_m] = sizes;
    const name = tr.dataset.name;
    if (name) part.name = name;
    if (tr.dataset.dcm) part.dcm_part_from_structure = JSON.parse(tr.dataset.dcm);
    return part;
  });
}

function designBody() {
  // the inertia (moments, tensor or mass model) and the orbit: the part every endpoint shares
  const mode = inertiaMode();
  if (mode === "parts") return { mass_model: { parts: partsValue() }, orbit: orbitValue() };
  if (mode === "tensor") {
    const j = (r, c) => numberOrNull(`j${Math.min(r, c)}${Math.max(r, c)}`);
    return { inertia_kg_m2: [0, 1, 2].map((r) => [0, 1, 2].map((c) => j(r, c))), orbit: orbitValue() };
  }
  return { inertia_kg_m2: ["ix", "iy", "iz"].map(numberOrNull), orbit: orbitValue() };
}

function orbitValue() {
  const by = $("orbit-by").value;
  const e = numberOrNull("ecc");
  const orbit = {};
  const eccentric = e !== null && e !== 0;
  orbit[eccentric && by === "altitude_km" ? "perigee_altitude_km" : by] = numberOrNull("orbit-value");
  if (eccentric) orbit.eccentricity = e;
  const body = $("body").value;
  const info = page.info;
  if (info && body && body !== info.default_body) {
    if (specHas("OrbitIn", "body")) orbit.body = body;
    else {
      orbit.mu_km3_s2 = info.bodies[body].mu_km3_s2;
      orbit.body_radius_km = info.bodies[body].radius_km;
    }
  }
  return orbit;
}

function specHas(schema, field) {
  const s = page.spec && page.spec.components && page.spec.components.schemas[schema];
  return Boolean(s && s.properties && field in s.properties);
}

function wheelValue() {
  return filled(["hx", "hy", "hz"]) ? ["hx", "hy", "hz"].map((id) => numberOrNull(id) ?? 0) : null;
}

function damperValue() {
  const kind = $("damper-kind").value;
  if (kind === "rate") return { kind, coefficients_n_m_s: ["cx", "cy", "cz"].map((id) => numberOrNull(id) ?? 0) };
  if (kind === "spherical") return { kind, inertia_kg_m2: numberOrNull("ds-inertia"), coefficient_n_m_s: numberOrNull("ds-coef") };
  return null;
}

function vector(ids) {
  return ids.map((id) => numberOrNull(id) ?? 0); // an empty component is 0
}

const DISTURBANCES = [
  // [group element, the inputs that make it "filled", the API's entry]
  ["dist-constant-body", ["tq-x", "tq-y", "tq-z"], () => ({ kind: "constant_body", torque_n_m: vector(["tq-x", "tq-y", "tq-z"]) })],
  ["dist-constant-lvlh", ["tl-x", "tl-y", "tl-z"], () => ({ kind: "constant_lvlh", torque_n_m: vector(["tl-x", "tl-y", "tl-z"]) })],
  ["dist-harmonic", ["hm-cx", "hm-cy", "hm-cz", "hm-sx", "hm-sy", "hm-sz"], () => ({
    kind: $("hm-frame").value, harmonic: numberOrNull("hm-k"),
    cos_n_m: vector(["hm-cx", "hm-cy", "hm-cz"]), sin_n_m: vector(["hm-sx", "hm-sy", "hm-sz"]) })],
  ["dist-aero", ["aero-rho"], () => ({
    kind: "aerodynamic", density_kg_m3: numberOrNull("aero-rho"), drag_coefficient: numberOrNull("aero-cd"),
    projected_areas_m2: listOf($("aero-areas").value), cp_offset_m: listOf($("aero-cp").value) })],
  ["dist-magnetic", ["md-x", "md-y", "md-z"], () => ({
    kind: "magnetic_dipole", dipole_a_m2: vector(["md-x", "md-y", "md-z"]), inclination_deg: numberOrNull("md-inc") })],
];

function disturbancesValue() {
  // each filled kind is one entry; its group takes the refusals of disturbances[i] (the API's index)
  const out = [];
  for (const [group, inputs, entry] of DISTURBANCES) {
    if (filled(inputs)) {
      $(group).dataset.field = `disturbances[${out.length}]`;
      out.push(entry());
    } else {
      $(group).removeAttribute("data-field");
    }
  }
  return out;
}

function withOptions(body, schema) {
  // wheel, damper and disturbances go only where the served spec lists them, and only when filled
  const wheel = wheelValue();
  const damper = damperValue();
  const disturbances = disturbancesValue();
  if (wheel && specHas(schema, "wheel_momentum_n_m_s")) body.wheel_momentum_n_m_s = wheel;
  if (damper && specHas(schema, "damper")) body.damper = damper;
  if (disturbances.length && specHas(schema, "disturbances")) body.disturbances = disturbances;
  return body;
}

function simulateBody(model) {
  return withOptions({
    ...designBody(),
    initial: { alpha_deg: ["ax", "ay", "az"].map(numberOrNull) },
    duration: { orbits: numberOrNull("orbits") },
    samples: numberOrNull("samples"),
    model,
  }, "SimulateRequest");
}

function selectedModels() {
  const models = [];
  if ($("model-nonlinear").checked) models.push("nonlinear");
  if ($("model-linear").checked) models.push("linear");
  return models;
}

// --- Stability ---------------------------------------------------------------------------------

function verdictClass(verdict) {
  return `verdict verdict-${verdict}`;
}

function showStability(s) {
  $("verdict").textContent = s.verdict;
  $("verdict").className = verdictClass(s.verdict);
  if (s.region === null) {
    $("region").textContent = `none: ${s.region_reason}`; // a pitch wheel moves the regions
  } else {
    const region = s.region.id === null ? s.region.name : `${s.region.id}: ${s.region.name}`;
    $("region").textContent = region + (s.region.boundaries.length ? ` (on ${s.region.boundaries.join(", ")})` : "");
  }
  for (const [id, v] of [["verdict-pitch", s.mode_verdicts.pitch], ["verdict-roll-yaw", s.mode_verdicts.roll_yaw]]) {
    $(id).textContent = v;
    $(id).className = verdictClass(v);
  }
  $("k-values").textContent = `${fmt(s.k.kx)}, ${fmt(s.k.ky)}, ${fmt(s.k.kz)}`;
  $("mean-motion").textContent = `${fmt(s.mean_motion_rad_s)} rad/s (orbit period ${fmt(s.orbit.period_s)} s)`;
  $("failed").textContent = s.failed_conditions.length
    ? s.conditions.filter((c) => !c.satisfied).map((c) => `${c.name} (${c.expression})`).join("; ")
    : "none";
  // columns the API adds to a mode (a damped model's damping ratio, settling time) are shown as they come
  const known = new Set(["name", "frequency_rad_s", "period_s", "growth_rate_1_s", "eigenvalue"]);
  const extra = [...new Set(s.modes.flatMap((m) => Object.keys(m)))].filter((k) => !known.has(k) &&
    s.modes.some((m) => typeof m[k] === "number"));
  const head = $("modes").tHead.rows[0];
  for (const th of [...head.cells].slice(5)) th.remove();
  for (const k of extra) head.appendChild(Object.assign(document.createElement("th"), { scope: "col", textContent: k.replace(/_/g, " ") }));
  rows($("modes"), s.modes, (m) => {
    const orbits = m.period_s === null ? null : m.period_s / s.orbit.period_s;
    return [m.name, fmt(m.frequency_rad_s), fmt(m.period_s), fmt(orbits, 4), fmt(m.growth_rate_1_s), ...extra.map((k) => fmt(m[k]))];
  });
  $("modes").hidden = s.modes.length === 0; // the rigid body's modes: none with a damper
  showDamped(s);
  $("eigenvalues").replaceChildren(...s.eigenvalues.map((z) => {
    const li = document.createElement("li");
    li.textContent = `${fmt(z.re)} ${z.im < 0 ? "−" : "+"} ${fmt(Math.abs(z.im))} i`;
    return li;
  }));
  const m = s.inertia.principal_moments_kg_m2;
  $("inertia-result").textContent = `principal moments ${m.map((x) => fmt(x)).join(", ")} kg m²` +
    (s.inertia.given_as === "principal_moments" ? "" : ` (${s.inertia.note})`);
  $("summary").hidden = false;
}

function showDamped(s) {
  // with a wheel or a damper: the modes of that linear model, how fast they decay, and the wheel parameter
  const wheel = s.wheel_momentum_n_m_s && s.wheel_momentum_n_m_s.some((h) => h !== 0);
  const shown = Boolean(s.damped_modes && (s.damper_kind || wheel));
  $("damped").hidden = !shown;
  if (!shown) return;
  $("asymptotic").textContent = s.asymptotically_stable
    ? "yes: every mode decays" : "no: some mode does not decay (no damping, or a growing mode)";
  $("slowest-decay").textContent = `${fmt(s.slowest_decay_rate_1_s)} 1/s`;
  $("settling-time").textContent = s.settling_time_s === null ? "– (not asymptotically stable)"
    : `${fmt(s.settling_time_s)} s (${fmt(s.settling_time_s / s.orbit.period_s, 4)} orbits)`;
  $("wheel-parameter").textContent = fmt(s.wheel_parameter);
  rows($("damped-modes"), s.damped_modes, (m) => [m.dominant_state, fmt(m.frequency_rad_s), fmt(m.damping_ratio),
    fmt(m.time_constant_s), fmt(m.settling_time_s)]);
}

function diagramUrl(s, label, format) {
  const q = new URLSearchParams({ kx: String(s.k.kx), ky: String(s.k.ky) });
  if (s.wheel_parameter) q.append("wheel_parameter", String(s.wheel_parameter)); // the regions a pitch wheel moves
  if (label) q.append("label", label);
  q.append("format", format);
  return `/v1/plots/stability-diagram?${q.toString()}`;
}

async function showDiagram(s, label, fresh) {
  const url = diagramUrl(s, label, "svg");
  const r = await api(url, { accept: "image/svg+xml", what: "The stability diagram", fresh });
  const shown = blobInto($("diagram"), r, "diagram", fresh);
  $("diagram-figure").hidden = false;
  $("diagram-svg").href = await shown;
  $("diagram-png").dataset.url = diagramUrl(s, label, "png"); // drawn only when asked for
}

async function downloadDiagramPng(event) {
  event.preventDefault();
  try {
    const r = await api(event.currentTarget.dataset.url, { accept: "image/png", what: "The stability diagram (PNG)" });
    save(await r.blob(), "stability-diagram.png");
  } catch (err) {
    report([err]);
  }
}

async function showOrientations(body, fresh) {
  const o = await apiJson("/v1/orientations", { body, what: "The orientation ranking", fresh });
  rows($("orientations"), o.options.slice(0, 6), (x) => [
    String(x.rank), x.description, x.verdict, x.region.id === null ? x.region.name : `${x.region.id}: ${x.region.name}`,
    `${fmt(x.k.kx, 3)}, ${fmt(x.k.ky, 3)}`,
  ]);
}

async function showRobustness(body, fresh) {
  const r = await apiJson("/v1/robustness", { body, what: "The robustness margins", fresh });
  const t = r.inertia_tolerance;
  $("rob-eps").textContent = t ? `${fmt(t.eps_percent, 4)} % on each moment keeps the verdict (limited by ${t.limited_by})` : "–";
  const k = r.k_plane_margins;
  $("rob-distance").textContent = k ? `${fmt(k.distance, 4)} to ${k.nearest_boundary} (signed ${fmt(k.signed_margin, 4)})` : "–";
  $("rob-worst").textContent = t && t.worst_case
    ? `${t.worst_case.moments_kg_m2.map((x) => fmt(x, 4)).join(", ")} kg m²: ${t.worst_case.verdict}` : "–";
}

async function showLinearModel(body, fresh) {
  const lm = await apiJson("/v1/linear-model", { body: withOptions({ ...body }, "StabilityRequest"), what: "The linear model", fresh });
  $("linear-equation").textContent = lm.state_equation;
  const head = $("state-matrix").tHead.rows[0];
  head.replaceChildren(...["", ...lm.state_names].map((n) => Object.assign(document.createElement("th"), { scope: "col", textContent: n })));
  rows($("state-matrix"), lm.state_matrix.map((row, i) => [lm.state_names[i], row]), ([name, row]) => [name, ...row.map((x) => fmt(x, 4))]);
  $("polynomials").replaceChildren(...Object.entries(lm.characteristic_polynomials).map(([name, p]) => {
    const li = document.createElement("li");
    li.textContent = `${name.replace(/_/g, "-")}: ${p.expression}; coefficients ${p.coefficients.map((c) => fmt(c, 4)).join(", ")}`;
    return li;
  }));
}

async function showMassProperties(fresh) {
  const mp = await apiJson("/v1/mass-properties", { body: { parts: partsValue() }, what: "The mass model", fresh });
  $("inertia-result").textContent = `mass ${fmt(mp.total_mass_kg)} kg, centre of mass ` +
    `(${mp.center_of_mass_m.map((x) => fmt(x, 4)).join(", ")}) m, principal moments ` +
    `${mp.principal_moments_kg_m2.map((x) => fmt(x)).join(", ")} kg m²`;
}

async function showEccentricStability(body, fresh) {
  // an eccentric orbit has no constant attitude to linearise about: the reference is the periodic pitch
  // libration, and the verdict comes from the Floquet multipliers of the linear model about it
  let inertia = body.inertia_kg_m2;
  if (body.mass_model) {
    const mp = await apiJson("/v1/mass-properties", { body: body.mass_model, what: "The mass model", fresh });
    inertia = mp.principal_moments_kg_m2; // the libration needs only the moments (its Kz)
  }
  const p = await apiJson("/v1/eccentric/pitch-libration", {
    body: { inertia_kg_m2: inertia, orbit: body.orbit, three_axis: true }, what: "The eccentric pitch libration", fresh });
  if (!p.found) {
    panelMessage("stability", [
      `No verdict for this design on this orbit (Kz = ${fmt(p.kz, 4)}, e = ${fmt(p.orbit.eccentricity, 3)}): the API ` +
        "finds no periodic pitch libration to linearise about, so there is no linear model to take a verdict from.",
      `The API's branch: ${p.branch}.`,
      "Motion integrates the nonlinear motion on this orbit; the e-Kz chart (Eccentric orbit, below) shows where the " +
        "libration exists and is stable.",
    ]);
    return;
  }
  const lm = await apiJson("/v1/eccentric/linear-model", {
    body: withOptions({ ...body }, "StabilityRequest"), what: "The eccentric linear model", fresh });
  const verdict = lm.stable ? "stable" : "unstable";
  $("ecc-verdict").textContent = verdict;
  $("ecc-verdict").className = verdictClass(verdict);
  $("ecc-reference").textContent = `the periodic pitch libration (${p.branch})`;
  const pitch = p.floquet_multipliers.map((z) => fmt(Math.hypot(z.re, z.im), 6)).join(", ");
  $("ecc-libration").textContent = `amplitude ${fmt(p.amplitude_rad / DEG, 4)} deg, rate at perigee ` +
    `${fmt(p.alpha_dot_z0_rad_s)} rad/s; pitch multipliers |z| = ${pitch}`;
  $("ecc-k-values").textContent = `${fmt(lm.k.kx)}, ${fmt(lm.k.ky)}, ${fmt(lm.k.kz)}`;
  $("ecc-orbit").textContent = `perigee ${orbitText(lm.orbit)}`;
  rows($("ecc-multipliers"), lm.floquet_multipliers, (z) => [`${fmt(z.re)} ${z.im < 0 ? "−" : "+"} ${fmt(Math.abs(z.im))} i`,
    fmt(Math.hypot(z.re, z.im), 6)]);
  $("ecc-equation").textContent = lm.state_equation;
  $("eccentric-summary").hidden = false;
}

// --- Motion: angles (unwrapped), rates, torques, drawn here as SVG ---------------------------

function unwrap(values) {
  // Euler angles jump by 2 pi where they pass +-180 deg; add back whole turns so the curve is continuous
  const out = values.slice();
  for (let i = 1; i < out.length; i++) {
    let d = values[i] - values[i - 1];
    d -= 2 * Math.PI * Math.round(d / (2 * Math.PI));
    out[i] = out[i - 1] + d;
  }
  return out;
}

function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) {
    const pad = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1;
    return niceTicks(lo - pad, hi + pad, count);
  }
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= raw);
  const ticks = [];
  for (let t = Math.floor(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push(Number(t.toPrecision(12)));
  if (ticks[ticks.length - 1] < hi) ticks.push(ticks[ticks.length - 1] + step);
  return ticks;
}

const SVGNS = "http://www.w3.org/2000/svg";
function svgEl(name, attrs, text) {
  const el = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (text !== undefined) el.textContent = text;
  return el;
}

function lineChart(title, panels, xLabel) {
  // panels: [{label, series: [{x, y, color, dash, name}]}]; one shared x axis
  const W = 640, PH = 130, L = 62, R = 12, T = 40, GAP = 18, B = 34;
  const H = T + panels.length * PH + (panels.length - 1) * GAP + B;
  const svg = svgEl("svg", { xmlns: SVGNS, width: W, height: H, viewBox: `0 0 ${W} ${H}`, "font-family": "sans-serif", "font-size": 11 });
  svg.appendChild(svgEl("rect", { x: 0, y: 0, width: W, height: H, fill: "#ffffff" }));
  svg.appendChild(svgEl("text", { x: L, y: 16, "font-size": 12, "font-weight": "bold", fill: "#1d2327" }, title));
  const all = panels.flatMap((p) => p.series);
  const xs = all.flatMap((s) => [s.x[0], s.x[s.x.length - 1]]);
  const xt = niceTicks(Math.min(...xs), Math.max(...xs), 6);
  const x0 = Math.min(...xs), x1 = Math.max(...xs) > x0 ? Math.max(...xs) : x0 + 1;
  const px = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R);
  const names = [...new Set(all.map((s) => s.name))];
  names.forEach((name, i) => {
    const s = all.find((q) => q.name === name);
    const lx = W - R - 150 + i * 75;
    svg.appendChild(svgEl("line", { x1: lx, y1: 28, x2: lx + 22, y2: 28, stroke: "#333", "stroke-width": 1.5, "stroke-dasharray": s.dash || "none" }));
    svg.appendChild(svgEl("text", { x: lx + 26, y: 31, fill: "#333" }, name));
  });
  panels.forEach((p, k) => {
    const top = T + k * (PH + GAP);
    const ys = p.series.flatMap((s) => s.y).filter(Number.isFinite);
    const yt = niceTicks(Math.min(...ys), Math.max(...ys), 4);
    const y0 = yt[0], y1 = yt[yt.length - 1];
    const py = (y) => top + PH - ((y - y0) / (y1 - y0)) * PH;
    svg.appendChild(svgEl("rect", { x: L, y: top, width: W - L - R, height: PH, fill: "none", stroke: "#999" }));
    for (const t of yt) {
      svg.appendChild(svgEl("line", { x1: L, y1: py(t), x2: W - R, y2: py(t), stroke: "#e3e7ea" }));
      svg.appendChild(svgEl("text", { x: L - 4, y: py(t) + 4, "text-anchor": "end", fill: "#444" }, fmt(t, 4)));
    }
    for (const t of xt) {
      if (t < x0 - 1e-12 || t > x1 + 1e-12) continue;
      svg.appendChild(svgEl("line", { x1: px(t), y1: top, x2: px(t), y2: top + PH, stroke: "#eef1f3" }));
      if (k === panels.length - 1) svg.appendChild(svgEl("text", { x: px(t), y: top + PH + 14, "text-anchor": "middle", fill: "#444" }, fmt(t, 4)));
    }
    svg.appendChild(svgEl("text", { x: 12, y: top + PH / 2, transform: `rotate(-90 12 ${top + PH / 2})`, "text-anchor": "middle", fill: "#1d2327" }, p.label));
    for (const s of p.series) {
      const step = Math.max(1, Math.floor(s.x.length / 1500));
      let d = "";
      for (let i = 0; i < s.x.length; i += step) {
        if (!Number.isFinite(s.y[i])) continue;
        d += `${d ? "L" : "M"}${px(s.x[i]).toFixed(1)},${py(s.y[i]).toFixed(1)}`;
      }
      svg.appendChild(svgEl("path", { d, fill: "none", stroke: s.color, "stroke-width": 1.3, "stroke-dasharray": s.dash || "none", "data-series": `${s.name} ${p.label}` }));
    }
  });
  svg.appendChild(svgEl("text", { x: L + (W - L - R) / 2, y: H - 6, "text-anchor": "middle", fill: "#1d2327" }, xLabel));
  return svg;
}

const COLORS = ["#1f77b4", "#d62728", "#2ca02c"];
const DASH = { nonlinear: "", linear: "6 4" };

function motionPanels(histories, period) {
  const panels = [];
  const groups = [["alpha", "α", "deg", (h, a) => unwrap(h.series[`alpha_${a}_rad`]).map((v) => v / DEG)]];
  if ($("show-rates").checked) groups.push(["omega", "ω", "deg/s", (h, a) => h.series[`omega_${a}_rad_s`].map((v) => v / DEG)]);
  if ($("show-torques").checked) groups.push(["torque", "T", "N m", (h, a) => h.series[`torque_${a}_n_m`]]);
  for (const [, symbol, unit, get] of groups) {
    ["x", "y", "z"].forEach((a, i) => {
      panels.push({
        label: `${symbol}${a} (${unit})`,
        series: histories.map((h) => ({ x: h.series.time_s.map((t) => t / period), y: get(h, a), color: COLORS[i], dash: DASH[h.model], name: h.model })),
      });
    });
  }
  return panels;
}

function orbitText(o) {
  const e = o.eccentricity ? `, e = ${fmt(o.eccentricity, 3)}` : "";
  return `${fmt(o.altitude_km, 5)} km${e}, period ${fmt(o.period_s, 5)} s`;
}

async function runMotion(bodies, caption, fresh) {
  // bodies: one /v1/simulate body per model; drawn together, angles unwrapped. A model the API refuses
  // (the linear one on an eccentric orbit without a periodic libration) is named in the panel's message
  const settled = await Promise.allSettled(bodies.map((b) => apiJson("/v1/simulate", { body: b, what: `The ${b.model} simulation`, fresh })));
  checkFresh(fresh);
  const drawn = settled.map((r, i) => [r, bodies[i]]).filter(([r]) => r.status === "fulfilled");
  const refused = settled.filter((r) => r.status === "rejected").map((r) => r.reason);
  if (!drawn.length) throw Object.assign(refused[0], { all: refused }); // every model's reason, each in its own line
  const histories = drawn.map(([r]) => r.value);
  bodies = drawn.map(([, b]) => b);
  const first = histories[0];
  const m = first.inertia.principal_moments_kg_m2.map((x) => fmt(x, 4)).join(", ");
  const title = `${caption}: I = ${m} kg m²; orbit ${orbitText(first.orbit)}`;
  const chart = lineChart(title, motionPanels(histories, first.orbit.period_s), "time (orbits)");
  $("motion-chart").replaceChildren(chart);
  $("motion-chart").dataset.drawn = "true";
  $("motion-caption").textContent = `${histories.map((h) => `${h.model}: ${h.message}`).join("; ")}. Angles are ` +
    "1-2-3 Euler angles from LVLH, unwrapped (whole turns added instead of jumps at ±180°); nonlinear solid, linear dashed.";
  page.motion = { bodies, title };
  if (refused.length) {
    panelMessage("motion", refused.map((e) => `Not drawn: ${e.message}`));
    for (const e of refused) showRefusal(e, [$("design-form")]);
  }
  const failed = histories.filter((h) => !h.success);
  if (failed.length) throw new Error(`The nonlinear integrator stopped early: ${failed[0].message}`);
}

async function downloadCsv() {
  if (!page.motion) return;
  const body = page.motion.bodies[0];
  try {
    const r = await api("/v1/simulate", { body, accept: "text/csv", what: "The CSV download" });
    save(await r.blob(), `simulation-${body.model}.csv`);
  } catch (err) {
    report([err]);
  }
}

async function downloadServerPng() {
  // the server's matplotlib figure of the same history (angles as integrated, not unwrapped)
  if (!page.motion) return;
  const body = { ...page.motion.bodies[0], models: page.motion.bodies.map((b) => b.model), format: "png" };
  delete body.model;
  try {
    const r = await api("/v1/plots/time-history", { body, accept: "image/png", what: "The server figure" });
    save(await r.blob(), "time-history.png");
  } catch (err) {
    report([err]);
  }
}

function downloadPng() {
  const svg = $("motion-chart").querySelector("svg");
  if (!svg) return;
  const source = new XMLSerializer().serializeToString(svg);
  const url = URL.createObjectURL(new Blob([source], { type: "image/svg+xml" }));
  const img = new Image();
  img.onload = () => {
    const canvas = document.createElement("canvas");
    canvas.width = svg.width.baseVal.value * 2;
    canvas.height = svg.height.baseVal.value * 2;
    const ctx = canvas.getContext("2d");
    ctx.scale(2, 2);
    ctx.drawImage(img, 0, 0);
    URL.revokeObjectURL(url);
    canvas.toBlob((png) => save(png, "motion.png"), "image/png");
  };
  img.src = url;
}

// --- Analyse: Stability and Motion for the design ---------------------------------------------

async function circularStability(body, label, fresh, errs) {
  const s = await apiJson("/v1/stability", { body: withOptions({ ...body }, "StabilityRequest"), what: "The stability analysis", fresh });
  page.stability = s;
  showStability(s);
  const keep = async (job) => {
    try {
      await job;
    } catch (err) {
      errs.push(err);
    }
  };
  await Promise.all([keep(showDiagram(s, label, fresh)), keep(showOrientations(body, fresh)), keep(showRobustness(body, fresh)),
    keep(showLinearModel(body, fresh))]);
}

async function analyse(event) {
  if (event) event.preventDefault();
  // a new analysis: the answers of every earlier one still in flight are dropped when they arrive
  const mine = ticket("analyse");
  const fresh = { stability: ticket("stability"), motion: ticket("motion") };
  clearErrors();
  saveState();
  clearStability();
  clearMotion();
  $("analyse").disabled = true;
  $("status").textContent = "Working…";
  document.body.dataset.state = "busy";
  const errs = { stability: [], motion: [], design: [] };
  const panel = async (name, job) => {
    try {
      await job;
    } catch (err) {
      errs[name].push(...(err.all || [err]));
    }
  };
  try {
    const body = designBody();
    const label = $("label").value.trim();
    const eccentric = Boolean(body.orbit.eccentricity);
    const jobs = [panel("stability", eccentric ? showEccentricStability(body, fresh.stability)
      : circularStability(body, label, fresh.stability, errs.stability))];
    if (inertiaMode() === "parts") jobs.push(panel("design", showMassProperties(fresh.stability)));
    const models = selectedModels();
    if (models.length) jobs.push(panel("motion", runMotion(models.map(simulateBody), label || "design", fresh.motion)));
    await Promise.all(jobs);
    if (!mine()) return; // a newer analysis owns the page
    const shown = (name) => errs[name].filter((e) => !(e instanceof StaleAnswer));
    for (const name of ["stability", "motion"]) {
      if (fresh[name]() && shown(name).length) panelMessage(name, shown(name).map((e) => e.message), "error");
    }
    const all = [...shown("stability"), ...shown("motion"), ...shown("design")];
    for (const err of all) showRefusal(err, [$("design-form")]);
    report(all);
    $("status").textContent = all.length ? "" : "Done.";
  } finally {
    if (mine()) {
      $("analyse").disabled = false;
      document.body.dataset.state = "done";
    }
  }
}

// --- Uncertainty: a sweep with live progress ---------------------------------------------------

function sweepBody() {
  const s = page.stability;
  const moments = s ? s.inertia.principal_moments_kg_m2 : ["ix", "iy", "iz"].map(numberOrNull);
  const pct = numberOrNull("sw-std");
  const tip = numberOrNull("sw-tipoff");
  const alpha = ["ax", "ay", "az"].map((id) => numberOrNull(id) ?? 0);
  const distributions = {};
  if (pct) ["x", "y", "z"].forEach((a, i) => (distributions[`inertia_${a}_kg_m2`] = { kind: "normal", mean: moments[i], std: (Math.abs(moments[i]) * pct) / 100 }));
  if (tip) ["x", "y", "z"].forEach((a, i) => (distributions[`alpha_${a}_deg`] = { kind: "uniform", low: alpha[i] - tip, high: alpha[i] + tip }));
  return {
    inertia_kg_m2: moments, orbit: orbitValue(), initial: { alpha_deg: alpha }, distributions,
    duration: { orbits: numberOrNull("sw-orbits") }, samples: numberOrNull("sw-samples"),
    runs: numberOrNull("sw-runs"), seed: numberOrNull("sw-seed"), threshold_deg: numberOrNull("sw-threshold"),
  };
}

function showProgress(job) {
  const f = job.progress ? job.progress.fraction : 0;
  $("sweep-progress").value = job.state === "done" ? 1 : f;
  $("sweep-percent").textContent = `${Math.round((job.state === "done" ? 1 : f) * 100)} % (${job.state}` +
    `${job.progress ? `, ${job.progress.runs_done} of ${job.progress.runs_total} runs` : ""})`;
}

async function runSweep() {
  clearErrors($("uncertainty-panel"));
  clearErrors($("design-form"));
  $("error").hidden = true;
  saveState();
  document.body.dataset.sweep = "running";
  $("sweep-run").disabled = true;
  $("sweep-results").hidden = true;
  try {
    const job = await apiJson("/v1/sweeps", { body: sweepBody(), what: "The sweep" });
    page.sweepId = job.id;
    showProgress(job);
    await followSweep(job.id);
  } catch (err) {
    showRefusal(err, [$("uncertainty-panel"), $("design-form")]);
    report([err]);
    document.body.dataset.sweep = "failed";
  } finally {
    $("sweep-run").disabled = false;
  }
}

async function followSweep(id) {
  for (;;) {
    const job = await apiJson(`/v1/sweeps/${id}`, { what: "The sweep's progress" });
    showProgress(job);
    if (job.state === "done") {
      await showSweep(job);
      document.body.dataset.sweep = "done";
      return;
    }
    if (!["queued", "running"].includes(job.state)) throw new Error(`The sweep ended ${job.state}: ${job.error || "no reason given"}`);
    await new Promise((resolve) => setTimeout(resolve, 400));
  }
}

async function sweepCsv(id) {
  return (await api(`/v1/sweeps/${id}/runs?format=csv`, { accept: "text/csv", what: "The sweep's runs" })).text();
}

function csvColumn(text, name) {
  const lines = text.trim().split("\n");
  const col = lines[0].split(",").indexOf(name);
  return lines.slice(1).map((l) => Number(l.split(",")[col])).filter(Number.isFinite);
}

function histogram(valuesDeg, thresholdDeg) {
  const W = 640, H = 220, L = 50, R = 12, T = 24, B = 36;
  const svg = svgEl("svg", { xmlns: SVGNS, width: W, height: H, viewBox: `0 0 ${W} ${H}`, "font-family": "sans-serif", "font-size": 11 });
  svg.appendChild(svgEl("rect", { x: 0, y: 0, width: W, height: H, fill: "#fff" }));
  svg.appendChild(svgEl("text", { x: L, y: 15, "font-weight": "bold", "font-size": 12 }, `Largest rotation from LVLH over each run (${valuesDeg.length} runs)`));
  const hi = Math.max(...valuesDeg, thresholdDeg || 0) * 1.05 || 1;
  const n = 20;
  const counts = new Array(n).fill(0);
  for (const v of valuesDeg) counts[Math.min(n - 1, Math.floor((v / hi) * n))] += 1;
  const cmax = Math.max(...counts, 1);
  const px = (x) => L + (x / hi) * (W - L - R);
  const py = (c) => T + (H - T - B) * (1 - c / cmax);
  counts.forEach((c, i) => svg.appendChild(svgEl("rect", { x: px((i * hi) / n) + 1, y: py(c), width: Math.max(1, px(hi / n) - L - 2), height: py(0) - py(c), fill: "#1f5fa8", "data-count": c })));
  for (const t of niceTicks(0, hi, 6)) {
    if (t > hi) continue;
    svg.appendChild(svgEl("text", { x: px(t), y: H - B + 14, "text-anchor": "middle" }, fmt(t, 4)));
  }
  for (const c of niceTicks(0, cmax, 3)) {
    if (c > cmax) continue;
    svg.appendChild(svgEl("text", { x: L - 4, y: py(c) + 4, "text-anchor": "end" }, String(c)));
  }
  svg.appendChild(svgEl("line", { x1: L, y1: py(0), x2: W - R, y2: py(0), stroke: "#666" }));
  if (thresholdDeg) {
    svg.appendChild(svgEl("line", { x1: px(thresholdDeg), y1: T, x2: px(thresholdDeg), y2: py(0), stroke: "#c62828", "stroke-dasharray": "5 3" }));
    svg.appendChild(svgEl("text", { x: px(thresholdDeg) + 4, y: T + 10, fill: "#c62828" }, `threshold ${fmt(thresholdDeg)}°`));
  }
  svg.appendChild(svgEl("text", { x: L + (W - L - R) / 2, y: H - 6, "text-anchor": "middle" }, "largest rotation (deg)"));
  return svg;
}

async function showSweep(job) {
  const s = job.summary;
  delete $("uncertainty-panel").dataset.stale; // these runs are of the sweep's own design
  lines($("uncertainty-message"), []);
  $("sweep-confidence").textContent = `${fmt(s.confidence * 100)} %`;
  rows($("sweep-outcomes"), Object.entries(s.outcomes), ([name, o]) => [
    name.replace(/_/g, " "), `${o.successes} of ${o.trials}`, fmt(o.estimate, 4), `[${fmt(o.lower, 4)}, ${fmt(o.upper, 4)}]`,
  ]);
  const angles = Object.entries(s.percentiles).filter(([name]) => name.endsWith("_rad"));
  rows($("sweep-percentiles"), angles, ([name, p]) => [name.replace(/_rad$/, "").replace(/_/g, " "),
    ...["p5", "p50", "p95", "p99"].map((k) => fmt(p[k] / DEG, 4))]);
  rows($("sweep-worst"), s.worst_runs, (w) => {
    const button = document.createElement("button");
    button.type = "button";
    button.className = "small replay";
    button.textContent = `Replay run ${w.run} in Motion`;
    button.addEventListener("click", () => replay(w));
    const i = w.rerun.inertia_kg_m2;
    return [String(w.run), (Array.isArray(i[0]) ? i.map((r, k) => r[k]) : i).map((x) => fmt(x, 4)).join(", "),
      w.rerun.initial.alpha_rad.map((x) => fmt(x / DEG, 3)).join(", "), fmt(w.metrics.max_rotation_rad / DEG, 4), button];
  });
  const runs = csvColumn(await sweepCsv(job.id), "max_rotation_rad").map((v) => v / DEG);
  $("sweep-histogram").replaceChildren(histogram(runs, job.spec.threshold_deg));
  $("sweep-results").hidden = false;
}

async function replay(worst) {
  clearErrors();
  const fresh = ticket("motion");
  clearMotion();
  document.body.dataset.state = "busy";
  try {
    const models = selectedModels().length ? selectedModels() : ["nonlinear"];
    await runMotion(models.map((model) => ({ ...worst.rerun, model })), `sweep run ${worst.run}`, fresh);
    $("motion-panel").scrollIntoView();
  } catch (err) {
    if (!(err instanceof StaleAnswer)) panelMessage("motion", (err.all || [err]).map((e) => e.message), "error");
    report(err.all || [err]);
  } finally {
    document.body.dataset.state = "done";
  }
}

async function listSweeps() {
  try {
    const list = await apiJson("/v1/sweeps?limit=1", { what: "The list of sweeps" });
    const last = list.sweeps.find((j) => j.state === "done");
    if (last && !page.sweepId) {
      page.sweepId = last.id;
      showProgress(last);
      await showSweep(last);
    }
  } catch (err) {
    /* no earlier sweep to show: the panel waits for one */
  }
}

// --- damper tuning, pointing budget, equilibria, eccentric orbit -----------------------------

async function tool(button, job) {
  clearErrors();
  document.body.dataset.tool = "busy";
  button.disabled = true;
  try {
    await job(designTicket()); // its answer is dropped if the design changes before it arrives
  } catch (err) {
    if (err instanceof StaleAnswer) return;
    showRefusal(err, [$("design-form")]);
    report([err]);
  } finally {
    button.disabled = false;
    document.body.dataset.tool = "done";
  }
}

async function runDamper(fresh) {
  const kind = $("damper-kind").value || "rate";
  const damper = kind === "spherical" ? { kind, inertia_kg_m2: numberOrNull("ds-inertia") }
    : { kind: "rate", coefficients_n_m_s: ["cx", "cy", "cz"].map((id) => numberOrNull(id) ?? 1) };
  const body = { ...designBody(), damper };
  if (wheelValue()) body.wheel_momentum_n_m_s = wheelValue();
  const d = await apiJson("/v1/design/damper", { body, what: "The damper tuning", fresh });
  $("damper-text").textContent = d.optimum
    ? `Best ${d.damper_kind} damper coefficient ${fmt(d.optimum.coefficient_n_m_s, 4)} N m s: slowest decay ` +
      `${fmt(d.optimum.slowest_decay_rate_1_s, 4)} 1/s, settling time ${fmt(d.optimum.settling_time_s, 4)} s ` +
      `(${fmt(d.optimum.settling_time_orbits, 3)} orbits)${d.optimum.at_range_edge ? ", at the edge of the range" : ""}.`
    : `No optimum: ${d.reason}`;
  $("damper-out").hidden = false;
  const r = await api("/v1/design/damper", { body: { ...body, format: "svg" }, accept: "image/svg+xml", what: "The damper curve", fresh });
  await blobInto($("damper-curve"), r, "damper", fresh);
}

async function runBudget(fresh) {
  const disturbances = disturbancesValue();
  if (!disturbances.length) {
    throw new ApiError("The pointing budget needs a disturbance: fill in a torque, a harmonic, a density or a dipole.", 422,
      [{ field: "disturbances", message: "fill in a disturbance: a torque, a harmonic, the aerodynamic density or a magnetic dipole (Wheel, damper and disturbances)" }]);
  }
  $("options").open = true;
  const body = withOptions({ ...designBody() }, "PointingBudgetRequest"); // the wheel and either damper too
  const b = await apiJson("/v1/pointing-budget", { body, what: "The pointing budget", fresh });
  $("budget-text").textContent = b.total.bounded
    ? `Largest pointing error ${fmt(b.total.max_angle_deg, 4)} deg (peaks x, y, z: ${b.total.peak_deg.map((x) => fmt(x, 3)).join(", ")} deg).`
    : `Unbounded: ${b.total.reason}`;
  $("budget-out").hidden = false;
  const r = await api("/v1/plots/pointing-budget", { body: { ...body, format: "svg" }, accept: "image/svg+xml", what: "The pointing budget chart", fresh });
  await blobInto($("budget-chart"), r, "budget", fresh);
}

async function runEquilibria(fresh) {
  const body = designBody();
  if (wheelValue()) body.wheel_momentum_n_m_s = wheelValue();
  if (damperValue()) body.damper = damperValue();
  const q = await apiJson("/v1/equilibria", { body, what: "The equilibria", fresh });
  const stable = q.equilibria.filter((e) => e.verdict === "stable").length;
  $("equilibria-text").textContent = `${q.count} relative equilibria (${stable} stable)${q.complete ? "" : ", the search may have missed some"}.`;
  rows($("equilibria"), q.equilibria, (e) => [String(q.equilibria.indexOf(e) + 1), e.euler_123_deg.map((x) => fmt(x, 4)).join(", "),
    e.verdict, e.nominal ? "yes" : ""]);
  $("equilibria-out").hidden = false;
}

async function runEccentric(fresh) {
  const body = designBody();
  const orbit = body.orbit;
  let text = "";
  if (orbit.eccentricity) {
    const p = await apiJson("/v1/eccentric/pitch-libration", { body, what: "The eccentric pitch libration", fresh });
    text = p.found
      ? `Kz = ${fmt(p.kz, 4)}, e = ${fmt(p.orbit.eccentricity, 3)}: periodic pitch libration of amplitude ` +
        `${fmt(p.amplitude_rad / DEG, 4)} deg, ${p.stable ? "stable" : "unstable"}.`
      : `Kz = ${fmt(p.kz, 4)}, e = ${fmt(p.orbit.eccentricity, 3)}: no periodic pitch libration on the branch (${p.branch}).`;
  } else {
    text = "Circular orbit: give an eccentricity in Design for the forced pitch libration; the chart shows where it is stable.";
  }
  $("eccentric-text").textContent = text;
  $("eccentric-out").hidden = false;
  const chart = { kz: { min: -1, max: 1, num: 41 }, eccentricity: { min: 0, max: 0.5, num: 11 }, format: "svg" };
  const r = await api("/v1/eccentric/stability-chart", { body: chart, accept: "image/svg+xml", what: "The e-Kz chart", fresh });
  await blobInto($("eccentric-chart"), r, "eccentric", fresh);
}

// --- the form: inertia modes, parts, presets, state in the URL -------------------------------

const PART_SIZES = { point: null, box: "size a, b, c", cylinder: "radius, length", rod: "length" };
const PART_DEFAULTS = { point: ["5", "3, 0, 0", ""], box: ["100", "0, 0, 0", "1, 1.2, 1.4"], cylinder: ["10", "0, 0, 0", "0.3, 1"], rod: ["2", "1.5, 0, 0", "2"] };

function addPart(kind, values = PART_DEFAULTS[kind], name = "") {
  const tr = document.createElement("tr");
  tr.dataset.kind = kind;
  if (name) tr.dataset.name = name;
  const i = partRows().length;
  tr.dataset.field = `mass_model.parts[${i}] parts[${i}]`;
  cell(tr, name ? `${kind} (${name})` : kind);
  const input = (cls, value, label) => {
    const el = document.createElement("input");
    el.type = "text";
    el.className = cls;
    el.value = value;
    el.setAttribute("aria-label", `part ${i + 1} ${label}`);
    el.addEventListener("change", saveState);
    tr.appendChild(document.createElement("td")).appendChild(el);
  };
  input("p-mass", values[0], "mass (kg)");
  input("p-pos", values[1], "position (m)");
  if (PART_SIZES[kind]) input("p-size", values[2], PART_SIZES[kind]);
  else cell(tr, "");
  const remove = document.createElement("button");
  remove.type = "button";
  remove.className = "small remove";
  remove.textContent = "×";
  remove.setAttribute("aria-label", `remove part ${i + 1}`);
  remove.addEventListener("click", () => {
    tr.remove();
    partRows().forEach((r, k) => (r.dataset.field = `mass_model.parts[${k}] parts[${k}]`));
    saveState();
    designChanged();
  });
  tr.appendChild(document.createElement("td")).appendChild(remove);
  $("parts").tBodies[0].appendChild(tr);
}

function partsState() {
  return JSON.stringify(partRows().map((tr) => [tr.dataset.kind, ...[".p-mass", ".p-pos", ".p-size"].map((c) => {
    const el = tr.querySelector(c);
    return el ? el.value : "";
  }), tr.dataset.name || "", tr.dataset.dcm || ""]));
}

function setParts(list) {
  $("parts").tBodies[0].replaceChildren();
  for (const [kind, mass, pos, size, name, dcm] of list) {
    if (!(kind in PART_SIZES)) continue;
    addPart(kind, [mass, pos, size], name);
    if (dcm) partRows()[partRows().length - 1].dataset.dcm = dcm;
  }
}

async function sizeBoom() {
  const button = $("boom-run");
  await tool(button, async () => {
    const body = {
      bus_mass_kg: numberOrNull("boom-bus-mass"), bus_size_m: listOf($("boom-bus-size").value),
      boom_mass_per_length_kg_m: numberOrNull("boom-rho"), tip_mass_kg: numberOrNull("boom-tip"),
      boom_axis: $("boom-axis").value, orbit: orbitValue(),
    };
    body[$("boom-target").value] = numberOrNull("boom-value");
    const b = await apiJson("/v1/design/boom-length", { body, what: "The boom-length helper" });
    $("boom-result").textContent = `Boom ${fmt(b.boom_length_m, 5)} m: moments ${b.moments_kg_m2.map((x) => fmt(x, 4)).join(", ")} ` +
      `kg m², ${b.verdict}, pitch period ${fmt(b.pitch_period_s, 5)} s.`;
    page.boom = b.mass_model.parts;
    $("boom-use").hidden = false;
  });
}

function useBoom() {
  const join = (v) => (v ? v.map((x) => fmt(x, 8)).join(", ") : "");
  setParts(page.boom.map((p) => [p.kind, String(p.mass_kg), join(p.position_m),
    p.kind === "box" ? join(p.size_m) : p.kind === "rod" ? fmt(p.length_m, 8) : p.kind === "cylinder" ? join([p.radius_m, p.length_m]) : "", p.name || ""]));
  // the boom lies along its axis: keep that as the rod's orientation
  partRows().forEach((tr, k) => {
    const dcm = page.boom[k].dcm_part_from_structure;
    if (dcm) tr.dataset.dcm = JSON.stringify(dcm);
  });
  analyse();
}

function mirrorTensor() {
  for (const [lower, upper] of [["j10", "j01"], ["j20", "j02"], ["j21", "j12"]]) $(lower).value = $(upper).value;
}

function showModes() {
  const mode = inertiaMode();
  $("principal-inputs").hidden = mode !== "principal";
  $("tensor-inputs").hidden = mode !== "tensor";
  $("parts-inputs").hidden = mode !== "parts";
  if (mode === "parts" && !partRows().length) ["box", "point"].forEach((k) => addPart(k));
  const kind = $("damper-kind").value;
  $("damper-rate").hidden = kind !== "rate";
  $("damper-spherical").hidden = kind !== "spherical";
  const by = $("orbit-by").value;
  const eccentric = Number($("ecc").value) > 0;
  $("orbit-value-label").textContent = { altitude_km: eccentric ? "Perigee altitude (km)" : "Altitude (km)", radius_km: "Radius (km)", period_s: "Period (s)" }[by];
}

function applyPreset(key) {
  const preset = page.presets[key];
  if (!preset) return;
  $("mode-principal").checked = true;
  ["ix", "iy", "iz"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j00", "j11", "j22"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j01", "j02", "j12"].forEach((id) => ($(id).value = "0"));
  mirrorTensor();
  $("label").value = preset.label;
  showModes();
}

function saveState() {
  const q = new URLSearchParams();
  q.set("mode", inertiaMode());
  for (const el of document.querySelectorAll("[data-keep]")) {
    const v = el.type === "checkbox" ? (el.checked ? "1" : "0") : el.value;
    q.set(el.dataset.keep, v);
  }
  if (inertiaMode() === "parts") q.set("parts", partsState());
  history.replaceState(null, "", `${location.pathname}?${q.toString()}${location.hash}`);
}

function loadState() {
  const q = new URLSearchParams(location.search);
  if (!q.has("mode")) return false;
  for (const el of document.querySelectorAll("[data-keep]")) {
    if (!q.has(el.dataset.keep)) continue;
    const v = q.get(el.dataset.keep);
    if (el.type === "checkbox") el.checked = v === "1";
    else if (el.tagName === "SELECT" && ![...el.options].some((o) => o.value === v)) el.appendChild(new Option(v, v)).selected = true;
    else el.value = v;
  }
  const mode = $(`mode-${q.get("mode")}`);
  if (mode) mode.checked = true;
  if (q.has("parts")) {
    try {
      setParts(JSON.parse(q.get("parts")));
    } catch (e) {
      /* a damaged link: keep the default parts */
    }
  }
  mirrorTensor();
  return true;
}

async function loadDescriptions() {
  // the worked examples, the served spec (which optional fields exist) and the central bodies
  const [presets, spec] = await Promise.all([
    fetch("/static/presets.json").then((r) => r.json()).catch(() => ({})),
    fetch("/openapi.json").then((r) => r.json()).catch(() => null),
  ]);
  page.presets = presets;
  page.spec = spec;
  for (const [key, p] of Object.entries(presets)) $("preset").appendChild(new Option(p.label, key));
  await loadInfo();
}

async function loadInfo() {
  try {
    page.info = await apiJson("/v1/info", { what: "The server's description" });
    const current = $("body").value;
    $("body").replaceChildren(...Object.keys(page.info.bodies).map((b) => new Option(b, b)));
    $("body").value = page.info.bodies[current] ? current : page.info.default_body;
  } catch (err) {
    page.info = null; // with keys on and none given yet: Earth only until the key is in
  }
}

document.addEventListener("DOMContentLoaded", async () => {
  document.body.dataset.state = "loading";
  const stored = sessionStorage.getItem(KEY_STORE);
  if (stored) $("api-key").value = stored;
  $("api-key").addEventListener("change", () => {
    sessionStorage.setItem(KEY_STORE, $("api-key").value.trim());
    if (!page.info) loadInfo(); // the central bodies, once the key is in
  });
  $("design-form").addEventListener("submit", analyse);
  $("design-form").addEventListener("input", designChanged);
  $("design-form").addEventListener("change", designChanged);
  document.addEventListener("change", (event) => {
    if (event.target.dataset && event.target.dataset.keep) saveState(); // the link follows every edit
  });
  for (const id of ["mode-principal", "mode-tensor", "mode-parts", "damper-kind", "orbit-by", "ecc"]) $(id).addEventListener("change", showModes);
  $("preset").addEventListener("change", () => {
    applyPreset($("preset").value);
    analyse();
  });
  for (const id of ["j01", "j02", "j12"]) $(id).addEventListener("input", mirrorTensor);
  for (const b of document.querySelectorAll("[data-add-part]")) b.addEventListener("click", () => {
    addPart(b.dataset.addPart);
    saveState();
    designChanged();
  });
  $("boom-run").addEventListener("click", sizeBoom);
  $("boom-use").addEventListener("click", useBoom);
  $("download-csv").addEventListener("click", downloadCsv);
  $("download-png").addEventListener("click", downloadPng);
  $("diagram-png").addEventListener("click", downloadDiagramPng);
  $("download-server-png").addEventListener("click", downloadServerPng);
  $("sweep-run").addEventListener("click", runSweep);
  $("sweep-csv").addEventListener("click", async () => {
    try {
      save(new Blob([await sweepCsv(page.sweepId)], { type: "text/csv" }), `sweep-${page.sweepId}-runs.csv`);
    } catch (err) {
      report([err]);
    }
  });
  $("damper-run").addEventListener("click", () => tool($("damper-run"), runDamper));
  $("budget-run").addEventListener("click", () => tool($("budget-run"), runBudget));
  $("equilibria-run").addEventListener("click", () => tool($("equilibria-run"), runEquilibria));
  $("eccentric-run").addEventListener("click", () => tool($("eccentric-run"), runEccentric));
  await loadDescriptions();
  const fromLink = loadState();
  if (!fromLink) {
    const first = Object.keys(page.presets)[0];
    if (first) {
      $("preset").value = first;
      applyPreset(first);
    }
  }
  showModes();
  await analyse(); // opens on a worked example (or the linked design): results without pressing anything
  listSweeps();
});
