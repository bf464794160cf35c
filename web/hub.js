// pawlink hub page: polls /fleet.json (with the staff token from the link's #token=…, or in
// LAN mode the token this browser paired for, sent as a Bearer header) and draws one tile per
// dog; E-STOP and ALL-STOP post to the hub, which asks the dogs over the fleet network. The
// staff page shows the pairing code other browsers enter. Tests read `window.pawlinkHub`:
// { polls, dogs, lastError }.

const PAIRED = 'pawlink.hub-pairing';
const staffToken = new URLSearchParams(location.hash.slice(1)).get('token');
let token = staffToken || localStorage.getItem(PAIRED);
const POLL_MS = 200;
const hub = { polls: 0, dogs: [], lastError: null };
window.pawlinkHub = hub;

const el = (id) => document.getElementById(id);
const userInput = el('user');
userInput.value = localStorage.getItem('pawlink-hub-user') || '';
userInput.addEventListener('change', () => localStorage.setItem('pawlink-hub-user', userInput.value.trim()));

function who() {
  return userInput.value.trim() || 'staff';
}

function problem(text) {
  el('problem').textContent = text || '';
  hub.lastError = text || null;
}

async function post(path) {
  const response = await fetch(path, {
    method: 'POST',
    headers: { Authorization: `Bearer ${token}`, 'Content-Type': 'application/json' },
    body: JSON.stringify({ user: who() }),
  });
  const text = await response.text();
  return { ok: response.ok, status: response.status, text };
}

function battery(status) {
  const percent = status?.health?.battery_percent;
  return percent == null ? '—' : `${Math.round(percent)} %`;
}

function describeEvent(event) {
  const detail = event.detail ? `: ${event.detail}` : '';
  return `${event.t.toFixed(1)} s ${event.event}${event.motion ? ` ${event.motion}` : ''}${detail}`;
}

const tiles = new Map();

function tileFor(name) {
  let tile = tiles.get(name);
  if (tile) return tile;
  tile = el('tile').content.firstElementChild.cloneNode(true);
  tile.dataset.dog = name;
  tile.querySelector('.name').textContent = name;
  tile.querySelector('.estop').addEventListener('click', async () => {
    const answer = tile.querySelector('.answer');
    answer.textContent = 'E-STOP sent…';
    const result = await post(`/fleet/${encodeURIComponent(name)}/estop`);
    answer.textContent = result.ok ? 'E-STOP confirmed by the dog' : `E-STOP NOT confirmed: ${result.text}`;
  });
  tiles.set(name, tile);
  const names = [...tiles.keys()].sort();
  el('tiles').replaceChildren(...names.map((n) => tiles.get(n)));
  return tile;
}

function draw(dog) {
  const tile = tileFor(dog.name);
  const latest = dog.latest;
  tile.dataset.status = dog.status;
  tile.dataset.mode = dog.mode || '';
  tile.querySelector('.badge').textContent = dog.status === 'live' ? 'live' : 'LOST';
  tile.querySelector('.mode').textContent = dog.mode || '—';
  tile.querySelector('.battery').textContent = battery(latest);
  tile.querySelector('.link').textContent = dog.status === 'live' ? (latest?.robot_link || '—') : `silent ${dog.silent_s.toFixed(1)} s`;
  tile.querySelector('.control').textContent = latest?.operator_connected ? 'a caregiver has control' : 'nobody has control';
  tile.querySelector('.time').textContent = dog.t == null ? '—' : `${dog.t.toFixed(1)} s`;
  const events = dog.events.slice(-3).map((e) => Object.assign(document.createElement('li'), { textContent: describeEvent(e) }));
  tile.querySelector('.events').replaceChildren(...events);
  for (const [cls, suffix] of [['.page', ''], ['.history', 'history']]) {
    const link = tile.querySelector(cls);
    link.hidden = !latest?.page;
    if (latest?.page) link.href = latest.page + suffix;
  }
}

// In LAN mode, a browser without the staff link pairs once with the code the staff page shows.
function askForPairing(why) {
  localStorage.removeItem(PAIRED);
  token = null;
  const form = el('pairing-form');
  form.hidden = false;
  el('pairing-message').textContent = why || '';
  el('connection').textContent = 'not paired';
}

el('pairing-form').addEventListener('submit', async (event) => {
  event.preventDefault();
  const response = await fetch('/pair', {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ code: el('pairing-input').value }),
  });
  if (!response.ok) {
    el('pairing-message').textContent = await response.text();
    return;
  }
  token = (await response.json()).token;
  localStorage.setItem(PAIRED, token);
  el('pairing-form').hidden = true;
  poll();
});

// The staff page shows the current pairing code (LAN mode only: 404 otherwise).
async function showPairingCode() {
  try {
    const response = await fetch('/fleet/pairing', { headers: { Authorization: `Bearer ${staffToken}` }, cache: 'no-store' });
    const pill = el('pairing-code');
    if (response.status === 404) {
      pill.hidden = true;
      return;
    }
    if (response.ok) {
      const { code, expires_in_s: left } = await response.json();
      pill.hidden = false;
      pill.textContent = `Pairing code ${code.slice(0, 3)} ${code.slice(3)}`;
      pill.title = `Another browser enters this code once to watch and stop the dogs. It changes after each use and in ${Math.round(left / 60)} min.`;
    }
  } catch (e) {
    // The poll reports an unreachable hub.
  }
  setTimeout(showPairingCode, 5000);
}

// The tiles' small 3D views: one shared renderer (the 3D viewer's wasm, as on the dog's page;
// a browser allows only some 16 WebGL contexts a page) draws each dog's pose in turn, twice a
// second, and each tile copies it into its own canvas. Only the pose is drawn (the overlays are
// off), so the state given to the viewer carries the status's pose and zeros elsewhere.
const VIEW = { width: 320, height: 180, everyMs: 500 };
let renderer = null;
hub.views = 0;

function stateLine(status) {
  const zero3 = [0, 0, 0];
  const zero12 = new Array(12).fill(0);
  return JSON.stringify({
    type: 'state', t: status.t, mode: status.mode, motion: status.motion, speed: 0,
    base: { pos: status.base_pos, quat: status.base_quat, rpy: zero3, vel: zero3, gyro: zero3 },
    joints: { q: status.q, dq: zero12, tau: zero12 },
    foot_force: [0, 0, 0, 0], feet: new Array(4).fill({ pos_body: zero3, height: 0 }), gesture: null,
    operator_connected: status.operator_connected, robot: status.robot, command_latency_ms: null,
    health: status.health, robot_link: status.robot_link,
  });
}

function drawViews() {
  for (const dog of hub.dogs) {
    const tile = tiles.get(dog.name);
    if (!tile || !dog.latest || dog.status !== 'live') continue;
    try {
      renderer.viewer.loadReplay(stateLine(dog.latest));
      renderer.viewer.setReplayPaused(true);
      renderer.viewer.frame(performance.now());
      tile.querySelector('canvas.view').getContext('2d').drawImage(renderer.canvas, 0, 0);
      hub.views += 1;
    } catch (e) {
      hub.viewError = String(e);
    }
  }
}

async function startViews() {
  try {
    const { default: init, Viewer } = await import('/assets/viz/pawlink_viz.js');
    await init();
    const urdf = await (await fetch('/robot/description.urdf')).text();
    const canvas = document.createElement('canvas');
    canvas.width = VIEW.width;
    canvas.height = VIEW.height;
    const viewer = await Viewer.create(canvas, VIEW.width, VIEW.height, urdf, 'webgl2');
    for (const overlay of ['forces', 'support', 'cop', 'target']) viewer.setOverlay(overlay, false);
    viewer.setFollow(true);
    renderer = { canvas, viewer };
    setInterval(drawViews, VIEW.everyMs);
  } catch (e) {
    // Without the viewer's files (a checkout not set up) the tiles show no 3D view.
    hub.viewError = String(e);
  }
}

async function poll() {
  if (!token) return;
  try {
    const response = await fetch('/fleet.json', { headers: { Authorization: `Bearer ${token}` }, cache: 'no-store' });
    if (response.status === 401 && !staffToken) {
      askForPairing('This browser\'s pairing is no longer valid (the hub restarted?): pair again.');
      return;
    }
    if (!response.ok) throw new Error(`${response.status}: ${await response.text()}`);
    const body = await response.json();
    hub.dogs = body.dogs;
    hub.polls += 1;
    body.dogs.forEach(draw);
    el('connection').textContent = `${body.dogs.length} dog(s), ${body.dogs.filter((d) => d.status === 'live').length} live`;
    problem('');
  } catch (e) {
    el('connection').textContent = 'the hub does not answer';
    problem(String(e.message || e));
  }
  setTimeout(poll, POLL_MS);
}

el('all-stop').addEventListener('click', async () => {
  const answer = el('all-stop-answer');
  answer.textContent = 'ALL-STOP sent…';
  const result = await post('/fleet/estop');
  answer.textContent = result.ok ? 'ALL-STOP confirmed by every dog' : `ALL-STOP NOT confirmed by every dog: ${result.text}`;
});

// Without a token: a hub in LAN mode asks this browser to pair; one on loopback wants its link.
async function start() {
  startViews();
  if (staffToken) showPairingCode();
  if (token) return poll();
  const response = await fetch('/fleet.json', { cache: 'no-store' });
  const why = await response.text();
  if (why.startsWith('pair this browser')) askForPairing('');
  else problem('open the hub with the link it printed (…/#token=…)');
}

start();
