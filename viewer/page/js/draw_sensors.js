// Drawing what robots sense and send: IR rays, light readings, radio messages.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

// Sensor poses in the world: calls fn(r, sensorIndex, x_m, y_m, yaw_rad, sensor, reading)
// for every sensor of `kind` of every robot at frame f.
function forEachSensor(P, f, kind, fn) {
  const pose = P.pose, N = P.N;
  for (let r = 0; r < N; r++) {
    const sensors = P.modelSensors[(P.robots[r] || {}).model || 0] || [];
    const i = (f * N + r) * 3;
    const x = pose[i], y = pose[i + 1], yaw = pose[i + 2];
    const c = Math.cos(yaw), sn = Math.sin(yaw);
    for (const g of sensors) {
      if (g.kind !== kind) continue;
      const reading = P.readingOf.get(g.groupIndex);
      for (let k = 0; k < g.size; k++) {
        const sx = x + c * g.x_m[k] - sn * g.y_m[k], sy = y + sn * g.x_m[k] + c * g.y_m[k];
        const value = reading ? reading.value[(f * N + r) * reading.size + k] : NaN;
        fn(r, k, sx, sy, yaw + g.yaw_rad[k], g, value);
      }
    }
  }
}

// Normalised readings in [0, 1] are drawn in a few levels, one path per level.
const RAY_LEVELS = [
  {max: 0.02, colour: 'rgba(110, 120, 135, 0.35)', width: 1},
  {max: 0.25, colour: 'rgba(213, 94, 0, 0.45)', width: 1.2},
  {max: 0.6, colour: 'rgba(213, 94, 0, 0.75)', width: 1.8},
  {max: Infinity, colour: 'rgba(190, 60, 0, 1)', width: 2.6},
];

function levelOf(levels, value) {
  for (let i = 0; i < levels.length; i++) if (value <= levels[i].max) return i;
  return levels.length - 1;
}

function drawRays(v, f) {
  const {ctx, P, s, ox, oy} = v;
  const paths = RAY_LEVELS.map(() => new Path2D());
  const labels = [];
  forEachSensor(P, f, 'proximity', (r, k, x, y, yaw, g, value) => {
    if (Number.isNaN(value)) return;
    const reach = g.reach_m || 0;
    const x0 = ox + x * s, y0 = oy - y * s;
    const x1 = ox + (x + Math.cos(yaw) * reach) * s, y1 = oy - (y + Math.sin(yaw) * reach) * s;
    const path = paths[levelOf(RAY_LEVELS, value)];
    path.moveTo(x0, y0);
    path.lineTo(x1, y1);
    if (r === selected) {
      // The label where the ray leaves the arena, if it does (the ray is clipped there).
      const dx = Math.cos(yaw) * reach, dy = Math.sin(yaw) * reach;
      const W = P.arena.width_m, H = P.arena.height_m;
      let t = 1;
      if (x + dx > W) t = Math.min(t, (W - x) / dx);
      if (x + dx < 0) t = Math.min(t, -x / dx);
      if (y + dy > H) t = Math.min(t, (H - y) / dy);
      if (y + dy < 0) t = Math.min(t, -y / dy);
      t = Math.max(0, t);
      labels.push([ox + (x + dx * t) * s, oy - (y + dy * t) * s, yaw, value]);
    }
  });
  RAY_LEVELS.forEach((lv, i) => {
    ctx.strokeStyle = lv.colour;
    ctx.lineWidth = lv.width;
    ctx.stroke(paths[i]);
  });
  return labels;
}

// The selected robot's readings at its rays' ends, drawn above the robots.
function drawRayLabels(v, labels) {
  const {ctx, P, s, ox, oy} = v;
  if (!labels.length) return;
  ctx.font = '10px ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  const left = ox + 12, right = ox + P.arena.width_m * s - 12;
  const top = oy - P.arena.height_m * s + 6, bottom = oy - 6;
  for (const [x, y, yaw, value] of labels) {
    // Just beyond the ray's end, kept inside the arena.
    const tx = Math.max(left, Math.min(right, x + Math.cos(yaw) * 12));
    const ty = Math.max(top, Math.min(bottom, y - Math.sin(yaw) * 12));
    ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
    ctx.fillRect(tx - 12, ty - 6, 24, 12);
    ctx.fillStyle = '#8a2e00';
    ctx.fillText(value.toFixed(2), tx, ty);
  }
}

const LIGHT_LEVELS = [0.05, 0.25, 0.5, 0.75, Infinity].map((max) => ({max}));

function drawLightReadings(v, f) {
  const {ctx, P, s, ox, oy} = v;
  const paths = LIGHT_LEVELS.map(() => new Path2D());
  const scale = Math.max(0.6, Math.min(1.6, s * 0.037 / 20));  // marks grow with the robots
  forEachSensor(P, f, 'light', (r, k, x, y, yaw, g, value) => {
    if (Number.isNaN(value)) return;
    const lvl = levelOf(LIGHT_LEVELS, value);
    const R = (1.3 + 1.2 * lvl) * scale;
    const px = ox + x * s, py = oy - y * s;
    paths[lvl].moveTo(px + R, py);
    paths[lvl].arc(px, py, R, 0, 2 * Math.PI);
  });
  // Bright yellow with a dark rim: visible on any state colour; brighter = higher reading.
  ctx.lineWidth = 1.1;
  ctx.strokeStyle = 'rgba(40, 30, 0, 0.9)';
  LIGHT_LEVELS.forEach((lv, i) => {
    ctx.fillStyle = `rgba(255, 240, ${Math.round(150 - 30 * i)}, ${(0.45 + 0.13 * i).toFixed(2)})`;
    ctx.fill(paths[i]);
    ctx.stroke(paths[i]);
  });
}

function drawMessages(v, f) {
  const {ctx, P, drawn} = v;
  const inbox = P.inbox, N = P.N;
  const offset = inbox.offset, sender = inbox.sender;
  const lines = new Path2D(), heads = new Path2D();
  let count = 0;
  for (let r = 0; r < N && count < MAX_MESSAGE_LINES; r++) {
    const slot = f * N + r;
    let last = -2;
    for (let m = offset[slot]; m < offset[slot + 1]; m++) {
      const from = sender[m];
      if (from === last || from < 0 || from >= N) continue;  // one line per sender
      last = from;
      const x0 = drawn.px[from], y0 = drawn.py[from], x1 = drawn.px[r], y1 = drawn.py[r];
      lines.moveTo(x0, y0);
      lines.lineTo(x1, y1);
      // A dot just outside the receiver's disc shows the direction.
      const d = Math.hypot(x1 - x0, y1 - y0) || 1, back = drawn.pr[r] + 3;
      const hx = x1 - ((x1 - x0) / d) * back, hy = y1 - ((y1 - y0) / d) * back;
      heads.moveTo(hx + 2.5, hy);
      heads.arc(hx, hy, 2.5, 0, 2 * Math.PI);
      count++;
    }
  }
  if (!count) return;
  ctx.strokeStyle = 'rgba(204, 121, 167, 0.8)';
  ctx.lineWidth = 1.4;
  ctx.stroke(lines);
  ctx.fillStyle = '#a34f80';
  ctx.fill(heads);
}
