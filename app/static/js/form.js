import { page } from "./state.js";
import { $, numberOrNull, listOf, fmt, cell } from "./dom.js";
import { apiJson } from "./api.js";
import { designChanged } from "./messages.js";
import { inertiaMode, partRows, orbitValue } from "./design.js";
import { analyse } from "./analyse.js";
import { tool } from "./tools_panel.js";

// --- the form: inertia modes, parts, presets, state in the URL -------------------------------

export const PART_SIZES = { point: null, box: "size a, b, c", cylinder: "radius, length", rod: "length" };
export const PART_DEFAULTS = { point: ["5", "3, 0, 0", ""], box: ["100", "0, 0, 0", "1, 1.2, 1.4"], cylinder: ["10", "0, 0, 0", "0.3, 1"], rod: ["2", "1.5, 0, 0", "2"] };

export function addPart(kind, values = PART_DEFAULTS[kind], name = "") {
  const tr = document.createElement("tr");
  tr.dataset.kind = kind;
  if (name) tr.dataset.name = name;
  const i = partRows().length;
  tr.dataset.field = `mass_model.parts[${i}] parts[${i}]`;
  cell(tr, name ? `${kind} (${name})` : kind);
  const input = (cls, value, label) => {
    const el = document.createElement("input");
    el.type = "text";
    el.className = cls;
    el.value = value;
    el.setAttribute("aria-label", `part ${i + 1} ${label}`);
    el.addEventListener("change", saveState);
    tr.appendChild(document.createElement("td")).appendChild(el);
  };
  input("p-mass", values[0], "mass (kg)");
  input("p-pos", values[1], "position (m)");
  if (PART_SIZES[kind]) input("p-size", values[2], PART_SIZES[kind]);
  else cell(tr, "");
  const remove = document.createElement("button");
  remove.type = "button";
  remove.className = "small remove";
  remove.textContent = "×";
  remove.setAttribute("aria-label", `remove part ${i + 1}`);
  remove.addEventListener("click", () => {
    tr.remove();
    partRows().forEach((r, k) => (r.dataset.field = `mass_model.parts[${k}] parts[${k}]`));
    saveState();
    designChanged();
  });
  tr.appendChild(document.createElement("td")).appendChild(remove);
  $("parts").tBodies[0].appendChild(tr);
}

export function partsState() {
  return JSON.stringify(partRows().map((tr) => [tr.dataset.kind, ...[".p-mass", ".p-pos", ".p-size"].map((c) => {
    const el = tr.querySelector(c);
    return el ? el.value : "";
  }), tr.dataset.name || "", tr.dataset.dcm || ""]));
}

export function setParts(list) {
  $("parts").tBodies[0].replaceChildren();
  for (const [kind, mass, pos, size, name, dcm] of list) {
    if (!(kind in PART_SIZES)) continue;
    addPart(kind, [mass, pos, size], name);
    if (dcm) partRows()[partRows().length - 1].dataset.dcm = dcm;
  }
}

export async function sizeBoom() {
  const button = $("boom-run");
  await tool(button, async () => {
    const body = {
      bus_mass_kg: numberOrNull("boom-bus-mass"), bus_size_m: listOf($("boom-bus-size").value),
      boom_mass_per_length_kg_m: numberOrNull("boom-rho"), tip_mass_kg: numberOrNull("boom-tip"),
      boom_axis: $("boom-axis").value, orbit: orbitValue(),
    };
    body[$("boom-target").value] = numberOrNull("boom-value");
    const b = await apiJson("/v1/design/boom-length", { body, what: "The boom-length helper" });
    $("boom-result").textContent = `Boom ${fmt(b.boom_length_m, 5)} m: moments ${b.moments_kg_m2.map((x) => fmt(x, 4)).join(", ")} ` +
      `kg m², ${b.verdict}, pitch period ${fmt(b.pitch_period_s, 5)} s.`;
    page.boom = b.mass_model.parts;
    $("boom-use").hidden = false;
  });
}

export function useParts(parts) {
  // a mass model's parts (the API's shape) become the Design's parts, and the design is analysed
  const join = (v) => (v ? v.map((x) => fmt(x, 8)).join(", ") : "");
  setParts(parts.map((p) => [p.kind, String(p.mass_kg), join(p.position_m),
    p.kind === "box" ? join(p.size_m) : p.kind === "rod" ? fmt(p.length_m, 8) : p.kind === "cylinder" ? join([p.radius_m, p.length_m]) : "", p.name || ""]));
  // a boom lies along its axis: keep that as the rod's orientation
  partRows().forEach((tr, k) => {
    const dcm = parts[k].dcm_part_from_structure;
    if (dcm) tr.dataset.dcm = JSON.stringify(dcm);
  });
  $("mode-parts").checked = true;
  showModes();
  return analyse();
}

export function useBoom() {
  useParts(page.boom);
}

export function mirrorTensor() {
  for (const [lower, upper] of [["j10", "j01"], ["j20", "j02"], ["j21", "j12"]]) $(lower).value = $(upper).value;
}

export function showModes() {
  const mode = inertiaMode();
  $("principal-inputs").hidden = mode !== "principal";
  $("tensor-inputs").hidden = mode !== "tensor";
  $("parts-inputs").hidden = mode !== "parts";
  if (mode === "parts" && !partRows().length) ["box", "point"].forEach((k) => addPart(k));
  const kind = $("damper-kind").value;
  $("damper-rate").hidden = kind !== "rate";
  $("damper-spherical").hidden = kind !== "spherical";
  const by = $("orbit-by").value;
  const eccentric = Number($("ecc").value) > 0;
  $("orbit-value-label").textContent = { altitude_km: eccentric ? "Perigee altitude (km)" : "Altitude (km)", radius_km: "Radius (km)", period_s: "Period (s)" }[by];
}

export function applyPreset(key) {
  const preset = page.presets[key];
  if (!preset) return;
  $("mode-principal").checked = true;
  ["ix", "iy", "iz"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j00", "j11", "j22"].forEach((id, i) => ($(id).value = String(preset.moments[i])));
  ["j01", "j02", "j12"].forEach((id) => ($(id).value = "0"));
  mirrorTensor();
  $("label").value = preset.label;
  showModes();
}

export function saveState() {
  const q = new URLSearchParams();
  q.set("mode", inertiaMode());
  for (const el of document.querySelectorAll("[data-keep]")) {
    const v = el.type === "checkbox" ? (el.checked ? "1" : "0") : el.value;
    q.set(el.dataset.keep, v);
  }
  if (inertiaMode() === "parts") q.set("parts", partsState());
  history.replaceState(null, "", `${location.pathname}?${q.toString()}${location.hash}`);
}

export function loadState() {
  const q = new URLSearchParams(location.search);
  if (!q.has("mode")) return false;
  for (const el of document.querySelectorAll("[data-keep]")) {
    if (!q.has(el.dataset.keep)) continue;
    const v = q.get(el.dataset.keep);
    if (el.type === "checkbox") el.checked = v === "1";
    else if (el.tagName === "SELECT" && ![...el.options].some((o) => o.value === v)) el.appendChild(new Option(v, v)).selected = true;
    else el.value = v;
  }
  const mode = $(`mode-${q.get("mode")}`);
  if (mode) mode.checked = true;
  if (q.has("parts")) {
    try {
      setParts(JSON.parse(q.get("parts")));
    } catch (e) {
      /* a damaged link: keep the default parts */
    }
  }
  mirrorTensor();
  return true;
}

export async function loadDescriptions() {
  // the worked examples, the served spec (which optional fields exist) and the central bodies
  const [presets, spec] = await Promise.all([
    fetch("/static/presets.json").then((r) => r.json()).catch(() => ({})),
    fetch("/openapi.json").then((r) => r.json()).catch(() => null),
  ]);
  page.presets = presets;
  page.spec = spec;
  for (const [key, p] of Object.entries(presets)) $("preset").appendChild(new Option(p.label, key));
  await loadInfo();
}

export async function loadInfo() {
  try {
    page.info = await apiJson("/v1/info", { what: "The server's description" });
    const current = $("body").value;
    $("body").replaceChildren(...Object.keys(page.info.bodies).map((b) => new Option(b, b)));
    $("body").value = page.info.bodies[current] ? current : page.info.default_body;
  } catch (err) {
    page.info = null; // with keys on and none given yet: Earth only until the key is in
  }
}
