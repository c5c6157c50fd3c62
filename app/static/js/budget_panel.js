import { $, DEG, fmt, fromPercent, listOf, numberOrNull, rows, lines } from "./dom.js";
import { ApiError, api, apiJson, blobInto, specHas } from "./api.js";
import { designBody, disturbancesValue, withOptions } from "./design.js";
import { panelMessage } from "./messages.js";

// --- the pointing budget: steady peaks per source, and the ECSS error indices ------------------

export const INDICES = ["ape", "mpe", "rpe", "pde"];

export function statisticsValue(form) {
  // form: {indices: {ape: bool, ..}, window_s, separation_s, probability_percent, interpretation, method,
  // line_of_sight: [..] or [], requirements_deg: {ape: number or null, ..}} -> the request's `statistics`
  const indices = INDICES.filter((i) => form.indices[i]).map((index) => {
    const entry = { index };
    if (index !== "ape") entry.window_s = form.window_s;
    if (index === "pde") entry.separation_s = form.separation_s;
    return entry;
  });
  const statistics = {
    indices,
    probability: fromPercent(form.probability_percent),
    interpretation: form.interpretation,
    method: form.method,
  };
  if (form.line_of_sight && form.line_of_sight.length) statistics.line_of_sight = form.line_of_sight;
  const requirements = {};
  for (const i of INDICES) {
    const r = form.requirements_deg[i];
    if (form.indices[i] && r !== null && r !== undefined) requirements[i] = [r, r, r]; // the same on every axis
  }
  if (Object.keys(requirements).length) statistics.requirements_deg = requirements;
  return statistics;
}

function statisticsForm() {
  return {
    indices: Object.fromEntries(INDICES.map((i) => [i, $(`st-${i}`).checked])),
    window_s: numberOrNull("st-window"),
    separation_s: numberOrNull("st-separation"),
    probability_percent: numberOrNull("st-probability"),
    interpretation: $("st-interpretation").value,
    method: $("st-method").value,
    line_of_sight: listOf($("st-los").value),
    requirements_deg: Object.fromEntries(INDICES.map((i) => [i, numberOrNull(`st-req-${i}`)])),
  };
}

const deg = (x) => (typeof x === "number" ? fmt(x / DEG, 4) : "–");
const degs = (v) => (Array.isArray(v) ? v.map(deg).join(", ") : deg(v));

export function unboundedText(statistics) {
  // where a variance or an amplitude is infinite (white noise on an undamped mode, a resonance) there is no number:
  // the API names the source and the mode instead
  if (statistics.bounded !== false) return null;
  const which = [statistics.source && `source ${statistics.source}`, statistics.mode && `mode ${statistics.mode}`]
    .filter(Boolean).join(", ");
  return `Unbounded${which ? ` (${which})` : ""}: ${statistics.reason || "a variance or an amplitude is infinite"}.`;
}

export function indexRows(statistics) {
  // one row per error index: totals per axis, the line of sight, requirement, compliance and margin (deg);
  // an axis without a number (unbounded) shows a dash
  return (statistics.indices || []).map((e) => {
    const window = e.window_s === null || e.window_s === undefined ? "–"
      : `${fmt(e.window_s)}${e.separation_s ? ` (separation ${fmt(e.separation_s)})` : ""}`;
    const total = e.total_rad || [];
    const compliant = e.compliant === null || e.compliant === undefined ? "–" : e.compliant ? "yes" : "no";
    return [e.index.toUpperCase(), window, deg(total[0]), deg(total[1]), deg(total[2]), deg(e.line_of_sight_rad),
      degs(e.requirement_rad), compliant, degs(e.margin_rad)];
  });
}

export function sourceRows(statistics) {
  return (statistics.indices || []).flatMap((e) => (e.sources || []).map((s) => [
    e.index.toUpperCase(), s.name, degs(s.mean_rad), degs(s.std_rad)]));
}

function showStatistics(statistics) {
  const shown = Boolean(statistics);
  $("budget-indices").hidden = !shown;
  $("budget-sources").hidden = !shown;
  if (!shown) return;
  const p = statistics.probability;
  $("budget-indices-caption").textContent = `Error indices` +
    (typeof p === "number" ? ` at ${fmt(p * 100, 5)} %` : "") +
    (statistics.interpretation ? `, ${statistics.interpretation} interpretation` : "") +
    (statistics.method ? `, ${statistics.method} method` : "");
  rows($("budget-indices"), indexRows(statistics), (r) => r);
  const sources = sourceRows(statistics);
  rows($("budget-sources"), sources, (r) => r);
  $("budget-sources").hidden = sources.length === 0;
}

export async function runBudget(fresh) {
  const disturbances = disturbancesValue();
  if (!disturbances.length) {
    throw new ApiError("The pointing budget needs a disturbance: fill in a torque, a harmonic, a density or a dipole.", 422,
      [{ field: "disturbances", message: "fill in a disturbance: a torque, a harmonic, the aerodynamic density or a magnetic dipole (Wheel, damper and disturbances)" }]);
  }
  $("options").open = true;
  const body = withOptions({ ...designBody() }, "PointingBudgetRequest"); // the wheel and either damper too
  const notes = [];
  if ($("st-on").checked) {
    if (specHas("PointingBudgetRequest", "statistics")) body.statistics = statisticsValue(statisticsForm());
    else notes.push("This server's pointing budget takes no ECSS statistics yet (its spec has no statistics field): " +
      "the steady peaks per source are shown, without error indices.");
  }
  const b = await apiJson("/v1/pointing-budget", { body, what: "The pointing budget", fresh });
  $("budget-text").textContent = b.total.bounded
    ? `Largest pointing error ${fmt(b.total.max_angle_deg, 4)} deg (peaks x, y, z: ${b.total.peak_deg.map((x) => fmt(x, 3)).join(", ")} deg).`
    : `Unbounded: ${b.total.reason}`;
  showStatistics(b.statistics);
  if (b.statistics) notes.push(...[unboundedText(b.statistics)].filter(Boolean), ...(b.statistics.notes || []));
  if (notes.length) panelMessage("budget", notes);
  else lines($("budget-message"), []);
  $("budget-out").hidden = false;
  const picture = { ...body, format: "svg" };
  if (!specHas("PointingBudgetPlotRequest", "statistics")) delete picture.statistics; // the peaks' chart then
  const r = await api("/v1/plots/pointing-budget", { body: picture, accept: "image/svg+xml", what: "The pointing budget chart", fresh });
  await blobInto($("budget-chart"), r, "budget", fresh);
}
