// The page: connects to the game, draws it every animation frame, keeps the HUD, the
// score list and the hotkey card, and exposes `window.qsr` (state, screen positions,
// the commands sent, draw timings) for the browser tests.

import { game, connect, on, send } from './net.js';
import { camera, clampCamera, draw, drawMinimap, prepareMap, centreOn, toScreen, drawnAt, isOwn, COLORS } from './render.js';
import { ui, install, panCamera, hotkeyRows, marker } from './controls.js';

const view = document.getElementById('view');
const ctx = view.getContext('2d');
const minimap = document.getElementById('minimap');
const mctx = minimap.getContext('2d');
const $ = (id) => document.getElementById(id);

const drawTimes = [];   // ms per draw of the view and minimap
const rafGaps = [];     // ms between animation frames (the page's refresh as it ran)
const perf = { drawTimes, rafGaps, get frameGaps() { return game.frameGaps; } };

function logLine(text) {
  const d = document.createElement('div');
  d.textContent = text;
  $('log').prepend(d);
  while ($('log').childElementCount > 30) $('log').lastChild.remove();
}

function banner(text) {
  const b = $('banner');
  b.hidden = !text;
  b.textContent = text || '';
}

const seconds = (frames) => {
  const s = frames / (game.start ? game.start.frame_rate : 23.81);
  return `${Math.floor(s / 60)}:${String(Math.floor(s % 60)).padStart(2, '0')}`;
};

function hud() {
  const f = game.frame, st = game.state;
  if (!f) { $('hud').textContent = ''; return; }
  let wave = '';
  if (st && st.waves.length) {
    const done = st.waves.filter((w) => w <= f.frame).length;
    const next = st.waves.find((w) => w > f.frame);
    wave = ` · wave <b>${done}</b>${next != null ? ` (next in ${seconds(next - f.frame)})` : ''}`;
  }
  const limit = st ? ` / ${seconds(st.frame_limit)}` : '';
  $('hud').innerHTML = `time <b>${seconds(f.frame)}</b>${limit} · frame ${f.frame}<br>` +
    `kills <b>${f.score.kills}</b> · losses <b>${f.score.losses}</b>${wave}`;
  const sel = f.units.filter((u) => ui.selected.has(u.id));
  $('selection').textContent = sel.length === 0 ? '' : sel.length === 1
    ? `${sel[0].type.replace(/_/g, ' ')} · hp ${sel[0].hp}${sel[0].shields ? ' · shields ' + sel[0].shields : ''} · ${sel[0].order.replace('_', ' ')}`
    : `${sel.length} units selected`;
  decisionText(sel);
}

/// The selected unit's latest decision in words, when its agent explains itself.
function decisionText(sel) {
  const d = sel.length === 1 ? game.decisions.get(sel[0].id) : null;
  const box = $('decision');
  box.hidden = !d;
  if (!d) return;
  const s = game.sampled.get(d.unit);
  let what = '';
  if (s && s.candidates.length) {
    const near = s.candidates.filter((c) => c.nearest).length;
    what = `${s.candidates.length} candidate points, ${near} nearest the prediction` +
      (s.picked ? `, picked (${s.picked.x}, ${s.picked.y})` : ', none picked') +
      (s.frame !== d.frame ? ` (frame ${s.frame})` : '');
  } else if (s && s.target != null) {
    what = `matched enemy ${s.target}` + (s.frame !== d.frame ? ` (frame ${s.frame})` : '');
  }
  const dist = d.distance != null ? `, CN distance ${d.distance}` : '';
  box.innerHTML = '<div class="title"></div><b></b><div></div><div></div><div></div>';
  box.children[0].textContent = `decision · frame ${d.frame} · ${d.reference} frame, ${d.sectors} sectors`;
  box.children[1].textContent = d.action;
  box.children[2].textContent = d.words;
  box.children[3].textContent = `confidence ${d.confidence.toFixed(2)} · ${d.outcome.replace('_', ' ')}${dist}`;
  box.children[4].textContent = what;
}

function fillHotkeys() {
  $('hotkeys').innerHTML = '';
  for (const r of hotkeyRows()) {
    const tr = document.createElement('tr');
    if (r.na) tr.className = 'na';
    tr.innerHTML = '<td></td><td></td>';
    tr.children[0].textContent = r.key;
    tr.children[1].textContent = r.what;
    $('hotkeys').append(tr);
  }
}

function fillScores(list) {
  const body = $('scores').querySelector('tbody');
  body.innerHTML = '';
  for (const e of list.slice().reverse()) {
    const tr = document.createElement('tr');
    for (const v of [e.episode, e.map, e.result, e.kills, e.losses, seconds(e.frames)]) {
      const td = document.createElement('td');
      td.textContent = v;
      tr.append(td);
    }
    body.append(tr);
  }
}

on('start', (s) => {
  prepareMap(s);
  ui.selected.clear();
  ui.markers.length = 0;
  banner(null);
  centred = false;
});
let centred = false;
on('frame', (f) => {
  if (!centred) {
    const own = f.units.filter(isOwn);
    if (own.length) {
      centreOn(own.reduce((a, u) => a + u.x, 0) / own.length, own.reduce((a, u) => a + u.y, 0) / own.length);
      centred = true;
    }
  }
  // Drop dead units from the selection.
  const alive = new Set(f.units.map((u) => u.id));
  for (const id of ui.selected) if (!alive.has(id)) ui.selected.delete(id);
  hud();
});
on('end', (e) => banner(`${e.result} — kills ${e.score.kills}, losses ${e.score.losses}, ${seconds(e.frames)}. Play again?`));
on('state', (st) => {
  const sel = $('map');
  if (sel.options.length !== st.maps.length) {
    sel.innerHTML = '';
    for (const m of st.maps) sel.append(new Option(m, m));
  }
  sel.value = st.map;
  $('speed').value = String(st.speed);
  $('pause').textContent = st.paused ? 'Resume' : 'Pause';
  const what = st.mode === 'watch' ? 'watching' : st.mode === 'spectate' ? 'spectating' : st.recording ? 'recording' : 'not recording';
  $('status').textContent = `${st.player} · episode ${st.episode} · ${what}${st.paused ? ' · paused' : ''}`;
  $('timeline').hidden = st.mode !== 'watch';
  noiseState(st);
  $('again').textContent = st.mode === 'watch' ? 'From the start' : 'Play again';
  fillHotkeys();
});
/// DART noise: the controls follow what the next episode gets (unless being edited), and
/// the note above the view says, whenever the person's orders are being turned, how much.
const noiseWords = (n) => `with probability ${n.p} each move, attack-move and patrol order you give is turned about its unit by up to ±${n.turn}° before it is played; the trace keeps the order you gave`;
const sameNoise = (a, b) => (a == null && b == null) || (a != null && b != null && a.p === b.p && a.turn === b.turn);
function noiseState(st) {
  $('noise-controls').hidden = st.mode !== 'play';
  const next = st.noise_next;
  if (document.activeElement !== $('noise-p') && document.activeElement !== $('noise-turn')) {
    $('noise-on').checked = next != null;
    if (next) { $('noise-p').value = String(next.p); $('noise-turn').value = String(next.turn); }
  }
  const parts = [];
  if (st.noise) parts.push(`DART noise is on: ${noiseWords(st.noise)}.`);
  if (!sameNoise(st.noise, next)) {
    parts.push(next ? `From the next episode, noise P ${next.p}, ±${next.turn}°.` : 'From the next episode, no noise.');
  }
  $('noise-note').hidden = parts.length === 0;
  $('noise-note').textContent = parts.join(' ');
}
function sendNoise() {
  send({ type: 'noise', on: $('noise-on').checked, p: Number($('noise-p').value), turn: Number($('noise-turn').value) });
}
for (const id of ['noise-on', 'noise-p', 'noise-turn']) $(id).addEventListener('change', sendNoise);

on('scores', fillScores);
on('decisions', () => { hudKey = ''; });

// Watching a trace: the timeline (drag to seek), the episode list, the recorded orders.
let dragging = false;
on('timeline', (t) => {
  const ep = $('episode');
  if (ep.options.length !== t.lengths.length) {
    ep.innerHTML = '';
    t.lengths.forEach((n, i) => ep.append(new Option(`${i} (${seconds(n)})`, String(i))));
  }
  ep.value = String(t.episode);
  $('seek').max = String(Math.max(0, t.lengths[t.episode] - 1));
  if (!dragging) $('seek').value = String(t.frame);
});
on('frame', (f) => {
  if (game.state && game.state.mode === 'watch' && !dragging) {
    $('seek').value = String(f.frame);
    $('where').textContent = `${seconds(f.frame)} / ${seconds(Number($('seek').max) + 1)}`;
  }
});
on('orders', (o) => {
  const units = game.frame ? game.frame.units : [];
  for (const c of o.commands) {
    if (c.x != null) marker(c.x, c.y, c.type);
    else if (c.target != null) {
      const t = units.find((u) => u.id === c.target);
      if (t) marker(t.x, t.y, 'attack');
    }
  }
});
$('seek').addEventListener('input', (ev) => {
  dragging = true;
  send({ type: 'seek', episode: Number($('episode').value), frame: Number(ev.target.value) });
});
$('seek').addEventListener('change', () => { dragging = false; });
$('episode').addEventListener('change', (ev) => send({ type: 'seek', episode: Number(ev.target.value), frame: 0 }));
on('error', (m) => { logLine(m); if (!game.start) banner(m); });
on('close', () => { $('status').textContent = 'disconnected'; });

$('map').addEventListener('change', (ev) => send({ type: 'map', name: ev.target.value }));
$('again').addEventListener('click', () => send({ type: 'restart' }));
$('speed').addEventListener('change', (ev) => send({ type: 'speed', factor: Number(ev.target.value) }));
$('pause').addEventListener('click', () => send({ type: 'pause', paused: !(game.state && game.state.paused) }));

install(view, minimap, logLine);
fillHotkeys();

/// Sizes the view's drawing buffer (and the camera) to the room the layout gives it, so
/// the page fits the window; the camera keeps its centre.
function fitView() {
  const w = Math.max(320, view.clientWidth), h = Math.max(240, view.clientHeight);
  if (view.width === w && view.height === h) return;
  const cx = camera.x + camera.w / 2, cy = camera.y + camera.h / 2;
  view.width = w; view.height = h;
  camera.w = w; camera.h = h;
  camera.x = cx - w / 2; camera.y = cy - h / 2;
  if (game.start) clampCamera();
}
fitView();

let last = performance.now();
let hudKey = '';
function tick(now) {
  fitView();
  // The selection changes between game frames too (and while paused).
  const key = `${[...ui.selected].join(',')}:${game.frame ? game.frame.frame : -1}`;
  if (key !== hudKey) { hudKey = key; hud(); }
  const last0 = last;
  panCamera(now - last);
  last = now;
  const t0 = performance.now();
  draw(ctx, ui, now);
  drawMinimap(mctx, minimap.width, now);
  if (game.frame && !game.end) {
    drawTimes.push(performance.now() - t0);
    rafGaps.push(now - last0);
    if (drawTimes.length > 20000) { drawTimes.splice(0, 10000); rafGaps.splice(0, 10000); }
  }
  ui.markers = ui.markers.filter((m) => now - m.t0 < 600);
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);

const params = new URLSearchParams(location.search);
connect(params.get('name') || 'human');

// For the browser tests: the game as the page knows it, where units are on the canvas
// (client px, relative to the page), the commands sent and the draw timings.
window.qsr = {
  game, ui, camera, perf, COLORS,
  unitsOnScreen() {
    const r = view.getBoundingClientRect();
    const now = performance.now();
    return (game.frame ? game.frame.units : []).map((u) => {
      const [sx, sy] = toScreen(...drawnAt(u, now));
      return { id: u.id, type: u.type, own: isOwn(u), x: u.x, y: u.y, hp: u.hp, order: u.order,
        cx: r.left + sx, cy: r.top + sy, inView: sx >= 0 && sy >= 0 && sx < camera.w && sy < camera.h };
    });
  },
  centreOn,
  toClient(x, y) { const r = view.getBoundingClientRect(); const [sx, sy] = toScreen(x, y); return [r.left + sx, r.top + sy]; },
};
