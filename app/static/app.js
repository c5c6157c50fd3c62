// gg-attitude dashboard: plain JavaScript, calls only this server's API (relative URLs).
"use strict";

const PRESETS = {
  lagrange: { label: "Lagrange", moments: [100, 200, 250] },
  debra: { label: "DeBra-Delp", moments: [100, 190, 95] },
  pitch: { label: "pitch unstable", moments: [200, 100, 250] },
};

const $ = (id) => document.getElementById(id);
let historyUrl = null; // blob URL of the current time-history picture
let diagramBlobUrl = null; // and of the diagram

function numberOrNull(id) {
  const text = $(id).value.trim();
  if (text === "") return null; // the API says what is missing
  const x = Number(text);
  return Number.isFinite(x) ? x : text; // a non-number goes as text: the API names it
}

function inertiaValue() {
  if ($("mode-tensor").checked) {
    const j = (r, c) => numberOrNull(`j${Math.min(r, c)}${Math.max(r, c)}`);
    return [0, 1, 2].map((r) => [0, 1, 2].map((c) => j(r, c)));
  }
  return ["ix", "iy", "iz"].map(numberOrNull);
}

function orbitValue() {
  return { altitude_km: numberOrNull("altitude") };
}

function selectedModels() {
  const models = [];
  if ($("model-nonlinear").checked) models.push("nonlinear");
  if ($("model-linear").checked) models.push("linear");
  return models;
}

function fmt(x, digits = 5) {
  if (x === null || x === undefined) return "–";
  if (x === 0) return "0";
  const a = Math.abs(x);
  return a >= 1e-3 && a < 1e6 ? Number(x.toPrecision(digits)).toString() : x.toExponential(digits - 1);
}

function showError(message) {
  const box = $("error");
  box.textContent = message;
  box.hidden = false;
}

function clearError() {
  $("error").textContent = "";
  $("error").hidden = true;
}

function headers(accept, json = false) {
  const h = { Accept: accept };
  if (json) h["Content-Type"] = "application/json";
  const key = $("api-key").value.trim();
  if (key) h["X-API-Key"] = key; // only when the server has GG_API_KEYS set
  return h;
}

async function apiError(response, what) {
  // the API's error body: {"detail": "...", "errors": [{"field", "message"}]}
  let detail = `${response.status} ${response.statusText}`;
  try {
    const body = await response.json();
    if (body && body.detail) detail = body.detail;
  } catch (e) {
    /* not JSON: keep the status line */
  }
  const s = response.status;
  if (s === 401) return `${what}: the server needs an API key (HTTP 401; fill in Server access): ${detail}`;
  if (s === 503) return `${what}: the server is busy (HTTP 503), try again in a moment: ${detail}`;
  if (s === 422 || s === 413) return `${what} refused the input (HTTP ${s}): ${detail}`;
  return `${what} failed (HTTP ${s}): ${detail}`;
}

function verdictClass(verdict) {
  return `verdict verdict-${verdict}`;
}

function showStability(s) {
  $("verdict").textContent = s.verdict;
  $("verdict").className = verdictClass(s.verdict);
  const region = s.region.id === null ? s.region.name : `${s.region.id}: ${s.region.name}`;
  $("region").textContent = region + (s.region.boundaries.length ? ` (on ${s.region.boundaries.join(", ")})` : "");
  for (const [id, v] of [["verdict-pitch", s.mode_verdicts.pitch], ["verdict-roll-yaw", s.mode_verdicts.roll_yaw]]) {
    $(id).textContent = v;
    $(id).className = verdictClass(v);
  }
  $("k-values").textContent = `${fmt(s.k.kx)}, ${fmt(s.k.ky)}, ${fmt(s.k.kz)}`;
  $("mean-motion").textContent = `${fmt(s.mean_motion_rad_s)} rad/s (orbit period ${fmt(s.orbit.period_s)} s)`;
  $("failed").textContent = s.failed_conditions.length
    ? s.conditions.filter((c) => !c.satisfied).map((c) => `${c.name} (${c.expression})`).join("; ")
    : "none";
  const rows = s.modes.map((m) => {
    const tr = document.createElement("tr");
    const orbits = m.period_s === null ? null : m.period_s / s.orbit.period_s;
    for (const text of [m.name, fmt(m.frequency_rad_s), fmt(m.period_s), fmt(orbits, 4), fmt(m.growth_rate_1_s)]) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.appendChild(td);
    }
    return tr;
  });
  $("modes").tBodies[0].replaceChildren(...rows);
  const eig = s.eigenvalues.map((z) => {
    const li = document.createElement("li");
    const sign = z.im < 0 ? "−" : "+";
    li.textContent = `${fmt(z.re)} ${sign} ${fmt(Math.abs(z.im))} i`;
    return li;
  });
  $("eigenvalues").replaceChildren(...eig);
  $("summary").hidden = false;
}

function diagramUrl(s, label, format) {
  const q = new URLSearchParams();
  q.append("kx", String(s.k.kx));
  q.append("ky", String(s.k.ky));
  if (label) q.append("label", label);
  q.append("format", format);
  return `/v1/plots/stability-diagram?${q.toString()}`;
}

function loadImage(img, src) {
  // resolves when the picture is shown (the test waits for data-loaded)
  return new Promise((resolve, reject) => {
    img.removeAttribute("data-loaded");
    img.onload = () => {
      img.setAttribute("data-loaded", "true");
      resolve();
    };
    img.onerror = () => reject(new Error(`the picture ${img.id} could not be shown`));
    img.src = src;
  });
}

async function showDiagram(s, label) {
  // a GET URL: the picture can be linked or bookmarked as it is
  const url = diagramUrl(s, label, "svg");
  const check = await fetch(url, { headers: headers("image/svg+xml") });
  if (!check.ok) throw new Error(await apiError(check, "The stability diagram"));
  if (diagramBlobUrl) URL.revokeObjectURL(diagramBlobUrl);
  diagramBlobUrl = URL.createObjectURL(await check.blob());
  $("diagram-figure").hidden = false;
  await loadImage($("diagram"), diagramBlobUrl);
  $("diagram-svg").href = url;
  $("diagram-png").href = diagramUrl(s, label, "png");
}

async function showTimeHistory(inertia, models) {
  const body = {
    inertia_kg_m2: inertia,
    orbit: orbitValue(),
    initial: { alpha_deg: ["ax", "ay", "az"].map(numberOrNull) },
    duration: { orbits: numberOrNull("orbits") },
    samples: numberOrNull("samples"),
    models,
  };
  const r = await fetch("/v1/plots/time-history", {
    method: "POST",
    headers: headers("image/svg+xml", true),
    body: JSON.stringify(body),
  });
  if (!r.ok) throw new Error(await apiError(r, "The time history"));
  if (historyUrl) URL.revokeObjectURL(historyUrl);
  historyUrl = URL.createObjectURL(await r.blob());
  $("history-figure").hidden = false;
  await loadImage($("time-history"), historyUrl);
  if (r.headers.get("X-Integrator-Success") === "false") {
    throw new Error("The nonlinear integrator stopped early: the time history ends where it stopped.");
  }
}

async function analyse(event) {
  event.preventDefault();
  clearError();
  const button = $("analyse");
  button.disabled = true;
  $("status").textContent = "Working…";
  document.body.dataset.state = "busy";
  try {
    const inertia = inertiaValue();
    const label = $("label").value.trim();
    const r = await fetch("/v1/stability", {
      method: "POST",
      headers: headers("application/json", true),
      body: JSON.stringify({ inertia_kg_m2: inertia, orbit: orbitValue() }),
    });
    if (!r.ok) {
      $("summary").hidden = true;
      $("diagram-figure").hidden = true;
      $("history-figure").hidden = true;
      throw new Error(await apiError(r, "The stability analysis"));
    }
    const s = await r.json();
    showStability(s);
    const models = selectedModels();
    const jobs = [showDiagram(s, label)];
    if (models.length) jobs.push(showTimeHistory(inertia, models));
    else $("history-figure").hidden = true;
    const results = await Promise.allSettled(jobs);
    const failed = results.filter((x) => x.status === "rejected").map((x) => x.reason.message);
    if (failed.length) throw new Error(failed.join(" "));
    $("status").textContent = "Done.";
  } catch (err) {
    showError(err instanceof TypeError ? `Could not reach the server: ${err.message}` : err.message);
    $("status").textContent = "";
  } finally {
    button.disabled = false;
    document.body.dataset.state = "done";
  }
}

function mirrorTensor() {
  for (const [lower, upper] of [["j10", "j01"], ["j20", "j02"], ["j21", "j12"]]) {
    $(lower).value = $(upper).value;
  }
}

function showInertiaMode() {
  const tensor = $("mode-tensor").checked;
  $("tensor-inputs").hidden = !tensor;
  $("principal-inputs").hidden = tensor;
}

function applyPreset() {
  const preset = PRESETS[$("preset").value];
  if (!preset) return;
  $("mode-principal").checked = true;
  showInertiaMode();
  ["ix", "iy", "iz"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j00", "j11", "j22"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j01", "j02", "j12"].forEach((id) => ($(id).value = "0"));
  mirrorTensor();
  $("label").value = preset.label;
}

document.addEventListener("DOMContentLoaded", () => {
  $("design-form").addEventListener("submit", analyse);
  $("mode-principal").addEventListener("change", showInertiaMode);
  $("mode-tensor").addEventListener("change", showInertiaMode);
  $("preset").addEventListener("change", applyPreset);
  for (const id of ["j01", "j02", "j12"]) $(id).addEventListener("input", mirrorTensor);
  showInertiaMode();
  document.body.dataset.state = "ready";
});
