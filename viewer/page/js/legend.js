// Legend and header.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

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
