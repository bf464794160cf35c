// Gesture control: webcam → MediaPipe hand and face landmarks (on this machine, offline, in a
// worker: landmarks-worker.js) → pawlink's gesture rules (Rust, wasm) → commands over the page's
// websocket. Camera frames never leave the browser.
import init, { GestureEngine } from '/assets/pkg/pawlink_gestures.js';
import { settings, apply, bind } from '/gesture-settings.js';
import * as faceMesh from '/face-mesh.js';
import { Calibration } from '/calibration.js';

const $ = (id) => document.getElementById(id);
const ui = {
  camera: $('camera'), send: $('gestures-send'), practice: $('gestures-practice'), speak: $('gestures-speak'),
  video: $('video'), overlay: $('overlay'), seen: $('gesture-seen'), why: $('gesture-why'), hold: $('gesture-hold'),
  sent: $('gesture-sent'), infer: $('gesture-infer'), rules: $('gesture-rules'), ack: $('gesture-ack'),
  hint: $('gesture-hint'), calibrate: $('calibrate'), cooldown: $('gesture-cooldown'),
};
const calibration = new Calibration({
  box: $('calibration'), prompt: $('calibration-prompt'), shots: [$('calibration-open'), $('calibration-fist')],
});

const SPOKEN = {
  MOVE_FWD: 'forward', MOVE_BWD: 'backward', SPEED_UP: 'faster', SPEED_DOWN: 'slower',
  STOP: 'stop', STAND: 'stand up', SIT: 'sit down',
};

// Per-frame timings (ms), the last 600 frames, for the benchmarks and for curious helpers; how
// many frames showed a hand or a face, and every command the rules emitted (sent or not), for
// the tests.
const STATS_FRAMES = 600;
const stats = {
  hand: [], face: [], rules: [], frameToCommand: [], frames: 0, handFrames: 0, faceFrames: 0, emitted: [],
  // The last 600 faces handed to the rules, in pawlink-classify's input format, so that a test
  // (or a helper) can replay what the page saw.
  faceTrace: [],
  headSource: settings.headSource,
};
window.pawlinkGestureStats = stats;
function record(list, value) {
  list.push(value);
  if (list.length > STATS_FRAMES) list.shift();
}

// Mean brightness (0–255) under which the picture is too dark for the landmark models.
const TOO_DARK = 40;
const BRIGHTNESS_EVERY = 15;
const probe = document.createElement('canvas');
probe.width = 16;
probe.height = 12;
let dark = false;

/** The landmark models' worker, once loaded; a frame is posted only when the last is answered. */
let models = null;
let inFlight = false;
let engine = null;
let running = false;
let lastVideoTime = -1;
// Ids of the commands this module sent, for their send → ack time.
const sentIds = new Set();

function newEngine() {
  engine = new GestureEngine(settings.holdMs, settings.cooldownMs);
  apply(engine);
}

/** Start the landmark worker and wait until its models are loaded. */
function loadModels() {
  const worker = new Worker('/landmarks-worker.js');
  const handModel = settings.handModel === 'lite' ? 'hand_landmarker_lite.task' : 'hand_landmarker.task';
  return new Promise((resolve, reject) => {
    worker.onmessage = ({ data }) => {
      if (data.type === 'loaded') resolve(worker);
      else if (data.type === 'error') reject(new Error(data.message));
    };
    worker.onerror = (e) => reject(new Error(e.message || 'the landmark worker failed'));
    worker.postMessage({ type: 'load', handModel });
  });
}

async function load() {
  await init();
  newEngine();
  const worker = await loadModels();
  worker.onmessage = ({ data }) => {
    inFlight = false;
    if (data.type === 'landmarks') onLandmarks(data);
    else if (data.type === 'error') ui.hint.textContent = `Hand and face models failed: ${data.message}`;
  };
  models = worker;
  stats.handModel = settings.handModel;
  if (settings.headSource === 'mesh') await faceMesh.load();
}

function speak(text) {
  if (!settings.speak || !('speechSynthesis' in window)) return;
  const utterance = new SpeechSynthesisUtterance(text);
  utterance.rate = settings.rate;
  if (settings.lang) utterance.lang = settings.lang;
  window.speechSynthesis.speak(utterance);
}

function draw(hand, face) {
  const c = ui.overlay;
  c.width = ui.video.videoWidth;
  c.height = ui.video.videoHeight;
  const g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  g.fillStyle = '#ffb020';
  for (const p of hand || []) g.fillRect(p.x * c.width - 3, p.y * c.height - 3, 6, 6);
  g.fillStyle = '#6cb6ff';
  const size = face && face.length > 6 ? 2 : 8;
  for (const p of face || []) g.fillRect(p.x * c.width - size / 2, p.y * c.height - size / 2, size, size);
}

function measureBrightness(video) {
  const g = probe.getContext('2d', { willReadFrequently: true });
  g.drawImage(video, 0, 0, probe.width, probe.height);
  const px = g.getImageData(0, 0, probe.width, probe.height).data;
  let sum = 0;
  for (let i = 0; i < px.length; i += 4) sum += 0.299 * px[i] + 0.587 * px[i + 1] + 0.114 * px[i + 2];
  dark = sum / (px.length / 4) < TOO_DARK;
}

function hintFor(hand, face) {
  if (dark) return 'Too dark: turn on a light or face a window.';
  if (!hand && !face) return 'No hand or face in view: move into the light, facing the camera.';
  if (!face) return 'No face in view: nods and shakes need your face in the picture.';
  return '';
}

/** Post the camera's newest frame to the landmark worker, unless it is still busy. */
function frame() {
  if (!running) return;
  const video = ui.video;
  if (!inFlight && video.readyState >= 2 && video.currentTime !== lastVideoTime) {
    lastVideoTime = video.currentTime;
    const t = performance.now();
    inFlight = true;
    createImageBitmap(video).then((bitmap) => {
      models.postMessage({ type: 'frame', bitmap, t, withFace: settings.headSource !== 'mesh' }, [bitmap]);
    }, () => { inFlight = false; });
  }
  requestAnimationFrame(frame);
}

/** A frame's landmarks from the worker (taken at `t`): the face (FaceDetector's 6 keypoints, or
 * the newest 478-point mesh) and the hand through the rules, the panel, and any command. */
function onLandmarks({ t, hand, face: detected, handMs, faceMs }) {
  if (!running) return;
  const video = ui.video;
  const face = settings.headSource === 'mesh' ? faceMesh.latest(video) : detected;
  const t1 = performance.now();
  record(stats.hand, handMs);
  record(stats.face, faceMs);
  stats.frames += 1;
  if (stats.frames % BRIGHTNESS_EVERY === 1) measureBrightness(video);
  if (hand) stats.handFrames += 1;
  if (face) {
    stats.faceFrames += 1;
    record(stats.faceTrace, { t_ms: t, face: face.map((p) => [p.x, p.y]), image_size: [video.videoWidth, video.videoHeight] });
  }
  const handFlat = new Float32Array(hand ? hand.flatMap((p) => [p.x, p.y, p.z]) : []);
  const faceFlat = new Float32Array(face ? face.flatMap((p) => [p.x, p.y]) : []);
  const out = JSON.parse(engine.push(t, handFlat, 3, faceFlat, 2, video.videoWidth / video.videoHeight));
  const t2 = performance.now();
  record(stats.rules, t2 - t1);
  ui.infer.textContent = (handMs + faceMs).toFixed(0);
  ui.rules.textContent = (t2 - t1).toFixed(2);
  ui.seen.textContent = out.candidate ? out.candidate.replace('_', ' ').toLowerCase() : (face ? 'face' : 'nothing');
  ui.seen.dataset.gesture = out.candidate || '';
  showWhy(out.why);
  ui.hold.value = out.hold;
  ui.cooldown.textContent = out.cooldown_ms > 0 ? `wait ${(out.cooldown_ms / 1000).toFixed(1)} s` : '';
  ui.hint.textContent = hintFor(hand, face);
  ui.hint.dataset.dark = dark ? 'true' : '';
  draw(hand, face);
  calibration.update(t, out.candidate, video, ui.overlay);
  for (const e of out.emitted) emit(e, t);
}

const DIGIT_NAMES = ['index', 'middle', 'ring', 'little', 'thumb'];

/** How the rules read each finger and where the thumb points, so a caregiver sees what the camera sees. */
function showWhy(why) {
  const items = why
    ? why.digits.map((state, i) => [DIGIT_NAMES[i], i === 4 && state === 'extended' ? `extended, pointing ${why.thumb}` : state, state])
    : [];
  ui.why.replaceChildren(...items.map(([digit, text, state]) => {
    const li = document.createElement('li');
    li.dataset.state = state;
    li.textContent = `${digit}: ${text}`;
    return li;
  }));
}

/** A command the rules emitted: sent unless practising, calibrating or switched off; spoken. */
function emit(e, t) {
  stats.emitted.push(e.command);
  const practice = ui.practice.checked || !ui.send.checked || calibration.active;
  const source = { kind: 'gesture', gesture: e.gesture, latency_ms: Math.round((performance.now() - t) * 10) / 10 };
  const id = !practice && window.pawlink.isOperator() && window.pawlink.send(e.command, source);
  if (id) {
    sentIds.add(id);
    record(stats.frameToCommand, performance.now() - t);
  }
  ui.sent.textContent = `${e.gesture.replace('_', ' ').toLowerCase()} → ${e.command}${id ? '' : ' (not sent)'}`;
  ui.sent.dataset.command = id ? e.command : '';
  speak(SPOKEN[e.command] || e.command);
}

window.addEventListener('pawlink-ack', (event) => {
  if (!sentIds.delete(event.detail.id)) return;
  ui.ack.textContent = event.detail.ms.toFixed(0);
});

async function startCamera() {
  ui.hint.textContent = 'Starting the camera and the hand and face models…';
  if (!engine) await load();
  const stream = await navigator.mediaDevices.getUserMedia({ video: { width: 640, height: 480 }, audio: false });
  ui.video.srcObject = stream;
  await ui.video.play();
  running = true;
  ui.camera.textContent = 'Camera off';
  ui.camera.setAttribute('aria-pressed', 'true');
  ui.calibrate.disabled = false;
  ui.hint.textContent = '';
  requestAnimationFrame(frame);
}

function stopCamera() {
  running = false;
  // Forget what was seen: a gesture shown after the camera comes back counts anew.
  newEngine();
  for (const track of ui.video.srcObject?.getTracks() || []) track.stop();
  ui.video.srcObject = null;
  ui.camera.textContent = 'Camera on';
  ui.camera.setAttribute('aria-pressed', 'false');
  ui.calibrate.disabled = true;
  ui.hint.textContent = 'Camera off.';
}

ui.camera.addEventListener('click', () => {
  (running ? Promise.resolve(stopCamera()) : startCamera()).catch((e) => {
    ui.hint.textContent = `Camera or models unavailable: ${e.message || e}`;
  });
});

ui.calibrate.addEventListener('click', () => calibration.start());

bind({
  hold: $('set-hold'), nod: $('set-nod'), shake: $('set-shake'), rate: $('set-rate'), source: $('set-source'),
  handModel: $('set-hand-model'),
  lang: $('set-lang'), speak: ui.speak, reset: $('set-reset'), outputs: document.querySelectorAll('output[data-key]'),
}, (key) => {
  stats.headSource = settings.headSource;
  if (key === 'handModel' && models) ui.hint.textContent = 'The hand model changes when the page is next loaded.';
  if (key === 'headSource' || key === 'all') {
    if (settings.headSource === 'mesh' && models) {
      ui.hint.textContent = 'Loading Face Mesh…';
      faceMesh.load().then(() => { ui.hint.textContent = ''; }, (e) => { ui.hint.textContent = `Face Mesh unavailable: ${e.message || e}`; });
    }
  }
  if (engine) apply(engine);
});
