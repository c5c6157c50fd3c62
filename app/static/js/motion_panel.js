import { page } from "./state.js";
import { $, fmt, lines, orbitText, rows } from "./dom.js";
import { checkFresh, api, apiJson, blobInto, save } from "./api.js";
import { showRefusal, report, panelMessage } from "./messages.js";

// --- Motion: the server's time-history picture of the models the API accepts ---------------

const PEAKS = [
  // [checkbox, quantity, series column of axis a, unit, scale from SI to the unit shown]
  ["show-rates", "rate ω", (a) => `omega_${a}_rad_s`, "deg/s", 180 / Math.PI],
  ["show-torques", "torque T", (a) => `torque_${a}_n_m`, "N m", 1],
];

export function peakRows(histories, shown) {
  // the largest |value| per axis of each quantity asked for, per model: the numbers the picture does not draw
  const out = [];
  for (const [id, name, column, unit, scale] of PEAKS) {
    if (!shown.includes(id)) continue;
    for (const h of histories) {
      const peaks = ["x", "y", "z"].map((a) => {
        const values = (h.series[column(a)] || []).filter(Number.isFinite);
        return values.length ? Math.max(...values.map(Math.abs)) * scale : null;
      });
      out.push([h.model, `${name} (${unit})`, ...peaks]);
    }
  }
  return out;
}

export function pictureBody(bodies, format) {
  // one /v1/plots/time-history body for the models drawn together: the /v1/simulate body with `models`
  const body = { ...bodies[0], models: bodies.map((b) => b.model), format };
  delete body.model;
  return body;
}

export async function runMotion(bodies, caption, fresh) {
  // bodies: one /v1/simulate body per model. A model the API refuses (the linear one on an eccentric orbit
  // without a periodic libration) is named in the panel's message; the others are drawn together by the server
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
  page.motion = { bodies, title };
  if (refused.length) {
    panelMessage("motion", refused.map((e) => `Not drawn: ${e.message}`));
    for (const e of refused) showRefusal(e, [$("design-form")]);
  }
  const shown = PEAKS.map(([id]) => id).filter((id) => $(id).checked);
  const peaks = peakRows(histories, shown);
  rows($("motion-peaks"), peaks, ([model, quantity, ...p]) => [model, quantity, ...p.map((x) => fmt(x, 4))]);
  $("motion-peaks").hidden = peaks.length === 0;
  $("motion-heading").textContent = title;
  $("motion-caption").textContent = `${histories.map((h) => `${h.model}: ${h.message}`).join("; ")}. Angles are ` +
    "1-2-3 Euler angles from LVLH as integrated; nonlinear solid, linear dashed. The CSV holds every series.";
  const r = await api("/v1/plots/time-history", { body: pictureBody(bodies, "svg"), accept: "image/svg+xml",
    what: "The time-history picture", fresh });
  $("motion-figure").hidden = false;
  $("motion-svg").href = await blobInto($("motion-chart"), r, "motion", fresh);
  const failed = histories.filter((h) => !h.success);
  if (failed.length) throw new Error(`The nonlinear integrator stopped early: ${failed[0].message}`);
}

export async function downloadCsv() {
  if (!page.motion) return;
  const body = page.motion.bodies[0];
  try {
    const r = await api("/v1/simulate", { body, accept: "text/csv", what: "The CSV download" });
    save(await r.blob(), `simulation-${body.model}.csv`);
  } catch (err) {
    report([err]);
  }
}

export async function downloadPng() {
  // the server's figure of the same histories, as PNG (drawn only when asked for)
  if (!page.motion) return;
  try {
    const r = await api("/v1/plots/time-history", { body: pictureBody(page.motion.bodies, "png"), accept: "image/png",
      what: "The time-history picture (PNG)" });
    save(await r.blob(), "time-history.png");
  } catch (err) {
    report([err]);
  }
}

export function clearMotion() {
  page.motion = null;
  $("motion-figure").hidden = true;
  $("motion-chart").removeAttribute("src");
  $("motion-chart").removeAttribute("data-loaded");
  $("motion-peaks").hidden = true;
  $("motion-heading").textContent = "";
  $("motion-caption").textContent = "";
  delete $("motion-panel").dataset.stale;
  lines($("motion-message"), []);
}
