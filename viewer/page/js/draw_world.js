// Drawing the world: arena, boxes, lights, walls, scale bar, trails and radio ranges.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

const layers = {trails: false, rays: false, light: false, messages: false, range: false,
  ids: false};
const stats = {frames: 0, drawMs: 0, lastMs: 0};
let selected = -1;

function niceLength(target) {
  const p = Math.pow(10, Math.floor(Math.log10(target)));
  for (const m of [5, 2, 1]) if (m * p <= target) return m * p;
  return p;
}

function lengthLabel(m) {
  if (m >= 1000) return `${m / 1000} km`;
  if (m >= 1) return `${m} m`;
  if (m >= 0.01) return `${+(m * 100).toFixed(2)} cm`;
  return `${+(m * 1000).toFixed(2)} mm`;
}

function drawStatic(v) {
  const {ctx, P, s, ox, oy} = v;
  const W = P.arena.width_m, H = P.arena.height_m;
  ctx.fillStyle = '#eef0f3';
  ctx.fillRect(0, 0, v.w, v.h);
  ctx.fillStyle = '#fbfbf8';
  ctx.fillRect(ox, oy - H * s, W * s, H * s);
  // A faint grid at the scale bar's step, to read distances anywhere.
  const step = niceLength(Math.min(Math.max(W, H), Math.max(v.w, v.h) / s) / 5);
  if (step * s >= 24) {
    ctx.beginPath();
    for (let x = step; x < W - 1e-9; x += step) {
      ctx.moveTo(ox + x * s, oy); ctx.lineTo(ox + x * s, oy - H * s);
    }
    for (let y = step; y < H - 1e-9; y += step) {
      ctx.moveTo(ox, oy - y * s); ctx.lineTo(ox + W * s, oy - y * s);
    }
    ctx.strokeStyle = 'rgba(30, 40, 60, 0.06)';
    ctx.lineWidth = 1;
    ctx.stroke();
  }
}

// Adds to the current path the rectangle of centre (x_m, y_m), sizes size_x_m, size_y_m along
// its own axes and yaw yaw_rad (a box, a floor patch), in the view's pixels.
function orientedRect(v, r) {
  const {ctx, s, ox, oy} = v;
  const c = Math.cos(r.yaw_rad || 0), sn = Math.sin(r.yaw_rad || 0);
  const hx = r.size_x_m / 2, hy = r.size_y_m / 2;
  [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]].forEach(([u, w], i) => {
    const x = ox + (r.x_m + c * u - sn * w) * s, y = oy - (r.y_m + sn * u + c * w) * s;
    if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  });
  ctx.closePath();
}

// Fills a disc of radius r around (x, y) with a glow fading outwards from r0: a light's, a
// lamp's.
function fillGlow(ctx, x, y, r0, r, stops) {
  const g = ctx.createRadialGradient(x, y, r0, x, y, r);
  for (const [at, colour] of stops) g.addColorStop(at, colour);
  ctx.fillStyle = g;
  ctx.beginPath();
  ctx.arc(x, y, r, 0, 2 * Math.PI);
  ctx.fill();
}

// A grey level of the floor (0 black, 1 white) as the arena's colour: white is the arena's
// usual off-white, black a dark slate, so that the robots' colours stay readable on both.
function floorColour(grey) {
  const g = Math.min(1, Math.max(0, grey));
  const mix = (dark, light) => Math.round(dark + (light - dark) * g);
  return `rgb(${mix(58, 251)}, ${mix(62, 251)}, ${mix(70, 248)})`;
}

// The floor's grey level and its patches (which ground sensors read), under everything else.
function drawFloor(v) {
  const {ctx, P, s, ox, oy} = v;
  const floor = P.floor;
  if (!floor) return;
  const W = P.arena.width_m, H = P.arena.height_m;
  ctx.save();
  ctx.beginPath();
  ctx.rect(ox, oy - H * s, W * s, H * s);
  ctx.clip();
  if (floor.grey !== 1) {
    ctx.fillStyle = floorColour(floor.grey);
    ctx.fillRect(ox, oy - H * s, W * s, H * s);
  }
  for (const p of floor.patches || []) {
    ctx.beginPath();
    if (p.radius_m > 0) {
      ctx.arc(ox + p.x_m * s, oy - p.y_m * s, p.radius_m * s, 0, 2 * Math.PI);
    } else {
      orientedRect(v, p);
    }
    ctx.fillStyle = floorColour(p.grey);
    ctx.fill();
  }
  ctx.restore();
}

function drawBoxes(v) {
  const {ctx, P} = v;
  if (!P.boxes.length) return;
  ctx.beginPath();
  for (const b of P.boxes) orientedRect(v, b);
  ctx.fillStyle = '#b9a48a';
  ctx.fill();
  ctx.strokeStyle = '#6e5a43';
  ctx.lineWidth = 1.2;
  ctx.stroke();
}

function drawLights(v) {
  const {ctx, P, s, ox, oy} = v;
  if (!P.lights.length) return;
  const maxI = Math.max(...P.lights.map((l) => Math.abs(l.intensity) || 0), 1e-12);
  const base = 0.14 * Math.min(P.arena.width_m, P.arena.height_m);  // glow of the brightest
  for (const l of P.lights) {
    const x = ox + l.x_m * s, y = oy - l.y_m * s;
    const r = Math.max(6, base * Math.sqrt(Math.abs(l.intensity) / maxI) * s);
    fillGlow(ctx, x, y, 0, r, [[0, 'rgba(255, 200, 40, 0.75)'], [0.35, 'rgba(255, 210, 70, 0.35)'],
      [1, 'rgba(255, 220, 90, 0)']]);
    // The light itself: a small star-like core with a dark outline (readable in print).
    ctx.beginPath();
    ctx.arc(x, y, 4.5, 0, 2 * Math.PI);
    ctx.fillStyle = '#ffcf26';
    ctx.fill();
    ctx.strokeStyle = '#5a4500';
    ctx.lineWidth = 1.2;
    ctx.stroke();
  }
}

function drawWalls(v) {
  const {ctx, P, s, ox, oy} = v;
  const W = P.arena.width_m * s, H = P.arena.height_m * s;
  ctx.strokeStyle = '#2f3a4a';
  ctx.lineWidth = 3;
  ctx.strokeRect(ox - 1.5, oy - H - 1.5, W + 3, H + 3);
}

function drawScaleBar(v) {
  const {ctx, P, s, ox, oy} = v;
  const len = niceLength(Math.min(P.arena.width_m, (v.w - 2 * VIEW_MARGIN) / s) / 4);
  // Under the arena's left corner, or at the canvas's when zoomed in.
  const x0 = Math.max(VIEW_MARGIN, ox), x1 = x0 + len * s, y = Math.min(v.h - 13, oy + 17);
  ctx.strokeStyle = '#2f3a4a';
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x0, y - 4); ctx.lineTo(x0, y); ctx.lineTo(x1, y); ctx.lineTo(x1, y - 4);
  ctx.stroke();
  ctx.fillStyle = '#2f3a4a';
  ctx.font = '11px system-ui, -apple-system, "Segoe UI", Roboto, "Noto Sans", sans-serif';
  ctx.textBaseline = 'middle';
  ctx.textAlign = 'left';
  ctx.fillText(lengthLabel(len), x1 + 6, y - 1);
  ctx.textAlign = 'right';
  ctx.fillStyle = '#5f6b7a';
  const size = `${P.arena.width_m} m \u00d7 ${P.arena.height_m} m` +
    (camera.zoom > 1 ? ` \u00b7 zoom ${+camera.zoom.toFixed(1)}\u00d7 (double-click: all)` : '');
  ctx.fillText(size, Math.min(v.w - VIEW_MARGIN, ox + P.arena.width_m * s), y - 1);
}

// Robot poses at frame f into the view's drawn arrays (CSS pixels in the canvas).
function placeRobots(v, f) {
  const {P, s, ox, oy, drawn} = v;
  const pose = P.pose, base = f * P.N * 3;
  for (let r = 0; r < P.N; r++) {
    drawn.px[r] = ox + pose[base + 3 * r] * s;
    drawn.py[r] = oy - pose[base + 3 * r + 1] * s;
    // Never smaller than 1.5 px, so that 10,000 robots in a large arena stay visible.
    drawn.pr[r] = Math.max(1.5, P.radius[r] * s);
  }
  drawn.frame = f;
}

function drawTrails(v, f) {
  const {ctx, P, s, ox, oy} = v;
  const span = Math.max(1, Math.round(TRAIL_SECONDS / (P.dt * P.every)));
  const points = Math.max(8, Math.min(TRAIL_POINTS, Math.floor(TRAIL_SEGMENTS / Math.max(1, P.N))));
  const stride = Math.max(1, Math.ceil(span / points));
  // Frames aligned on the stride, so points stay put while the clock moves; then f itself.
  const pts = [];
  for (let g = Math.max(0, Math.ceil((f - span) / stride) * stride); g < f; g += stride) pts.push(g);
  pts.push(f);
  if (pts.length < 2) return;
  const pose = P.pose, N = P.N;
  ctx.lineWidth = 1.6;
  ctx.lineJoin = 'round';
  const chunks = Math.min(TRAIL_CHUNKS, pts.length - 1);
  for (let c = 0; c < chunks; c++) {
    const a = Math.floor((c * (pts.length - 1)) / chunks);
    const b = Math.floor(((c + 1) * (pts.length - 1)) / chunks);
    ctx.beginPath();
    for (let r = 0; r < N; r++) {
      for (let k = a; k <= b; k++) {
        const i = (pts[k] * N + r) * 3;
        const x = ox + pose[i] * s, y = oy - pose[i + 1] * s;
        if (k === a) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      }
    }
    ctx.strokeStyle = `rgba(40, 60, 90, ${(0.08 + 0.42 * (c + 1) / chunks).toFixed(3)})`;
    ctx.stroke();
  }
}

function drawRangeCircles(v) {
  const {ctx, P, s, drawn} = v;
  ctx.beginPath();
  let any = false;
  for (let r = 0; r < P.N; r++) {
    const range = P.range[r];
    if (!(range > 0) || !Number.isFinite(range)) continue;  // -1 = infinite, 0 = no radio
    const R = range * s;
    ctx.moveTo(drawn.px[r] + R, drawn.py[r]);
    ctx.arc(drawn.px[r], drawn.py[r], R, 0, 2 * Math.PI);
    any = true;
  }
  if (!any) return;
  ctx.setLineDash([5, 4]);
  ctx.strokeStyle = 'rgba(86, 180, 233, 0.85)';
  ctx.lineWidth = 1.2;
  ctx.stroke();
  ctx.fillStyle = 'rgba(86, 180, 233, 0.05)';
  ctx.fill();
  ctx.setLineDash([]);
}
