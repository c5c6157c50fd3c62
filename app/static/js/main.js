// gg-attitude design workbench: ES modules, no build step, calls only this server's API (relative URLs).
// The page opens on a worked example (presets.json), keeps the form in the URL, shows each refusal
// next to its field and sends the API key (asked once, kept in this tab) with every request.
// This module wires the page's controls to the panels (one module each) and starts the first analysis.
import { KEY_STORE, page } from "./state.js";
import { $ } from "./dom.js";
import { save } from "./api.js";
import { report, designChanged } from "./messages.js";
import { partsValue } from "./design.js";
import { downloadDiagramPng } from "./stability_panel.js";
import { downloadCsv, downloadPng } from "./motion_panel.js";
import { analyse } from "./analyse.js";
import { runSweep, sweepCsv, listSweeps } from "./uncertainty_panel.js";
import { tool, runDamper, runEquilibria, runEccentric } from "./tools_panel.js";
import { runBudget } from "./budget_panel.js";
import { runLoop, runSettling } from "./magnetics_panel.js";
import { runOptimisation, cancelOptimisation } from "./optimisation_panel.js";
import { addPart, sizeBoom, useBoom, mirrorTensor, showModes, applyPreset, saveState, loadState, loadDescriptions,
  loadInfo } from "./form.js";

// The one name the page puts on window: what the browser tests read and call (the last request bodies sent,
// the parts as sent, an analysis). Nothing else is global.
window.ggDashboard = Object.freeze({ page, partsValue, analyse });

document.addEventListener("DOMContentLoaded", async () => {
  document.body.dataset.state = "loading";
  const stored = sessionStorage.getItem(KEY_STORE);
  if (stored) $("api-key").value = stored;
  $("api-key").addEventListener("change", () => {
    sessionStorage.setItem(KEY_STORE, $("api-key").value.trim());
    if (!page.info) loadInfo(); // the central bodies, once the key is in
  });
  $("design-form").addEventListener("submit", analyse);
  $("design-form").addEventListener("input", designChanged);
  $("design-form").addEventListener("change", designChanged);
  document.addEventListener("change", (event) => {
    if (event.target.dataset && event.target.dataset.keep) saveState(); // the link follows every edit
  });
  for (const id of ["mode-principal", "mode-tensor", "mode-parts", "damper-kind", "orbit-by", "ecc"]) $(id).addEventListener("change", showModes);
  $("preset").addEventListener("change", () => {
    applyPreset($("preset").value);
    analyse();
  });
  for (const id of ["j01", "j02", "j12"]) $(id).addEventListener("input", mirrorTensor);
  for (const b of document.querySelectorAll("[data-add-part]")) b.addEventListener("click", () => {
    addPart(b.dataset.addPart);
    saveState();
    designChanged();
  });
  $("boom-run").addEventListener("click", sizeBoom);
  $("boom-use").addEventListener("click", useBoom);
  $("download-csv").addEventListener("click", downloadCsv);
  $("download-png").addEventListener("click", downloadPng);
  $("diagram-png").addEventListener("click", downloadDiagramPng);
  $("sweep-run").addEventListener("click", runSweep);
  $("sweep-csv").addEventListener("click", async () => {
    try {
      save(new Blob([await sweepCsv(page.sweepId)], { type: "text/csv" }), `sweep-${page.sweepId}-runs.csv`);
    } catch (err) {
      report([err]);
    }
  });
  $("damper-run").addEventListener("click", () => tool($("damper-run"), runDamper));
  $("budget-run").addEventListener("click", () => tool($("budget-run"), runBudget));
  $("equilibria-run").addEventListener("click", () => tool($("equilibria-run"), runEquilibria));
  $("eccentric-run").addEventListener("click", () => tool($("eccentric-run"), runEccentric));
  $("loop-run").addEventListener("click", () => tool($("loop-run"), runLoop, [$("magnetics-panel")]));
  $("settling-run").addEventListener("click", () => tool($("settling-run"), runSettling, [$("magnetics-panel"), $("design-form")]));
  $("opt-run").addEventListener("click", runOptimisation);
  $("opt-cancel").addEventListener("click", cancelOptimisation);
  await loadDescriptions();
  const fromLink = loadState();
  if (!fromLink) {
    const first = Object.keys(page.presets)[0];
    if (first) {
      $("preset").value = first;
      applyPreset(first);
    }
  }
  showModes();
  await analyse(); // opens on a worked example (or the linked design): results without pressing anything
  listSweeps();
});
