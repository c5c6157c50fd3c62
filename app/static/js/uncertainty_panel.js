import { page, ticket } from "./state.js";
import { $, DEG, numberOrNull, fmt, rows, lines } from "./dom.js";
import { StaleAnswer, api, apiJson } from "./api.js";
import { clearErrors, showRefusal, report, panelMessage } from "./messages.js";
import { orbitValue, selectedModels } from "./design.js";
import { runMotion, clearMotion } from "./motion_panel.js";
import { saveState } from "./form.js";

// --- Uncertainty: a sweep with live progress ---------------------------------------------------

export function sweepBody() {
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

export function showProgress(job) {
  const f = job.progress ? job.progress.fraction : 0;
  $("sweep-progress").value = job.state === "done" ? 1 : f;
  $("sweep-percent").textContent = `${Math.round((job.state === "done" ? 1 : f) * 100)} % (${job.state}` +
    `${job.progress ? `, ${job.progress.runs_done} of ${job.progress.runs_total} runs` : ""})`;
}

export async function runSweep() {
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

export async function followSweep(id) {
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

export async function sweepCsv(id) {
  return (await api(`/v1/sweeps/${id}/runs?format=csv`, { accept: "text/csv", what: "The sweep's runs" })).text();
}

export function csvColumn(text, name) {
  const lines = text.trim().split("\n");
  const col = lines[0].split(",").indexOf(name);
  return lines.slice(1).map((l) => Number(l.split(",")[col])).filter(Number.isFinite);
}

export function histogramBins(valuesDeg, thresholdDeg, n = 12) {
  // equal bins from 0 to a little beyond the largest value (or the threshold); each says whether it lies beyond the threshold
  const hi = Math.max(...valuesDeg, thresholdDeg || 0) * 1.05 || 1;
  const counts = new Array(n).fill(0);
  for (const v of valuesDeg) counts[Math.min(n - 1, Math.floor((v / hi) * n))] += 1;
  return counts.map((count, i) => {
    const low = (i * hi) / n;
    const high = ((i + 1) * hi) / n;
    return { low, high, count, beyond: Boolean(thresholdDeg) && low >= thresholdDeg };
  });
}

function showHistogram(valuesDeg, thresholdDeg) {
  // a table of bins with a native <meter> per bin: the counts as numbers, and their shape at a glance
  const bins = histogramBins(valuesDeg, thresholdDeg);
  const most = Math.max(1, ...bins.map((b) => b.count));
  $("sweep-histogram").caption.textContent = `Largest rotation from LVLH over each run (${valuesDeg.length} runs` +
    `${thresholdDeg ? `, threshold ${fmt(thresholdDeg)}°` : ""})`;
  rows($("sweep-histogram"), bins, (b) => {
    const bar = Object.assign(document.createElement("meter"), { min: 0, max: most, value: b.count });
    bar.setAttribute("aria-label", `${b.count} runs`);
    return [`${fmt(b.low, 3)} to ${fmt(b.high, 3)}`, String(b.count), bar, b.beyond ? "beyond" : ""];
  });
  [...$("sweep-histogram").tBodies[0].rows].forEach((tr, i) => {
    tr.dataset.count = String(bins[i].count);
    if (bins[i].beyond) tr.className = "beyond";
  });
}

export async function showSweep(job) {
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
  showHistogram(runs, job.spec.threshold_deg);
  $("sweep-results").hidden = false;
}

export async function replay(worst) {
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

export async function listSweeps() {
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
