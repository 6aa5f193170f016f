// Robot panel: what the selected robot sensed, heard and decided, per panel side by side.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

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
