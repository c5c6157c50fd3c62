import { page } from "./state.js";
import { $, DEG, fmt, fromPercent, listOf, numberOrNull, lines, rows } from "./dom.js";
import { api, apiJson, blobInto, requirePath } from "./api.js";
import { clearErrors, showRefusal, report, panelMessage } from "./messages.js";
import { disturbancesValue, orbitValue } from "./design.js";
import { useParts } from "./form.js";

// --- Optimisation: a Pareto front of boom designs, as a job with progress -----------------------

export const OPTIMIZE = "/v1/design/optimize";
export const FRONT_PICTURE = "/v1/plots/pareto-front";
export const OBJECTIVES = ["added_mass_kg", "total_mass_kg", "pointing_rad", "stability_margin"];
const POLL_MS = 500;

export function optimizeBody(form) {
  // form: the panel's values, the Design's orbit and disturbances -> the POST /v1/design/optimize body
  const objectives = OBJECTIVES.filter((o) => form.objectives[o]);
  const body = {
    bus: { mass_kg: form.bus_mass_kg, size_m: form.bus_size_m },
    boom: { axis: form.boom_axis, mass_per_length_kg_m: form.boom_mass_per_length_kg_m },
    orbit: form.orbit,
    variables: { boom_length_m: form.boom_length_m, tip_mass_kg: form.tip_mass_kg },
    objectives,
    algorithm: { population: form.population, generations: form.generations, seed: form.seed },
  };
  if (form.disturbances.length) body.disturbances = form.disturbances;
  const pointing = objectives.includes("pointing_rad") || form.pointing_max_deg !== null;
  if (pointing) {
    // APE is the steady budget's peak; a windowed index also takes its window and probability
    body.pointing = { index: form.index };
    if (form.index !== "ape") {
      body.pointing.window_s = form.window_s;
      body.pointing.probability = fromPercent(form.probability_percent);
    }
  }
  if (form.pointing_max_deg !== null) body.constraints = { pointing_rad: { max: form.pointing_max_deg * DEG } };
  return body;
}

export function jobUrl(response, job) {
  // the job's own address: the 202's Location, else the job's own link, else the collection's path and its id
  const location = response.headers.get("Location");
  return location || (job.links && job.links.self) || `${OPTIMIZE}/${job.id}`;
}

export function frontRows(front) {
  // one row per front point: its variables and objectives in words, and its certificate's verdict
  const words = (o) => Object.entries(o || {}).map(([k, v]) =>
    `${k.replace(/_rad$/, " (deg)").replace(/_/g, " ")} ${fmt(k.endsWith("_rad") ? v / DEG : v, 4)}`).join(", ");
  return front.map((p, i) => [String(i + 1), words(p.variables), words(p.objectives),
    p.certificate ? p.certificate.verdict : "–"]);
}

export function pictureBody(job, format) {
  // the front as result.front gives it, drawn as the first objective against the second
  return { front: job.result.front, format };
}

function optimisationForm() {
  const range = (low, high) => ({ low: numberOrNull(low), high: numberOrNull(high) });
  return {
    bus_mass_kg: numberOrNull("op-bus-mass"), bus_size_m: listOf($("op-bus-size").value), boom_axis: $("op-boom-axis").value,
    boom_mass_per_length_kg_m: numberOrNull("op-boom-rho"), orbit: orbitValue(), disturbances: disturbancesValue(),
    boom_length_m: range("op-len-low", "op-len-high"), tip_mass_kg: range("op-tip-low", "op-tip-high"),
    objectives: Object.fromEntries(OBJECTIVES.map((o) => [o, $(`op-obj-${o}`).checked])),
    index: $("op-index").value, window_s: numberOrNull("op-window"), probability_percent: numberOrNull("op-probability"),
    pointing_max_deg: numberOrNull("op-pointing-max"), population: numberOrNull("op-population"),
    generations: numberOrNull("op-generations"), seed: numberOrNull("op-seed"),
  };
}

function showProgress(job) {
  const done = job.state === "done";
  const f = done ? 1 : job.progress && typeof job.progress.fraction === "number" ? job.progress.fraction : 0;
  $("opt-progress").value = f;
  $("opt-percent").textContent = `${Math.round(f * 100)} % (${job.state})`;
}

async function showFront(job) {
  const front = (job.result && job.result.front) || [];
  rows($("opt-front"), front.map((p, i) => [p, frontRows(front)[i]]), ([p, row]) => {
    const button = document.createElement("button");
    button.type = "button";
    button.className = "small load-design";
    button.textContent = "Load into Design";
    const parts = p.certificate && p.certificate.mass_model && p.certificate.mass_model.parts;
    button.disabled = !parts;
    button.addEventListener("click", () => useParts(parts));
    return [...row, button];
  });
  $("opt-results").hidden = false;
  panelMessage("optimisation", front.length ? `${front.length} designs on the front.`
    : "No feasible design: none of the evaluated designs is stable, bounded and within the constraints.");
  if (!front.length) return;
  requirePath("The Pareto front picture", FRONT_PICTURE);
  const r = await api(FRONT_PICTURE, { body: pictureBody(job, "svg"), accept: "image/svg+xml", what: "The Pareto front picture" });
  await blobInto($("pareto-chart"), r, "pareto");
}

async function follow(url) {
  for (;;) {
    const job = await apiJson(url, { what: "The optimisation's progress" });
    showProgress(job);
    if (job.state === "done") return job;
    if (!["queued", "running"].includes(job.state)) throw new Error(`The optimisation ended ${job.state}: ${job.error || "no reason given"}`);
    await new Promise((resolve) => setTimeout(resolve, POLL_MS));
  }
}

export async function runOptimisation() {
  clearErrors($("optimisation-panel"));
  lines($("optimisation-message"), []);
  $("error").hidden = true;
  document.body.dataset.optimise = "running";
  $("opt-run").disabled = true;
  $("opt-results").hidden = true;
  try {
    requirePath("The optimisation", OPTIMIZE);
    const r = await api(OPTIMIZE, { body: optimizeBody(optimisationForm()), what: "The optimisation" });
    const job = await r.json();
    page.optimisation = jobUrl(r, job);
    $("opt-cancel").hidden = false;
    showProgress(job);
    await showFront(await follow(page.optimisation));
    document.body.dataset.optimise = "done";
  } catch (err) {
    if (err.status === 404) {
      panelMessage("optimisation", err.message); // not on this server (yet): the panel says so, nothing is wrong
      document.body.dataset.optimise = "unavailable";
    } else {
      showRefusal(err, [$("optimisation-panel"), $("design-form")]);
      report([err]);
      document.body.dataset.optimise = "failed";
    }
  } finally {
    $("opt-run").disabled = false;
    $("opt-cancel").hidden = true;
  }
}

export async function cancelOptimisation() {
  if (!page.optimisation) return;
  try {
    await api(page.optimisation, { method: "DELETE", what: "Cancelling the optimisation" });
  } catch (err) {
    report([err]);
  }
}
