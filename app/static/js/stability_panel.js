import { page } from "./state.js";
import { $, DEG, fmt, rows, lines, orbitText } from "./dom.js";
import { api, apiJson, blobInto, save } from "./api.js";
import { report, panelMessage } from "./messages.js";
import { partsValue, withOptions } from "./design.js";

// --- Stability ---------------------------------------------------------------------------------

export function verdictClass(verdict) {
  return `verdict verdict-${verdict}`;
}

export function showStability(s) {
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

export function showDamped(s) {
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

export function diagramUrl(s, label, format) {
  const q = new URLSearchParams({ kx: String(s.k.kx), ky: String(s.k.ky) });
  if (s.wheel_parameter) q.append("wheel_parameter", String(s.wheel_parameter)); // the regions a pitch wheel moves
  if (label) q.append("label", label);
  q.append("format", format);
  return `/v1/plots/stability-diagram?${q.toString()}`;
}

export async function showDiagram(s, label, fresh) {
  const url = diagramUrl(s, label, "svg");
  const r = await api(url, { accept: "image/svg+xml", what: "The stability diagram", fresh });
  const shown = blobInto($("diagram"), r, "diagram", fresh);
  $("diagram-figure").hidden = false;
  $("diagram-svg").href = await shown;
  $("diagram-png").dataset.url = diagramUrl(s, label, "png"); // drawn only when asked for
}

export async function downloadDiagramPng(event) {
  event.preventDefault();
  try {
    const r = await api(event.currentTarget.dataset.url, { accept: "image/png", what: "The stability diagram (PNG)" });
    save(await r.blob(), "stability-diagram.png");
  } catch (err) {
    report([err]);
  }
}

export async function showOrientations(body, fresh) {
  const o = await apiJson("/v1/orientations", { body, what: "The orientation ranking", fresh });
  rows($("orientations"), o.options.slice(0, 6), (x) => [
    String(x.rank), x.description, x.verdict, x.region.id === null ? x.region.name : `${x.region.id}: ${x.region.name}`,
    `${fmt(x.k.kx, 3)}, ${fmt(x.k.ky, 3)}`,
  ]);
}

export async function showRobustness(body, fresh) {
  const r = await apiJson("/v1/robustness", { body, what: "The robustness margins", fresh });
  const t = r.inertia_tolerance;
  $("rob-eps").textContent = t ? `${fmt(t.eps_percent, 4)} % on each moment keeps the verdict (limited by ${t.limited_by})` : "–";
  const k = r.k_plane_margins;
  $("rob-distance").textContent = k ? `${fmt(k.distance, 4)} to ${k.nearest_boundary} (signed ${fmt(k.signed_margin, 4)})` : "–";
  $("rob-worst").textContent = t && t.worst_case
    ? `${t.worst_case.moments_kg_m2.map((x) => fmt(x, 4)).join(", ")} kg m²: ${t.worst_case.verdict}` : "–";
}

export async function showLinearModel(body, fresh) {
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

export async function showMassProperties(fresh) {
  const mp = await apiJson("/v1/mass-properties", { body: { parts: partsValue() }, what: "The mass model", fresh });
  $("inertia-result").textContent = `mass ${fmt(mp.total_mass_kg)} kg, centre of mass ` +
    `(${mp.center_of_mass_m.map((x) => fmt(x, 4)).join(", ")}) m, principal moments ` +
    `${mp.principal_moments_kg_m2.map((x) => fmt(x)).join(", ")} kg m²`;
}

export async function showEccentricStability(body, fresh) {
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

export function clearStability() {
  page.stability = null;
  for (const id of ["summary", "eccentric-summary", "diagram-figure"]) $(id).hidden = true;
  delete $("stability-panel").dataset.stale;
  lines($("stability-message"), []);
}
