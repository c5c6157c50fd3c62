import { designTicket } from "./state.js";
import { $, DEG, numberOrNull, fmt, rows } from "./dom.js";
import { StaleAnswer, api, apiJson, blobInto } from "./api.js";
import { clearErrors, showRefusal, report } from "./messages.js";
import { designBody, wheelValue, damperValue } from "./design.js";

// --- damper tuning, equilibria, eccentric orbit (each a tool of the design) ------------------

export async function tool(button, job, scopes = [$("design-form")]) {
  // scopes: where the refusals of this tool's fields are shown (its own panel, then the design form)
  clearErrors();
  document.body.dataset.tool = "busy";
  button.disabled = true;
  try {
    await job(designTicket()); // its answer is dropped if the design changes before it arrives
  } catch (err) {
    if (err instanceof StaleAnswer) return;
    showRefusal(err, scopes);
    report([err]);
  } finally {
    button.disabled = false;
    document.body.dataset.tool = "done";
  }
}

export async function runDamper(fresh) {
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
  const r = await api("/v1/plots/damper-curve", { body: { ...body, format: "svg" }, accept: "image/svg+xml", what: "The damper curve", fresh });
  await blobInto($("damper-curve"), r, "damper", fresh);
}

export async function runEquilibria(fresh) {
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

export async function runEccentric(fresh) {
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
  const r = await api("/v1/plots/eccentric-stability-chart", { body: chart, accept: "image/svg+xml", what: "The e-Kz chart", fresh });
  await blobInto($("eccentric-chart"), r, "eccentric", fresh);
}
