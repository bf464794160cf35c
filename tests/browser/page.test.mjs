// The operator page in headless Chromium against the real server and simulation: buttons and
// keys drive the robot, the page shows what the state stream says, and nothing leaves loopback.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { closeContexts, launchChromium, robotConnected, standUp, startServer, stopServer, until } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
// Extra `pawlink serve` arguments, e.g. `--robot go1 --go1-high 127.0.0.1:PORT` for the virtual Go1.
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
const SHOTS = process.env.PAWLINK_SCREENSHOTS;
let server;
let operatorLink;
let origin;
let browser;
const foreign = [];

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  ({ server, link: operatorLink } = await startServer(BIN, SERVE_ARGS));
  origin = new URL(operatorLink).origin;
  browser = await launchChromium();
});

// Each test closes its pages whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

/** Abort and record every request that is not to the server's own origin. */
async function guard(context, page) {
  await context.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if (u.origin === origin) return route.continue();
    foreign.push(route.request().url());
    return route.abort();
  });
  page.on('websocket', (ws) => {
    if (new URL(ws.url()).host !== new URL(origin).host) foreign.push(ws.url());
  });
}

async function openPage(url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  await guard(context, page);
  await page.goto(url);
  return page;
}

const text = (page, id) => page.locator(`#${id}`).innerText();

/** Wait until the page shows `value` in element `id` (the page draws each state a moment after
 * this test has seen it in the stream). */
async function waitForText(page, id, value) {
  await page.waitForFunction(([i, v]) => document.getElementById(i).innerText === v, [id, value], { timeout: 10000 });
}

async function waitForMode(page, mode) {
  await page.waitForFunction((m) => document.getElementById('mode').dataset.mode === m, mode, { timeout: 30000 });
}

/** Follows the state stream the page itself receives. */
function watchStates(page) {
  const stream = { latest: null, waiters: [] };
  page.on('websocket', (ws) => {
    ws.on('framereceived', ({ payload }) => {
      const msg = JSON.parse(payload);
      if (msg.type !== 'state') return;
      stream.latest = msg;
      stream.waiters = stream.waiters.filter((w) => !w(msg));
    });
  });
  /** Resolve with the first state (from now on) that satisfies `pred`; robot time bounds it. */
  stream.until = (what, seconds, pred) => new Promise((resolve, reject) => {
    let t0 = null;
    const timer = setTimeout(() => reject(new Error(`${what}: no matching state (wall-clock safety limit)`)), 60000);
    stream.waiters.push((s) => {
      t0 ??= s.t;
      if (pred(s)) { clearTimeout(timer); resolve(s); return true; }
      if (s.t - t0 > seconds) { clearTimeout(timer); reject(new Error(`${what}: not within ${seconds} s of robot time; last ${JSON.stringify({ t: s.t, mode: s.mode, pos: s.base.pos, rpy: s.base.rpy })}`)); return true; }
      return false;
    });
  });
  return stream;
}

const speedOf = (s) => Math.hypot(s.base.vel[0], s.base.vel[1]);

test('the operator page drives the simulated dog: stand, forward, stop, turn, sit, E-stop, reset', async () => {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  const stream = watchStates(page);
  await guard(context, page);
  await page.goto(operatorLink);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  assert.equal(await text(page, 'role'), 'You have control');
  await waitForMode(page, 'damped');
  await robotConnected(page);
  const click = (name) => page.getByRole('button', { name }).click();

  await click(/Stand up/);
  const stood = await stream.until('stand', 3.5, (s) => s.mode === 'standing' && s.base.pos[2] >= 0.27 && s.base.pos[2] <= 0.31);
  await waitForMode(page, 'standing');
  await page.waitForFunction(() => {
    const h = Number(document.getElementById('height').innerText);
    return h >= 0.27 && h <= 0.31;
  }, null, { timeout: 10000 });

  await click(/Forward/);
  const walked = await stream.until('forward', 5, (s) => s.base.pos[0] - stood.base.pos[0] >= 0.3);
  assert.ok(Math.abs(walked.base.rpy[0]) < 0.3 && Math.abs(walked.base.rpy[1]) < 0.3);
  await waitForText(page, 'mode', 'walking');
  await waitForText(page, 'motion', 'walk forward');
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'operator-walking.png') });

  await click(/^Stop/);
  await stream.until('stop', 1, (s) => speedOf(s) < 0.05);
  await waitForMode(page, 'standing');
  await waitForText(page, 'motion', 'none');

  const before = stream.latest;
  await click(/Turn left/);
  const turned = await stream.until('turn left', 5, (s) => s.base.rpy[2] - before.base.rpy[2] > 0.3);
  const moved = Math.hypot(turned.base.pos[0] - before.base.pos[0], turned.base.pos[1] - before.base.pos[1]);
  assert.ok(moved < 0.3, `turned in place (moved ${moved} m)`);
  await waitForText(page, 'motion', 'turn left');

  await click(/Sit down/);
  await stream.until('sit', 4, (s) => s.mode === 'lying' && s.base.pos[2] < 0.15);
  await waitForMode(page, 'lying');
  // The page draws the same stream a moment after this test sees it: wait for it to show it.
  await page.waitForFunction(() => Number(document.getElementById('height').innerText) < 0.15, null, { timeout: 10000 });

  await page.keyboard.press('u');
  await stream.until('stand by key', 4, (s) => s.mode === 'standing');

  await click(/E-STOP/);
  await stream.until('estop', 1, (s) => s.mode === 'estop');
  await waitForMode(page, 'estop');
  await click(/Stand up/);
  await page.waitForFunction(() => /STAND: rejected/.test(document.getElementById('last-ack').innerText));
  assert.equal(stream.latest.mode, 'estop', 'E-stop refuses motion');
  await click(/Reset/);
  await stream.until('reset', 1, (s) => s.mode === 'damped');
  await waitForMode(page, 'damped');
  const events = await page.locator('#events li').allInnerTexts();
  assert.ok(events.some((e) => e.includes('estop latched')), events.join('\n'));
  assert.ok(Number(await text(page, 'latency')) >= 0);
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'operator-after-reset.png') });
  await context.close();
});

test('the viewer page watches and offers only the E-stop', async () => {
  const page = await openPage(`${origin}/`);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  assert.match(await text(page, 'role'), /Watching/);
  assert.equal(await page.getByRole('button', { name: /Stand up/ }).isDisabled(), true);
  assert.equal(await page.getByRole('button', { name: /E-STOP/ }).isEnabled(), true);
  // The live plots follow the stream: three plots, a second of states and more.
  await page.waitForFunction(() => window.pawlinkPlots?.plots === 3 && window.pawlinkPlots.points > 50, null, { timeout: 20000 });
  const t = await page.evaluate(() => window.pawlinkPlots.lastT);
  await page.waitForFunction((t0) => window.pawlinkPlots.lastT > t0 + 0.5, t, { timeout: 20000 });
  assert.equal(await page.locator('.plots canvas').count(), 3, 'each plot is drawn on a canvas');
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'viewer.png'), fullPage: true });
  await page.context().close();
});

test('a second page with the operator link asks for control and the operator hands it over', async () => {
  // The operator has the page open and loaded (the 3D view drawing the robot) when a second page
  // with the link appears. While the first page is still starting its 3D view (wasm, shaders and
  // meshes on its main thread, 250–400 ms tasks alone), a second page loading beside it on 2 cores
  // stretched those tasks to ~1 s, and the first page then answered no ping for the deadman's
  // 500 ms (measured: 4 of 8 set-ups dropped it; once loaded, 0 of 10, longest stall 430 ms).
  const first = await openPage(operatorLink);
  await first.waitForFunction(() => window.pawlink.isOperator() && window.pawlinkViewer.ready, null, { timeout: 30000 });
  const second = await openPage(operatorLink);
  await second.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 20000 });
  assert.equal(await first.evaluate(() => window.pawlink.isOperator()), true, 'the first page keeps control');
  await second.locator('#ask-control').waitFor({ state: 'visible', timeout: 20000 });
  assert.match(await second.locator('#role').innerText(), /Watching/);
  await second.locator('#ask-control').click();
  await first.locator('#handover').waitFor({ state: 'visible', timeout: 10000 });
  assert.match(await first.locator('#handover-text').innerText(), /asks for control/);
  await first.getByRole('button', { name: 'Hand over control' }).click();
  await second.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 10000 });
  await first.waitForFunction(() => !window.pawlink.isOperator(), null, { timeout: 10000 });
  assert.match(await second.locator('#role').innerText(), /You have control/);
  assert.match(await first.locator('#role').innerText(), /Watching/);
  assert.equal(await first.getByRole('button', { name: /Stand up/ }).isDisabled(), true, 'the old operator only watches');
  assert.equal(await second.getByRole('button', { name: /Stand up/ }).isEnabled(), true);
  await first.context().close();
  await second.context().close();
});

test('closing the operator\'s tab mid-walk stops the robot within half a second (robot time)', async () => {
  const operator = await openPage(operatorLink);
  await operator.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 20000 });
  const watcher = await openPage(`${origin}/`);
  const states = [];
  watcher.on('websocket', (ws) => ws.on('framereceived', ({ payload }) => {
    const msg = JSON.parse(payload);
    if (msg.type === 'state') states.push(msg);
  }));
  await watcher.reload();
  await standUp(operator);
  await operator.getByRole('button', { name: /Forward/ }).click();
  await operator.waitForFunction(() => document.getElementById('mode').dataset.mode === 'walking', null, { timeout: 10000 });
  // The watcher's copies of the frames come through the debugging protocol and may lag the
  // operator's page: time the close from a walking state the watcher has itself received, so a
  // state from before the walk is never taken for the stop.
  await watcher.waitForFunction(() => document.getElementById('mode').dataset.mode === 'walking', null, { timeout: 10000 });
  await until(() => states.at(-1)?.motion === 'walk_forward', 5000, 'the watcher records the walk');
  const closedAt = states.at(-1).t;
  await operator.context().close(); // the tab and its connection go away
  await watcher.waitForFunction(() => document.getElementById('mode').dataset.mode !== 'walking', null, { timeout: 10000 });
  const stopped = states.find((s) => s.t > closedAt && s.motion !== 'walk_forward');
  assert.ok(stopped, 'the walk stopped');
  assert.ok(stopped.t - closedAt <= 0.5, `stopped ${(stopped.t - closedAt).toFixed(3)} s of robot time after the tab closed`);
  assert.equal(stopped.operator_connected, false);
  await watcher.context().close();
});

test('a frozen operator tab mid-walk stops the robot within half a second of its heartbeat, and keeps control', async () => {
  // The operator page declares its heartbeat by default.
  const operator = await openPage(operatorLink);
  await operator.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 20000 });
  const states = [];
  const events = [];
  operator.on('websocket', (ws) => ws.on('framereceived', ({ payload }) => {
    const msg = JSON.parse(payload);
    if (msg.type === 'state') states.push(msg);
    if (msg.type === 'event') events.push(msg);
  }));
  await operator.reload();
  await operator.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 20000 });
  await operator.evaluate(() => window.addEventListener('pawlink-state', (e) => { window.lastStateT = e.detail.state.t; }));
  await standUp(operator);
  await operator.getByRole('button', { name: /Forward/ }).click();
  await operator.waitForFunction(() => document.getElementById('mode').dataset.mode === 'walking', null, { timeout: 10000 });
  // The tab's script freezes for 1.5 s; the browser still answers the server's pings. The
  // freeze is timed by the last state the page's own script saw before it (the test's copies
  // of the frames arrive later, through the browser's debugging protocol).
  const frozenAt = await operator.evaluate(() => {
    const t = window.lastStateT;
    const end = performance.now() + 1500;
    while (performance.now() < end) { /* frozen */ }
    return t;
  });
  // The frames that came during the freeze are reported once the page runs again.
  await operator.waitForFunction(() => document.getElementById('mode').dataset.mode !== 'walking', null, { timeout: 10000 });
  const stopped = states.find((s) => s.t >= frozenAt && s.motion !== 'walk_forward');
  assert.ok(stopped, 'the walk stopped while the script was frozen');
  // 500 ms of silence checked every 100 ms, the last beat up to 100 ms before the freeze, one
  // state period, and a loaded 2-core machine's scheduling (measured here: 0.66 s). Without
  // the heartbeat the walk would go on for the whole 1.5 s freeze.
  console.log(`the walk stopped ${(stopped.t - frozenAt).toFixed(3)} s of robot time after the freeze`);
  assert.ok(stopped.t - frozenAt <= 0.8, `stopped ${(stopped.t - frozenAt).toFixed(3)} s of robot time after the freeze`);
  assert.equal(stopped.operator_connected, true, 'the page keeps control');
  assert.ok(events.some((e) => e.event === 'heartbeat_lost'), 'the page is told why');
  assert.equal(await operator.evaluate(() => window.pawlink.isOperator()), true);
  await operator.context().close();
});

test('the operator page declares a heartbeat unless its link says heartbeat=0', async () => {
  const hellos = async (link) => {
    const sent = [];
    const page = await openPage('about:blank');
    page.on('websocket', (ws) => ws.on('framesent', ({ payload }) => sent.push(JSON.parse(payload))));
    await page.goto(link);
    await page.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 20000 });
    await page.waitForTimeout(300);
    await page.context().close();
    return sent;
  };
  const beating = await hellos(operatorLink);
  assert.equal(beating.find((m) => m.type === 'hello').heartbeat, true);
  assert.ok(beating.some((m) => m.type === 'beat'), 'beats follow the hello');
  const quiet = await hellos(`${operatorLink}&heartbeat=0`);
  assert.equal(quiet.find((m) => m.type === 'hello').heartbeat, false);
  assert.ok(!quiet.some((m) => m.type === 'beat'), 'no beats without the declaration');
});

test('no request left the page\'s own origin', () => {
  assert.deepEqual(foreign, []);
});
