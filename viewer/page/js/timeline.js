// Timeline: events binned per pixel column, one lane per kind (and per panel side by side).
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

const tl = {canvas: null, ctx: null, w: 0, h: 0, gx: 0, gw: 1, lanes: [], rect: null};

const TL_GUTTER = 104;   // lane labels
const TL_AXIS = 16;      // time axis under the lanes

function layoutTimeline() {
  const c = tl.canvas;
  const multi = panels.length > 1;
  const laneH = multi ? Math.max(5, Math.min(9, Math.floor(72 / (panels.length * 3)))) : 13;
  const lanes = [];
  let y = 4;
  panels.forEach((P, pi) => {
    if (multi && pi > 0) y += 4;
    EVENT_KINDS.forEach((kind, k) => {
      lanes.push({panel: pi, kind: k, y, h: laneH,
        label: multi ? (k === 1 ? P.label || `panel ${pi + 1}` : '') : kind.name});
      y += laneH + 1;
    });
  });
  const height = y + TL_AXIS;
  c.style.height = `${height}px`;
  const dpr = window.devicePixelRatio || 1;
  tl.w = c.clientWidth;
  tl.h = height;
  c.width = Math.max(1, Math.round(tl.w * dpr));
  c.height = Math.max(1, Math.round(height * dpr));
  tl.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  tl.gx = TL_GUTTER;
  tl.gw = Math.max(1, Math.floor(tl.w - TL_GUTTER - 14));
  // Bins: per lane and pixel column, the count and the first event's tick.
  const t0 = main.tick[0], span = Math.max(1, main.tick[main.F - 1] - t0);
  for (const lane of lanes) {
    lane.count = new Uint32Array(tl.gw);
    lane.first = new Float64Array(tl.gw).fill(-1);
    lane.max = 0;
  }
  panels.forEach((P, pi) => {
    const ev = P.events;
    for (let e = 0; e < ev.count; e++) {
      const kind = ev.kind[e];
      if (kind >= EVENT_KINDS.length) continue;
      const lane = lanes[pi * EVENT_KINDS.length + kind];
      // Placed where the first frame showing it is: at tick + 1 (see frameShowingEvent).
      const col = Math.max(0, Math.min(tl.gw - 1, Math.floor(((ev.tick[e] + 1 - t0) / span) * tl.gw)));
      if (lane.count[col]++ === 0 || ev.tick[e] < lane.first[col]) lane.first[col] = ev.tick[e];
      if (lane.count[col] > lane.max) lane.max = lane.count[col];
    }
  });
  tl.lanes = lanes;
}

function tickToX(t) {
  const t0 = main.tick[0], span = Math.max(1, main.tick[main.F - 1] - t0);
  return tl.gx + ((t - t0) / span) * tl.gw;
}

function drawTimeline() {
  const ctx = tl.ctx;
  if (!ctx || tl.w < 2) return;
  ctx.clearRect(0, 0, tl.w, tl.h);
  ctx.font = '11px system-ui, -apple-system, "Segoe UI", Roboto, "Noto Sans", sans-serif';
  ctx.textBaseline = 'middle';
  for (const lane of tl.lanes) {
    ctx.fillStyle = '#f3f5f8';
    ctx.fillRect(tl.gx, lane.y, tl.gw, lane.h);
    if (lane.label) {
      ctx.fillStyle = '#5f6b7a';
      ctx.textAlign = 'right';
      ctx.fillText(lane.label, tl.gx - 8, lane.y + lane.h / 2, TL_GUTTER - 14);
    }
    // One mark per column: its opacity grows with the number of events binned into it.
    const colour = EVENT_KINDS[lane.kind].colour;
    ctx.fillStyle = colour;
    const logMax = Math.log1p(lane.max || 1);
    for (let c = 0; c < tl.gw; c++) {
      const n = lane.count[c];
      if (!n) continue;
      ctx.globalAlpha = 0.45 + 0.55 * (Math.log1p(n) / logMax);
      ctx.fillRect(tl.gx + c, lane.y, 1.5, lane.h);
    }
    ctx.globalAlpha = 1;
  }
  // Time axis.
  const axisY = tl.h - TL_AXIS + 2;
  const t0s = timeOfFrame(0), t1s = timeOfFrame(main.F - 1);
  const stepS = niceLength(Math.max(1e-9, (t1s - t0s)) / Math.max(1, tl.gw / 90));
  ctx.fillStyle = '#5f6b7a';
  ctx.strokeStyle = '#c5ccd6';
  ctx.lineWidth = 1;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  ctx.beginPath();
  for (let t = Math.ceil(t0s / stepS) * stepS; t <= t1s + 1e-9; t += stepS) {
    const x = Math.round(tickToX(t / main.dt)) + 0.5;
    ctx.moveTo(x, axisY - 3);
    ctx.lineTo(x, axisY);
    ctx.fillText(`${+t.toFixed(3)} s`, x, axisY + 1);
  }
  ctx.stroke();
  // Play head.
  const x = Math.round(tickToX(main.tick[clock.frame])) + 0.5;
  ctx.strokeStyle = '#0b63b6';
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x, 1);
  ctx.lineTo(x, axisY - 1);
  ctx.stroke();
  tl.rect = tl.canvas.getBoundingClientRect();
}

// The mark nearest the pointer, within 4 pixel columns, in the lane under it (or null).
function markNear(px, py) {
  const col = Math.floor(px - tl.gx);
  const lane = tl.lanes.find((l) => py >= l.y - 1 && py <= l.y + l.h + 1);
  if (!lane) return null;
  for (let d = 0; d <= 4; d++) {
    for (const c of [col - d, col + d]) {
      if (c >= 0 && c < tl.gw && lane.count[c]) return {tick: lane.first[c]};
    }
  }
  return null;
}

function onTimelinePointer(e) {
  const rect = tl.canvas.getBoundingClientRect();
  const px = e.clientX - rect.left, py = e.clientY - rect.top;
  if (px < tl.gx - 4) return;
  const mark = e.type === 'pointerdown' ? markNear(px, py) : null;
  if (mark) {
    seek(frameShowingEvent(mark.tick));
    return;
  }
  const t0 = main.tick[0], span = Math.max(1, main.tick[main.F - 1] - t0);
  const t = t0 + Math.max(0, Math.min(1, (px - tl.gx) / tl.gw)) * span;
  seek(nearestFrame(t));
}

function nearestFrame(t) {
  const f = frameAtTick(t);
  if (f + 1 < main.F && main.tick[f + 1] - t < t - main.tick[f]) return f + 1;
  return f;
}

function setupTimeline() {
  tl.canvas = el('timeline');
  tl.ctx = tl.canvas.getContext('2d');
  // A press on a mark goes to its event; a press elsewhere, or a drag, scrubs.
  let dragging = false;
  tl.canvas.addEventListener('pointerdown', (e) => {
    dragging = true;
    tl.canvas.setPointerCapture(e.pointerId);
    onTimelinePointer(e);
  });
  tl.canvas.addEventListener('pointermove', (e) => { if (dragging) onTimelinePointer(e); });
  tl.canvas.addEventListener('pointerup', () => { dragging = false; });
  tl.canvas.addEventListener('pointercancel', () => { dragging = false; });
  tl.canvas.addEventListener('mousemove', (e) => {
    const rect = tl.canvas.getBoundingClientRect();
    const px = e.clientX - rect.left, py = e.clientY - rect.top;
    const col = Math.floor(px - tl.gx);
    const lane = tl.lanes.find((l) => py >= l.y - 1 && py <= l.y + l.h + 1);
    if (lane && col >= 0 && col < tl.gw && lane.count[col]) {
      const kind = EVENT_KINDS[lane.kind];
      const where = panels.length > 1 ? ` (${panels[lane.panel].label})` : '';
      tl.canvas.title = `${lane.count[col]} ${kind.short}${lane.count[col] > 1 ? 's' : ''}` +
        ` from t = ${(lane.first[col] * main.dt).toFixed(3)} s${where}: click to go there`;
    } else {
      tl.canvas.title = 'click or drag to seek';
    }
  });
}
