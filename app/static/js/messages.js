import { page } from "./state.js";
import { $, lines } from "./dom.js";
import { StaleAnswer } from "./api.js";

// --- refusals next to their fields -----------------------------------------------------------

export function clearErrors(scope = document) {
  for (const p of scope.querySelectorAll(".field-error-row, .field-error")) p.remove();
  for (const e of scope.querySelectorAll("[aria-invalid]")) e.removeAttribute("aria-invalid");
  if (scope === document) {
    $("error").textContent = "";
    $("error").hidden = true;
  }
}

export function fieldHome(field, scopes) {
  // the element whose data-field names the longest prefix of the API's field path
  for (const scope of scopes) {
    let best = null;
    let bestLength = -1;
    for (const el of scope.querySelectorAll("[data-field]")) {
      for (const token of el.dataset.field.split(" ")) {
        const hit = field === token || field.startsWith(token + ".") || field.startsWith(token + "[");
        if (hit && token.length > bestLength) {
          best = el;
          bestLength = token.length;
        }
      }
    }
    if (best && !best.closest("[hidden]")) return best;
  }
  return null;
}

export function showRefusal(err, scopes = [document]) {
  const messages = [];
  for (const e of err.errors || []) {
    const home = e.field ? fieldHome(e.field, scopes) : null;
    if (!home) continue;
    const p = document.createElement("p");
    p.className = "field-error";
    p.textContent = e.message;
    const inputs = home.matches("input, select") ? [home] : home.querySelectorAll("input, select");
    for (const input of inputs) input.setAttribute("aria-invalid", "true");
    const id = `err-${Math.random().toString(36).slice(2)}`;
    p.id = id;
    if (home.matches("input, select")) home.setAttribute("aria-describedby", id);
    if (home.tagName === "TR") {
      // a mass-model part: the message goes in a row of its own under the part
      const next = home.nextElementSibling;
      if (next && next.classList.contains("field-error-row") && next.textContent.includes(e.message)) continue;
      const tr = document.createElement("tr");
      tr.className = "field-error-row";
      const td = tr.appendChild(document.createElement("td"));
      td.colSpan = home.cells.length;
      td.appendChild(p);
      home.insertAdjacentElement("afterend", tr);
    } else {
      const anchor = home.matches("input, select") ? home.closest(".row, label, td") || home : home;
      const next = anchor.nextElementSibling;
      if (next && next.classList.contains("field-error") && next.textContent === e.message) continue;
      anchor.insertAdjacentElement(anchor.tagName === "TD" ? "beforeend" : "afterend", p);
    }
    messages.push(e.message);
  }
  return messages;
}

export function report(errs) {
  const texts = errs.filter((e) => !(e instanceof StaleAnswer)).map((e) => e.message);
  if (texts.length) lines($("error"), texts);
}

export function panelMessage(panel, texts, kind = "note") {
  // a panel's own message: why it shows no answer (or only part of one), or that its answer is out of date
  const box = $(`${panel}-message`);
  box.className = `panel-message panel-message-${kind}`;
  lines(box, Array.isArray(texts) ? texts : [texts]);
}

export const RESULT_PANELS = ["stability", "motion"];
export const TOOL_OUTPUTS = ["damper-out", "budget-out", "equilibria-out", "eccentric-out", "settling-out"];
export const OUT_OF_DATE = "Out of date: the design has changed since these answers; press Analyse for the new design's.";

export function designChanged(event) {
  // every answer on screen is of the previous design: drop those in flight, mark or clear the rest
  const t = event && event.target;
  if (t && (!t.closest || t.closest("#access, #boom-helper") || t.id === "preset")) return;
  page.design += 1;
  for (const name of RESULT_PANELS) {
    page.gen[name] += 1;
    $(`${name}-panel`).dataset.stale = "true";
    panelMessage(name, OUT_OF_DATE, "stale");
  }
  for (const id of TOOL_OUTPUTS) $(id).hidden = true;
  if (!$("sweep-results").hidden && !$("uncertainty-panel").dataset.stale) {
    $("uncertainty-panel").dataset.stale = "true";
    panelMessage("uncertainty", "These runs are of the design the sweep was started with; the design has changed since.", "stale");
  }
}
