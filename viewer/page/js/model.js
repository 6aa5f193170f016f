// Model helpers: frames, ticks and times.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

let doc = null;      // the parsed document
let panels = [];     // decoded panels
let main = null;     // panels[0]: the clock's frames, ticks and dt

// The last frame whose tick is at most t (0 if none).
function frameAtTick(t) {
  const ticks = main.tick;
  let lo = 0, hi = ticks.length - 1;
  if (t <= ticks[0]) return 0;
  if (t >= ticks[hi]) return hi;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (ticks[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

// An event's tick is the step it happened in (the world's tick during that step, as in the
// event log), so the first frame that shows it is the first with more completed steps:
// tick > t (with every step traced, tick t + 1).
function frameShowingEvent(t) {
  const f = frameAtTick(t + 1);
  return main.tick[f] > t || f === main.F - 1 ? f : f + 1;
}

function timeOfFrame(f) { return main.tick[f] * main.dt; }

// Colours by state name, so that side-by-side panels (each with its own state indexes, in
// order of first appearance) colour a state alike: named states in order of first appearance
// over the panels; "" (no state machine) grey, unless it is the only state.
const stateColours = new Map();
let stateNames = [];  // the legend's order

function assignStateColours() {
  stateNames = [];
  for (const P of panels) for (const name of P.states) if (!stateNames.includes(name)) stateNames.push(name);
  const named = stateNames.filter((n) => n !== '');
  named.forEach((name, i) => stateColours.set(name, PALETTE[i % PALETTE.length]));
  stateColours.set('', named.length ? NO_STATE_COLOUR : PALETTE[0]);
}

function stateColour(P, s) { return stateColours.get(P.states[s]) || NO_STATE_COLOUR; }

// Behaviour names over all panels, the first panel's order first.
function behaviorNames() {
  const names = [];
  for (const P of panels) for (const b of P.behaviors) if (!names.includes(b)) names.push(b);
  return names;
}
