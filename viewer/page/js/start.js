// Start: decode the document, build the page, draw the first frame.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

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
