// Clock and controls: one clock for every panel; keys, buttons, canvas pointer.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

const clock = {frame: 0, time: 0, playing: false, speed: 1, loop: false, last: 0, raf: 0};

function seek(f, keepTime) {
  f = Math.max(0, Math.min(main.F - 1, Math.round(f)));
  clock.frame = f;
  if (!keepTime) clock.time = timeOfFrame(f);
  render();
}

function step(n) {
  if (clock.playing) setPlaying(false);
  seek(clock.frame + n);
}

function setPlaying(on) {
  if (on && clock.frame >= main.F - 1 && !clock.loop) seek(0);
  clock.playing = on;
  const b = el('btn-play');
  b.classList.toggle('playing', on);
  b.setAttribute('aria-label', on ? 'pause' : 'play');
  if (on && !clock.raf) {
    clock.last = performance.now();
    clock.raf = requestAnimationFrame(animate);
  }
}

// While playing: simulated time advances by speed x wall time; the frame shown is the last one
// at or before it. A frame is drawn only when the shown frame changes.
function animate(now) {
  clock.raf = 0;
  if (!clock.playing) return;
  const wall = Math.min(0.25, Math.max(0, (now - clock.last) / 1000));  // a hidden tab jumps
  clock.last = now;
  const start = timeOfFrame(0), end = timeOfFrame(main.F - 1);
  let t = clock.time + wall * clock.speed;
  if (t >= end) {
    if (clock.loop && end > start) {
      t = start + ((t - start) % (end - start + main.dt * main.every));
      if (t > end) t = start;
    } else {
      t = end;
      clock.playing = false;
      setPlaying(false);
    }
  }
  clock.time = t;
  const f = frameAtTick(Math.floor(t / main.dt + 1e-6));
  if (f !== clock.frame) seek(f, true); else updateClockText();
  if (clock.playing) clock.raf = requestAnimationFrame(animate);
}

function setSpeed(speed) {
  clock.speed = speed;
  el('speed').value = String(speed);
}

function changeSpeed(dir) {
  let i = SPEEDS.indexOf(clock.speed);
  if (i < 0) i = SPEEDS.indexOf(1);
  setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, i + dir))]);
}

function formatSpeed(s) { return `${s}\u00d7`; }

function clockText(f) {
  const t = timeOfFrame(f), end = timeOfFrame(main.F - 1);
  return `t ${t.toFixed(3)} / ${end.toFixed(3)} s \u00b7 tick ${main.tick[f]} \u00b7 frame ${f + 1}/${main.F}`;
}

function updateClockText() {
  const f = clock.frame;
  const slider = el('slider');
  if (+slider.value !== f) slider.value = String(f);
  el('clock').textContent = clockText(f);
}

function setLayer(key, on) {
  layers[key] = on;
  const box = document.querySelector(`#layers input[data-layer="${key}"]`);
  if (box) box.checked = on;
  render();
}

function setupControls() {
  const speed = el('speed');
  for (const s of SPEEDS) {
    const o = document.createElement('option');
    o.value = String(s);
    o.textContent = formatSpeed(s);
    speed.appendChild(o);
  }
  speed.value = '1';
  speed.addEventListener('change', () => { clock.speed = +speed.value; });

  el('btn-play').addEventListener('click', () => setPlaying(!clock.playing));
  el('btn-back').addEventListener('click', () => step(-1));
  el('btn-fwd').addEventListener('click', () => step(1));
  el('loop').addEventListener('change', (e) => { clock.loop = e.target.checked; });

  const slider = el('slider');
  slider.max = String(main.F - 1);
  // The clock's text at the last frame is the longest: fixed width, so nothing moves.
  el('clock').style.minWidth = `${clockText(main.F - 1).length + 1}ch`;
  slider.addEventListener('input', () => seek(+slider.value));

  const host = el('layers');
  for (const layer of LAYERS) {
    const label = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.dataset.layer = layer.key;
    box.checked = layers[layer.key];
    box.addEventListener('change', () => setLayer(layer.key, box.checked));
    label.appendChild(box);
    label.appendChild(document.createTextNode(` ${layer.label}`));
    if (layer.shortcut) label.title = `toggle: ${layer.shortcut.toUpperCase()}`;
    host.appendChild(label);
  }

  // Keys act on the page wherever the focus is (a focused slider or select would otherwise
  // move too), except in a text field.
  window.addEventListener('keydown', onKey, true);
  window.addEventListener('keyup', (e) => {
    if (e.key === ' ' && !isTextField(e.target)) e.preventDefault();  // no button "click"
  }, true);
}

function isTextField(t) {
  return t && (t.tagName === 'TEXTAREA' || (t.tagName === 'INPUT' && t.type === 'text'));
}

function onKey(e) {
  if (isTextField(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
  const key = e.key;
  let handled = true;
  if (key === ' ' || key === 'Spacebar') setPlaying(!clock.playing);
  else if (key === 'ArrowRight') step(e.shiftKey ? 10 : 1);
  else if (key === 'ArrowLeft') step(e.shiftKey ? -10 : -1);
  else if (key === 'Home') { if (clock.playing) setPlaying(false); seek(0); }
  else if (key === 'End') { if (clock.playing) setPlaying(false); seek(main.F - 1); }
  else if (key === '+' || key === '=') changeSpeed(1);
  else if (key === '-' || key === '_') changeSpeed(-1);
  else if (key === 'Escape') select(-1);
  else if (key === 'l' || key === 'L') { clock.loop = !clock.loop; el('loop').checked = clock.loop; }
  else {
    const layer = LAYERS.find((l) => l.shortcut && l.shortcut === key.toLowerCase());
    if (layer) setLayer(layer.key, !layers[layer.key]);
    else handled = false;
  }
  if (handled) e.preventDefault();
}

// On a canvas: a click selects the robot under it (in every panel) or clears the selection; a
// drag pans and the wheel zooms (every panel alike); a double click shows the whole arena.
// Pointer events: their coordinates are fractional (a MouseEvent's are truncated).
function setupCanvasPointer(v) {
  const c = v.canvas;
  let press = null;
  c.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    press = {x: e.clientX, y: e.clientY, camX: camera.x, camY: camera.y, moved: false};
    c.setPointerCapture(e.pointerId);
  });
  c.addEventListener('pointermove', (e) => {
    if (!press) return;
    const dx = e.clientX - press.x, dy = e.clientY - press.y;
    if (!press.moved && Math.hypot(dx, dy) < 4) return;
    press.moved = true;
    if (camera.zoom > 1) moveCamera(v, press.camX - dx / v.s, press.camY + dy / v.s);
  });
  c.addEventListener('pointerup', (e) => {
    if (press && !press.moved) onCanvasClick(v, e);
    press = null;
  });
  c.addEventListener('pointercancel', () => { press = null; });
  c.addEventListener('wheel', (e) => {
    e.preventDefault();
    const rect = c.getBoundingClientRect();
    zoomAt(v, e.clientX - rect.left, e.clientY - rect.top, Math.pow(1.0015, -e.deltaY));
  }, {passive: false});
  c.addEventListener('dblclick', resetCamera);
}

function onCanvasClick(v, e) {
  const rect = v.canvas.getBoundingClientRect();
  const x = e.clientX - rect.left, y = e.clientY - rect.top;
  const {px, py, pr} = v.drawn;
  let best = -1, bestD = Infinity;
  for (let r = 0; r < v.P.N; r++) {
    const d = Math.hypot(px[r] - x, py[r] - y);
    if (d <= Math.max(pr[r], 6) + 2 && d < bestD) { best = r; bestD = d; }
  }
  select(best);
}

function select(r) {
  selected = r;
  render();
  if (r < 0) updateRobotPanel();
}
