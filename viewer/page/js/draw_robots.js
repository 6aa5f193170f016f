// Drawing the robots, their ids and the selection; one panel, then every panel.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

function drawRobots(v, f) {
  const {ctx, P, drawn} = v;
  const N = P.N, state = P.state, pose = P.pose, base = f * N;
  const S = P.states.length;
  const paths = [];
  for (let k = 0; k < S; k++) paths.push(null);
  const outline = new Path2D(), heading = new Path2D();
  let small = true;
  for (let r = 0; r < N; r++) {
    const st = state[base + r];
    const path = paths[st] || (paths[st] = new Path2D());
    const x = drawn.px[r], y = drawn.py[r], R = drawn.pr[r];
    if (R < 2) {
      // A few pixels across a square looks the same as a disc and rasterises far faster
      // (10,000 robots in a large arena).
      path.rect(x - R, y - R, 2 * R, 2 * R);
      continue;
    }
    path.moveTo(x + R, y);
    path.arc(x, y, R, 0, 2 * Math.PI);
    if (R >= 3) {
      small = false;
      outline.moveTo(x + R, y);
      outline.arc(x, y, R, 0, 2 * Math.PI);
      const yaw = pose[(base + r) * 3 + 2];
      heading.moveTo(x, y);
      heading.lineTo(x + Math.cos(yaw) * R, y - Math.sin(yaw) * R);
    }
  }
  for (let k = 0; k < paths.length; k++) {
    if (!paths[k]) continue;
    ctx.fillStyle = stateColour(P, k);
    ctx.fill(paths[k]);
  }
  if (!small) {
    ctx.strokeStyle = 'rgba(15, 20, 30, 0.75)';
    ctx.lineWidth = 1;
    ctx.stroke(outline);
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = Math.max(1.5, Math.min(3, drawn.pr[0] / 6));
    ctx.lineCap = 'round';
    ctx.stroke(heading);
    ctx.lineCap = 'butt';
  }
}

function drawIds(v) {
  const {ctx, P, drawn} = v;
  ctx.font = '600 10px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'bottom';
  ctx.lineWidth = 3;
  ctx.strokeStyle = 'rgba(255, 255, 255, 0.9)';
  ctx.fillStyle = '#1d2330';
  for (let r = 0; r < P.N; r++) {
    const x = drawn.px[r] + drawn.pr[r] * 0.75, y = drawn.py[r] - drawn.pr[r] * 0.75;
    ctx.strokeText(String(r), x, y);
    ctx.fillText(String(r), x, y);
  }
}

function drawSelection(v) {
  const {ctx, P, drawn} = v;
  if (selected < 0 || selected >= P.N) return;
  const x = drawn.px[selected], y = drawn.py[selected], R = drawn.pr[selected] + 4;
  ctx.beginPath();
  ctx.arc(x, y, R, 0, 2 * Math.PI);
  ctx.strokeStyle = '#ffffff';
  ctx.lineWidth = 5;
  ctx.stroke();
  ctx.strokeStyle = '#1d2330';
  ctx.lineWidth = 2;
  ctx.stroke();
}

// The lamps robots carry: a glow around each lamp-carrying robot, sized by the lamp's intensity
// as a fixed light's is.
function drawLamps(v) {
  const {ctx, P, drawn, s} = v;
  const lit = P.robots.filter((r) => r.lamp_intensity !== undefined);
  if (!lit.length) return;
  const maxI = Math.max(...lit.map((r) => r.lamp_intensity), 1e-12);
  const base = 0.08 * Math.min(P.arena.width_m, P.arena.height_m);
  for (const robot of lit) {
    const r = robot.id, x = drawn.px[r], y = drawn.py[r];
    const R = Math.max(drawn.pr[r] * 1.8, base * Math.sqrt(robot.lamp_intensity / maxI) * s);
    fillGlow(ctx, x, y, drawn.pr[r] * 0.5, R, [[0, 'rgba(255, 200, 40, 0.6)'],
      [1, 'rgba(255, 220, 90, 0)']]);
  }
}

function drawPanel(v, f) {
  const {ctx} = v;
  if (v.w < 2 || v.h < 2) return;
  ctx.save();
  let rayLabels = null;
  placeRobots(v, f);
  drawStatic(v);
  drawFloor(v);
  if (layers.range) drawRangeCircles(v);
  if (layers.trails) drawTrails(v, f);
  drawBoxes(v);
  drawLights(v);
  if (layers.rays) {
    // Rays stop at the walls, as the sensors' do.
    ctx.save();
    ctx.beginPath();
    ctx.rect(v.ox, v.oy - v.P.arena.height_m * v.s, v.P.arena.width_m * v.s, v.P.arena.height_m * v.s);
    ctx.clip();
    rayLabels = drawRays(v, f);
    ctx.restore();
  }
  if (layers.messages) drawMessages(v, f);
  drawLamps(v);
  drawRobots(v, f);
  if (layers.light) drawLightReadings(v, f);
  drawSelection(v);
  if (rayLabels) drawRayLabels(v, rayLabels);
  if (layers.ids) drawIds(v);
  drawWalls(v);
  drawScaleBar(v);
  ctx.restore();
  v.rect = v.canvas.getBoundingClientRect();
}

function render() {
  const t0 = performance.now();
  for (const v of views) drawPanel(v, clock.frame);
  drawTimeline();
  updateClockText();
  if (selected >= 0) updateRobotPanel();
  const ms = performance.now() - t0;
  stats.frames++;
  stats.drawMs += ms;
  stats.lastMs = ms;
}
