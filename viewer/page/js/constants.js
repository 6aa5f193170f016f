// Constants: palette, event kinds, speeds, layers and drawing limits.
// Part of the replay page's one classic script (viewer/page/js/, joined in the order
// viewer/CMakeLists.txt lists; see start.js).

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
