// The gesture panel's helpers for seniors and caregivers, in headless Chromium with fake
// cameras: practice mode (recognised and spoken, not sent), settings kept between visits, the
// calibration that shows the user their own open hand, the "too dark" hint, and Face Mesh as the
// head landmark source. Nothing leaves the page's origin.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { launchChromium, originOnlyContext, standUp, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
const PALM = process.env.PAWLINK_PALM_CAMERA;
const DARK = process.env.PAWLINK_DARK_CAMERA;
const HEAD = process.env.PAWLINK_HEAD_MEDIA;
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
const SKIP = SERVE_ARGS.includes('go1') && 'the page does not depend on the robot; run against the simulation';
let server;
let link;

before(async () => {
  assert.ok(BIN && PALM && DARK && HEAD, 'PAWLINK_BIN and the fake cameras are set (cargo xtask test sets them)');
  ({ server, link } = await startServer(BIN, SERVE_ARGS));
});

after(async () => {
  await stopServer(server);
});

/** Run `body` with a connected operator page whose camera plays `camera`; closes the browser. */
async function withPage(camera, body) {
  const browser = await launchChromium(camera);
  try {
    const { context, foreign } = await originOnlyContext(browser, link, { width: 1280, height: 1400 });
    const page = await context.newPage();
    await page.goto(link);
    await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
    await body(page);
    assert.deepEqual(foreign, [], 'no request leaves the origin');
  } finally {
    await browser.close();
  }
}

const mode = (page) => page.locator('#mode').getAttribute('data-mode');

test('practice mode recognises the palm and sends nothing; settings are kept between visits', { skip: SKIP }, () => withPage(PALM, async (page) => {
  await standUp(page);
  await page.locator('#gesture-settings summary').click();
  await page.locator('#set-hold').fill('600');
  await page.locator('#set-rate').fill('0.7');
  await page.getByLabel('Practice').check();
  await page.getByRole('button', { name: 'Camera on' }).click();
  await page.waitForFunction(() => /open palm → MOVE_FWD \(not sent\)/.test(document.getElementById('gesture-sent').textContent), null, { timeout: 60000 });
  assert.equal(await mode(page), 'standing', 'practice sends nothing: the dog stays');
  await page.reload();
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  assert.equal(await page.locator('#set-hold').inputValue(), '600', 'the hold time is remembered');
  assert.equal(await page.locator('#set-rate').inputValue(), '0.7', 'the speaking rate is remembered');
  await page.locator('#gesture-settings summary').click();
  await page.getByRole('button', { name: 'Reset to defaults' }).click();
  assert.equal(await page.locator('#set-hold').inputValue(), '300');
}));

test('calibration shows the user their own open hand, then asks for a fist', { skip: SKIP }, () => withPage(PALM, async (page) => {
  await standUp(page);
  await page.getByRole('button', { name: 'Camera on' }).click();
  await page.waitForFunction(() => !document.getElementById('calibrate').disabled, null, { timeout: 60000 });
  await page.getByRole('button', { name: 'Calibrate' }).click();
  await page.waitForFunction(() => document.getElementById('calibration-open').dataset.taken === 'OPEN_PALM', null, { timeout: 60000 });
  assert.match(await page.locator('#calibration-prompt').innerText(), /fist/);
  // The picture is the camera frame: not blank.
  const lit = await page.evaluate(() => {
    const c = document.getElementById('calibration-open');
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let sum = 0;
    for (let i = 0; i < px.length; i += 4) sum += px[i] + px[i + 1] + px[i + 2];
    return sum / (px.length / 4) / 3;
  });
  assert.ok(lit > 30, `the snapshot shows the picture (mean ${lit})`);
  // The palm video never shows a fist: the calibration gives up with advice, having sent nothing.
  await page.waitForFunction(() => /Not recognised/.test(document.getElementById('calibration-prompt').textContent), null, { timeout: 40000 });
  assert.equal(await mode(page), 'standing', 'nothing was sent during the calibration');
}));

test('a dark room gets a clear hint', { skip: SKIP }, () => withPage(DARK, async (page) => {
  await page.getByRole('button', { name: 'Camera on' }).click();
  await page.waitForFunction(() => /Too dark/.test(document.getElementById('gesture-hint').textContent), null, { timeout: 60000 });
}));

test('Face Mesh as the head source hands 478 points to the rules', { skip: SKIP }, () => withPage(join(HEAD, 'nod.y4m'), async (page) => {
  await page.locator('#gesture-settings summary').click();
  await page.locator('#set-source').selectOption('mesh');
  await page.getByRole('button', { name: 'Camera on' }).click();
  // Either the rules get 478-point faces, or the page says why not (then the test fails with it).
  await page.waitForFunction(() => window.pawlinkGestureStats?.faceTrace.some((f) => f.face.length === 478)
    || /unavailable|did not start/.test(document.getElementById('gesture-hint').textContent), null, { timeout: 150000 });
  const { meshed, hint } = await page.evaluate(() => ({
    meshed: window.pawlinkGestureStats.faceTrace.some((f) => f.face.length === 478),
    hint: document.getElementById('gesture-hint').textContent,
  }));
  assert.ok(meshed, `478-point faces reach the rules (the page says: "${hint}")`);
  assert.equal(await page.evaluate(() => window.pawlinkGestureStats.headSource), 'mesh');
}));
