// Decode: the replay document's base64 little-endian columns into typed arrays.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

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
    floor: p.floor || null,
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
