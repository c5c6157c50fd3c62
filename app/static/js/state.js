// The page's state: what it has loaded and sent, and the request generations that keep old answers off the page.
export const KEY_STORE = "gg-attitude-api-key";
export const page = {
  presets: {}, info: null, spec: null, stability: null, blobs: {}, motion: null, sweepId: null, keyAsked: false,
  boom: null, sent: {}, optimisation: null,
  // request generations: an answer is shown only while its panel's generation is the one it was asked in
  gen: { analyse: 0, stability: 0, motion: 0 }, design: 0,
};

export function ticket(name) {
  // a new request for a panel: answers to its older requests are dropped when they arrive
  const g = ++page.gen[name];
  return () => page.gen[name] === g;
}

export function designTicket() {
  // a tool's answer is shown only while the design it was asked for is still the form's
  const v = page.design;
  return () => page.design === v;
}
