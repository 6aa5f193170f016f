// Layout: one canvas per panel in a grid, sized to the window.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

const el = (id) => document.getElementById(id);
const views = [];  // per panel: {P, box, canvas, ctx, w, h, s, ox, oy, drawn}

function buildPanels() {
  const host = el('panels');
  host.textContent = '';
  for (const P of panels) {
    const wrap = document.createElement('div');
    wrap.className = 'panel';
    if (panels.length > 1 || P.label) {
      const h = document.createElement('h3');
      h.textContent = P.label || `panel ${P.index + 1}`;
      wrap.appendChild(h);
    }
    const box = document.createElement('div');
    box.className = 'canvas-box';
    const canvas = document.createElement('canvas');
    canvas.setAttribute('aria-label', `arena ${P.label}`.trim());
    box.appendChild(canvas);
    wrap.appendChild(box);
    host.appendChild(wrap);
    const view = {P, wrap, box, canvas, ctx: canvas.getContext('2d', {alpha: false}),
      w: 0, h: 0, s: 1, ox: 0, oy: 0, rect: null,
      drawn: {frame: -1, px: new Float32Array(P.N), py: new Float32Array(P.N),
        pr: new Float32Array(P.N)}};
    setupCanvasPointer(view);
    views.push(view);
  }
}

// Columns for n panels: the count that gives each arena the largest scale.
function gridColumns(n, width, height) {
  const aw = main.arena.width_m, ah = main.arena.height_m;
  let best = 1, bestScale = 0;
  for (let cols = 1; cols <= n; cols++) {
    const rows = Math.ceil(n / cols);
    const cw = (width - 8 * (cols - 1)) / cols, ch = (height - 8 * (rows - 1)) / rows - 24;
    const scale = Math.min(cw / aw, ch / ah);
    if (scale > bestScale) { bestScale = scale; best = cols; }
  }
  return best;
}

function layout() {
  const host = el('panels');
  const cols = gridColumns(views.length, host.clientWidth, host.clientHeight);
  host.style.gridTemplateColumns = `repeat(${cols}, minmax(0, 1fr))`;
  host.style.gridTemplateRows = `repeat(${Math.ceil(views.length / cols)}, minmax(0, 1fr))`;
  const dpr = window.devicePixelRatio || 1;
  for (const v of views) {
    const w = v.box.clientWidth, h = v.box.clientHeight;
    v.w = w; v.h = h;
    v.canvas.width = Math.max(1, Math.round(w * dpr));
    v.canvas.height = Math.max(1, Math.round(h * dpr));
    v.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    placeView(v);
  }
  layoutTimeline();
}

// The camera: a zoom about a world point, shared by every panel so that side-by-side panels
// stay aligned. Zoom 1 shows the whole arena, centred.
const camera = {zoom: 1, x: 0, y: 0};
const VIEW_MARGIN = 12, VIEW_BOTTOM = 30;  // room below the arena for the scale bar

// World metres to CSS pixels, y up: pixel x = ox + x_m * s, pixel y = oy - y_m * s.
function placeView(v) {
  const aw = v.P.arena.width_m, ah = v.P.arena.height_m;
  const areaH = v.h - VIEW_MARGIN - VIEW_BOTTOM;
  const fit = Math.max(1e-6, Math.min((v.w - 2 * VIEW_MARGIN) / aw, areaH / ah));
  v.s = fit * camera.zoom;
  const cx = camera.zoom === 1 ? aw / 2 : camera.x, cy = camera.zoom === 1 ? ah / 2 : camera.y;
  v.ox = v.w / 2 - cx * v.s;
  v.oy = VIEW_MARGIN + areaH / 2 + cy * v.s;
}

// Zooms by `factor` keeping the world point under (mx, my) of view v where it is.
function zoomAt(v, mx, my, factor) {
  const wx = (mx - v.ox) / v.s, wy = (v.oy - my) / v.s;
  const zoom = Math.max(1, Math.min(64, camera.zoom * factor));
  const s = v.s * (zoom / camera.zoom);
  const areaH = v.h - VIEW_MARGIN - VIEW_BOTTOM;
  camera.zoom = zoom;
  moveCamera(v, wx - (mx - v.w / 2) / s, wy + (my - VIEW_MARGIN - areaH / 2) / s);
}

function moveCamera(v, x, y) {
  camera.x = Math.max(0, Math.min(v.P.arena.width_m, x));
  camera.y = Math.max(0, Math.min(v.P.arena.height_m, y));
  for (const w of views) placeView(w);
  render();
}

function resetCamera() {
  camera.zoom = 1;
  for (const w of views) placeView(w);
  render();
}
