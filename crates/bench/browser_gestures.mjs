// Benchmark rows for the page's gesture pipeline in headless Chromium: MediaPipe hand (full and
// lite) and face inference per frame, the rules (wasm) per frame, and camera frame → command
// sent for a hand gesture (the open-palm photo) and a head gesture (the nod video). Practice mode
// is off, so every recognised gesture sends.
// Usage: node crates/bench/browser_gestures.mjs PAWLINK_BINARY PALM.y4m NOD.y4m SECONDS
// Prints Markdown rows `| benchmark | figure | notes |`.
import { launchChromium, startServer } from '../../tests/browser/harness.mjs';

const [bin, palm, nod, seconds = '20'] = process.argv.slice(2);
const { server, link } = await startServer(bin, ['--walk-timeout', '1']);

/** Play `camera` for `seconds` with the given hand model; the page's statistics. */
async function measure(camera, handModel, reshow) {
  const browser = await launchChromium(camera);
  const page = await browser.newPage();
  await page.goto(link);
  await page.evaluate((m) => localStorage.setItem('pawlink.gestures', JSON.stringify({ handModel: m })), handModel);
  await page.reload();
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected');
  await page.click('#camera');
  await page.waitForFunction(() => (window.pawlinkGestureStats?.hand.length || 0) > 20, null, { timeout: 120000 });
  const end = Date.now() + Number(seconds) * 1000;
  while (Date.now() < end) {
    await page.waitForTimeout(2500);
    if (reshow) {
      // Re-show the palm now and then (camera off and on) so that commands keep being sent.
      await page.click('#camera');
      await page.waitForTimeout(300);
      await page.click('#camera');
    }
  }
  const stats = await page.evaluate(() => window.pawlinkGestureStats);
  await browser.close();
  return stats;
}

const full = await measure(palm, 'full', true);
const lite = await measure(palm, 'lite', true);
const head = await measure(nod, 'full', false);
server.kill();

const pct = (values, p) => {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.round((p / 100) * (s.length - 1)))];
};
const row = (name, values, notes, digits = 1) => {
  if (!values.length) return console.log(`| ${name} | not measured | ${notes} |`);
  console.log(`| ${name} | p50 ${pct(values, 50).toFixed(digits)} ms, p95 ${pct(values, 95).toFixed(digits)} ms | ${notes}, ${values.length} frames |`);
};
row('MediaPipe HandLandmarker (full) per frame, headless Chromium', full.hand, 'CPU delegate, VIDEO mode, one hand, 640×480 fake camera');
row('MediaPipe HandLandmarker (lite) per frame, headless Chromium', lite.hand, 'the same with the lite landmark model');
row('MediaPipe FaceDetector per frame, headless Chromium', head.face, 'short-range model, 6 keypoints, the nod video');
row('gesture rules per frame (wasm), headless Chromium', full.rules, 'smoothing, rules, hold and cooldown, JSON out; the browser clock has 0.1 ms steps', 3);
row('camera frame → command sent (hand), headless Chromium', full.frameToCommand, 'inference + rules + websocket send; the paper: 22 ms (hand)');
row('camera frame → command sent (head, nod), headless Chromium', head.frameToCommand, 'hand and face inference + rules + send, on the frame that completes the nod; the paper: 9 ms (head)');
