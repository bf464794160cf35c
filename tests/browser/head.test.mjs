// Head gestures end to end: Chromium's fake camera plays videos of a real face (the astronaut
// portrait's mesh turned in 3-D, made by tools/make_head_media.py); the page runs MediaPipe's
// FaceDetector offline and pawlink's rules (wasm). A nod makes the simulated dog STAND, a shake
// makes it SIT; a look aside, a look down, a lean and a drift across the frame send nothing.
// Nothing leaves the page's origin.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { launchChromium, originOnlyContext, reportHeartbeat, robotConnected, standUp, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
const MEDIA = process.env.PAWLINK_HEAD_MEDIA;
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
// Face frames the page must have looked at before "nothing was sent" means anything: the
// look-alike videos are about 100 frames long and loop.
const FRAMES_TO_WATCH = 220;
// The camera-to-command path is the same whichever robot is behind the server, and the videos
// are slow to play: run them once, against the simulation.
const SKIP = SERVE_ARGS.includes('go1') && 'the camera path does not depend on the robot; run against the simulation';
let server;
let link;

before(async () => {
  assert.ok(BIN && MEDIA, 'PAWLINK_BIN and PAWLINK_HEAD_MEDIA are set (cargo xtask test sets them)');
  ({ server, link } = await startServer(BIN, SERVE_ARGS));
});

after(async () => {
  await stopServer(server);
});

/** Run `body` with a page whose camera plays `video`, connected as the operator; the browser is
 * closed afterwards whatever happens (its page holds control of the robot). */
async function withCamera(video, body) {
  const opened = await open(video);
  try {
    await body(opened);
  } finally {
    await reportHeartbeat(opened.page);
    await opened.browser.close();
  }
}

/** A page whose camera plays `video`, connected as the operator, with the robot's states. */
async function open(video) {
  const browser = await launchChromium(join(MEDIA, `${video}.y4m`));
  const { context, foreign } = await originOnlyContext(browser, link);
  const page = await context.newPage();
  const robot = { latest: null };
  page.on('websocket', (ws) => ws.on('framereceived', ({ payload }) => {
    const msg = JSON.parse(payload);
    if (msg.type === 'state') robot.latest = msg;
  }));
  await page.goto(link);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  return { browser, page, robot, foreign };
}

const waitForMode = (page, mode, timeout = 30000) =>
  page.waitForFunction((m) => document.getElementById('mode').dataset.mode === m, mode, { timeout });

async function cameraOn(page) {
  await page.getByRole('button', { name: 'Camera on' }).click();
}

test('a nod on the camera stands the simulated dog up', { skip: SKIP }, () => withCamera('nod', async ({ page, robot, foreign }) => {
  assert.notEqual(robot.latest?.mode, 'standing', 'the dog starts down');
  await robotConnected(page);
  await cameraOn(page);
  await page.waitForFunction(() => document.getElementById('gesture-sent').dataset.command === 'STAND', null, { timeout: 90000 });
  assert.match(await page.locator('#gesture-sent').innerText(), /nod → STAND/);
  await waitForMode(page, 'standing');
  assert.deepEqual(foreign, []);
}));

test('a shake on the camera sits the standing dog down', { skip: SKIP }, () => withCamera('shake', async ({ page, foreign }) => {
  await standUp(page);
  await cameraOn(page);
  await page.waitForFunction(() => document.getElementById('gesture-sent').dataset.command === 'SIT', null, { timeout: 90000 });
  assert.match(await page.locator('#gesture-sent').innerText(), /shake → SIT/);
  await waitForMode(page, 'lying');
  assert.deepEqual(foreign, []);
}));

for (const video of ['look_aside', 'look_down', 'lean', 'drift']) {
  test(`${video.replace('_', ' ')} on the camera sends nothing`, { skip: SKIP }, () => withCamera(video, async ({ page, robot, foreign }) => {
    await standUp(page);
    await cameraOn(page);
    await page.waitForFunction((n) => (window.pawlinkGestureStats?.faceFrames || 0) >= n, FRAMES_TO_WATCH, { timeout: 180000 });
    const { emitted } = await page.evaluate(() => window.pawlinkGestureStats);
    assert.deepEqual(emitted, [], `${video}: no gesture recognised`);
    assert.equal(robot.latest.mode, 'standing', 'the dog is still standing');
    assert.deepEqual(foreign, []);
  }));
}
