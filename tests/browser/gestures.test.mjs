// Gesture control end to end: Chromium's fake camera plays a real photo of an open palm, the
// page runs MediaPipe offline and pawlink's rules (wasm), sends MOVE_FWD, and the simulated dog
// walks forward. Nothing leaves the page's origin.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { closeContexts, launchChromium, originOnlyContext, reportHeartbeat, standUp, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
const CAMERA = process.env.PAWLINK_PALM_CAMERA;
const SHOTS = process.env.PAWLINK_SCREENSHOTS;
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
let server;
let browser;
let link;

before(async () => {
  assert.ok(BIN && CAMERA, 'PAWLINK_BIN and PAWLINK_PALM_CAMERA are set (cargo xtask test sets them)');
  ({ server, link } = await startServer(BIN, SERVE_ARGS));
  browser = await launchChromium(CAMERA);
});

// Each test closes its pages whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

test('an open palm on the camera walks the simulated dog forward', async () => {
  const { context, foreign } = await originOnlyContext(browser, link);
  const page = await context.newPage();
  let latest = null;
  page.on('websocket', (ws) => ws.on('framereceived', ({ payload }) => {
    const msg = JSON.parse(payload);
    if (msg.type === 'state') latest = msg;
  }));
  await page.goto(link);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  await page.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 30000 });
  await standUp(page);
  const start = latest.base.pos[0];

  await page.getByRole('button', { name: 'Camera on' }).click();
  await page.waitForFunction(() => document.getElementById('gesture-sent').dataset.command === 'MOVE_FWD', null, { timeout: 60000 });
  assert.match(await page.locator('#gesture-sent').innerText(), /open palm → MOVE_FWD/);
  // The panel says why: every finger read extended, the thumb not flexed.
  const why = await page.locator('#gesture-why li').allInnerTexts();
  assert.deepEqual(why.slice(0, 4), ['index: extended', 'middle: extended', 'ring: extended', 'little: extended'], `why: ${why}`);
  assert.match(why[4] ?? '', /^thumb: (extended|unsure)/, `why: ${why}`);
  await page.waitForFunction(() => document.getElementById('mode').dataset.mode === 'walking', null, { timeout: 30000 });
  const t0 = latest.t;
  await page.waitForFunction(() => true, null, { timeout: 1000 });
  while (latest.base.pos[0] - start < 0.3) {
    assert.ok(latest.t - t0 < 8, `walks 0.3 m within 8 s of robot time (at ${latest.base.pos[0] - start} m)`);
    await new Promise((r) => setTimeout(r, 100));
  }
  const inference = Number(await page.locator('#gesture-infer').innerText());
  assert.ok(inference > 0, 'the page reports its inference time');
  const ack = Number(await page.locator('#gesture-ack').innerText());
  assert.ok(Number.isFinite(ack) && ack >= 0, `the page reports the command's send → ack time (${ack})`);
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'gestures.png'), fullPage: true });
  assert.deepEqual(foreign, []);
  await reportHeartbeat(page);
  await context.close();
});
