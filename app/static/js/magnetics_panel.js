import { $, fmt, listOf, numberOrNull, lines } from "./dom.js";
import { api, apiJson, blobInto, requirePath, specHas } from "./api.js";
import { simulateBody } from "./design.js";
import { panelMessage } from "./messages.js";

// --- Magnetics: a rod's hysteresis loop, and settling with a magnet and rods ---------------

export const LOOP = "/v1/magnetics/hysteresis-loop";
export const LOOP_PICTURE = "/v1/plots/hysteresis-loop";
const AXES = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };

export function rodValue(form) {
  // the rod's apparent loop (A/m, T) as the API names it
  return { coercivity_a_m: form.coercivity_a_m, remanence_t: form.remanence_t, saturation_t: form.saturation_t };
}

export function loopBody(form) {
  const body = { rod: rodValue(form), h_max_a_m: form.h_max_a_m, samples: 2001 };
  if (form.volume_m3 !== null && form.volume_m3 !== undefined) body.volume_m3 = form.volume_m3;
  return body;
}

export function magneticsValue(form) {
  // the `magnetics` block of /v1/simulate: the field along the orbit, the magnet, one rod per axis ticked
  const block = { field: form.field, inclination_deg: form.inclination_deg, magnet_a_m2: form.magnet_a_m2,
    rods: form.rod_axes.map((a) => ({ axis: AXES[a], volume_m3: form.volume_m3, ...rodValue(form) })) };
  if (form.field === "igrf") block.epoch = form.epoch;
  return block;
}

export function settlingText(settling) {
  // the API's settling answer in words: when the magnet's axis stayed within the angle of the field line
  if (!settling) return "The answer has no settling time.";
  const where = settling.reference === "lvlh" ? "of LVLH" : "of the field line";
  if (!settling.settled) {
    return `Not settled within ${fmt(settling.angle_deg)}° ${where} by the end of the history` +
      (settling.final_angle_deg === null || settling.final_angle_deg === undefined ? "." : ` (last angle ${fmt(settling.final_angle_deg, 4)}°).`);
  }
  return `Settled within ${fmt(settling.angle_deg)}° ${where} after ${fmt(settling.settling_time_days, 4)} days ` +
    `(${fmt(settling.settling_time_s, 5)} s, ${fmt(settling.settling_time_orbits, 4)} orbits)` +
    (settling.final_angle_deg === null || settling.final_angle_deg === undefined ? "." : `; last angle ${fmt(settling.final_angle_deg, 4)}°.`);
}

function magneticsForm() {
  return {
    coercivity_a_m: numberOrNull("mg-hc"), remanence_t: numberOrNull("mg-br"), saturation_t: numberOrNull("mg-bs"),
    h_max_a_m: numberOrNull("mg-hmax"), volume_m3: numberOrNull("mg-volume"),
    field: $("mg-field").value, inclination_deg: numberOrNull("mg-inc"), epoch: $("mg-epoch").value.trim(),
    magnet_a_m2: listOf($("mg-magnet").value), rod_axes: ["x", "y", "z"].filter((a) => $(`mg-rod-${a}`).checked),
  };
}

async function unavailable(job) {
  // a 404 (an operation or a field this server does not have yet) is the panel's message, not an error
  try {
    lines($("magnetics-message"), []);
    await job();
  } catch (err) {
    if (err.status !== 404) throw err;
    panelMessage("magnetics", err.message);
  }
}

export function runLoop(fresh) {
  return unavailable(async () => {
    requirePath("The hysteresis loop", LOOP);
    const body = loopBody(magneticsForm());
    const loop = await apiJson(LOOP, { body, what: "The hysteresis loop", fresh });
    $("loop-text").textContent = `Apparent loop Hc ${fmt(loop.coercivity_a_m, 4)} A/m, Br ${fmt(loop.remanence_t, 4)} T, ` +
      `Bs ${fmt(loop.saturation_t, 4)} T: ${fmt(loop.loop_area_j_m3, 4)} J/m³ per cycle` +
      (loop.loop_energy_j === null || loop.loop_energy_j === undefined ? "." : ` (${fmt(loop.loop_energy_j, 4)} J for the rod).`);
    $("loop-out").hidden = false;
    requirePath("The hysteresis loop picture", LOOP_PICTURE);
    const r = await api(LOOP_PICTURE, { body: { ...body, format: "svg" }, accept: "image/svg+xml", what: "The hysteresis loop picture", fresh });
    await blobInto($("loop-chart"), r, "loop", fresh);
  });
}

export function runSettling(fresh) {
  return unavailable(async () => {
    if (!specHas("SimulateRequest", "magnetics")) {
      const err = new Error("The settling: this server's /v1/simulate takes no magnetics yet (its spec has no magnetics " +
        "field; HTTP 404 for the feature); the panel works once the server offers it.");
      err.status = 404;
      throw err;
    }
    const form = magneticsForm();
    const body = simulateBody("nonlinear");
    body.duration = { orbits: numberOrNull("mg-orbits") };
    body.samples = numberOrNull("mg-samples");
    body.magnetics = magneticsValue(form);
    if (specHas("SimulateRequest", "settling")) body.settling = { reference: "field", angle_deg: numberOrNull("mg-settle") };
    const h = await apiJson("/v1/simulate", { body, what: "The magnetic settling simulation", fresh });
    $("settling-text").textContent = `${settlingText(h.settling)} ${h.message || ""}`.trim();
    $("settling-out").hidden = false;
    const picture = { ...body, format: "svg" };
    if (!specHas("TimeHistoryPlotRequest", "settling")) delete picture.settling;
    const r = await api("/v1/plots/time-history", { body: picture, accept: "image/svg+xml", what: "The settling history picture", fresh });
    await blobInto($("settling-chart"), r, "settling", fresh);
  });
}
