// Test API: read-only views of what the page shows (docs/viewer.md).
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

let ready = false;

function viewportOf(v) {
  // The canvas's place when it was last drawn: drawn px,py are relative to it.
  return v.rect || v.canvas.getBoundingClientRect();
}

const api = {
  get ready() { return ready; },
  get frame() { return clock.frame; },
  get tick() { return main ? main.tick[clock.frame] : 0; },
  get time_s() { return main ? timeOfFrame(clock.frame) : 0; },
  get frames() { return main ? main.F : 0; },
  get playing() { return clock.playing; },
  get speed() { return clock.speed; },
  get loop() { return clock.loop; },
  get panelCount() { return panels.length; },
  get selected() { return selected; },
  get layers() { return {...layers}; },
  ticks() { return main ? Array.from(main.tick) : []; },
  // Robots exactly as drawn in the last render of a panel, px,py in viewport CSS pixels.
  drawnRobots(panel = 0) {
    const v = views[panel];
    if (!v || v.drawn.frame < 0) return [];
    const rect = viewportOf(v), f = v.drawn.frame, N = v.P.N, pose = v.P.pose;
    const out = new Array(N);
    for (let r = 0; r < N; r++) {
      const i = (f * N + r) * 3;
      out[r] = {id: r, x_m: pose[i], y_m: pose[i + 1], yaw_rad: pose[i + 2],
        px: rect.left + v.drawn.px[r], py: rect.top + v.drawn.py[r], radius_px: v.drawn.pr[r],
        state: v.P.states[v.P.state[f * N + r]] ?? ''};
    }
    return out;
  },
  lastRender(panel = 0) {
    const v = views[panel];
    if (!v) return null;
    const f = v.drawn.frame;
    return {frame: f, tick: f >= 0 ? v.P.tick[f] : -1, label: v.P.label,
      scale_px_per_m: v.s};
  },
  robotPanel() {
    const d = shownPanel;
    return d ? JSON.parse(JSON.stringify(d, (k, x) => (Number.isNaN(x) ? null : x))) : null;
  },
  robotPanelText() { return el('robot').innerText; },
  legend() {
    return stateNames.map((name) => ({state: name, colour: stateColours.get(name)}));
  },
  // The timeline's marks as drawn: one per pixel column, kind and panel.
  eventMarks() {
    const rect = tl.rect || tl.canvas.getBoundingClientRect();
    const out = [];
    for (const lane of tl.lanes) {
      for (let c = 0; c < tl.gw; c++) {
        if (!lane.count[c]) continue;
        out.push({tick: lane.first[c], kind: lane.kind, kindName: EVENT_KINDS[lane.kind].short,
          panel: lane.panel, count: lane.count[c],
          px: rect.left + tl.gx + c + 0.5, py: rect.top + lane.y + lane.h / 2});
      }
    }
    return out;
  },
  renderStats() { return {frames: stats.frames, drawMs: stats.drawMs, lastMs: stats.lastMs}; },
};
Object.freeze(api);
Object.defineProperty(window, 'vehiclesViewer', {value: api, writable: false,
  configurable: false, enumerable: true});
