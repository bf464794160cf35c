// pawlink 3D viewer: the robot drawn from its URDF by the wgpu module (static/viz, built from
// wasm_viz/), mirroring the state stream (app.js re-dispatches each `state` message as a
// `pawlink-state` event) or playing a recorded state log. Works on every page (operator and
// viewers) and on its own (replay.html, no server connection needed).
//
// Tests read `window.pawlinkViewer`: { ready, frames, lastStateT, backend, stale, messages, error }.
import init, { Viewer } from '/assets/viz/pawlink_viz.js';

const handle = {
  ready: false, frames: 0, lastStateT: null, backend: null, stale: true, messages: [], error: null,
  // For tests: where a foot (SDK leg 0–3) or a world point was drawn in the last frame, in CSS
  // pixels from the canvas's top-left corner; and the offscreen frame's pixels (WebGPU only).
  // Timings for the benchmark: ms per viewer.frame() call and between drawn frames (last 2000).
  stats: { call: [], interval: [] },
  projectFoot: () => null, projectPoint: () => null, drawnBase: () => null, readPixels: async () => null, viewer: null,
};
window.pawlinkViewer = handle;

const query = new URLSearchParams(location.search);
const gpu = query.get('gpu') || 'auto';           // auto | webgpu | webgl2
const offscreen = query.get('viewer') === 'offscreen';
// `?size=1280x720` fixes the drawing size (the benchmark's), whatever the canvas's CSS size.
const fixedSize = (query.get('size') || '').match(/^(\d{2,4})x(\d{2,4})$/);
const RECORD_SECONDS = 120;

const el = (id) => document.getElementById(id);
const canvas = el('viewer-canvas');
const status = el('viewer-status');
const staleBadge = el('viewer-stale');
const messagesList = el('viewer-messages');

// A parsed state's numbers in the order the viewer's pushPose reads them (wasm_viz
// Sample::from_packed): time, base position, base quaternion (w, x, y, z), 12 joint angles,
// 4 foot forces, the lifted foot's target (NaN when none). The page parses each state once.
function packPose(state) {
  const packed = new Float64Array(27).fill(NaN);
  packed[0] = state.t;
  packed.set(state.base.pos, 1);
  packed.set(state.base.quat, 4);
  packed.set(state.joints.q, 8);
  packed.set(state.foot_force, 20);
  const target = state.gesture?.foot_target_body;
  if (target) packed.set(target, 24);
  return packed;
}

function showStatus(text, kind = 'info') {
  if (!status) return;
  status.textContent = text;
  status.dataset.kind = kind;
  status.hidden = !text;
}

function showMessages(messages) {
  handle.messages = messages;
  if (!messagesList) return;
  messagesList.replaceChildren(...messages.map((m) => Object.assign(document.createElement('li'), { textContent: m })));
  messagesList.hidden = messages.length === 0;
}

// The robot description: the server's (`--robot-description DIR`, or the project's own model).
async function fetchDescription() {
  try {
    const response = await fetch('/robot/description.urdf', { cache: 'no-cache' });
    if (!response.ok) return { urdf: '', base: '', note: `the robot description is not available (HTTP ${response.status})` };
    return { urdf: await response.text(), base: response.headers.get('x-robot-files-base') || '', note: null };
  } catch (e) {
    return { urdf: '', base: '', note: `the robot description cannot be fetched (${e.message})` };
  }
}

// Where a mesh file the URDF names is served: `package://<package>/<path>` and paths relative to
// the URDF both resolve inside the description folder the server was given.
function meshUrl(filename, base) {
  let path = filename;
  if (path.startsWith('package://')) path = path.slice('package://'.length).split('/').slice(1).join('/');
  else if (path.startsWith('file://')) path = path.slice('file://'.length).split('/').pop();
  else path = base + path;
  return '/robot/files/' + path.split('/').filter((p) => p && p !== '.').map(encodeURIComponent).join('/');
}

async function loadMeshes(viewer, base) {
  for (const name of viewer.awaitedMeshes()) {
    try {
      const response = await fetch(meshUrl(name, base));
      if (!response.ok) throw new Error(`HTTP ${response.status}`);
      viewer.setMesh(name, new Uint8Array(await response.arrayBuffer()));
    } catch (e) {
      viewer.meshMissing(name, String(e.message || e));
    }
  }
  showMessages(viewer.messages());
}

function canvasSize() {
  if (fixedSize) return [Number(fixedSize[1]), Number(fixedSize[2])];
  if (offscreen) return [1280, 720];
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  const rect = canvas.getBoundingClientRect();
  return [Math.max(1, Math.round(rect.width * ratio)), Math.max(1, Math.round(rect.height * ratio))];
}

function cssScale() {
  if (offscreen || !canvas) return 1;
  return canvas.getBoundingClientRect().width / canvas.width;
}

// Keep the last RECORD_SECONDS of live states for "Save recording" (JSON lines, replayable).
const recorded = [];
function record(line, t) {
  recorded.push({ t, line });
  while (recorded.length && t - recorded[0].t > RECORD_SECONDS) recorded.shift();
}

function saveRecording() {
  if (!recorded.length) return;
  const blob = new Blob([recorded.map((r) => r.line).join('\n') + '\n'], { type: 'application/x-ndjson' });
  const link = document.createElement('a');
  link.href = URL.createObjectURL(blob);
  link.download = `pawlink-states-${new Date().toISOString().replace(/[:.]/g, '-')}.jsonl`;
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}

function bindPointer(viewer) {
  const pointers = new Map();
  let pinch = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey });
  });
  canvas.addEventListener('pointermove', (e) => {
    const p = pointers.get(e.pointerId);
    if (!p) return;
    const dx = e.clientX - p.x, dy = e.clientY - p.y;
    p.x = e.clientX; p.y = e.clientY;
    if (pointers.size === 1) {
      if (p.pan) viewer.pan(dx / cssScale(), dy / cssScale());
      else viewer.orbit(dx, dy);
    } else if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const distance = Math.hypot(a.x - b.x, a.y - b.y);
      if (pinch) viewer.zoom(pinch / Math.max(distance, 1));
      pinch = distance;
      viewer.pan(dx / 2 / cssScale(), dy / 2 / cssScale());
    }
    syncFollow(viewer);
  });
  const end = (e) => { pointers.delete(e.pointerId); if (pointers.size < 2) pinch = null; };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('wheel', (e) => { e.preventDefault(); viewer.zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });
  // Camera keys act only while the view has focus; Escape (E-STOP) and every robot key
  // other than these still reach the page.
  canvas.addEventListener('keydown', (e) => {
    const step = 25;
    const actions = {
      ArrowLeft: () => viewer.orbit(-step, 0), ArrowRight: () => viewer.orbit(step, 0),
      ArrowUp: () => viewer.orbit(0, step), ArrowDown: () => viewer.orbit(0, -step),
      '+': () => viewer.zoom(0.9), '=': () => viewer.zoom(0.9), '-': () => viewer.zoom(1.1),
      f: () => viewer.setFollow(!viewer.follow), Home: () => viewer.resetView(), 0: () => viewer.resetView(),
    };
    const action = actions[e.key];
    if (!action) return;
    e.preventDefault();
    e.stopPropagation();
    action();
    syncFollow(viewer);
  });
}

function syncFollow(viewer) {
  const box = el('viewer-follow');
  if (box) box.checked = viewer.follow;
}

function bindControls(viewer) {
  for (const box of document.querySelectorAll('#viewer-controls input[data-overlay]')) {
    viewer.setOverlay(box.dataset.overlay, box.checked);
    box.addEventListener('change', () => viewer.setOverlay(box.dataset.overlay, box.checked));
  }
  el('viewer-follow')?.addEventListener('change', (e) => viewer.setFollow(e.target.checked));
  el('viewer-reset')?.addEventListener('click', () => { viewer.resetView(); syncFollow(viewer); });
  el('viewer-save')?.addEventListener('click', saveRecording);
  const speed = el('replay-speed');
  const pause = el('replay-pause');
  const seek = el('replay-seek');
  const replayBar = el('replay-bar');
  el('replay-file')?.addEventListener('change', async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    try {
      const count = viewer.loadReplay(await file.text());
      viewer.setReplaySpeed(Number(speed?.value || 1));
      showStatus(`Replaying ${file.name}: ${count} states`, 'replay');
      if (replayBar) replayBar.hidden = false;
      handle.replaying = true;
    } catch (err) {
      showStatus(`Cannot replay ${file.name}: ${err}`, 'error');
    }
  });
  speed?.addEventListener('change', () => viewer.setReplaySpeed(Number(speed.value)));
  pause?.addEventListener('click', () => {
    const paused = pause.getAttribute('aria-pressed') !== 'true';
    pause.setAttribute('aria-pressed', String(paused));
    pause.textContent = paused ? 'Play' : 'Pause';
    viewer.setReplayPaused(paused);
  });
  seek?.addEventListener('input', () => viewer.seekReplay(Number(seek.value) / 1000));
}

async function start() {
  if (!canvas && !offscreen) return;
  showStatus('Loading the 3D view…');
  const description = await fetchDescription();
  let viewer;
  try {
    await init();
    const [w, h] = canvasSize();
    if (!offscreen) { canvas.width = w; canvas.height = h; }
    viewer = await Viewer.create(offscreen ? undefined : canvas, w, h, description.urdf, gpu);
  } catch (e) {
    handle.error = String(e);
    showStatus(`The 3D view cannot start: ${e}`, 'error');
    return;
  }
  handle.viewer = viewer;
  handle.backend = viewer.backend;
  const messages = viewer.messages();
  if (description.note) messages.unshift(description.note);
  showMessages(messages);
  // The stand-alone replay page has no connection (app.js is not loaded there).
  showStatus(window.pawlink ? 'Waiting for the robot state…' : 'Open a recording (JSON lines of state messages) to replay it.');
  await loadMeshes(viewer, description.base);
  if (description.note) showMessages([description.note, ...viewer.messages()]);
  handle.projectFoot = (leg) => {
    const p = viewer.projectFoot(leg);
    return p.length ? [p[0] * cssScale(), p[1] * cssScale()] : null;
  };
  handle.projectPoint = (x, y, z) => {
    const p = viewer.projectPoint(x, y, z);
    return p.length ? [p[0] * cssScale(), p[1] * cssScale()] : null;
  };
  handle.drawnBase = () => { const b = viewer.drawnBase(); return b.length ? b : null; };
  handle.readPixels = async () => ({ width: canvasSize()[0], height: canvasSize()[1], data: await viewer.readPixels() });

  window.addEventListener('pawlink-state', (e) => {
    if (handle.replaying) return;
    try {
      const state = e.detail.state;
      viewer.pushPose(packPose(state), state.gesture?.gesture, state.gesture?.phase, String(state.mode ?? ''), performance.now());
      record(e.detail.text, e.detail.state.t);
    } catch (err) {
      handle.error = String(err);
    }
  });
  // `#log=URL` (from the history page): replay that recording straight away.
  const fragment = new URLSearchParams(location.hash.slice(1));
  const logUrl = fragment.get('log');
  if (logUrl && logUrl.startsWith('/history/recordings/')) {
    try {
      // In LAN mode the recordings need the history page's token (from this page's fragment) or
      // this browser's pairing, sent as a header.
      const logToken = fragment.get('token') || localStorage.getItem('pawlink.pairing');
      const response = await fetch(logUrl, logToken ? { headers: { Authorization: `Bearer ${logToken}` } } : {});
      if (!response.ok) throw new Error(`${response.status} ${await response.text()}`);
      const count = viewer.loadReplay(await response.text());
      handle.replaying = true;
      el('replay-bar').hidden = false;
      showStatus(`Replaying the recording: ${count} states`, 'replay');
    } catch (err) {
      showStatus(`Cannot replay the recording: ${err.message || err}`, 'error');
    }
  }
  el('replay-live')?.addEventListener('click', () => {
    handle.replaying = false;
    el('replay-bar').hidden = true;
    showStatus('');
  });
  if (canvas && !offscreen) bindPointer(viewer);
  bindControls(viewer);

  const seek = el('replay-seek');
  const clock = el('replay-time');
  let lastFrameAt = null;
  // At most 30 frames a second: smooth enough for a walking dog, half the work of 60.
  const FRAME_MS = 1000 / 30 - 2;
  const frame = () => {
    const now = performance.now();
    if (lastFrameAt !== null && now - lastFrameAt < FRAME_MS) {
      requestAnimationFrame(frame);
      return;
    }
    if (!offscreen) {
      const [w, h] = canvasSize();
      if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; viewer.resize(w, h); }
    }
    let t = null;
    try {
      t = viewer.frame(now);
    } catch (e) {
      handle.error = String(e);
    }
    if (t !== undefined && t !== null) {
      const { call, interval } = handle.stats;
      call.push(performance.now() - now);
      if (lastFrameAt !== null) interval.push(now - lastFrameAt);
      lastFrameAt = now;
      if (call.length > 2000) call.shift();
      if (interval.length > 2000) interval.shift();
    }
    if (t !== undefined && t !== null) {
      if (!handle.ready && !handle.replaying) showStatus('');
      handle.ready = true;
      handle.lastStateT = t;
      handle.frames = viewer.frames;
      const span = viewer.replaySpan();
      if (handle.replaying && span.length === 2) {
        if (seek && document.activeElement !== seek) seek.value = String(Math.round(((t - span[0]) / Math.max(span[1] - span[0], 1e-9)) * 1000));
        if (clock) clock.textContent = `${(t - span[0]).toFixed(1)} / ${(span[1] - span[0]).toFixed(1)} s`;
      }
    }
    handle.stale = viewer.isStale(now);
    if (staleBadge) staleBadge.hidden = !(handle.ready && handle.stale);
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

start();
