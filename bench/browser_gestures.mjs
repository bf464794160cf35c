// Benchmark rows for the page's gesture pipeline in headless Chromium: MediaPipe hand and face
// inference per frame, the rules (wasm) per frame, and camera frame → command sent. The fake
// camera plays a photo of an open palm; practice mode is off, so every recognised palm sends.
// Usage: node bench/browser_gestures.mjs PAWLINK_BINARY CAMERA.y4m SECONDS
// Prints Markdown rows `| benchmark | figure | notes |`.
import { launchChromium, startServer } from '../tests/browser/harness.mjs';

const [bin, camera, seconds = '20'] = process.argv.slice(2);
const { server, link } = await startServer(bin, ['--walk-timeout', '1']);
const browser = await launchChromium(camera);
const page = await browser.newPage();
await page.goto(link);
await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected');
await page.click('#camera');
await page.waitForFunction(() => (window.pawlinkGestureStats?.hand.length || 0) > 20, null, { timeout: 120000 });
// Re-show the palm now and then (camera off and on) so that commands keep being sent.
const end = Date.now() + Number(seconds) * 1000;
while (Date.now() < end) {
  await page.waitForTimeout(2500);
  await page.click('#camera');
  await page.waitForTimeout(300);
  await page.click('#camera');
}
const stats = await page.evaluate(() => window.pawlinkGestureStats);
await browser.close();
server.kill();

const pct = (values, p) => {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.round((p / 100) * (s.length - 1)))];
};
const row = (name, values, notes, digits = 1) => {
  if (!values.length) return console.log(`| ${name} | not measured | ${notes} |`);
  console.log(`| ${name} | p50 ${pct(values, 50).toFixed(digits)} ms, p95 ${pct(values, 95).toFixed(digits)} ms | ${notes}, ${values.length} frames |`);
};
row('MediaPipe HandLandmarker (full) per frame, headless Chromium', stats.hand, 'CPU delegate, VIDEO mode, one hand, 640×480 fake camera');
row('MediaPipe FaceDetector per frame, headless Chromium', stats.face, 'short-range model, 6 keypoints');
row('gesture rules per frame (wasm), headless Chromium', stats.rules, 'smoothing, rules, hold and cooldown, JSON out; the browser clock has 0.1 ms steps', 3);
row('camera frame → command sent (hand), headless Chromium', stats.frameToCommand, 'inference + rules + websocket send; the paper: 22 ms (hand)');
