// Brood War's controls: left click / drag box selects (at most 12 own units), shift adds
// or removes, double click selects every own unit of that type on screen; right click is
// the smart command (attack an enemy, else move); A, M, P then a left click give an
// attack-move, move or patrol there; S stops, H holds; Ctrl+digit sets a control group,
// the digit recalls it (twice: the camera goes there); arrows, the screen edge and the
// minimap move the camera.

import { game, sendCommands, send } from './net.js';
import { camera, clampCamera, centreOn, toWorld, unitAt, isOwn, drawnAt, minimapToWorld } from './render.js';

export const MAX_SELECTION = 12;

/// What each order key gives: the wire command type, whether it needs a target click.
/// The server's `state.commands` lists what it accepts; a key whose type is not there is
/// greyed on the card and says "not available".
export const ORDER_KEYS = {
  a: { order: 'attack_move', target: true, label: 'Attack (then click a point or an enemy)' },
  m: { order: 'move', target: true, label: 'Move (then click)' },
  p: { order: 'patrol', target: true, label: 'Patrol (then click)' },
  s: { order: 'stop', target: false, label: 'Stop' },
  h: { order: 'hold', target: false, label: 'Hold position' },
};

/// The command of `order` for `unit` at world point (x, y) or on `target`.
export function commandOf(order, unit, x, y, target) {
  x = Math.round(x); y = Math.round(y);
  switch (order) {
    case 'move': return { type: 'move', unit, x, y };
    case 'attack_move': return target ? { type: 'attack', unit, target: target.id } : { type: 'attack_move', unit, x, y };
    case 'attack': return { type: 'attack', unit, target: target.id };
    case 'stop': return { type: 'stop', unit };
    case 'hold': return { type: 'hold', unit };
    case 'patrol': return { type: 'patrol', unit, x, y };
    default: return null;
  }
}

export const ui = {
  selected: new Set(),
  groups: new Map(),   // digit → [unit ids]
  markers: [],
  box: null,
  pending: null,       // order key waiting for its target click
  keys: new Set(),     // arrow keys held
  mouse: null,         // last mouse position over the view, screen px
  lastRecall: { digit: null, t: 0 },
};

let log = () => {};

function available(order) {
  const st = game.state;
  // `attack` is what an A-click on an enemy sends.
  return !st || st.commands.includes(order === 'attack_move' ? 'attack_move' : order);
}

function ownAlive(ids) {
  if (!game.frame) return [];
  const here = new Set(game.frame.units.filter(isOwn).map((u) => u.id));
  return ids.filter((id) => here.has(id));
}

function selectedUnits() {
  if (!game.frame) return [];
  return game.frame.units.filter((u) => ui.selected.has(u.id) && isOwn(u));
}

export function marker(x, y, kind) { ui.markers.push({ x, y, kind, t0: performance.now() }); }

/// Gives `order` to the selection at world (x, y) / on `target`.
function order(order, x, y, target) {
  const units = selectedUnits();
  if (units.length === 0) return;
  if (!available(order)) { log(`${order.replace('_', ' ')}: not available yet in the emulator`); return; }
  const cmds = units.map((u) => commandOf(order, u.id, x, y, target)).filter(Boolean);
  if (sendCommands(cmds) && x != null) {
    marker(target ? target.x : x, target ? target.y : y, target ? 'attack' : order);
  }
}

function setSelection(units, add) {
  if (!add) ui.selected.clear();
  for (const u of units) {
    if (ui.selected.size >= MAX_SELECTION) break;
    ui.selected.add(u.id);
  }
}

export function install(view, minimap, logger) {
  log = logger;
  let down = null;       // left button press: {sx, sy}
  let lastClick = { t: 0, id: null };
  const pos = (ev) => {
    const r = view.getBoundingClientRect();
    return [ev.clientX - r.left, ev.clientY - r.top];
  };
  view.addEventListener('contextmenu', (ev) => ev.preventDefault());
  view.addEventListener('mousedown', (ev) => {
    view.focus({ preventScroll: true });
    const [sx, sy] = pos(ev);
    const [wx, wy] = toWorld(sx, sy);
    const now = performance.now();
    if (ev.button === 2) {
      // Right click: the smart command; it also cancels a pending order key.
      if (ui.pending) { ui.pending = null; view.classList.remove('targeting'); return; }
      const t = unitAt(wx, wy, now);
      if (t && !isOwn(t)) order('attack', wx, wy, t);
      else order('move', wx, wy, null);
      return;
    }
    if (ev.button !== 0) return;
    if (ui.pending) {
      const p = ui.pending;
      ui.pending = null;
      view.classList.remove('targeting');
      const t = unitAt(wx, wy, now);
      order(p.order, wx, wy, t && !isOwn(t) && p.order === 'attack_move' ? t : null);
      return;
    }
    down = { sx, sy };
    ui.box = { x0: sx, y0: sy, x1: sx, y1: sy };
  });
  window.addEventListener('mousemove', (ev) => {
    const [sx, sy] = pos(ev);
    ui.mouse = sx >= 0 && sy >= 0 && sx < camera.w && sy < camera.h ? [sx, sy] : null;
    if (down && ui.box) { ui.box.x1 = sx; ui.box.y1 = sy; }
  });
  view.addEventListener('mouseleave', () => { ui.mouse = null; });
  window.addEventListener('mouseup', (ev) => {
    if (ev.button !== 0 || !down) return;
    const [sx, sy] = pos(ev);
    const now = performance.now();
    const box = ui.box;
    down = null;
    ui.box = null;
    if (!game.frame) return;
    if (Math.abs(box.x1 - box.x0) > 4 || Math.abs(box.y1 - box.y0) > 4) {
      const [ax, ay] = toWorld(Math.min(box.x0, sx), Math.min(box.y0, sy));
      const [bx, by] = toWorld(Math.max(box.x0, sx), Math.max(box.y0, sy));
      const inBox = game.frame.units.filter((u) => {
        if (!isOwn(u)) return false;
        const [x, y] = drawnAt(u, now);
        return x >= ax && x <= bx && y >= ay && y <= by;
      });
      if (inBox.length) setSelection(inBox, ev.shiftKey);
      return;
    }
    const [wx, wy] = toWorld(sx, sy);
    const u = unitAt(wx, wy, now);
    if (!u) { if (!ev.shiftKey) ui.selected.clear(); return; }
    if (!isOwn(u)) { ui.selected.clear(); ui.selected.add(u.id); return; }
    const double = now - lastClick.t < 350 && lastClick.id === u.id;
    lastClick = { t: now, id: u.id };
    if (double) {
      const same = game.frame.units.filter((v) => {
        if (!isOwn(v) || v.type !== u.type) return false;
        const [x, y] = drawnAt(v, now);
        return x >= camera.x && x <= camera.x + camera.w && y >= camera.y && y <= camera.y + camera.h;
      });
      setSelection([u, ...same.filter((v) => v.id !== u.id)], ev.shiftKey);
      return;
    }
    if (ev.shiftKey) {
      if (ui.selected.has(u.id)) ui.selected.delete(u.id);
      else if (ui.selected.size < MAX_SELECTION) ui.selected.add(u.id);
    } else {
      // A click on an own unit drops any enemy shown as selected.
      ui.selected.clear();
      ui.selected.add(u.id);
    }
  });
  window.addEventListener('keydown', (ev) => {
    // Typing into a field (the noise figures) gives no orders.
    if (ev.target instanceof HTMLSelectElement || (ev.target instanceof HTMLInputElement && ev.target.type !== 'checkbox')) return;
    const k = ev.key;
    if (k.startsWith('Arrow')) { ui.keys.add(k); ev.preventDefault(); return; }
    if (k === 'Escape') { ui.pending = null; view.classList.remove('targeting'); return; }
    if (k === 'Pause' || k === 'F10') {
      send({ type: 'pause', paused: !(game.state && game.state.paused) });
      ev.preventDefault();
      return;
    }
    if (/^[0-9]$/.test(k)) {
      if (ev.ctrlKey) {
        ui.groups.set(k, [...ui.selected].filter((id) => ownAlive([id]).length));
        ev.preventDefault();
      } else {
        const ids = ownAlive(ui.groups.get(k) || []);
        if (ids.length) {
          ui.selected = new Set(ids);
          const now = performance.now();
          if (ui.lastRecall.digit === k && now - ui.lastRecall.t < 400) {
            const us = selectedUnits();
            if (us.length) centreOn(us[0].x, us[0].y);
          }
          ui.lastRecall = { digit: k, t: now };
        }
      }
      return;
    }
    if (ev.ctrlKey || ev.altKey || ev.metaKey) return;
    const o = ORDER_KEYS[k.toLowerCase()];
    if (!o) return;
    if (!available(o.order)) { log(`${o.label}: not available yet in the emulator`); return; }
    if (o.target) {
      if (selectedUnits().length) { ui.pending = o; view.classList.add('targeting'); }
    } else {
      order(o.order, null, null, null);
    }
  });
  window.addEventListener('keyup', (ev) => ui.keys.delete(ev.key));
  const jump = (ev) => {
    const r = minimap.getBoundingClientRect();
    const [wx, wy] = minimapToWorld(ev.clientX - r.left, ev.clientY - r.top, minimap.width);
    centreOn(wx, wy);
  };
  let dragging = false;
  minimap.addEventListener('mousedown', (ev) => {
    if (ev.button === 2 && ui.selected.size) {
      const r = minimap.getBoundingClientRect();
      const [wx, wy] = minimapToWorld(ev.clientX - r.left, ev.clientY - r.top, minimap.width);
      order('move', wx, wy, null);
      return;
    }
    dragging = true; jump(ev);
  });
  minimap.addEventListener('contextmenu', (ev) => ev.preventDefault());
  window.addEventListener('mousemove', (ev) => { if (dragging) jump(ev); });
  window.addEventListener('mouseup', () => { dragging = false; });
}

/// Moves the camera for held arrow keys and a mouse at the screen edge; `dt` in ms.
export function panCamera(dt) {
  const speed = 0.9 * dt;  // px per ms
  let dx = 0, dy = 0;
  if (ui.keys.has('ArrowLeft')) dx -= 1;
  if (ui.keys.has('ArrowRight')) dx += 1;
  if (ui.keys.has('ArrowUp')) dy -= 1;
  if (ui.keys.has('ArrowDown')) dy += 1;
  if (ui.mouse && !ui.box) {
    const e = 6;
    if (ui.mouse[0] < e) dx -= 1;
    if (ui.mouse[0] > camera.w - e) dx += 1;
    if (ui.mouse[1] < e) dy -= 1;
    if (ui.mouse[1] > camera.h - e) dy += 1;
  }
  if (dx || dy) { camera.x += dx * speed; camera.y += dy * speed; clampCamera(); }
}

/// The hotkey card, rows greyed where the emulator lacks the command.
export function hotkeyRows() {
  const rows = [
    ['Left click / drag', 'Select (at most 12); Shift adds or removes'],
    ['Double click', 'All own units of that type on screen'],
    ['Right click', 'Smart: attack an enemy, else move'],
  ];
  const out = rows.map(([k, v]) => ({ key: k, what: v, na: false }));
  for (const [k, o] of Object.entries(ORDER_KEYS)) {
    out.push({ key: k.toUpperCase(), what: o.label + (available(o.order) ? '' : ' — not available yet'), na: !available(o.order) });
  }
  out.push({ key: 'Ctrl+0…9', what: 'Set a control group', na: false });
  out.push({ key: '0…9', what: 'Recall a group (twice: go there)', na: false });
  out.push({ key: 'Arrows, edge, minimap', what: 'Move the camera', na: false });
  out.push({ key: 'Pause / F10', what: 'Pause', na: false });
  out.push({ key: 'Esc', what: 'Cancel a pending order', na: false });
  return out;
}
