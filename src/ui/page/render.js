// Drawing the game on the 2-D canvas: terrain and walls, regions faintly, the fog of the
// player's vision, units as their footprint boxes in their player's colour with their type
// written, hit point / shield / cooldown bars, the selection and its orders, click
// markers, the drag box; the decision overlay of an agent that explains itself (a
// learned one, spectated); and the minimap. Positions move on with each unit's velocity
// between two game frames (at most one frame ahead), so play looks smooth at any speed.

import { game } from './net.js';

export const COLORS = {
  own: '#2f8cff',      // the player's units
  enemy: '#ff3b3b',    // everyone else's
  hp: ['#33ff33', '#ffd633', '#ff5533'],  // hit points: high, middle, low
  shields: '#66ccff',
  cooldown: '#ff9900',
  select: '#7dff7d',
  move: '#55ff55', attack: '#ff5555', attack_move: '#ffcc33',
  wall: '#3a3a40', ground: '#1e2a1c', region: 'rgba(200,200,255,0.10)',
  // The decision overlay: sectors and rings, the predicted cell, the sampled points.
  overlay: '#ff4dff', overlayCell: 'rgba(255,77,255,0.22)', candidate: '#b0b0b0', picked: '#ffffff',
};

export const camera = { x: 0, y: 0, w: 960, h: 640 };

let terrain = null;   // one pixel per 8 px walk tile

/// Builds the terrain image of a `start` message's map and centres the camera on the
/// player's units.
export function prepareMap(start) {
  const walk = start.map.walk;
  terrain = document.createElement('canvas');
  terrain.width = walk.width;
  terrain.height = walk.height;
  const t = terrain.getContext('2d');
  const img = t.createImageData(walk.width, walk.height);
  const ground = [0x1e, 0x2a, 0x1c], wall = [0x3a, 0x3a, 0x40];
  for (let y = 0; y < walk.height; y++) {
    const row = walk.rows[y] || '';
    for (let x = 0; x < walk.width; x++) {
      const c = row[x] === '#' ? wall : ground;
      const i = (y * walk.width + x) * 4;
      img.data[i] = c[0]; img.data[i + 1] = c[1]; img.data[i + 2] = c[2]; img.data[i + 3] = 255;
    }
  }
  t.putImageData(img, 0, 0);
}

export function mapSize() {
  const m = game.start && game.start.map;
  return m ? [m.width, m.height] : [1, 1];
}

export function clampCamera() {
  const [w, h] = mapSize();
  camera.x = Math.max(0, Math.min(camera.x, w - camera.w));
  camera.y = Math.max(0, Math.min(camera.y, h - camera.h));
  if (w < camera.w) camera.x = (w - camera.w) / 2;
  if (h < camera.h) camera.y = (h - camera.h) / 2;
}

export function centreOn(x, y) {
  camera.x = x - camera.w / 2;
  camera.y = y - camera.h / 2;
  clampCamera();
}

export const toScreen = (x, y) => [x - camera.x, y - camera.y];
export const toWorld = (sx, sy) => [sx + camera.x, sy + camera.y];

/// How far past the latest frame the picture is, in frames (0 to 1).
function ahead(now) {
  const st = game.state;
  if (!game.frame || game.end || (st && st.paused)) return 0;
  const fps = game.start.frame_rate * (st ? st.speed : 1);
  return Math.min(1, ((now - game.frameAt) / 1000) * fps);
}

/// Where unit `u` is drawn now (world px).
export function drawnAt(u, now) {
  const k = ahead(now);
  return [u.x + (u.vx || 0) * k, u.y + (u.vy || 0) * k];
}

export function isOwn(u) { return game.start && u.player === game.start.self_player; }

/// The unit whose box holds world point (x, y), own units last so enemies win ties.
export function unitAt(x, y, now) {
  if (!game.frame) return null;
  let best = null;
  for (const u of game.frame.units) {
    const t = game.types.get(u.type);
    if (!t) continue;
    const [ux, uy] = drawnAt(u, now);
    const [l, up, r, d] = t.dimensions;
    const m = 3;
    if (x >= ux - l - m && x <= ux + r + m && y >= uy - up - m && y <= uy + d + m) {
      if (!best || (isOwn(best) && !isOwn(u))) best = u;
    }
  }
  return best;
}

function shortName(type) { return type.replace(/^(Terran|Zerg|Protoss)_/, '').replace(/_/g, ' '); }

/// Draws the view. `ui`: {selected: Set, markers: [], box: null|{x0,y0,x1,y1}} (screen px).
export function draw(ctx, ui, now) {
  const W = camera.w, H = camera.h;
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, W, H);
  if (!game.start || !terrain) return;
  drawBackground(ctx);
  if (!game.frame) return;
  const units = game.frame.units;
  drawFog(ctx, units, now);
  // Orders of the selected units.
  ctx.setLineDash([4, 4]);
  for (const u of units) {
    if (!ui.selected.has(u.id)) continue;
    const [ux, uy] = toScreen(...drawnAt(u, now));
    let to = null, color = null;
    if (u.order_target != null) {
      const t = units.find((v) => v.id === u.order_target);
      if (t) { to = toScreen(...drawnAt(t, now)); color = COLORS.attack; }
    } else if (u.order_position) {
      to = toScreen(u.order_position.x, u.order_position.y);
      color = u.order === 'attack_move' ? COLORS.attack_move : COLORS.move;
    }
    if (to) {
      ctx.strokeStyle = color;
      ctx.beginPath(); ctx.moveTo(ux, uy); ctx.lineTo(to[0], to[1]); ctx.stroke();
    }
  }
  ctx.setLineDash([]);
  // Units.
  ctx.textAlign = 'center';
  for (const u of units) {
    const t = game.types.get(u.type);
    if (!t) continue;
    const [ux, uy] = toScreen(...drawnAt(u, now));
    const [l, up, r, d] = t.dimensions;
    const x0 = ux - l, y0 = uy - up, w = l + r + 1, h = up + d + 1;
    if (x0 > W + 40 || y0 > H + 40 || x0 + w < -40 || y0 + h < -40) continue;
    const own = isOwn(u);
    const color = own ? COLORS.own : COLORS.enemy;
    if (ui.selected.has(u.id)) {
      ctx.strokeStyle = COLORS.select;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.ellipse(ux, uy + d * 0.5, (l + r) * 0.75 + 3, (up + d) * 0.45 + 2, 0, 0, Math.PI * 2);
      ctx.stroke();
    }
    // A unit known but not seen this frame is drawn faintly.
    ctx.globalAlpha = u.visible === false ? 0.35 : 1;
    ctx.fillStyle = color;
    ctx.fillRect(x0, y0, w, h);
    ctx.strokeStyle = u.attacking ? '#fff' : '#000';
    ctx.lineWidth = 1;
    ctx.strokeRect(x0 + 0.5, y0 + 0.5, w - 1, h - 1);
    // Facing.
    ctx.strokeStyle = '#fff';
    ctx.beginPath();
    ctx.moveTo(ux, uy);
    ctx.lineTo(ux + Math.cos(u.angle || 0) * (w / 2 + 2), uy + Math.sin(u.angle || 0) * (h / 2 + 2));
    ctx.stroke();
    // Bars: shields, hit points, cooldown, above the box.
    const bw = Math.max(w, 16), bx = ux - bw / 2;
    let by = y0 - 4;
    const frac = Math.max(0, Math.min(1, u.hp / t.hp));
    ctx.fillStyle = '#000';
    ctx.fillRect(bx - 1, by - 1, bw + 2, 5);
    ctx.fillStyle = COLORS.hp[frac > 0.66 ? 0 : frac > 0.33 ? 1 : 2];
    ctx.fillRect(bx, by, bw * frac, 3);
    if (t.shields > 0) {
      by -= 4;
      ctx.fillStyle = '#000';
      ctx.fillRect(bx - 1, by - 1, bw + 2, 4);
      ctx.fillStyle = COLORS.shields;
      ctx.fillRect(bx, by, bw * Math.max(0, Math.min(1, u.shields / t.shields)), 2);
    }
    if (t.weapon && u.cooldown > 0) {
      const cy = y0 + h + 2;
      ctx.fillStyle = COLORS.cooldown;
      ctx.fillRect(bx, cy, bw * Math.min(1, u.cooldown / t.weapon.cooldown), 2);
    }
    ctx.fillStyle = '#eee';
    ctx.fillText(shortName(u.type), ux, y0 + h + 13);
    ctx.globalAlpha = 1;
  }
  ctx.textAlign = 'start';
  // Click markers: a shrinking ring where an order went.
  for (const m of ui.markers) {
    const age = (now - m.t0) / 600;
    if (age >= 1) continue;
    const [sx, sy] = toScreen(m.x, m.y);
    ctx.strokeStyle = COLORS[m.kind] || COLORS.move;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(sx, sy, 12 * (1 - age) + 2, 0, Math.PI * 2);
    ctx.stroke();
  }
  ctx.lineWidth = 1;
  // The decision overlay of the one selected unit, when its agent explains itself.
  if (ui.selected.size === 1) {
    const [id] = ui.selected;
    const d = game.decisions.get(id);
    if (d) drawDecision(ctx, d, game.sampled.get(id), units);
  }
  if (ui.box) {
    ctx.strokeStyle = COLORS.select;
    const { x0, y0, x1, y1 } = ui.box;
    ctx.strokeRect(Math.min(x0, x1) + 0.5, Math.min(y0, y1) + 0.5, Math.abs(x1 - x0), Math.abs(y1 - y0));
  }
}

/// The map bearing, radians clockwise from east, of the boundary at `k` sectors from
/// sector 0 of decision `d` (its frame's axis, reflected frames counting the other way).
function sectorBearing(d, k) {
  const deg = d.axis_degrees + (d.reflected ? -1 : 1) * k * 360 / d.sectors;
  return deg * Math.PI / 180;
}

/// The outline of distance `r` from the unit: a circle for centre distances, the unit's
/// box grown by `r` (rounded) for box distances.
function ringPath(ctx, d, sx, sy, r, dims) {
  if (d.ring_measure === 'box' && dims) {
    const [l, up, rt, dn] = dims;
    ctx.roundRect(sx - l - r, sy - up - r, l + rt + 1 + 2 * r, up + dn + 1 + 2 * r, r);
  } else {
    ctx.moveTo(sx + r, sy);
    ctx.arc(sx, sy, r, 0, Math.PI * 2);
  }
}

/// What the agent saw and chose for one unit (`d`, a `decisions` entry): its star sectors
/// (sector 0 thicker and numbered) and rings around the unit in the decision's frame, the
/// predicted sector and ring filled, the predicted action written, and from the latest
/// decision that sampled (`s`): the candidate move points (grey; those nearest the
/// prediction in the overlay colour), the one picked (white), or the matched target.
function drawDecision(ctx, d, s, units) {
  const [sx, sy] = toScreen(d.x, d.y);
  const me = units.find((u) => u.id === d.unit);
  const t = me && game.types.get(me.type);
  const dims = t ? t.dimensions : null;
  const width = d.rings.length ? d.rings[0] : 64;
  // Box distances start at the unit's box: the sectors and the predicted cell reach that
  // much further than the centre distances of a move.
  const grow = d.ring_measure === 'box' && dims ? Math.max(dims[0] + dims[2], dims[1] + dims[3]) / 2 : 0;
  const outer = (d.rings.length + 1) * width + grow;   // the sampled disc of the last, open ring
  ctx.save();
  // The predicted cell: its sector between its ring's boundaries.
  if (d.kind !== 'idle' && d.sector < d.sectors) {
    const inner = d.ring === 0 ? 0 : d.rings[d.ring - 1] + grow;
    const out = d.ring < d.rings.length ? d.rings[d.ring] + grow : outer;
    const a0 = sectorBearing(d, d.sector), a1 = sectorBearing(d, d.sector + 1);
    ctx.fillStyle = COLORS.overlayCell;
    ctx.beginPath();
    ctx.arc(sx, sy, out, a0, a1, d.reflected);
    ctx.arc(sx, sy, inner, a1, a0, !d.reflected);
    ctx.closePath();
    ctx.fill();
  }
  // Sector boundaries and rings.
  ctx.strokeStyle = COLORS.overlay;
  ctx.fillStyle = COLORS.overlay;
  ctx.font = '10px system-ui, sans-serif';
  ctx.textAlign = 'center';
  for (let k = 0; k < d.sectors; k++) {
    const a = sectorBearing(d, k);
    ctx.lineWidth = k === 0 ? 2.5 : 1;
    ctx.beginPath();
    ctx.moveTo(sx, sy);
    ctx.lineTo(sx + Math.cos(a) * outer, sy + Math.sin(a) * outer);
    ctx.stroke();
    const mid = sectorBearing(d, k + 0.5);
    ctx.fillText(String(k), sx + Math.cos(mid) * (outer + 9), sy + Math.sin(mid) * (outer + 9) + 3);
  }
  ctx.lineWidth = 2;
  ctx.beginPath();
  for (const r of d.rings) ringPath(ctx, d, sx, sy, r, dims);
  ctx.stroke();
  ctx.setLineDash([3, 3]);
  ctx.lineWidth = 1;
  ctx.beginPath();
  ringPath(ctx, d, sx, sy, outer, dims);
  ctx.stroke();
  ctx.setLineDash([]);
  // The sampled points, the pick, the matched target.
  if (s) {
    for (const c of s.candidates) {
      const [cx, cy] = toScreen(c.x, c.y);
      ctx.fillStyle = c.nearest ? COLORS.overlay : COLORS.candidate;
      const k = c.nearest ? 5 : 3;
      ctx.fillRect(Math.round(cx - k / 2), Math.round(cy - k / 2), k, k);
    }
    const [ox, oy] = toScreen(s.x, s.y);
    ctx.strokeStyle = COLORS.picked;
    ctx.lineWidth = 2;
    if (s.picked) {
      const [px, py] = toScreen(s.picked.x, s.picked.y);
      ctx.beginPath(); ctx.moveTo(ox, oy); ctx.lineTo(px, py); ctx.stroke();
      ctx.beginPath(); ctx.arc(px, py, 7, 0, Math.PI * 2); ctx.stroke();
    } else if (s.target != null) {
      const e = units.find((u) => u.id === s.target);
      if (e) {
        const [ex, ey] = toScreen(...drawnAt(e, performance.now()));
        ctx.beginPath(); ctx.moveTo(ox, oy); ctx.lineTo(ex, ey); ctx.stroke();
        ctx.beginPath(); ctx.arc(ex, ey, 14, 0, Math.PI * 2); ctx.stroke();
      }
    }
  }
  // The predicted action, under the unit.
  ctx.font = 'bold 12px system-ui, sans-serif';
  ctx.fillStyle = COLORS.overlay;
  ctx.fillText(d.action, sx, sy + outer + 22);
  ctx.restore();
}

let background = null;   // terrain and regions of the view, redrawn when the camera moves
let backgroundKey = '';

/// The terrain, walls and regions under the camera (cached: one copy per camera spot).
function drawBackground(ctx) {
  const W = camera.w, H = camera.h;
  const key = `${camera.x},${camera.y},${W},${H},${game.start.map.name}`;
  if (!background || background.width !== W || background.height !== H) {
    background = document.createElement('canvas');
    background.width = W; background.height = H;
    backgroundKey = '';
  }
  if (key !== backgroundKey) {
    backgroundKey = key;
    const b = background.getContext('2d');
    b.fillStyle = '#000';
    b.fillRect(0, 0, W, H);
    b.imageSmoothingEnabled = false;
    b.drawImage(terrain, camera.x / 8, camera.y / 8, W / 8, H / 8, 0, 0, W, H);
    b.strokeStyle = COLORS.region;
    b.fillStyle = COLORS.region;
    b.font = '10px system-ui, sans-serif';
    b.lineWidth = 1;
    for (const r of game.start.map.regions) {
      const [sx, sy] = toScreen(r.left, r.top);
      const w = r.right - r.left + 1, h = r.bottom - r.top + 1;
      if (sx > W || sy > H || sx + w < 0 || sy + h < 0) continue;
      b.strokeRect(sx + 0.5, sy + 0.5, w - 1, h - 1);
      b.fillText(r.name, sx + 3, sy + 11);
    }
  }
  ctx.drawImage(background, 0, 0);
}

const FOG_SCALE = 4;     // the fog is drawn at a quarter of the view's resolution
let fog = null;

/// Darkens what none of the player's units can see (their sight circles).
function drawFog(ctx, units, now) {
  const W = Math.ceil(camera.w / FOG_SCALE), H = Math.ceil(camera.h / FOG_SCALE);
  if (!fog || fog.width !== W || fog.height !== H) {
    fog = document.createElement('canvas');
    fog.width = W; fog.height = H;
  }
  const f = fog.getContext('2d');
  f.globalCompositeOperation = 'source-over';
  f.clearRect(0, 0, W, H);
  f.fillStyle = 'rgba(0,0,0,0.6)';
  f.fillRect(0, 0, W, H);
  f.globalCompositeOperation = 'destination-out';
  f.fillStyle = '#000';
  f.beginPath();
  for (const u of units) {
    if (!isOwn(u)) continue;
    const t = game.types.get(u.type);
    if (!t) continue;
    const [sx, sy] = toScreen(...drawnAt(u, now));
    f.moveTo(sx / FOG_SCALE + t.sight / FOG_SCALE, sy / FOG_SCALE);
    f.arc(sx / FOG_SCALE, sy / FOG_SCALE, t.sight / FOG_SCALE, 0, Math.PI * 2);
  }
  f.fill();
  ctx.imageSmoothingEnabled = true;
  ctx.drawImage(fog, 0, 0, W * FOG_SCALE, H * FOG_SCALE);
}

/// The minimap: the whole map, units as dots, the camera's rectangle.
export function drawMinimap(mctx, size, now) {
  mctx.fillStyle = '#000';
  mctx.fillRect(0, 0, size, size);
  if (!game.start || !terrain) return;
  const [w, h] = mapSize();
  const k = size / Math.max(w, h);
  mctx.imageSmoothingEnabled = false;
  mctx.drawImage(terrain, 0, 0, w * k, h * k);
  if (game.frame) {
    for (const u of game.frame.units) {
      const [x, y] = drawnAt(u, now);
      mctx.fillStyle = isOwn(u) ? COLORS.own : COLORS.enemy;
      mctx.fillRect(x * k - 1.5, y * k - 1.5, 3, 3);
    }
  }
  mctx.strokeStyle = '#fff';
  mctx.strokeRect(camera.x * k + 0.5, camera.y * k + 0.5, camera.w * k, camera.h * k);
}

/// Minimap pixel → world point.
export function minimapToWorld(mx, my, size) {
  const [w, h] = mapSize();
  const k = size / Math.max(w, h);
  return [mx / k, my / k];
}
