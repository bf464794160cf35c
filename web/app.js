// pawlink operator and viewer page: one websocket to the server (protocol v1, docs/protocol.md).
// With `#token=…` in the address the page asks for control; without it, it watches.
'use strict';

const params = new URLSearchParams(location.hash.slice(1));
const operatorToken = params.get('token');
const viewerToken = params.get('viewer');
const STALE_MS = 1000;
/** How often the page's script tells the server it runs, when the hello declares it. */
const HEARTBEAT_MS = 100;
/** The page declares a heartbeat unless its link says `heartbeat=0` (for a machine too slow to
 * keep it): the landmark models run in a worker (landmarks-worker.js), so this script keeps
 * beating while they work. `window.pawlinkHeartbeat` counts the beats and the longest gap. */
const heartbeat = params.get('heartbeat') !== '0';
const beats = { sent: 0, longestGapMs: 0, gapsOver500: 0, last: null };
window.pawlinkHeartbeat = beats;

const ui = {
  connection: document.getElementById('connection'),
  role: document.getElementById('role'),
  robot: document.getElementById('robot'),
  notice: document.getElementById('notice'),
  speed: document.getElementById('speed'),
  lastAck: document.getElementById('last-ack'),
  mode: document.getElementById('mode'),
  motion: document.getElementById('motion'),
  height: document.getElementById('height'),
  roll: document.getElementById('roll'),
  pitch: document.getElementById('pitch'),
  groundSpeed: document.getElementById('ground-speed'),
  feet: document.getElementById('feet'),
  gesture: document.getElementById('gesture'),
  pawHeight: document.getElementById('paw-height'),
  time: document.getElementById('time'),
  latency: document.getElementById('latency'),
  robotLatency: document.getElementById('robot-latency'),
  battery: document.getElementById('battery'),
  temperatures: document.getElementById('temperatures'),
  link: document.getElementById('link'),
  events: document.getElementById('events'),
  buttons: Array.from(document.querySelectorAll('button.cmd')),
};

let socket = null;
let role = null;          // granted role
let wantOperator = Boolean(operatorToken);
let nextId = 1;
const pending = new Map(); // command id -> { command, sentAt }
let lastStateAt = 0;
let retryMs = 500;
let reconnectTimer = null;
let lastAutoAsk = 0;
let refusal = null;        // the error code of the latest `error` on this connection
let recordingFailureShown = false; // the notice that this run's recording stopped, once

/** Ask the operator's page for control (this page holds the operator link but watches). */
function requestControl() {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: 'request_control', token: operatorToken }));
}

/** The operator's page: another page with the link asks for control. */
function askToHandOver(from, peer) {
  const box = document.getElementById('handover');
  document.getElementById('handover-text').textContent = `Another page (client ${from}, ${peer}) asks for control. The robot stops while control changes hands.`;
  box.hidden = false;
  const answer = (accept) => {
    box.hidden = true;
    socket.send(JSON.stringify({ type: 'handover', to: from, accept }));
  };
  document.getElementById('handover-yes').onclick = () => answer(true);
  document.getElementById('handover-no').onclick = () => answer(false);
}
let gestures = [];        // social gestures the robot can perform (from `welcome`)

function setConnection(state, text) {
  ui.connection.dataset.state = state;
  ui.connection.textContent = text;
}

function showNotice(text) {
  ui.notice.hidden = !text;
  ui.notice.textContent = text || '';
}

function updateButtons() {
  for (const button of ui.buttons) {
    const connected = socket && socket.readyState === WebSocket.OPEN && role;
    const allowed = role === 'operator' || button.dataset.viewer === 'yes';
    const possible = button.dataset.gesture !== 'yes' || gestures.includes(button.dataset.command);
    button.disabled = !(connected && allowed && possible);
    if (button.dataset.gesture === 'yes' && !gestures.includes(button.dataset.command)) {
      button.title = `${button.dataset.command}: this robot has no trained policy for it yet`;
    }
  }
}

function connect() {
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const ws = new WebSocket(`${scheme}://${location.host}/ws`);
  socket = ws;
  role = null;
  setConnection('connecting', 'Connecting…');
  updateButtons();
  ws.addEventListener('open', () => {
    // The heartbeat: the server stops a running motion when this script goes quiet (a frozen
    // or hidden tab) even while the browser still answers its pings.
    const hello = { type: 'hello', role: wantOperator ? 'operator' : 'viewer', heartbeat };
    if (wantOperator) hello.token = operatorToken;
    else if (viewerToken) hello.token = viewerToken;
    else if (window.pawlinkPairing?.token()) hello.token = window.pawlinkPairing.token();
    ws.send(JSON.stringify(hello));
  });
  ws.addEventListener('message', (e) => {
    const msg = JSON.parse(e.data);
    // Parsed once, here: the plots take the object, the 3D view (viewer.js) the text as it
    // came, which its wasm reads.
    if (msg.type === 'state') window.dispatchEvent(new CustomEvent('pawlink-state', { detail: { state: msg, text: e.data } }));
    if (msg.type === 'error') refusal = msg.code;
    handle(msg);
  });
  ws.addEventListener('close', (e) => {
    if (socket !== ws) return;
    role = null;
    beats.last = null;
    pending.clear();
    updateButtons();
    const reason = e.reason ? `: ${e.reason}` : '';
    setConnection('disconnected', `Disconnected${reason}`);
    // What the server refused, by its error code (sent just before it closed).
    const refused = refusal;
    refusal = null;
    if (refused === 'control_held') {
      // Someone else operates: watch instead. Control comes here when their page closes, or
      // when they hand it over (Ask for control).
      showNotice(`${e.reason}. Watching meanwhile; control returns here when their page closes.`);
      wantOperator = false;
      document.getElementById('ask-control').hidden = false;
    } else if (refused === 'pairing_required') {
      showNotice('This server is on the network: pair this browser with the code shown on the operator\'s page.');
      window.pawlinkPairing?.ask(() => {
        showNotice('');
        retryMs = 500;
        clearTimeout(reconnectTimer);
        connect();
      });
    } else if (refused === 'unauthorized') {
      showNotice(`The server refused this link (${e.reason}). Ask for a new operator link.`);
      wantOperator = false;
    }
    reconnectTimer = setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, 5000);
  });
}

function handle(msg) {
  switch (msg.type) {
    case 'welcome':
      refusal = null; // only a refused hello decides what the close means
      role = msg.role;
      retryMs = 500;
      setConnection('connected', 'Connected');
      ui.role.textContent = role === 'operator' ? 'You have control' : 'Watching (viewer)';
      ui.robot.textContent = `robot: ${msg.robot}`;
      gestures = Array.isArray(msg.gestures) ? msg.gestures : [];
      if (role === 'operator') showNotice('');
      // The history page reads the log with the operator's token (needed in LAN mode).
      if (role === 'operator') document.getElementById('history-link').href = `/history#token=${operatorToken}`;
      else if (!operatorToken) showNotice('Viewer page: you can watch and press E-STOP. Open the operator link to control the robot.');
      updateButtons();
      break;
    case 'state':
      showState(msg);
      // Holding the operator link while watching: take control as soon as nobody has it.
      if (operatorToken && role === 'viewer' && msg.operator_connected === false && performance.now() - lastAutoAsk > 2000) {
        lastAutoAsk = performance.now();
        requestControl();
      }
      break;
    case 'ack':
      showAck(msg);
      break;
    case 'pairing':
      window.pawlinkPairing?.showCode(msg.code, msg.expires_in_s, msg.guessed);
      break;
    case 'handover_request':
      askToHandOver(msg.from, msg.peer);
      break;
    case 'role_changed':
      role = msg.role;
      ui.role.textContent = role === 'operator' ? 'You have control' : 'Watching (viewer)';
      document.getElementById('ask-control').hidden = role === 'operator' || !operatorToken;
      document.getElementById('handover').hidden = true;
      showNotice(msg.detail);
      updateButtons();
      break;
    case 'event':
      addEvent(msg);
      break;
    case 'error':
      ui.lastAck.className = 'ack rejected';
      ui.lastAck.textContent = `Error: ${msg.message}`;
      if (msg.code === 'control_held') showNotice(`${msg.message}. Watching.`);
      break;
  }
}

const fmt = (x, digits) => (Number.isFinite(x) ? x.toFixed(digits) : '—');
const DEG = 180 / Math.PI;

function showState(s) {
  lastStateAt = performance.now();
  ui.mode.textContent = s.mode.replace('_', ' ');
  ui.mode.dataset.mode = s.mode;
  ui.motion.textContent = s.motion ? s.motion.replace(/_/g, ' ') : 'none';
  ui.speed.textContent = fmt(s.speed, 1);
  ui.height.textContent = fmt(s.base.pos[2], 3);
  ui.roll.textContent = fmt(s.base.rpy[0] * DEG, 1);
  ui.pitch.textContent = fmt(s.base.rpy[1] * DEG, 1);
  ui.groundSpeed.textContent = fmt(Math.hypot(s.base.vel[0], s.base.vel[1]), 2);
  ui.feet.textContent = s.foot_force.map((f) => f.toFixed(0)).join(' · ');
  ui.gesture.textContent = s.gesture ? `${s.gesture.gesture}: ${s.gesture.phase}` : 'none';
  ui.gesture.dataset.phase = s.gesture ? s.gesture.phase : '';
  ui.pawHeight.textContent = s.feet ? fmt(s.feet[1].height, 3) : '—';
  ui.time.textContent = fmt(s.t, 1);
  ui.robotLatency.textContent = s.command_latency_ms == null ? '—' : fmt(s.command_latency_ms, 1);
  showHealth(s.health || {});
  showRobotLink(s);
  document.body.dataset.mode = s.mode;
  for (const button of ui.buttons) {
    const c = button.dataset.command;
    const active = (c === 'MOVE_FWD' && s.motion === 'walk_forward') || (c === 'MOVE_BWD' && s.motion === 'walk_backward')
      || (c === 'TURN_LEFT' && s.motion === 'turn_left') || (c === 'TURN_RIGHT' && s.motion === 'turn_right')
      || (c === 'STAND' && s.motion === 'stand_up') || (c === 'SIT' && s.motion === 'sit_down')
      || (s.gesture != null && c === s.gesture.gesture);
    button.classList.toggle('active', active);
  }
}

/** The robot's link: a robot that is still starting is "connecting" (motion waits), not a fault. */
function showRobotLink(s) {
  const connecting = s.robot_link === 'connecting';
  ui.robot.textContent = connecting ? `robot: ${s.robot}, connecting…` : `robot: ${s.robot}`;
  ui.robot.dataset.state = connecting ? 'connecting' : 'connected';
  ui.robot.title = connecting ? (s.robot_link_note || 'waiting for the robot') : '';
  if (connecting) ui.link.textContent = `connecting: ${s.robot_link_note || 'waiting for the robot'}`;
  if (s.recording_failure && !recordingFailureShown) {
    recordingFailureShown = true;
    showNotice(`Recording stopped: ${s.recording_failure}. The dog can still be driven; the event log still records every command.`);
  }
}

function showHealth(h) {
  const pct = h.battery_percent;
  const volts = h.battery_voltage == null ? '' : ` (${fmt(h.battery_voltage, 1)} V)`;
  ui.battery.textContent = pct == null ? '—' : `${fmt(pct, 0)} %${volts}`;
  ui.battery.dataset.level = pct == null ? '' : pct < 10 ? 'critical' : pct < 20 ? 'low' : 'ok';
  const temps = [];
  if (h.battery_temperature_c != null) temps.push(`battery ${fmt(h.battery_temperature_c, 0)} °C`);
  if (h.motor_temperature_max_c != null) temps.push(`motors ≤ ${fmt(h.motor_temperature_max_c, 0)} °C`);
  ui.temperatures.textContent = temps.length ? temps.join(', ') : 'not reported';
  ui.link.textContent = h.link_loss_percent == null ? 'direct' : `${fmt(h.link_loss_percent, 0)} % lost`;
}

function showAck(msg) {
  const sent = pending.get(msg.id);
  pending.delete(msg.id);
  const name = sent ? sent.command : `#${msg.id}`;
  if (sent) {
    const ms = performance.now() - sent.sentAt;
    ui.latency.textContent = fmt(ms, 0);
    window.dispatchEvent(new CustomEvent('pawlink-ack', { detail: { id: msg.id, command: sent.command, status: msg.status, ms } }));
  }
  ui.lastAck.className = `ack ${msg.status}`;
  const reason = msg.reason ? ` — ${msg.reason}` : '';
  ui.lastAck.textContent = `${name}: ${msg.status}${reason}`;
}

function addEvent(e) {
  const li = document.createElement('li');
  const time = document.createElement('span');
  time.className = 'time';
  time.textContent = `${fmt(e.t, 1)} s`;
  li.append(time, `${e.event.replace(/_/g, ' ')}${e.motion ? ` (${e.motion.replace(/_/g, ' ')})` : ''}${e.detail ? `: ${e.detail}` : ''}`);
  ui.events.prepend(li);
  while (ui.events.children.length > 50) ui.events.lastChild.remove();
}

/** Send a command; its id (a positive number), or 0 when there is no connection. Its ack comes
 * as a `pawlink-ack` event on window ({id, command, status, ms}). */
/** Send `command`; `source` ({ kind: 'button' | 'key' | 'gesture', gesture, latency_ms }) goes
 * to the server's event log. Returns the command's id (0 when not connected). */
function send(command, source) {
  if (!socket || socket.readyState !== WebSocket.OPEN || !role) return 0;
  const id = nextId++;
  pending.set(id, { command, sentAt: performance.now() });
  const message = { type: 'command', id, command };
  if (source) message.source = source;
  socket.send(JSON.stringify(message));
  return id;
}

document.getElementById('ask-control').addEventListener('click', () => {
  requestControl();
  showNotice('Asked the operator for control…');
});

// The gesture module (gestures.js) sends through the same connection.
window.pawlink = { send, isOperator: () => role === 'operator' };

for (const button of ui.buttons) {
  button.addEventListener('click', () => send(button.dataset.command, { kind: 'button' }));
}

const keyAliases = { '=': '+', '_': '-' };
document.addEventListener('keydown', (e) => {
  if (e.repeat || e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.target instanceof HTMLButtonElement && (e.key === ' ' || e.key === 'Enter')) {
    if (e.key === 'Enter') return; // the focused button handles Enter itself
  }
  const key = keyAliases[e.key] || (e.key.length === 1 ? e.key.toLowerCase() : e.key);
  const button = ui.buttons.find((b) => b.dataset.key === key);
  if (button && !button.disabled) {
    e.preventDefault();
    send(button.dataset.command, { kind: 'key' });
  }
});

if (heartbeat) {
  setInterval(() => {
    if (!(socket && socket.readyState === WebSocket.OPEN && role)) return;
    socket.send('{"type":"beat"}');
    const now = performance.now();
    if (beats.last !== null) {
      const gap = now - beats.last;
      beats.longestGapMs = Math.max(beats.longestGapMs, gap);
      if (gap > 500) beats.gapsOver500 += 1;
    }
    beats.last = now;
    beats.sent += 1;
  }, HEARTBEAT_MS);
}

setInterval(() => {
  if (role && performance.now() - lastStateAt > STALE_MS) setConnection('stale', 'Connected, no robot state');
  else if (role) setConnection('connected', 'Connected');
}, 250);

connect();
