// The replay page of `vehicles view` (docs/viewer.md is the user guide, docs/replay-format.md
// the data it reads). Plain ES2020 in one classic script: no modules, no dependencies, no
// network, so that the page works from file:// once `vehicles view` has inlined it.
//
// Sections: constants · decode · model helpers · layout · draw · timeline · clock and controls ·
// robot panel · test API · start.
(function () {
  'use strict';

  // ===========================================================================================
  // Constants
  // ===========================================================================================

  // Okabe & Ito's palette: distinguishable with the common colour-vision deficiencies.
  const PALETTE = ['#0072B2', '#E69F00', '#009E73', '#D55E00', '#CC79A7', '#56B4E9', '#F0E442',
    '#000000'];
  const NO_STATE_COLOUR = '#8a94a3';  // state "" when other states exist (no machine)

  const EVENT_KINDS = [
    {name: 'state change', short: 'state', colour: '#0072B2'},
    {name: 'message sent', short: 'sent', colour: '#CC79A7'},
    {name: 'collision', short: 'collision', colour: '#D55E00'},
  ];

  const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10, 20, 50, 100];

  const LAYERS = [
    {key: 'trails', label: 'Trails', shortcut: 't'},
    {key: 'rays', label: 'IR rays', shortcut: 'r'},
    {key: 'light', label: 'Light readings', shortcut: 'i'},
    {key: 'messages', label: 'Radio messages', shortcut: 'm'},
    {key: 'range', label: 'Radio range', shortcut: 'c'},
    {key: 'ids', label: 'Robot ids', shortcut: ''},
  ];

  const TRAIL_SECONDS = 8;       // how far back a trail reaches
  const TRAIL_POINTS = 48;       // at most this many points per trail (subsampled, aligned)
  const TRAIL_SEGMENTS = 24000;  // and at most this many segments in all (many robots)
  const TRAIL_CHUNKS = 4;        // fading: one path per chunk, older chunks fainter
  const TRAILS_DEFAULT_MAX = 2000;  // above this many robots trails start off
  const IDS_DEFAULT_MAX = 40;
  const MAX_MESSAGE_LINES = 100000;  // radio lines drawn per panel and frame, at most

  // ===========================================================================================
  // Decode: the replay document's base64 little-endian columns into typed arrays
  // ===========================================================================================

  const LITTLE_ENDIAN = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;

  const TYPES = {
    u8: [Uint8Array, 'getUint8', 1],
    u16: [Uint16Array, 'getUint16', 2],
    i16: [Int16Array, 'getInt16', 2],
    u32: [Uint32Array, 'getUint32', 4],
    i32: [Int32Array, 'getInt32', 4],
    f32: [Float32Array, 'getFloat32', 4],
  };

  // The bytes of a base64 text, in a fresh ArrayBuffer of their own (offset 0, so any typed
  // array view of it is aligned).
  function base64Bytes(text) {
    const bin = atob(text || '');
    const n = bin.length;
    const bytes = new Uint8Array(n);
    for (let i = 0; i < n; i++) bytes[i] = bin.charCodeAt(i);
    return bytes;
  }

  // One column: `count` values of `type`; a different count is an error naming the column.
  function column(text, type, count, name) {
    if (typeof text !== 'string') throw new Error(`replay: "${name}" is missing`);
    const [Ctor, getter, size] = TYPES[type];
    const bytes = base64Bytes(text);
    if (bytes.length !== count * size) {
      throw new Error(`replay: "${name}" holds ${bytes.length} bytes, expected ${count} x ${size}`);
    }
    if (LITTLE_ENDIAN) return new Ctor(bytes.buffer, 0, count);
    const out = new Ctor(count), view = new DataView(bytes.buffer);
    for (let i = 0; i < count; i++) out[i] = view[getter](i * size, true);
    return out;
  }

  // Defines obj[key] as decoded on first use: the large columns a page may never need (the
  // readings while no ray is drawn and no robot is selected) cost nothing at load.
  function lazy(obj, key, make) {
    Object.defineProperty(obj, key, {
      configurable: true,
      enumerable: true,
      get() {
        const value = make();
        Object.defineProperty(obj, key, {value, enumerable: true});
        return value;
      },
    });
  }

  // The run's record: an object (a text holding one is read too), or null.
  function readRecord(record) {
    if (typeof record === 'string') {
      try { record = JSON.parse(record); } catch (err) { return {record}; }
    }
    return record && typeof record === 'object' ? record : null;
  }

  function decodePanel(p, index) {
    const where = `panel ${index}`;
    const F = p.frames, N = p.count;
    if (!Number.isInteger(F) || F < 1) throw new Error(`replay: ${where} has no frames`);
    if (!Number.isInteger(N) || N < 0) throw new Error(`replay: ${where} has no robot count`);
    const B = p.behaviors.length;
    const FN = F * N;
    const P = {
      index,
      label: p.label || '',
      source: p.source || {},
      record: readRecord(p.record),
      arena: p.arena,
      boxes: p.boxes || [],
      lights: p.lights || [],
      dt: p.dt_s,
      every: p.every || 1,
      models: p.models || [],
      robots: p.robots || [],
      states: p.states || [''],
      behaviors: p.behaviors || [],
      groups: p.groups || [],
      payloads: p.payloads || [],
      flags: p.flags || [],
      F, N, B,
      tick: column(p.tick, 'u32', F, 'tick'),
      pose: column(p.pose, 'f32', FN * 3, 'pose'),
      state: column(p.state, 'u16', FN, 'state'),
    };
    lazy(P, 'command', () => column(p.command, 'f32', FN * 2, 'command'));
    lazy(P, 'winner', () => column(p.winner, 'i16', FN, 'winner'));
    lazy(P, 'activation', () => column(p.activation, 'f32', FN * B, 'activation'));
    lazy(P, 'share', () => column(p.share, 'f32', FN * B, 'share'));
    lazy(P, 'flagBits', () => column(p.flag_bits, 'u32', FN, 'flag_bits'));
    // A reading's group (and a model sensor's) is a name of `groups` or its index.
    const groupIndex = (g) => (typeof g === 'number' ? g : P.groups.indexOf(g));
    P.readings = (p.readings || []).map((r, k) => {
      const group = groupIndex(r.group);
      const entry = {group, name: P.groups[group] ?? String(r.group), size: r.size};
      lazy(entry, 'raw', () => column(r.raw, 'f32', FN * r.size, `readings[${k}].raw`));
      // The normalised values: a column of their own, or (when every model normalises the group
      // alike) (raw - raw_none) / (raw_full - raw_none) in [0, 1], as the simulator computes them.
      lazy(entry, 'value', () => {
        if (r.value !== undefined) return column(r.value, 'f32', FN * r.size, `readings[${k}].value`);
        const raw = entry.raw, out = new Float32Array(raw.length);
        const none = r.raw_none, inverse = 1 / (r.raw_full - r.raw_none);
        for (let i = 0; i < raw.length; i++) {
          out[i] = Math.min(1, Math.max(0, (raw[i] - none) * inverse));  // (NaN stays NaN)
        }
        return out;
      });
      return entry;
    });
    const inbox = p.inbox || {};
    P.inbox = {};
    lazy(P.inbox, 'offset', () => column(inbox.offset, 'u32', FN + 1, 'inbox.offset'));
    const M = () => P.inbox.offset[FN];
    lazy(P.inbox, 'sender', () => column(inbox.sender, 'i32', M(), 'inbox.sender'));
    lazy(P.inbox, 'payload', () => column(inbox.payload, 'u16', M(), 'inbox.payload'));
    lazy(P.inbox, 'channel', () => column(inbox.channel, 'i16', M(), 'inbox.channel'));
    lazy(P.inbox, 'distance', () => column(inbox.distance_m, 'f32', M(), 'inbox.distance_m'));

    // Events are needed at once (the timeline); their count is that of the tick column.
    const ev = p.events || {};
    const E = base64Bytes(ev.tick).length / 4;
    P.events = {
      count: E,
      tick: column(ev.tick, 'u32', E, 'events.tick'),
      robot: column(ev.robot, 'i32', E, 'events.robot'),
      kind: column(ev.kind, 'u8', E, 'events.kind'),
      a: column(ev.a, 'i32', E, 'events.a'),
      b: column(ev.b, 'i32', E, 'events.b'),
    };

    // Per robot: its model's radius and sensor groups, resolved once.
    P.radius = new Float32Array(N);
    P.range = new Float32Array(N);
    for (let r = 0; r < N; r++) {
      const info = P.robots[r] || {};
      const model = P.models[info.model || 0] || {radius_m: 0.037, sensors: []};
      P.radius[r] = model.radius_m;
      P.range[r] = info.radio_range_m ?? -1;
    }
    P.modelSensors = P.models.map((m) => (m.sensors || []).map((s) => ({
      ...s,
      groupIndex: groupIndex(s.group),
    })));
    P.readingOf = new Map(P.readings.map((r) => [r.group, r]));
    return P;
  }

  // ===========================================================================================
  // Model helpers: frames, ticks and times
  // ===========================================================================================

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

  // ===========================================================================================
  // Layout: one canvas per panel in a grid, sized to the window
  // ===========================================================================================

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

  // ===========================================================================================
  // Draw
  // ===========================================================================================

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

  function drawBoxes(v) {
    const {ctx, P, s, ox, oy} = v;
    if (!P.boxes.length) return;
    ctx.beginPath();
    for (const b of P.boxes) {
      const c = Math.cos(b.yaw_rad || 0), sn = Math.sin(b.yaw_rad || 0);
      const hx = b.size_x_m / 2, hy = b.size_y_m / 2;
      const corners = [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]];
      corners.forEach(([u, w], i) => {
        const x = ox + (b.x_m + c * u - sn * w) * s, y = oy - (b.y_m + sn * u + c * w) * s;
        if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      });
      ctx.closePath();
    }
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
      const g = ctx.createRadialGradient(x, y, 0, x, y, r);
      g.addColorStop(0, 'rgba(255, 200, 40, 0.75)');
      g.addColorStop(0.35, 'rgba(255, 210, 70, 0.35)');
      g.addColorStop(1, 'rgba(255, 220, 90, 0)');
      ctx.fillStyle = g;
      ctx.beginPath();
      ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.fill();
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

  function drawPanel(v, f) {
    const {ctx} = v;
    if (v.w < 2 || v.h < 2) return;
    ctx.save();
    let rayLabels = null;
    placeRobots(v, f);
    drawStatic(v);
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

  // ===========================================================================================
  // Timeline: events binned per pixel column, one lane per kind (and per panel side by side)
  // ===========================================================================================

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

  // ===========================================================================================
  // Clock and controls: one clock for every panel
  // ===========================================================================================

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

  // ===========================================================================================
  // Robot panel: what the selected robot sensed, heard and decided, per panel side by side
  // ===========================================================================================

  // The panel's data for one panel at frame f (what the table shows, before formatting).
  function robotData(P, r, f) {
    const N = P.N, slot = f * N + r, B = P.B;
    const pose = P.pose, cmd = P.command;
    const winner = P.winner[slot];
    const behaviors = P.behaviors.map((name, b) => {
      const activation = P.activation[slot * B + b], share = P.share[slot * B + b];
      const evaluated = activation !== -1;
      return {name, activation, share, evaluated, winner: b === winner,
        suppressed: evaluated && activation > 0 && share === 0};
    });
    const sensors = {};
    for (const rd of P.readings) {
      const at = slot * rd.size;
      const value = Array.from(rd.value.subarray(at, at + rd.size));
      if (value.every(Number.isNaN)) continue;  // this robot lacks the group
      sensors[rd.name] = {value, raw: Array.from(rd.raw.subarray(at, at + rd.size))};
    }
    const inbox = [];
    for (let m = P.inbox.offset[slot]; m < P.inbox.offset[slot + 1]; m++) {
      inbox.push({sender: P.inbox.sender[m], payload: P.payloads[P.inbox.payload[m]] ?? '',
        channel: P.inbox.channel[m], distance_m: P.inbox.distance[m]});
    }
    const bits = P.flagBits[slot];
    const flags = P.flags.filter((_, k) => k < 32 && (bits >>> k) & 1);
    return {
      label: P.label,
      x_m: pose[slot * 3], y_m: pose[slot * 3 + 1], yaw_rad: pose[slot * 3 + 2],
      left: cmd[slot * 2], right: cmd[slot * 2 + 1],
      state: P.states[P.state[slot]] ?? '', stateIndex: P.state[slot],
      winner: winner >= 0 ? P.behaviors[winner] ?? '' : '',
      behaviors, sensors, inbox, flags,
    };
  }

  function robotPanelData() {
    if (selected < 0) return null;
    const f = clock.frame;
    return {
      robot: selected, frame: f, tick: main.tick[f], time_s: timeOfFrame(f),
      panels: panels.map((P) => (selected < P.N ? robotData(P, selected, f) : null)),
    };
  }

  const fmt = (x, d) => (Number.isNaN(x) ? '\u2013' : x.toFixed(d));
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;',
    '"': '&quot;'}[c]));

  // One table per section (so each has its own columns): a label column, then per panel the
  // section's sub-columns; side by side a header row names the panels.
  function renderRobotTable(data) {
    const multi = panels.length > 1;
    const ps = data.panels;
    const out = [];
    let open = false;
    const close = () => { if (open) out.push('</tbody></table>'); open = false; };
    if (multi) {
      out.push('<table class="heads"><colgroup><col class="label"></colgroup><thead><tr><th></th>');
      // Long level names (winner_take_all) may break after an underscore.
      for (const p of ps) out.push(`<th>${esc(p ? p.label : '').replace(/_/g, '_<wbr>')}</th>`);
      out.push('</tr></thead></table>');
    }
    // section(title, sub-column names, [label width, sub-column widths...] in %, optional).
    const section = (title, subs, widths) => {
      close();
      const n = 1 + ps.length * Math.max(1, subs.length);
      const cols = widths ? widths.map((w) => `<col style="width:${w}%">`).join('') : '<col class="label">';
      out.push(`<table><colgroup>${cols}</colgroup><tbody>` +
        `<tr class="section"><td colspan="${n}">${esc(title)}</td></tr>`);
      open = true;
      if (subs.length > 1) {
        out.push('<tr class="subs"><td></td>');
        for (let i = 0; i < ps.length; i++) for (const h of subs) out.push(`<td>${esc(h)}</td>`);
        out.push('</tr>');
      }
    };
    // row(label, p => [cell html, ...]): cells are html, already escaped.
    const row = (label, cells, cls) => {
      out.push(`<tr><td>${esc(label)}</td>`);
      for (const p of ps) {
        const list = p ? cells(p) : [''];
        for (const c of list) out.push(`<td class="${cls || 'num'}">${c}</td>`);
      }
      out.push('</tr>');
    };
    // With several panels each value gets its own cell in the panel's column; one sub-column.
    section('Pose and wheels', []);
    row('x (m)', (p) => [fmt(p.x_m, 4)]);
    row('y (m)', (p) => [fmt(p.y_m, 4)]);
    row('yaw (rad)', (p) => [fmt(p.yaw_rad, 4)]);
    row('wheel left', (p) => [fmt(p.left, 3)]);
    row('wheel right', (p) => [fmt(p.right, 3)]);
    section('Controller', []);
    row('state', (p) => [
      `<span class="dot" style="background:${stateColours.get(p.state) || NO_STATE_COLOUR}"></span>` +
      `${esc(p.state || '(none)')}`], 'text');
    row('winner', (p) => [p.winner ? esc(p.winner) : '<span class="none">none</span>'], 'text');
    row('flags', (p) => [p.flags.length ? esc(p.flags.join(', ')) : '<span class="none">none</span>'],
      'text');

    // The winner and suppressed behaviours are tagged; "off" = not evaluated this tick.
    section('Behaviours', multi ? [] : ['activation', 'share', ''], multi ? null : [27, 21, 21, 31]);
    behaviorNames().forEach((name) => {
      row(name, (p) => {
        const x = p.behaviors.find((y) => y.name === name);
        if (!x || !x.evaluated) {
          return multi ? ['<span class="tag off">off</span>'] :
            ['\u2013', '\u2013', '<span class="tag off">off</span>'];
        }
        const tag = x.winner ? '<span class="tag win">winner</span>' :
          x.suppressed ? '<span class="tag sup">suppressed</span>' : '';
        if (multi) {
          const short = x.winner ? '<span class="tag win">W</span>' :
            x.suppressed ? '<span class="tag sup">S</span>' : '';
          return [`${fmt(x.activation, 2)}/${fmt(x.share, 2)}${short}`];
        }
        return [fmt(x.activation, 3), fmt(x.share, 3), tag];
      });
    });
    out.push(`<tr><td class="note" colspan="${1 + ps.length * (multi ? 1 : 3)}">` +
      (multi ? 'activation/share; W winner, S suppressed, off = not evaluated' :
        'suppressed: active but no share of the command; off: not evaluated this tick') + '</td></tr>');

    for (const rd of panels[0].readings) {
      const name = rd.name;
      if (!ps.some((p) => p && p.sensors[name])) continue;
      section(multi ? `${name}: raw, normalised` : name, multi ? [] : ['raw', 'normalised']);
      for (let k = 0; k < rd.size; k++) {
        row(`${name}[${k}]`, (p) => {
          const s = p.sensors[name];
          if (!s) return multi ? ['\u2013'] : ['\u2013', '\u2013'];
          const v = s.value[k];
          const bar = `<span class="bar" style="width:${Math.round(Math.max(0, Math.min(1, v)) * 28)}px"></span>`;
          if (multi) return [`${fmt(s.raw[k], 1)} <b>${fmt(v, 3)}</b>`];
          return [fmt(s.raw[k], 1), `${bar}${fmt(v, 3)}`];
        });
      }
    }

    const most = Math.max(0, ...ps.map((p) => (p ? p.inbox.length : 0)));
    section(`Inbox`, multi || !most ? [] : ['from', 'payload', 'ch', 'dist (m)']);
    if (!most) row('messages', () => ['<span class="none">empty</span>'], 'text');
    for (let i = 0; i < most; i++) {
      row(`#${i + 1}`, (p) => {
        const m = p.inbox[i];
        if (!m) return multi ? [''] : ['', '', '', ''];
        if (multi) return [`${m.sender}: ${esc(m.payload)} (ch ${m.channel}, ${fmt(m.distance_m, 3)} m)`];
        return [String(m.sender), esc(m.payload), String(m.channel), fmt(m.distance_m, 3)];
      }, multi ? 'text' : 'num');
    }
    close();
    return out.join('');
  }

  let shownPanel = null;  // the data the panel shows now (the test API returns it)

  function updateRobotPanel() {
    const host = el('robot');
    const title = el('robot-title');
    const data = robotPanelData();
    shownPanel = data;
    if (!data) {
      title.textContent = '';
      host.innerHTML = '<p class="hint">Click a robot to see what it sensed, heard and decided.</p>';
      return;
    }
    title.textContent = `${data.robot} \u00b7 t ${data.time_s.toFixed(3)} s`;
    host.innerHTML = renderRobotTable(data);
  }

  // ===========================================================================================
  // Legend, header
  // ===========================================================================================

  function buildLegend() {
    const host = el('legend');
    host.textContent = '';
    // The states of every panel; "" only when it is the only one.
    stateNames.forEach((name) => {
      if (name === '' && stateNames.length > 1) return;
      const item = document.createElement('span');
      item.className = 'item';
      item.dataset.state = name;
      item.innerHTML = `<span class="swatch" style="background:${stateColours.get(name)}"></span>` +
        esc(name || 'robot (no state machine)');
      host.appendChild(item);
    });
    const ev = el('event-legend');
    ev.textContent = '';
    for (const k of EVENT_KINDS) {
      const item = document.createElement('span');
      item.className = 'item';
      item.innerHTML = `<span class="swatch" style="background:${k.colour}"></span>${esc(k.name)}`;
      ev.appendChild(item);
    }
  }

  function buildHeader() {
    const title = doc.title || 'replay';
    el('title').textContent = title;
    document.title = `${title} \u00b7 vehicles replay`;
    const src = main.source || {};
    const parts = [];
    // The scenario's path, unless the title already says it.
    if (src.scenario && !title.includes(String(src.scenario))) parts.push(String(src.scenario));
    if (src.seed !== undefined) parts.push(`seed ${src.seed}`);
    if (src.run !== undefined && panels.length === 1) parts.push(`run ${src.run}`);
    if (src.level !== undefined && panels.length === 1) parts.push(`level ${src.level}`);
    parts.push(`${main.N} robot${main.N === 1 ? '' : 's'}`);
    parts.push(`dt ${main.dt} s${main.every > 1 ? `, every ${main.every} steps` : ''}`);
    el('source').textContent = parts.join(' \u00b7 ');
    el('source').title = parts.join('\n');
    if (panels.length > 1) {
      document.documentElement.style.setProperty('--side-w',
        `${Math.min(600, 150 + 86 * panels.length)}px`);
      el('robot').classList.add('multi');
    }
    buildRecord();
  }

  // The run's record (a page made with --run, or each level's side by side): its scalar fields,
  // one column per panel, in a box that opens on demand.
  function buildRecord() {
    const records = panels.map((P) => P.record);
    if (!records.some(Boolean)) return;
    const keys = [];
    for (const r of records) {
      for (const [k, x] of Object.entries(r || {})) {
        if ((x === null || typeof x !== 'object') && !keys.includes(k)) keys.push(k);
      }
    }
    // Integers (seeds, counts) exactly; other numbers to 6 significant digits.
    const cell = (x) => (x === undefined ? '' : esc(typeof x === 'number' && !Number.isInteger(x) ? +x.toPrecision(6) : x));
    const multi = panels.length > 1;
    const head = multi ? '<thead><tr><th></th>' +
      panels.map((P) => `<th>${esc(P.label).replace(/_/g, '_<wbr>')}</th>`).join('') + '</tr></thead>' : '';
    // Long names and numbers are cut to the column; their title holds them whole.
    const body = keys.map((k) => `<tr><td title="${esc(k)}">${esc(k)}</td>` +
      records.map((r) => `<td class="num" title="${cell(r ? r[k] : undefined)}">${cell(r ? r[k] : undefined)}</td>`)
        .join('') + '</tr>').join('');
    const box = document.createElement('section');
    box.className = 'box record';
    box.innerHTML = `<details><summary><h2>Run record${multi ? 's' : ''}</h2></summary>` +
      `<div class="robot${multi ? ' multi' : ''}"><table class="heads">${multi ? '<colgroup><col class="label"></colgroup>' : ''}` +
      `${head}<tbody>${body}</tbody></table></div></details>`;
    el('robot').closest('.box').before(box);
  }

  // ===========================================================================================
  // Test API: read-only views of what the page shows (docs/viewer.md)
  // ===========================================================================================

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

  // ===========================================================================================
  // Start
  // ===========================================================================================

  function fail(err) {
    const box = el('error');
    box.hidden = false;
    box.textContent = `This replay could not be shown.\n\n${err && err.message ? err.message : err}`;
    console.error(err);
  }

  function start() {
    const node = el('vehicles-replay');
    doc = JSON.parse(node.textContent);
    if (!doc || doc.format !== 'vehicles-replay') throw new Error('not a vehicles replay document');
    if (doc.version !== 1) throw new Error(`replay document version ${doc.version}; this page reads 1`);
    if (!Array.isArray(doc.panels) || !doc.panels.length) throw new Error('the replay has no panel');
    panels = doc.panels.map(decodePanel);
    main = panels[0];
    for (const P of panels) {
      if (P.F !== main.F || P.N !== main.N) {
        throw new Error(`panel "${P.label}" has ${P.F} frames of ${P.N} robots, ` +
          `the first ${main.F} of ${main.N}: side-by-side panels must match`);
      }
    }
    node.textContent = '';  // the base64 text is decoded: let it go
    assignStateColours();
    layers.trails = main.N <= TRAILS_DEFAULT_MAX;
    layers.ids = main.N <= IDS_DEFAULT_MAX;
    buildHeader();
    buildPanels();
    buildLegend();
    setupTimeline();
    setupControls();
    layout();
    seek(0);
    let pending = 0;
    const relayout = () => {
      if (pending) return;
      pending = requestAnimationFrame(() => { pending = 0; layout(); render(); });
    };
    window.addEventListener('resize', relayout);
    if (window.ResizeObserver) new ResizeObserver(relayout).observe(el('panels'));
    ready = true;
  }

  function boot() {
    try { start(); } catch (err) { fail(err); }
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', boot);
  else boot();
})();
