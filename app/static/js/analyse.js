import { page, ticket } from "./state.js";
import { $ } from "./dom.js";
import { StaleAnswer, apiJson } from "./api.js";
import { clearErrors, showRefusal, report, panelMessage } from "./messages.js";
import { inertiaMode, designBody, withOptions, simulateBody, selectedModels } from "./design.js";
import { showStability, showDiagram, showOrientations, showRobustness, showLinearModel, showMassProperties, showEccentricStability, clearStability } from "./stability_panel.js";
import { runMotion, clearMotion } from "./motion_panel.js";
import { saveState } from "./form.js";

// --- Analyse: Stability and Motion for the design ---------------------------------------------

export async function circularStability(body, label, fresh, errs) {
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

export async function analyse(event) {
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
