// The page as a client of the game: the wire protocol of bridge/PROTOCOL.md over /ws
// (hello → start → frame … → end), plus the UI's additions (state, scores; speed,
// pause, restart, map). Keeps the latest of everything the server said in `game`.

export const PROTOCOL_VERSION = 2;

export const game = {
  start: null,        // the `start` message
  types: new Map(),   // unit type name → its `unit_types` entry
  frame: null,        // the latest `frame` message
  prev: new Map(),    // unit id → its state in the frame before
  frameAt: 0,         // performance.now() when `frame` arrived
  state: null,        // the UI's `state` event
  scores: [],         // the UI's `scores` event
  timeline: null,     // watching: the `timeline` event
  end: null,          // the `end` message of the episode that ended, if any
  errors: [],         // texts of `error` messages
  sent: [],           // every `commands` sent: {frame, commands}
  frameGaps: [],      // ms between consecutive frames (the game's pace as the page sees it)
  decisions: new Map(), // spectating an agent that explains itself: unit id → its latest `decisions` entry
  sampled: new Map(),   // unit id → its latest decision that sampled move points or matched a target
};

let socket = null;
const listeners = { start: [], frame: [], end: [], state: [], scores: [], error: [], close: [], timeline: [], orders: [], decisions: [] };

export function on(kind, f) { listeners[kind].push(f); }
function emit(kind, x) { for (const f of listeners[kind]) f(x); }

export function connect(name) {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const params = new URLSearchParams(location.search);
  const q = new URLSearchParams({ ui: '1' });
  for (const k of ['map', 'speed', 'lockstep']) if (params.has(k)) q.set(k, params.get(k));
  socket = new WebSocket(`${proto}//${location.host}/ws?${q}`);
  socket.onopen = () => send({ type: 'hello', protocol: PROTOCOL_VERSION, name });
  socket.onmessage = (ev) => receive(ev.data);
  socket.onclose = () => emit('close', null);
}

export function send(msg) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(msg));
}

/// Sends commands as the answer to the latest frame; returns false when there is none.
export function sendCommands(commands) {
  if (!game.frame || game.end || commands.length === 0) return false;
  // Watching a trace or an agent: the page gives no orders.
  if (game.state && game.state.mode !== 'play') return false;
  const msg = { type: 'commands', frame: game.frame.frame, commands };
  game.sent.push({ frame: msg.frame, commands });
  send(msg);
  return true;
}

function receive(text) {
  let m;
  try { m = JSON.parse(text); } catch (e) { return; }
  switch (m.type) {
    case 'start':
      game.start = m;
      game.types = new Map(m.unit_types.map((t) => [t.type, t]));
      game.frame = null;
      game.prev = new Map();
      game.end = null;
      game.frameGaps = [];
      game.decisions = new Map();
      game.sampled = new Map();
      emit('start', m);
      break;
    case 'frame': {
      const now = performance.now();
      if (game.frame) {
        game.frameGaps.push(now - game.frameAt);
        game.prev = new Map(game.frame.units.map((u) => [u.id, u]));
      }
      game.frame = m;
      game.frameAt = now;
      emit('frame', m);
      break;
    }
    case 'end': game.end = m; emit('end', m); break;
    case 'state': game.state = m; emit('state', m); break;
    case 'scores': game.scores = m.episodes; emit('scores', m.episodes); break;
    case 'timeline': game.timeline = m; emit('timeline', m); break;
    case 'orders': emit('orders', m); break;
    case 'decisions':
      for (const d of m.decisions) {
        game.decisions.set(d.unit, d);
        if (d.candidates.length || d.target != null) game.sampled.set(d.unit, d);
      }
      emit('decisions', m);
      break;
    case 'error': game.errors.push(m.message); emit('error', m.message); break;
    default: break;
  }
}
