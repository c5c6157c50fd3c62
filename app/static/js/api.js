import { page } from "./state.js";
import { $ } from "./dom.js";

// --- talking to the server -----------------------------------------------------------------

export class ApiError extends Error {
  constructor(message, status, errors) {
    super(message);
    this.status = status;
    this.errors = errors || [];
  }
}

export class StaleAnswer extends Error {
  // an answer to a request that a newer one (or a change of the design) has replaced: never shown
  constructor() {
    super("an answer for an earlier request, dropped");
  }
}

export function checkFresh(fresh) {
  if (fresh && !fresh()) throw new StaleAnswer();
}

export function headers(accept, json = false) {
  const h = { Accept: accept };
  if (json) h["Content-Type"] = "application/json";
  const key = $("api-key").value.trim();
  if (key) h["X-API-Key"] = key; // only when the server has GG_API_KEYS set
  return h;
}

export async function api(path, { body = undefined, accept = "application/json", what = path, fresh = null, method = null } = {}) {
  const init = { method: method || (body === undefined ? "GET" : "POST"), headers: headers(accept, body !== undefined) };
  if (body !== undefined) init.body = JSON.stringify(body);
  page.sent[path.split("?")[0]] = body; // the last body sent to each endpoint (the browser test reads it)
  let r;
  try {
    r = await fetch(path, init);
  } catch (err) {
    throw new ApiError(`${what}: could not reach the server (${err.message})`, 0, []);
  }
  checkFresh(fresh); // the answer (or refusal) of an earlier request is dropped
  if (r.ok) return r;
  // the API's error body: {"detail": "...", "errors": [{"field", "message"}]}
  let detail = `${r.status} ${r.statusText}`;
  let errors = [];
  try {
    const b = await r.json();
    if (b && b.detail) detail = typeof b.detail === "string" ? b.detail : JSON.stringify(b.detail);
    if (b && Array.isArray(b.errors)) errors = b.errors;
  } catch (e) {
    /* not JSON: keep the status line */
  }
  const s = r.status;
  if (s === 401) {
    askForKey();
    throw new ApiError(`${what}: the server needs an API key (HTTP 401; fill in Server access): ${detail}`, s, []);
  }
  if (s === 503 || s === 429) throw new ApiError(`${what}: the server is busy (HTTP ${s}), try again in a moment: ${detail}`, s, []);
  if (s === 422 || s === 413) throw new ApiError(`${what} refused the input (HTTP ${s}): ${detail}`, s, errors);
  if (s === 404 && detail === "Not Found") throw notOnServer(what, path.split("?")[0]); // no such route here
  throw new ApiError(`${what} failed (HTTP ${s}): ${detail}`, s, errors);
}

export async function apiJson(path, options = {}) {
  const answer = await (await api(path, options)).json();
  checkFresh(options.fresh);
  return answer;
}

export function askForKey() {
  // asked once: the key box opens and takes the focus; the key then goes with every request
  $("access").open = true;
  if (!page.keyAsked) {
    page.keyAsked = true;
    $("api-key").focus();
  }
}

export async function blobInto(img, response, name, fresh = null) {
  // pictures come by fetch (the key goes with them), then show from a blob: URL
  const blob = await response.blob();
  checkFresh(fresh);
  if (page.blobs[name]) URL.revokeObjectURL(page.blobs[name]);
  const url = URL.createObjectURL(blob);
  page.blobs[name] = url;
  await new Promise((resolve, reject) => {
    img.removeAttribute("data-loaded");
    img.onload = () => {
      img.setAttribute("data-loaded", "true");
      resolve();
    };
    img.onerror = () => reject(new Error(`the picture ${img.id} could not be shown`));
    img.src = url;
  });
  return url;
}

export function save(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
  document.body.dataset.download = filename;
}

export function specHas(schema, field) {
  const s = page.spec && page.spec.components && page.spec.components.schemas[schema];
  return Boolean(s && s.properties && field in s.properties);
}

export function specPath(path) {
  // whether the served spec has this operation (true when the spec could not be read: the server answers then)
  const paths = page.spec && page.spec.paths;
  return !paths || path in paths;
}

export function notOnServer(what, path) {
  // an operation this server does not have (yet): the panels that need it say so instead of failing
  return new ApiError(`${what}: this server has no ${path} (HTTP 404); the panel works once the server offers it.`, 404, []);
}

export function requirePath(what, path) {
  if (!specPath(path)) throw notOnServer(what, path);
}
