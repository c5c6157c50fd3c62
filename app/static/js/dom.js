export const $ = (id) => document.getElementById(id);
export const DEG = Math.PI / 180;

// --- numbers and small helpers -------------------------------------------------------------

export function numberOrNull(id) {
  const text = $(id).value.trim();
  if (text === "") return null; // the API says what is missing
  const x = Number(text);
  return Number.isFinite(x) ? x : text; // a non-number goes as text: the API names it
}

export function filled(ids) {
  return ids.some((id) => $(id).value.trim() !== "");
}

export function listOf(text) {
  // "1, 2, 3" -> [1, 2, 3]; a word that is not a number goes as text so that the API names it
  return text.split(/[,;\s]+/).filter((w) => w !== "").map((w) => (Number.isFinite(Number(w)) ? Number(w) : w));
}

export function fmt(x, digits = 5) {
  if (x === null || x === undefined) return "–";
  if (typeof x !== "number") return String(x);
  if (x === 0) return "0";
  const a = Math.abs(x);
  return a >= 1e-3 && a < 1e6 ? Number(x.toPrecision(digits)).toString() : x.toExponential(digits - 1);
}

export function cell(tr, text) {
  const td = document.createElement("td");
  td.textContent = text;
  tr.appendChild(td);
  return td;
}

export function rows(table, items, columns) {
  table.tBodies[0].replaceChildren(...items.map((item) => {
    const tr = document.createElement("tr");
    for (const column of columns(item)) {
      if (column instanceof Node) tr.appendChild(document.createElement("td")).appendChild(column);
      else cell(tr, column);
    }
    return tr;
  }));
}

export function lines(box, texts) {
  // one paragraph per message: two messages never run together
  box.replaceChildren(...[...new Set(texts)].map((t) => Object.assign(document.createElement("p"), { textContent: t })));
  box.hidden = texts.length === 0;
}

export function orbitText(o) {
  const e = o.eccentricity ? `, e = ${fmt(o.eccentricity, 3)}` : "";
  return `${fmt(o.altitude_km, 5)} km${e}, period ${fmt(o.period_s, 5)} s`;
}

export function fromPercent(p) {
  // 99.73 % -> 0.9973 (12 digits: no 0.9973000000000001 from binary division); a non-number goes as it is
  return typeof p === "number" ? Number((p / 100).toPrecision(12)) : p;
}
