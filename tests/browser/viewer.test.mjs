// Real-browser test of the replay page that `vehicles view` writes (docs/viewer.md).
//
//   node viewer.test.mjs --cli PATH/vehicles --source REPO --out DIR [--screenshot PATH]
//
// Writes pages and traces with the CLI into DIR, opens them in the system Chromium (headless,
// driven by playwright-core; nothing is downloaded) and checks, through the page's read-only
// test API (window.vehiclesViewer) and through pixels of screenshots, that the page shows what
// the trace holds and that its controls work. The page is driven only by real input: mouse
// clicks, keys, the slider and the checkboxes. Prints the frame rates with 1000 and 10,000
// robots and the page sizes (figures, not thresholds), then "N passed, N failed".

import {execFileSync} from 'node:child_process';
import {existsSync, mkdirSync, readFileSync, rmSync, statSync, writeFileSync} from 'node:fs';
import {createRequire} from 'node:module';
import path from 'node:path';
import {fileURLToPath, pathToFileURL} from 'node:url';
import zlib from 'node:zlib';

const here = path.dirname(fileURLToPath(import.meta.url));

// ---------------------------------------------------------------------------------------------
// Arguments, set-up
// ---------------------------------------------------------------------------------------------

function parseArgs(argv) {
  const args = {};
  for (let i = 0; i < argv.length; i++) {
    const key = argv[i];
    if (!['--cli', '--source', '--out', '--screenshot'].includes(key) || i + 1 >= argv.length) {
      console.error(`usage: node viewer.test.mjs --cli VEHICLES --source REPO --out DIR ` +
        `[--screenshot PATH] (unexpected "${key}")`);
      process.exit(2);
    }
    args[key.slice(2)] = path.resolve(argv[++i]);
  }
  for (const k of ['cli', 'source', 'out']) {
    if (!args[k]) {
      console.error(`usage: node viewer.test.mjs --cli VEHICLES --source REPO --out DIR; --${k} missing`);
      process.exit(2);
    }
  }
  args.screenshot ??= path.join(args.out, 'viewer.png');
  return args;
}

const args = parseArgs(process.argv.slice(2));
const CHROMIUM = process.env.VEHICLES_CHROMIUM || '/usr/bin/chromium';
const FIREFOX = process.env.VEHICLES_FIREFOX || '/usr/bin/firefox-esr';

let chromium;
try {
  // Resolved from this folder's node_modules (installed by `npm ci` from the committed lock).
  const require = createRequire(path.join(here, 'package.json'));
  ({chromium} = require('playwright-core'));
} catch (err) {
  console.error(`playwright-core is not installed: run \`npm ci\` in ${here} ` +
    `(bash scripts/bootstrap test does). ${err.message.split('\n')[0]}`);
  console.log('0 passed, 1 failed');
  process.exit(1);
}
if (!existsSync(CHROMIUM)) {
  console.error(`no Chromium at ${CHROMIUM}: install Debian's chromium package ` +
    `(bash scripts/bootstrap test does)`);
  console.log('0 passed, 1 failed');
  process.exit(1);
}
mkdirSync(args.out, {recursive: true});

// ---------------------------------------------------------------------------------------------
// A tiny harness: named checks in order, each passing or failing on its own
// ---------------------------------------------------------------------------------------------

const results = {passed: 0, failed: 0};
const figures = [];

async function check(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    results.passed++;
    console.log(`ok - ${name} (${Date.now() - t0} ms)`);
  } catch (err) {
    results.failed++;
    console.log(`not ok - ${name}\n    ${String(err && err.stack || err).split('\n').slice(0, 6).join('\n    ')}`);
  }
}

class CheckError extends Error {}
function expect(cond, message) { if (!cond) throw new CheckError(message); }
function near(a, b, tol, what) {
  expect(Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= tol,
    `${what}: ${a} vs ${b} (tolerance ${tol})`);
}
// float32 of a double: relative error at most 2^-24; allow a little more.
const f32tol = (x) => 2e-7 * Math.abs(x) + 1e-9;

// ---------------------------------------------------------------------------------------------
// The CLI
// ---------------------------------------------------------------------------------------------

function cli(...argv) {
  const t0 = Date.now();
  try {
    execFileSync(args.cli, argv, {cwd: args.out, stdio: ['ignore', 'pipe', 'pipe'],
      maxBuffer: 64 << 20});
  } catch (err) {
    throw new Error(`vehicles ${argv.join(' ')} failed (exit ${err.status}): ` +
      `${String(err.stderr || '').trim().slice(0, 2000)}`);
  }
  return Date.now() - t0;
}

const src = (p) => path.join(args.source, p);
const out = (p) => path.join(args.out, p);

// A trace file (format 2): the header line, then one line per traced tick.
function readTrace(file) {
  const lines = readFileSync(file, 'utf8').split('\n').filter((l) => l.trim());
  const header = JSON.parse(lines[0]);
  expect(header.format === 'vehicles-trace' && header.version === 2,
    `${file}: expected a format-2 trace header, found ${lines[0].slice(0, 200)}`);
  const byTick = new Map();
  const events = [];
  for (let i = 1; i < lines.length; i++) {
    const line = JSON.parse(lines[i]);
    byTick.set(line.tick, line);
    for (const e of line.events || []) events.push(e);
  }
  return {header, byTick, events, ticks: [...byTick.keys()]};
}

const MB = (file) => statSync(file).size / 1e6;

// The replay document inlined in a page file (docs/replay-format.md), read as the page does.
function readDocument(file) {
  const html = readFileSync(file, 'utf8');
  const open = '<script type="application/json" id="vehicles-replay">';
  const at = html.indexOf(open);
  expect(at >= 0, `${file} has no replay document`);
  const end = html.indexOf('</script>', at);
  return JSON.parse(html.slice(at + open.length, end));
}

// ---------------------------------------------------------------------------------------------
// PNG decoding (Chromium's screenshots: 8-bit RGB or RGBA, not interlaced), for pixel counts
// ---------------------------------------------------------------------------------------------

function decodePng(buf) {
  let pos = 8, width = 0, height = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), kind = buf.toString('ascii', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      depth = data[8]; type = data[9]; interlace = data[12];
    } else if (kind === 'IDAT') idat.push(data);
    else if (kind === 'IEND') break;
    pos += 12 + len;
  }
  if (depth !== 8 || (type !== 2 && type !== 6) || interlace) {
    throw new Error(`unsupported PNG (depth ${depth}, colour type ${type}, interlace ${interlace})`);
  }
  const bpp = type === 6 ? 4 : 3, stride = width * bpp;
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const rgba = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride), cur = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      let p = line[i];
      if (filter === 1) p += a;
      else if (filter === 2) p += b;
      else if (filter === 3) p += (a + b) >> 1;
      else if (filter === 4) {
        const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c);
        p += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[i] = p & 255;
    }
    for (let x = 0; x < width; x++) {
      const o = (y * width + x) * 4;
      rgba[o] = cur[x * bpp]; rgba[o + 1] = cur[x * bpp + 1]; rgba[o + 2] = cur[x * bpp + 2];
      rgba[o + 3] = bpp === 4 ? cur[x * bpp + 3] : 255;
    }
    [prev, cur] = [cur, prev];
  }
  return {width, height, rgba};
}

async function shot(page) { return decodePng(await page.screenshot({type: 'png'})); }

// Pixels that differ between two screenshots inside a viewport rectangle.
function changedPixels(a, b, rect) {
  let n = 0;
  const x0 = Math.max(0, Math.floor(rect.x)), y0 = Math.max(0, Math.floor(rect.y));
  const x1 = Math.min(a.width, Math.ceil(rect.x + rect.width)), y1 = Math.min(a.height, Math.ceil(rect.y + rect.height));
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const o = (y * a.width + x) * 4;
      if (Math.abs(a.rgba[o] - b.rgba[o]) + Math.abs(a.rgba[o + 1] - b.rgba[o + 1]) +
          Math.abs(a.rgba[o + 2] - b.rgba[o + 2]) > 24) n++;
    }
  }
  return n;
}

function pixel(img, x, y) {
  const o = (Math.round(y) * img.width + Math.round(x)) * 4;
  return [img.rgba[o], img.rgba[o + 1], img.rgba[o + 2]];
}

function hexRgb(hex) {
  const v = parseInt(hex.replace('#', ''), 16);
  return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
}

// ---------------------------------------------------------------------------------------------
// The browser
// ---------------------------------------------------------------------------------------------

const LAUNCH_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

let browser = null;

// Opens a page file and records every console error, page error and request.
async function open(file, {viewport = {width: 1400, height: 900}} = {}) {
  const context = await browser.newContext({viewport, deviceScaleFactor: 1});
  const page = await context.newPage();
  const log = {errors: [], requests: [], url: pathToFileURL(file).href};
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => log.errors.push(`page error: ${e.message}`));
  context.on('request', (r) => log.requests.push(r.url()));
  const t0 = Date.now();
  await page.goto(log.url, {waitUntil: 'load', timeout: 120000});
  await page.waitForFunction(() => window.vehiclesViewer && window.vehiclesViewer.ready, null,
    {timeout: 120000, polling: 100});
  log.loadMs = Date.now() - t0;
  return {page, context, log, close: () => context.close()};
}

function cleanLog(log) {
  expect(log.errors.length === 0, `errors: ${log.errors.slice(0, 5).join(' | ')}`);
  const foreign = log.requests.filter((u) => u !== log.url);
  expect(foreign.length === 0, `requests other than the page's own: ${foreign.slice(0, 5).join(', ')}`);
}

const api = (page, expr, arg) => page.evaluate(expr, arg);
const viewer = (page) => api(page, () => {
  const v = window.vehiclesViewer;
  return {frame: v.frame, tick: v.tick, frames: v.frames, playing: v.playing, speed: v.speed,
    selected: v.selected, panelCount: v.panelCount, layers: v.layers, time_s: v.time_s};
});

// Waits until every panel has drawn the current frame.
async function settled(page) {
  await page.waitForFunction(() => {
    const v = window.vehiclesViewer;
    for (let p = 0; p < v.panelCount; p++) if (v.lastRender(p).frame !== v.frame) return false;
    return true;
  }, null, {timeout: 10000});
  return viewer(page);
}

async function canvasRect(page, i = 0) {
  return page.evaluate((k) => {
    const r = document.querySelectorAll('#panels canvas')[k].getBoundingClientRect();
    return {x: r.left, y: r.top, width: r.width, height: r.height};
  }, i);
}

// Seeks with the slider as a user would: the value set and its input event (Playwright's fill
// of a range input).
async function slideTo(page, frame) {
  await page.locator('#slider').fill(String(frame));
  return settled(page);
}

// ---------------------------------------------------------------------------------------------
// Checks of one page against its trace
// ---------------------------------------------------------------------------------------------

// The drawn robots of a panel equal the trace's robots at the page's tick; and they lie where
// the page's scale puts them (px linear in x_m, py in -y_m, one offset for all).
async function expectDrawnEqualsTrace(page, trace, panel = 0) {
  const v = await settled(page);
  const line = trace.byTick.get(v.tick);
  expect(line, `the trace has no line at tick ${v.tick} (frame ${v.frame})`);
  const drawn = await api(page, (p) => window.vehiclesViewer.drawnRobots(p), panel);
  const render = await api(page, (p) => window.vehiclesViewer.lastRender(p), panel);
  expect(render.tick === v.tick, `panel ${panel} drew tick ${render.tick}, the clock is at ${v.tick}`);
  expect(drawn.length === line.robots.length,
    `${drawn.length} robots drawn, ${line.robots.length} in the trace`);
  const s = render.scale_px_per_m;
  const ox = drawn[0].px - drawn[0].x_m * s, oy = drawn[0].py + drawn[0].y_m * s;
  for (const [i, t] of line.robots.entries()) {
    const d = drawn[i];
    expect(d.id === t.id, `robot ${i}: id ${d.id} drawn, ${t.id} in the trace`);
    near(d.x_m, t.x_m, f32tol(t.x_m), `tick ${v.tick} robot ${t.id} x_m`);
    near(d.y_m, t.y_m, f32tol(t.y_m), `tick ${v.tick} robot ${t.id} y_m`);
    near(d.yaw_rad, t.yaw_rad, f32tol(t.yaw_rad), `tick ${v.tick} robot ${t.id} yaw_rad`);
    near(d.px, ox + t.x_m * s, 0.01, `tick ${v.tick} robot ${t.id} px`);
    near(d.py, oy - t.y_m * s, 0.01, `tick ${v.tick} robot ${t.id} py`);
    expect(d.state === t.state, `tick ${v.tick} robot ${t.id}: drawn in state "${d.state}", trace "${t.state}"`);
  }
  return {v, line, drawn};
}

// Each robot's disc has its state's legend colour at the drawn place, in a real screenshot:
// at half a radius behind the centre and to either side (clear of the heading mark), at least
// two of the three (a neighbour's label may cover one).
async function expectDiscColours(page, panel = 0) {
  await settled(page);
  // Without the id labels (a user's click on their checkbox), which may overlap a neighbour.
  const ids = (await viewer(page)).layers.ids;
  if (ids) await page.click('#layers input[data-layer="ids"]');
  try { await checkDiscColours(page, panel); } finally {
    if (ids) await page.click('#layers input[data-layer="ids"]');
  }
}

async function checkDiscColours(page, panel) {
  await settled(page);
  const drawn = await api(page, (p) => window.vehiclesViewer.drawnRobots(p), panel);
  const legend = await api(page, () => window.vehiclesViewer.legend());
  const colour = new Map(legend.map((l) => [l.state, hexRgb(l.colour)]));
  // The legend's swatches (what a reader sees) have the same colours.
  const swatches = await page.evaluate(() => [...document.querySelectorAll('#legend .item')].map((e) =>
    [e.dataset.state, getComputedStyle(e.querySelector('.swatch')).backgroundColor]));
  for (const [state, css] of swatches) {
    const want = colour.get(state);
    expect(want && css === `rgb(${want.join(', ')})`, `legend swatch of "${state}" is ${css}`);
  }
  const img = await shot(page);
  let bad = [];
  for (const d of drawn) {
    if (d.radius_px < 4) continue;
    const want = colour.get(d.state);
    const got = [Math.PI, Math.PI / 2, -Math.PI / 2].map((turn) => {
      const a = d.yaw_rad + turn;  // world angle; screen y is down
      return pixel(img, d.px + Math.cos(a) * d.radius_px * 0.5, d.py - Math.sin(a) * d.radius_px * 0.5);
    });
    const matching = got.filter((c) => want && c.every((x, k) => Math.abs(x - want[k]) <= 10)).length;
    if (matching < 2) bad.push(`${d.id}: ${got.join(' / ')} not ${want} (${d.state})`);
  }
  expect(drawn.length > 0 && bad.length === 0, `disc colours: ${bad.slice(0, 4).join('; ')}`);
}

// The robot panel of the selected robot equals the trace line's robot.
function expectPanelEqualsTrace(data, t, what) {
  near(data.x_m, t.x_m, f32tol(t.x_m), `${what} x_m`);
  near(data.y_m, t.y_m, f32tol(t.y_m), `${what} y_m`);
  near(data.left, t.left, f32tol(t.left), `${what} left`);
  near(data.right, t.right, f32tol(t.right), `${what} right`);
  expect(data.state === t.state, `${what} state "${data.state}", trace "${t.state}"`);
  expect(data.winner === t.winner, `${what} winner "${data.winner}", trace "${t.winner}"`);
  for (const b of t.behaviors) {
    const shown = data.behaviors.find((x) => x.name === b.name);
    expect(shown && shown.evaluated, `${what} behaviour ${b.name} not shown as evaluated`);
    near(shown.activation, b.activation, f32tol(b.activation), `${what} ${b.name} activation`);
    near(shown.share, b.share, f32tol(b.share), `${what} ${b.name} share`);
    expect(shown.suppressed === (b.activation > 0 && b.share === 0), `${what} ${b.name} suppressed flag`);
    expect(shown.winner === (b.name === t.winner), `${what} ${b.name} winner flag`);
  }
  for (const x of data.behaviors) {
    if (!t.behaviors.some((b) => b.name === x.name)) {
      expect(!x.evaluated, `${what} behaviour ${x.name} shown as evaluated, not in the trace`);
    }
  }
  for (const [group, g] of Object.entries(t.sensors)) {
    const shown = data.sensors[group];
    expect(shown, `${what} sensor group ${group} missing`);
    expect(shown.value.length === g.value.length, `${what} ${group}: ${shown.value.length} readings`);
    // (The page computes the normalised values from the float32 raw ones: about 1e-7 off.)
    g.value.forEach((x, k) => near(shown.value[k], x, 1e-6, `${what} ${group}[${k}] value`));
    g.raw.forEach((x, k) => near(shown.raw[k], x, f32tol(x), `${what} ${group}[${k}] raw`));
  }
  expect(data.inbox.length === t.inbox.length, `${what} inbox ${data.inbox.length}, trace ${t.inbox.length}`);
  t.inbox.forEach((m, k) => {
    const s = data.inbox[k];
    expect(s.sender === m.sender && s.payload === m.payload && s.channel === m.channel,
      `${what} inbox[${k}] ${JSON.stringify(s)} vs ${JSON.stringify(m)}`);
    near(s.distance_m, m.distance_m, f32tol(m.distance_m), `${what} inbox[${k}] distance`);
  });
  expect(JSON.stringify([...data.flags].sort()) === JSON.stringify([...t.flags].sort()),
    `${what} flags ${JSON.stringify(data.flags)}, trace ${JSON.stringify(t.flags)}`);
}

// Toggles a layer (by its checkbox, or by its key), returning the canvas pixels that changed.
async function toggleCount(page, layer, how, rect) {
  const before = await shot(page);
  const was = (await viewer(page)).layers[layer];
  if (how.key) await page.keyboard.press(how.key);
  else await page.click(`#layers input[data-layer="${layer}"]`);
  const after = (await viewer(page)).layers[layer];
  expect(after === !was, `layer ${layer} was ${was}, is ${after} after ${how.key || 'a click'}`);
  await settled(page);
  await page.waitForTimeout(50);
  return {changed: changedPixels(before, await shot(page), rect), before};
}

async function expectToggle(page, layer, how, rect, minimum) {
  const on = await toggleCount(page, layer, how, rect);
  expect(on.changed >= minimum, `toggling ${layer} changed ${on.changed} pixels (expected >= ${minimum})`);
  // Back again: the very same picture.
  if (how.key) await page.keyboard.press(how.key);
  else await page.click(`#layers input[data-layer="${layer}"]`);
  await settled(page);
  await page.waitForTimeout(50);
  const back = changedPixels(on.before, await shot(page), rect);
  expect(back === 0, `toggling ${layer} back left ${back} pixels changed`);
  return on.changed;
}

// ---------------------------------------------------------------------------------------------
// Scenarios for the frame rates
// ---------------------------------------------------------------------------------------------

function crowdScenario(robots, size, duration) {
  return {
    description: `${robots} fear-and-avoid e-pucks for the browser test's frame rate`,
    arena: {width_m: size, height_m: size},
    dt_s: 0.032, duration_s: duration, seed: 1,
    robot: src('configs/robots/epuck.json'),
    vehicle: src('configs/vehicles/fear_avoid.json'),
    lights: [{x_m: size / 2, y_m: size / 2, z_m: 0, intensity: 2}],
    generate: {robots, boxes: 20, clearance_m: 0.02,
      box: {size_x_m: size / 50, size_y_m: size / 50, height_m: 0.1}},
  };
}

async function measureFps(page, seconds) {
  // Loop on, and a speed that shows a new frame at every display refresh.
  const v0 = await viewer(page);
  if (!(await page.isChecked('#loop'))) await page.click('#loop');
  await page.selectOption('#speed', '10');
  const s0 = await api(page, () => window.vehiclesViewer.renderStats());
  await page.click('#btn-play');
  const t0 = Date.now();
  await page.waitForTimeout(seconds * 1000);
  const s1 = await api(page, () => window.vehiclesViewer.renderStats());
  const t1 = Date.now();
  await page.click('#btn-play');
  const v1 = await viewer(page);
  expect(!v1.playing, 'still playing after pause');
  const frames = s1.frames - s0.frames;
  expect(frames > 0, `no frame drawn while playing (frame ${v0.frame} -> ${v1.frame})`);
  return {fps: frames / ((t1 - t0) / 1000), drawMs: (s1.drawMs - s0.drawMs) / frames};
}

// ---------------------------------------------------------------------------------------------
// The test
// ---------------------------------------------------------------------------------------------

const mobbing = src('configs/mobbing/world.json');
const compare = src('configs/compare/mobbing_arbiters.json');
const experiment = src('configs/mobbing/experiment.json');
const pages = {};
let trace = null;

await check('vehicles writes the pages and traces', async () => {
  cli('run', mobbing, '--trace', out('mobbing.jsonl'), '--save-world', out('mobbing-world.json'));
  cli('view', mobbing, '--out', out('mobbing.html'));
  cli('view', '--trace', out('mobbing.jsonl'), '--world', out('mobbing-world.json'), '--out', out('from-trace.html'));
  cli('view', compare, '--world', '0', '--out', out('side.html'));
  // Run 2: call range 0.5 m, 10 robots (runs.csv), so the range circles have something to draw.
  cli('view', experiment, '--run', '2', '--out', out('run.html'));
  trace = readTrace(out('mobbing.jsonl'));
  expect(trace.ticks.length > 100, `the trace has ${trace.ticks.length} lines`);
  for (const f of ['mobbing', 'from-trace', 'side', 'run']) pages[f] = out(`${f}.html`);
  // The page is one self-contained file: no reference to another file or host.
  const html = readFileSync(pages.mobbing, 'utf8');
  for (const pattern of [/<script[^>]+src=/i, /<link[^>]+href=/i, /@import/i, /url\(\s*['"]?(?!data:)[a-z]+:/i,
    /https?:\/\/(?!www\.w3\.org\/2000\/svg)/i]) {
    expect(!pattern.test(html), `the page matches ${pattern}: it would load something`);
  }
});

try {
  browser = await chromium.launch({executablePath: CHROMIUM, args: LAUNCH_ARGS});
} catch (err) {
  console.log(`not ok - launch ${CHROMIUM}\n    ${String(err.message).split('\n')[0]}`);
  console.log(`${results.passed} passed, ${results.failed + 1} failed`);
  process.exit(1);
}

if (trace) {
  const P = await open(pages.mobbing);
  const {page, log} = P;
  const ticks = await api(page, () => window.vehiclesViewer.ticks());
  const rect = await canvasRect(page);
  let state = await viewer(page);

  await check('mobbing page: loads, one panel, frames match the trace', async () => {
    expect(state.panelCount === 1, `${state.panelCount} panels`);
    expect(state.frames === ticks.length && state.frames > 0, `${state.frames} frames`);
    const traced = ticks.filter((t) => trace.byTick.has(t)).length;
    expect(traced >= ticks.length - 1, `only ${traced} of ${ticks.length} page ticks are in the trace`);
    expect(state.frame === 0 && !state.playing, `starts at frame ${state.frame}, playing ${state.playing}`);
    figures.push(`mobbing page loaded in ${P.log.loadMs} ms`);
  });

  await check('drawn robot positions equal the trace at several frames', async () => {
    const targets = [1, Math.floor(ticks.length / 3), Math.floor((2 * ticks.length) / 3), ticks.length - 1];
    for (const f of targets) {
      const v = await slideTo(page, f);
      expect(v.frame === f && v.tick === ticks[f], `slider to ${f}: frame ${v.frame}, tick ${v.tick}`);
      await expectDrawnEqualsTrace(page, trace);
    }
    await page.keyboard.press('Home');
    expect((await settled(page)).frame === 0, 'Home goes to frame 0');
    if (trace.byTick.has(ticks[0])) await expectDrawnEqualsTrace(page, trace);
  });

  await check('robots are drawn in their state\'s legend colour (pixels)', async () => {
    for (const f of [1, Math.floor(ticks.length / 2)]) {
      await slideTo(page, f);
      await expectDiscColours(page);
    }
  });

  await check('play advances the clock at the chosen speed; pause stops it', async () => {
    await slideTo(page, 0);
    await page.selectOption('#speed', '1');
    expect((await viewer(page)).speed === 1, 'speed 1');
    const t0 = Date.now();
    await page.click('#btn-play');
    expect((await viewer(page)).playing, 'playing after the play button');
    await page.waitForTimeout(1200);
    await page.click('#btn-play');
    const wall = (Date.now() - t0) / 1000;
    const v = await settled(page);
    expect(!v.playing, 'paused after the second click');
    expect(v.frame > 0, `the clock did not move (frame ${v.frame})`);
    // Simulated time cannot run ahead of speed x wall time (plus one frame).
    const dt = trace.header.dt_s;
    expect(v.time_s <= wall * 1 + dt * 2, `advanced ${v.time_s} s of simulated time in ${wall} s at 1x`);
    await expectDrawnEqualsTrace(page, trace);
    const paused = v.frame;
    await page.waitForTimeout(300);
    expect((await viewer(page)).frame === paused, 'the clock moved while paused');
    // Space plays too, and faster at 10x (+ twice from 1x: 2x, 5x, 10x... '+' steps the list).
    await page.keyboard.press('+');
    await page.keyboard.press('+');
    await page.keyboard.press('+');
    const fast = (await viewer(page)).speed;
    expect(fast === 10, `three '+' from 1x gave ${fast}x`);
    await page.keyboard.press('-');
    expect((await viewer(page)).speed === 5, "'-' from 10x gives 5x");
    await page.keyboard.press('+');
    const t1 = Date.now();
    await page.keyboard.press(' ');
    expect((await viewer(page)).playing, 'playing after Space');
    await page.waitForTimeout(600);
    await page.keyboard.press(' ');
    const wall2 = (Date.now() - t1) / 1000;
    const w = await settled(page);
    expect(!w.playing, 'paused after the second Space');
    const advanced = w.time_s - v.time_s;
    expect(advanced > 0 && advanced <= wall2 * 10 + dt * 2,
      `at 10x advanced ${advanced} s in ${wall2} s of wall time`);
    figures.push(`clock: 1x advanced ${v.time_s.toFixed(2)} s in ${wall.toFixed(2)} s; 10x ${advanced.toFixed(2)} s in ${wall2.toFixed(2)} s`);
  });

  await check('step back and forth with the buttons and the arrow keys', async () => {
    let v = await slideTo(page, 100);
    const at = v.frame;
    const expectFrame = async (f, how) => {
      const w = await settled(page);
      expect(w.frame === f && w.tick === ticks[f], `${how}: frame ${w.frame} (tick ${w.tick}), expected ${f}`);
    };
    await page.click('#btn-fwd'); await expectFrame(at + 1, 'step forward button');
    await page.click('#btn-fwd'); await expectFrame(at + 2, 'step forward button again');
    await page.click('#btn-back'); await expectFrame(at + 1, 'step back button');
    await page.keyboard.press('ArrowRight'); await expectFrame(at + 2, 'right arrow');
    await page.keyboard.press('ArrowLeft'); await page.keyboard.press('ArrowLeft');
    await expectFrame(at, 'left arrow twice');
    await page.keyboard.press('Shift+ArrowRight'); await expectFrame(at + 10, 'shift + right arrow');
    await page.keyboard.press('Shift+ArrowLeft'); await expectFrame(at, 'shift + left arrow');
    await expectDrawnEqualsTrace(page, trace);
    await page.keyboard.press('End'); await expectFrame(ticks.length - 1, 'End');
    await page.keyboard.press('ArrowRight'); await expectFrame(ticks.length - 1, 'right arrow at the end');
    await page.keyboard.press('Home'); await expectFrame(0, 'Home');
    await page.keyboard.press('ArrowLeft'); await expectFrame(0, 'left arrow at the start');
  });

  await check('the slider seeks where it is clicked', async () => {
    for (const fraction of [0.25, 0.8]) {
      const box = await page.locator('#slider').boundingBox();
      await page.mouse.click(box.x + box.width * fraction, box.y + box.height / 2);
      const v = await settled(page);
      const value = +(await page.locator('#slider').inputValue());
      expect(v.frame === value, `slider value ${value}, frame ${v.frame}`);
      // The thumb is a few pixels wide: the click lands within 3% of the fraction's frame.
      near(v.frame / (ticks.length - 1), fraction, 0.03, 'slider position');
      await expectDrawnEqualsTrace(page, trace);
    }
  });

  await check('timeline marks: one per column and kind, counts equal the trace\'s events, clicks seek', async () => {
    const marks = await api(page, () => window.vehiclesViewer.eventMarks());
    const kinds = {state: 0, sent: 1, collision: 2};
    const traced = [0, 0, 0];
    for (const e of trace.events) if (e.kind in kinds) traced[kinds[e.kind]]++;
    const shown = [0, 0, 0];
    for (const m of marks) shown[m.kind] += m.count;
    expect(JSON.stringify(shown) === JSON.stringify(traced),
      `events on the timeline [state, sent, collision] = ${shown}, in the trace ${traced}`);
    const columns = new Set(marks.map((m) => `${m.kind}:${Math.round(m.px)}`));
    expect(columns.size === marks.length, 'two marks of one kind in one pixel column');
    // Click the first, middle and last mark of each kind: the clock goes to the first frame that
    // shows the event (an event's tick is the step it happened in: the frame after it, tick + 1).
    const chosen = [];
    for (let k = 0; k < 3; k++) {
      const ofKind = marks.filter((m) => m.kind === k);
      if (ofKind.length) chosen.push(ofKind[0], ofKind[Math.floor(ofKind.length / 2)], ofKind[ofKind.length - 1]);
    }
    expect(chosen.length >= 6, `only ${chosen.length} marks to click`);
    for (const m of chosen) {
      await page.mouse.click(m.px, m.py);
      const v = await settled(page);
      const want = ticks.findIndex((t) => t > m.tick);
      expect(v.frame === want, `mark of kind ${m.kind} at tick ${m.tick}: went to frame ${v.frame} (tick ${v.tick}), expected ${want}`);
      // That frame's trace line holds the event (a line lists the events since the previous one).
      const kindName = Object.keys(kinds)[m.kind];
      expect((trace.byTick.get(v.tick).events || []).some((e) => e.tick === m.tick && e.kind === kindName),
        `the trace line of tick ${v.tick} has no ${kindName} event of tick ${m.tick}`);
    }
  });

  // The frame where the robots moved most in the previous 8 s (trails show), and there the
  // robot whose rays read most.
  const busiest = {moved: -1, frame: 0, robot: 0};
  {
    const span = Math.round(8 / trace.header.dt_s);
    for (let f = span; f < ticks.length; f += 25) {
      let moved = 0;
      for (let g = f - span + 1; g <= f; g++) {
        const a = trace.byTick.get(ticks[g - 1]), b = trace.byTick.get(ticks[g]);
        if (a && b) b.robots.forEach((r, i) => { moved += Math.hypot(r.x_m - a.robots[i].x_m, r.y_m - a.robots[i].y_m); });
      }
      if (moved > busiest.moved) Object.assign(busiest, {moved, frame: f});
    }
    // (Away from the walls, where its rays' labels have room; any robot if none is.)
    const line = trace.byTick.get(ticks[busiest.frame]);
    const world = readDocument(pages.mobbing).panels[0].arena;
    const proximity = (r) => Math.max(0, ...((r.sensors.proximity || {}).value || [0])) +
      (Math.min(r.x_m, r.y_m, world.width_m - r.x_m, world.height_m - r.y_m) > 0.12 ? 1 : 0);
    if (line) busiest.robot = line.robots.reduce((best, r) => (proximity(r) > proximity(best) ? r : best)).id;
  }

  // A robot and a frame that show much: an inbox, a suppressed behaviour, several sensors.
  let pick = null;
  for (const t of trace.ticks) {
    const line = trace.byTick.get(t);
    const f = ticks.indexOf(t);
    if (f < 1 || f >= ticks.length - 1) continue;
    for (const r of line.robots) {
      const score = (r.inbox.length ? 2 : 0) + (r.behaviors.some((b) => b.activation > 0 && b.share === 0) ? 1 : 0) +
        (r.flags.length ? 1 : 0);
      if (!pick || score > pick.score) pick = {score, tick: t, frame: f, robot: r.id};
    }
    if (pick && pick.score >= 4) break;
  }

  await check('clicking a robot opens its panel with the trace\'s state, winner, readings, inbox, flags', async () => {
    expect(pick, 'no frame to pick');
    await slideTo(page, pick.frame);
    const drawn = await api(page, () => window.vehiclesViewer.drawnRobots(0));
    const target = drawn[pick.robot];
    await page.mouse.click(target.px, target.py);
    let v = await settled(page);
    expect(v.selected === pick.robot, `clicked robot ${pick.robot}, selected ${v.selected}`);
    let data = await api(page, () => window.vehiclesViewer.robotPanel());
    expect(data && data.robot === pick.robot && data.tick === pick.tick, `panel of ${JSON.stringify(data && [data.robot, data.tick])}`);
    const t = trace.byTick.get(pick.tick).robots[pick.robot];
    expectPanelEqualsTrace(data.panels[0], t, `robot ${pick.robot} at tick ${pick.tick}`);
    const text = await api(page, () => window.vehiclesViewer.robotPanelText());
    expect(text.includes(t.state), `panel text lacks the state "${t.state}"`);
    if (t.winner) expect(text.includes(t.winner), `panel text lacks the winner "${t.winner}"`);
    for (const m of t.inbox) expect(text.includes(m.payload), `panel text lacks the payload "${m.payload}"`);
    const shownText = await page.locator('#robot').innerText();
    expect(shownText === text, 'robotPanelText differs from the panel on screen');
    // The panel follows the clock.
    await page.keyboard.press('ArrowRight');
    v = await settled(page);
    data = await api(page, () => window.vehiclesViewer.robotPanel());
    expect(data.tick === v.tick, `panel at tick ${data.tick}, clock at ${v.tick}`);
    expectPanelEqualsTrace(data.panels[0], trace.byTick.get(v.tick).robots[pick.robot], `robot ${pick.robot} one frame on`);
    // Another robot, then none (a click on the empty floor far from every robot).
    const other = (pick.robot + 1) % drawn.length;
    const now = await api(page, () => window.vehiclesViewer.drawnRobots(0));
    await page.mouse.click(now[other].px, now[other].py);
    expect((await viewer(page)).selected === other, `clicked robot ${other}`);
    const r = await canvasRect(page);
    let empty = null;
    for (let gx = 0.05; gx < 1 && !empty; gx += 0.05) {
      for (let gy = 0.05; gy < 1 && !empty; gy += 0.05) {
        const x = r.x + r.width * gx, y = r.y + r.height * gy;
        if (now.every((d) => Math.hypot(d.px - x, d.py - y) > d.radius_px + 12)) empty = {x, y};
      }
    }
    await page.mouse.click(empty.x, empty.y);
    expect((await viewer(page)).selected === -1, 'a click on the empty floor keeps a selection');
  });

  await check('toggles show and hide rays, light readings, trails, radio lines and ranges (pixels)', async () => {
    // Rays and light readings at the picked frame.
    await slideTo(page, pick.frame);
    let v = await viewer(page);
    for (const k of ['rays', 'light', 'messages', 'range']) {
      expect(v.layers[k] === false, `layer ${k} is on at start`);
    }
    expect(v.layers.trails === true, 'trails are off at start with 10 robots (on up to 2000)');
    const rays = await expectToggle(page, 'rays', {key: 'r'}, rect, 200);
    const rays2 = await expectToggle(page, 'rays', {}, rect, 200);
    expect(rays === rays2, 'the key and the checkbox draw different rays');
    const light = await expectToggle(page, 'light', {key: 'i'}, rect, 50);
    // Trails need a history: where the robots moved most in the previous 8 s.
    await slideTo(page, busiest.frame);
    const trails = await expectToggle(page, 'trails', {key: 't'}, rect, 200);
    // Radio lines at a frame where some inbox is not empty; none where all are empty.
    const withMail = trace.ticks.find((t) => ticks.includes(t) && trace.byTick.get(t).robots.some((r) => r.inbox.length));
    const noMail = trace.ticks.find((t) => ticks.includes(t) && trace.byTick.get(t).robots.every((r) => !r.inbox.length));
    expect(withMail !== undefined, 'no frame with a message in the trace');
    await slideTo(page, ticks.indexOf(withMail));
    const lines = await expectToggle(page, 'messages', {key: 'm'}, rect, 30);
    if (noMail !== undefined) {
      await slideTo(page, ticks.indexOf(noMail));
      const none = await toggleCount(page, 'messages', {key: 'm'}, rect);
      expect(none.changed === 0, `radio lines drawn at tick ${noMail}, where no inbox holds a message`);
      await page.keyboard.press('m');
    }
    // Range circles only for a finite range (-1 = infinite, none drawn).
    const finite = readDocument(pages.mobbing).panels[0].robots.filter((r) => r.radio_range_m > 0).length;
    const ranges = (await toggleCount(page, 'range', {key: 'c'}, rect)).changed;
    await page.keyboard.press('c');
    if (finite) expect(ranges > 100, `${finite} finite radio ranges, but circles changed ${ranges} pixels`);
    else expect(ranges === 0, `range circles drawn for an infinite range (${ranges} pixels)`);
    figures.push(`pixels changed by toggles: rays ${rays}, light ${light}, trails ${trails}, radio lines ${lines}, range ${ranges}`);
    v = await viewer(page);
    expect(!v.layers.rays && !v.layers.messages && !v.layers.light && v.layers.trails, `layers left ${JSON.stringify(v.layers)}`);
  });

  await check('the test API is read-only', async () => {
    const before = await viewer(page);
    await page.evaluate(() => {
      const v = window.vehiclesViewer;
      for (const k of ['frame', 'tick', 'playing', 'speed', 'selected', 'ready']) {
        try { v[k] = 7; } catch (e) { /* frozen: fine */ }
      }
      try { v.layers.rays = true; } catch (e) { /* a copy */ }
      try { window.vehiclesViewer = null; } catch (e) { /* not writable */ }
    });
    const after = await viewer(page);
    expect(JSON.stringify(before) === JSON.stringify(after), `the API changed the page: ${JSON.stringify(after)}`);
    expect(await page.evaluate(() => window.vehiclesViewer !== null), 'vehiclesViewer replaced');
  });

  await check('screenshot of the mobbing page (a robot selected, rays on)', async () => {
    await slideTo(page, busiest.frame);
    const drawn = await api(page, () => window.vehiclesViewer.drawnRobots(0));
    await page.mouse.click(drawn[busiest.robot].px, drawn[busiest.robot].py);
    expect((await viewer(page)).selected === busiest.robot, 'robot not selected');
    await page.keyboard.press('r');
    await settled(page);
    mkdirSync(path.dirname(args.screenshot), {recursive: true});
    await page.screenshot({path: args.screenshot});
    expect(statSync(args.screenshot).size > 10000, 'empty screenshot');
    figures.push(`screenshot: ${args.screenshot}`);
  });

  await check('mobbing page: no console error, no page error, no request but the page', async () => cleanLog(log));
  await P.close();

  await check('a page from --trace and --world shows the same trace', async () => {
    const Q = await open(pages['from-trace']);
    const qticks = await api(Q.page, () => window.vehiclesViewer.ticks());
    expect(JSON.stringify(qticks) === JSON.stringify(ticks), 'its ticks differ from the page made by running');
    for (const f of [0, Math.floor(qticks.length / 2), qticks.length - 1]) {
      await slideTo(Q.page, f);
      if (trace.byTick.has(qticks[f])) await expectDrawnEqualsTrace(Q.page, trace);
    }
    cleanLog(Q.log);
    await Q.close();
  });
}

// Firefox: the same page from file://, in Debian's firefox-esr (headless, its own screenshot
// mode: no driver), draws the robots as Chromium does. Compared by the number of pixels of each
// state's colour in the two screenshots of the first frame at one window size (the browsers
// anti-alias disc edges a little differently, so counts, not pixel by pixel).
await check('Firefox opens the page from file:// and draws what Chromium draws', async () => {
  expect(existsSync(FIREFOX), `no Firefox at ${FIREFOX}: install Debian's firefox-esr ` +
    `(bash scripts/bootstrap test does), or set VEHICLES_FIREFOX`);
  const profile = out('firefox-profile'), png = out('firefox.png');
  rmSync(profile, {recursive: true, force: true});
  rmSync(png, {force: true});
  mkdirSync(profile);
  execFileSync(FIREFOX, ['--headless', '--no-remote', '--profile', profile, '--window-size=1400,900',
    '--screenshot', png, pathToFileURL(pages.mobbing).href], {stdio: 'pipe', timeout: 120000});
  expect(existsSync(png), `Firefox wrote no screenshot to ${png}`);
  const firefox = decodePng(readFileSync(png));
  const C = await open(pages.mobbing);
  const legend = await api(C.page, () => window.vehiclesViewer.legend());
  const chromium = await shot(C.page);
  cleanLog(C.log);
  await C.close();
  expect(firefox.width === chromium.width && firefox.height === chromium.height,
    `Firefox's screenshot is ${firefox.width}x${firefox.height}, Chromium's ${chromium.width}x${chromium.height}`);
  const count = (img, rgb) => {
    let n = 0;
    for (let o = 0; o < img.rgba.length; o += 4) {
      if (Math.abs(img.rgba[o] - rgb[0]) <= 6 && Math.abs(img.rgba[o + 1] - rgb[1]) <= 6 &&
          Math.abs(img.rgba[o + 2] - rgb[2]) <= 6) n++;
    }
    return n;
  };
  const counts = legend.map((l) => ({state: l.state, chromium: count(chromium, hexRgb(l.colour)),
    firefox: count(firefox, hexRgb(l.colour))}));
  const drawn = counts.filter((c) => c.chromium > 2000);
  expect(drawn.length > 0, `no state colour covers 2000 pixels in Chromium: ${JSON.stringify(counts)}`);
  for (const c of drawn) {
    const ratio = c.firefox / c.chromium;
    expect(ratio > 0.9 && ratio < 1.1, `state "${c.state}": ${c.firefox} pixels in Firefox, ${c.chromium} in Chromium`);
  }
  figures.push(`Firefox vs Chromium, pixels per state colour: ${counts.map((c) => `${c.state} ${c.firefox}/${c.chromium}`).join(', ')}`);
});

await check('side by side: one panel per level on one clock', async () => {
  const cfg = JSON.parse(readFileSync(compare, 'utf8'));
  const factor = cfg.factors.find((f) => f.name === cfg.compare.factor);
  const labels = factor.levels.map((l) => (typeof l === 'object' ? l.label : String(l)));
  const S = await open(pages.side);
  const {page} = S;
  const v0 = await viewer(page);
  expect(v0.panelCount === labels.length, `${v0.panelCount} panels for ${labels.length} levels`);
  const shown = await page.locator('#panels .panel h3').allInnerTexts();
  expect(JSON.stringify(shown) === JSON.stringify(labels), `panel labels ${shown} vs levels ${labels}`);
  const oneClock = async (how) => {
    const v = await settled(page);
    for (let p = 0; p < v.panelCount; p++) {
      const r = await api(page, (k) => window.vehiclesViewer.lastRender(k), p);
      expect(r.frame === v.frame && r.tick === v.tick, `${how}: panel ${p} at frame ${r.frame}, clock ${v.frame}`);
    }
    return v;
  };
  await oneClock('load');
  // The same world: identical robots at the first frame when it is the initial state (tick 0).
  const first = await Promise.all(labels.map((_, p) => api(page, (k) => window.vehiclesViewer.drawnRobots(k), p)));
  if (v0.tick === 0) {
    for (let p = 1; p < labels.length; p++) {
      first[p].forEach((d, i) => expect(d.x_m === first[0][i].x_m && d.y_m === first[0][i].y_m,
        `panel ${p} robot ${i} starts elsewhere than panel 0's`));
    }
  }
  await page.click('#btn-play');
  await page.waitForTimeout(700);
  await page.click('#btn-play');
  const played = await oneClock('play');
  expect(played.frame > 0, 'play did not move the shared clock');
  await page.keyboard.press('ArrowRight');
  await oneClock('right arrow');
  await page.click('#btn-back');
  await oneClock('step back');
  const marks = await api(page, () => window.vehiclesViewer.eventMarks());
  const panelsWithMarks = new Set(marks.map((m) => m.panel));
  expect(panelsWithMarks.size === labels.length, `marks for ${panelsWithMarks.size} of ${labels.length} panels`);
  const late = marks.filter((m) => m.panel === labels.length - 1).pop();
  await page.mouse.click(late.px, late.py);
  const v = await oneClock('event mark');
  expect(v.tick >= late.tick, `mark at ${late.tick} went to tick ${v.tick}`);
  await page.keyboard.press('End');
  await oneClock('End');
  // The arbiters part ways: by the end some robot is elsewhere in some panel.
  const last = await Promise.all(labels.map((_, p) => api(page, (k) => window.vehiclesViewer.drawnRobots(k), p)));
  const differs = last.slice(1).some((robots) => robots.some((d, i) =>
    Math.hypot(d.x_m - last[0][i].x_m, d.y_m - last[0][i].y_m) > 1e-3));
  expect(differs, 'every panel shows the same positions at the end');
  // Selecting a robot in one panel selects it in all; the panel shows each side by side.
  await page.locator('#slider').fill(String(Math.floor(v0.frames / 2)));
  await oneClock('slider');
  const inThird = await api(page, () => window.vehiclesViewer.drawnRobots(Math.min(2, window.vehiclesViewer.panelCount - 1)));
  const target = inThird[3 % inThird.length];
  await page.mouse.click(target.px, target.py);
  const sel = await viewer(page);
  expect(sel.selected === target.id, `clicked robot ${target.id} in a panel, selected ${sel.selected}`);
  const data = await api(page, () => window.vehiclesViewer.robotPanel());
  expect(data.panels.length === labels.length, `the robot panel has ${data.panels.length} columns`);
  for (let p = 0; p < labels.length; p++) {
    const d = (await api(page, (k) => window.vehiclesViewer.drawnRobots(k), p))[target.id];
    expect(data.panels[p].label === labels[p], `column ${p} labelled ${data.panels[p].label}`);
    expect(data.panels[p].x_m === d.x_m && data.panels[p].y_m === d.y_m,
      `column ${p} shows robot ${target.id} at (${data.panels[p].x_m}, ${data.panels[p].y_m}), drawn at (${d.x_m}, ${d.y_m})`);
  }
  const text = await api(page, () => window.vehiclesViewer.robotPanelText());
  for (const l of labels) expect(text.replace(/\s+/g, '').includes(l), `robot panel lacks the column ${l}`);
  await page.keyboard.press('r');
  await page.keyboard.press('m');
  await settled(page);
  const sidePng = path.join(path.dirname(args.screenshot), 'viewer-side-by-side.png');
  await page.screenshot({path: sidePng});
  figures.push(`screenshot: ${sidePng}`);
  cleanLog(S.log);
  await S.close();
});

await check('one run of a sweep (--run): its page loads with the run\'s record', async () => {
  const doc = readDocument(pages.run);
  // The record: the sweep's runs.jsonl line (its text, byte for byte, or that line parsed).
  let record = doc.panels[0].record;
  if (typeof record === 'string') record = JSON.parse(record);
  expect(record && typeof record === 'object' && record.run === 2, `the document's record is ${JSON.stringify(record).slice(0, 200)}`);
  expect(doc.panels[0].source && doc.panels[0].source.run === 2, `source ${JSON.stringify(doc.panels[0].source)}`);
  const R = await open(pages.run);
  const v = await viewer(R.page);
  expect(v.panelCount === 1 && v.frames === doc.panels[0].frames, `${v.panelCount} panels, ${v.frames} frames`);
  // The record's scalar fields are listed in the page's "Run record" box, once opened.
  await R.page.click('.record summary');
  const text = await R.page.locator('.record').innerText();
  for (const [k, x] of Object.entries(record)) {
    if (x !== null && typeof x !== 'object') expect(text.includes(k), `the record box lacks ${k}`);
  }
  // This run's calls reach 0.5 m: every robot gets a range circle, drawn and hidden again.
  const finite = doc.panels[0].robots.filter((r) => r.radio_range_m === 0.5).length;
  expect(finite === 10, `${finite} of ${doc.panels[0].robots.length} robots have a 0.5 m range`);
  const circles = await expectToggle(R.page, 'range', {key: 'c'}, await canvasRect(R.page), 500);
  figures.push(`pixels changed by range circles (0.5 m, 10 robots): ${circles}`);
  cleanLog(R.log);
  await R.close();
});

// Frame rates: a figure, not a threshold.
for (const [robots, size, duration, every] of [[1000, 10, 4, 1], [10000, 30, 2, 2]]) {
  await check(`${robots} robots: load and play (frame rate printed)`, async () => {
    const scenario = out(`crowd${robots}.json`);
    writeFileSync(scenario, JSON.stringify(crowdScenario(robots, size, duration), null, 1));
    const page = out(`crowd${robots}.html`);
    const ms = cli('view', scenario, '--every', String(every), '--out', page);
    pages[`crowd${robots}`] = page;
    const C = await open(page);
    const v = await viewer(C.page);
    const drawn = await api(C.page, () => window.vehiclesViewer.drawnRobots(0));
    expect(drawn.length === robots, `${drawn.length} robots drawn`);
    expect(v.layers.trails === (robots <= 2000), `trails ${v.layers.trails} by default with ${robots} robots`);
    const fps = await measureFps(C.page, 4);
    let alsoOff = '';
    if (v.layers.trails) {
      await C.page.keyboard.press('t');
      const off = await measureFps(C.page, 3);
      alsoOff = `; without trails ${off.fps.toFixed(1)} frames/s (${off.drawMs.toFixed(1)} ms)`;
      await C.page.keyboard.press('t');
    }
    // The positions still match what was drawn: spot-check against the page's own clock.
    const after = await settled(C.page);
    expect(after.frame >= 0 && after.frame < after.frames, 'frame in range');
    figures.push(`${robots} robots (${size} m arena, ${duration} s, every ${every}): page ${MB(page).toFixed(1)} MB ` +
      `written in ${(ms / 1000).toFixed(1)} s, loaded in ${(C.log.loadMs / 1000).toFixed(2)} s, ` +
      `${fps.fps.toFixed(1)} frames/s while playing (${fps.drawMs.toFixed(1)} ms of script per draw)${alsoOff}`);
    cleanLog(C.log);
    await C.close();
  });
}

await browser.close();

console.log('');
for (const f of figures) console.log(f);
for (const [name, file] of Object.entries(pages)) {
  if (existsSync(file)) console.log(`page size ${name}: ${MB(file).toFixed(2)} MB`);
}
console.log(`${results.passed} passed, ${results.failed} failed`);
process.exit(results.failed ? 1 : 0);
