// Gesture control: webcam → MediaPipe hand and face landmarks (on this machine, offline) →
// pawlink's gesture rules (Rust, wasm) → commands over the page's websocket. Camera frames never
// leave the browser.
import { FilesetResolver, HandLandmarker, FaceDetector } from '/assets/mediapipe/vision_bundle.mjs';
import init, { GestureEngine } from '/assets/pkg/pawlink_gestures.js';

const $ = (id) => document.getElementById(id);
const ui = {
  camera: $('camera'), send: $('gestures-send'), practice: $('gestures-practice'), speak: $('gestures-speak'),
  video: $('video'), overlay: $('overlay'), seen: $('gesture-seen'), hold: $('gesture-hold'),
  sent: $('gesture-sent'), infer: $('gesture-infer'), rules: $('gesture-rules'), hint: $('gesture-hint'),
};
const SETTINGS = 'pawlink.gestures';
const settings = { holdMs: 300, cooldownMs: 1000, speak: true, ...JSON.parse(localStorage.getItem(SETTINGS) || '{}') };
ui.speak.checked = settings.speak;
ui.speak.addEventListener('change', () => {
  settings.speak = ui.speak.checked;
  localStorage.setItem(SETTINGS, JSON.stringify(settings));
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
};
window.pawlinkGestureStats = stats;
function record(list, value) {
  list.push(value);
  if (list.length > STATS_FRAMES) list.shift();
}

let hands = null;
let faces = null;
let engine = null;
let running = false;
let lastVideoTime = -1;

async function load() {
  await init();
  engine = new GestureEngine(settings.holdMs, settings.cooldownMs);
  const files = await FilesetResolver.forVisionTasks('/assets/mediapipe/wasm');
  hands = await HandLandmarker.createFromOptions(files, {
    baseOptions: { modelAssetPath: '/assets/models/hand_landmarker.task', delegate: 'CPU' },
    runningMode: 'VIDEO', numHands: 1,
  });
  faces = await FaceDetector.createFromOptions(files, {
    baseOptions: { modelAssetPath: '/assets/models/face_detection_short_range.tflite', delegate: 'CPU' },
    runningMode: 'VIDEO',
  });
}

function speak(text) {
  if (!settings.speak || !('speechSynthesis' in window)) return;
  window.speechSynthesis.speak(new SpeechSynthesisUtterance(text));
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
  for (const p of face || []) g.fillRect(p.x * c.width - 4, p.y * c.height - 4, 8, 8);
}

function frame() {
  if (!running) return;
  const video = ui.video;
  if (video.readyState >= 2 && video.currentTime !== lastVideoTime) {
    lastVideoTime = video.currentTime;
    const t = performance.now();
    const handResult = hands.detectForVideo(video, t);
    const tHand = performance.now();
    const faceResult = faces.detectForVideo(video, t);
    const t1 = performance.now();
    record(stats.hand, tHand - t);
    record(stats.face, t1 - tHand);
    const hand = handResult.landmarks[0];
    const face = faceResult.detections[0]?.keypoints;
    stats.frames += 1;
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
    ui.infer.textContent = (t1 - t).toFixed(0);
    ui.rules.textContent = (t2 - t1).toFixed(2);
    ui.seen.textContent = out.candidate ? out.candidate.replace('_', ' ').toLowerCase() : (face ? 'face' : 'nothing');
    ui.seen.dataset.gesture = out.candidate || '';
    ui.hold.value = out.hold;
    ui.hint.textContent = hand || face ? '' : 'No hand or face in view: move into the light, facing the camera.';
    draw(hand, face);
    for (const e of out.emitted) {
      stats.emitted.push(e.command);
      const practice = ui.practice.checked || !ui.send.checked;
      const sent = !practice && window.pawlink.isOperator() && window.pawlink.send(e.command);
      if (sent) record(stats.frameToCommand, performance.now() - t);
      ui.sent.textContent = `${e.gesture.replace('_', ' ').toLowerCase()} → ${e.command}${sent ? '' : ' (not sent)'}`;
      ui.sent.dataset.command = sent ? e.command : '';
      speak(SPOKEN[e.command] || e.command);
    }
  }
  requestAnimationFrame(frame);
}

async function startCamera() {
  ui.hint.textContent = 'Starting the camera and the hand and face models…';
  if (!engine) await load();
  const stream = await navigator.mediaDevices.getUserMedia({ video: { width: 640, height: 480 }, audio: false });
  ui.video.srcObject = stream;
  await ui.video.play();
  running = true;
  ui.camera.textContent = 'Camera off';
  ui.camera.setAttribute('aria-pressed', 'true');
  ui.hint.textContent = '';
  requestAnimationFrame(frame);
}

function stopCamera() {
  running = false;
  // Forget what was seen: a gesture shown after the camera comes back counts anew.
  engine = new GestureEngine(settings.holdMs, settings.cooldownMs);
  for (const track of ui.video.srcObject?.getTracks() || []) track.stop();
  ui.video.srcObject = null;
  ui.camera.textContent = 'Camera on';
  ui.camera.setAttribute('aria-pressed', 'false');
  ui.hint.textContent = 'Camera off.';
}

ui.camera.addEventListener('click', () => {
  (running ? Promise.resolve(stopCamera()) : startCamera()).catch((e) => {
    ui.hint.textContent = `Camera or models unavailable: ${e.message || e}`;
  });
});
