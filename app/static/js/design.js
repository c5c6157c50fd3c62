import { page } from "./state.js";
import { $, numberOrNull, filled, listOf } from "./dom.js";
import { specHas } from "./api.js";

// --- the design as request bodies ------------------------------------------------------------

export function inertiaMode() {
  return document.querySelector('input[name="inertia-mode"]:checked').value;
}

export function partRows() {
  return [...$("parts").tBodies[0].rows].filter((tr) => !tr.classList.contains("field-error-row"));
}

export function partsValue() {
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

export function designBody() {
  // the inertia (moments, tensor or mass model) and the orbit: the part every endpoint shares
  const mode = inertiaMode();
  if (mode === "parts") return { mass_model: { parts: partsValue() }, orbit: orbitValue() };
  if (mode === "tensor") {
    const j = (r, c) => numberOrNull(`j${Math.min(r, c)}${Math.max(r, c)}`);
    return { inertia_kg_m2: [0, 1, 2].map((r) => [0, 1, 2].map((c) => j(r, c))), orbit: orbitValue() };
  }
  return { inertia_kg_m2: ["ix", "iy", "iz"].map(numberOrNull), orbit: orbitValue() };
}

export function orbitValue() {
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

export function wheelValue() {
  return filled(["hx", "hy", "hz"]) ? ["hx", "hy", "hz"].map((id) => numberOrNull(id) ?? 0) : null;
}

export function damperValue() {
  const kind = $("damper-kind").value;
  if (kind === "rate") return { kind, coefficients_n_m_s: ["cx", "cy", "cz"].map((id) => numberOrNull(id) ?? 0) };
  if (kind === "spherical") return { kind, inertia_kg_m2: numberOrNull("ds-inertia"), coefficient_n_m_s: numberOrNull("ds-coef") };
  return null;
}

export function vector(ids) {
  return ids.map((id) => numberOrNull(id) ?? 0); // an empty component is 0
}

export const DISTURBANCES = [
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

export function disturbancesValue() {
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

export function withOptions(body, schema) {
  // wheel, damper and disturbances go only where the served spec lists them, and only when filled
  const wheel = wheelValue();
  const damper = damperValue();
  const disturbances = disturbancesValue();
  if (wheel && specHas(schema, "wheel_momentum_n_m_s")) body.wheel_momentum_n_m_s = wheel;
  if (damper && specHas(schema, "damper")) body.damper = damper;
  if (disturbances.length && specHas(schema, "disturbances")) body.disturbances = disturbances;
  return body;
}

export function simulateBody(model) {
  return withOptions({
    ...designBody(),
    initial: { alpha_deg: ["ax", "ay", "az"].map(numberOrNull) },
    duration: { orbits: numberOrNull("orbits") },
    samples: numberOrNull("samples"),
    model,
  }, "SimulateRequest");
}

export function selectedModels() {
  const models = [];
  if ($("model-nonlinear").checked) models.push("nonlinear");
  if ($("model-linear").checked) models.push("linear");
  return models;
}
