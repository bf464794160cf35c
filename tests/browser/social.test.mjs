// The social gesture G1 from the operator page, against the real server and the simulated Go1
// running the shipped policy: the paw goes up within 1.5 s of robot time, stays up through the
// active phase, and comes down to a four-leg stand; STOP during the gesture returns it safely.
// Against a Go1 in joint mode (`--go1-level low`, the virtual Go1 serving LowCmd) the same
// tests run through the real robot's low-level path; against a Go1 in sport mode (high level,
// no joint control) the buttons stay disabled.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { closeContexts, launchChromium, standUp, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
const SHOTS = process.env.PAWLINK_SCREENSHOTS;
// A Go1 in sport mode: the robot walks by itself and pawlink has no joint control.
const SPORT_MODE = SERVE_ARGS.includes('go1') && !SERVE_ARGS.includes('low');
const FL = 1;
let server;
let link;
let browser;
const foreign = [];

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  ({ server, link } = await startServer(BIN, SERVE_ARGS));
  browser = await launchChromium();
});

// Each test closes its page whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

/** The operator page, with every request off its origin blocked and recorded, and the state
 * stream it receives. */
async function operatorPage() {
  const origin = new URL(link).origin;
  const context = await browser.newContext({ viewport: { width: 1280, height: 1000 } });
  const page = await context.newPage();
  await context.route('**/*', (route) => {
    if (new URL(route.request().url()).origin === origin) return route.continue();
    foreign.push(route.request().url());
    return route.abort();
  });
  const stream = { latest: null, waiters: [] };
  page.on('websocket', (ws) => ws.on('framereceived', ({ payload }) => {
    const msg = JSON.parse(payload);
    if (msg.type !== 'state') return;
    stream.latest = msg;
    stream.waiters = stream.waiters.filter((w) => !w(msg));
  }));
  /** Every state for `seconds` of robot time from now, or until `pred` holds. */
  stream.collect = (what, seconds, pred = () => false) => new Promise((resolve, reject) => {
    const seen = [];
    const timer = setTimeout(() => reject(new Error(`${what}: the stream stalled (wall-clock safety limit)`)), 90000);
    stream.waiters.push((s) => {
      seen.push(s);
      if (pred(s) || s.t - seen[0].t >= seconds) { clearTimeout(timer); resolve(seen); return true; }
      return false;
    });
  });
  await page.goto(link);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  return { page, stream, context };
}

const lifted = (s) => s.foot_force[FL] < 5 && s.feet[FL].height > 0.03;
const fourFeetDown = (s) => s.foot_force.every((f) => f > 10) && s.feet.every((f) => f.height < 0.01);

test('G1 from the page: the paw lifts within 1.5 s, stays up, and the dog returns to four legs', { skip: SPORT_MODE && 'sport mode has no learned gestures' }, async () => {
  const { page, stream, context } = await operatorPage();
  await standUp(page);
  const button = page.getByRole('button', { name: /Paw lift/ });
  assert.equal(await button.isEnabled(), true, 'G1 is offered');
  let seen = false;
  const watching = stream.collect('gesture', 12, (s) => {
    seen ||= s.gesture !== null;
    return seen && s.gesture === null && s.mode === 'standing';
  });
  await button.click();
  const states = await watching;
  const start = states.find((s) => s.motion === 'gesture');
  assert.ok(start, 'the gesture started');
  const first = states.find((s) => lifted(s));
  assert.ok(first, 'the paw was lifted');
  assert.ok(first.t - start.t <= 1.5, `paw up ${(first.t - start.t).toFixed(2)} s after the gesture started`);
  const active = states.filter((s) => s.gesture?.phase === 'active' && s.t - start.t >= 1.5);
  assert.ok(active.length > 100, `${active.length} states of the active phase`);
  const up = active.filter(lifted).length;
  assert.ok(up >= 0.9 * active.length, `paw up in ${up} of ${active.length} active states`);
  const lastActive = active.at(-1).t - start.t;
  assert.ok(lastActive > 4.5 && lastActive < 6.0, `active until ${lastActive.toFixed(2)} s (settle 0.5 + 5 s)`);
  assert.ok(states.some((s) => s.gesture?.phase === 'returning'), 'it returned through the return phase');
  await page.waitForFunction(() => /G1: active|none/.test(document.getElementById('gesture').innerText));
  const end = await stream.collect('stand after the gesture', 3, (s) => s.mode === 'standing' && fourFeetDown(s));
  assert.ok(fourFeetDown(end.at(-1)), `four feet down: ${JSON.stringify(end.at(-1).foot_force)}`);
  await context.close();
});

test('STOP during G1 lowers the paw at once and leaves the dog standing', { skip: SPORT_MODE && 'sport mode has no learned gestures' }, async () => {
  const { page, stream, context } = await operatorPage();
  await standUp(page);
  await page.getByRole('button', { name: /Paw lift/ }).click();
  const up = await stream.collect('paw up', 3, lifted);
  assert.ok(lifted(up.at(-1)), 'the paw went up');
  await page.waitForFunction(() => document.getElementById('gesture').innerText.startsWith('G1'));
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'operator-g1.png') });
  await page.keyboard.press(' ');
  // The return: the paw is placed (about 1.8 s), then the stand controller takes over (2.4 s).
  const after = await stream.collect('stop', 7, (s) => s.mode === 'standing' && fourFeetDown(s));
  const last = after.at(-1);
  assert.equal(last.mode, 'standing', 'standing after STOP');
  assert.ok(fourFeetDown(last), 'four feet down after STOP');
  assert.ok(after.some((s) => s.gesture?.phase === 'returning'), 'STOP went through the return phase');
  assert.ok(after.every((s) => Math.abs(s.base.rpy[0]) < 0.5 && Math.abs(s.base.rpy[1]) < 0.5), 'no tipping');
  await context.close();
});

// G2 and G3 point with the front-left / front-right paw (lift first, then the extension policy
// sends the paw to its target), G4 lifts and lowers the front-left paw, G5 swings it.
const COMPOSED = [
  { gesture: 'G2', button: /Go left/, leg: 1 },
  { gesture: 'G3', button: /Go right/, leg: 0 },
  { gesture: 'G4', button: /Waiting/, leg: 1 },
  { gesture: 'G5', button: /Wave/, leg: 1 },
];

test('G2–G5 from the page: each lifts its paw (G2/G3 reach their target), shows its phase, and STOP brings it back to four legs', { skip: SPORT_MODE && 'sport mode has no learned gestures' }, async () => {
  const { page, stream, context } = await operatorPage();
  await standUp(page);
  for (const { gesture, button, leg } of COMPOSED) {
    const control = page.getByRole('button', { name: button });
    assert.equal(await control.isEnabled(), true, `${gesture} is offered`);
    const paw = (s) => s.foot_force[leg] < 5 && s.feet[leg].height > 0.03;
    const watching = stream.collect(`${gesture} running`, 4, (s) => s.gesture?.gesture === gesture && s.gesture.phase === 'active' && paw(s));
    await control.click();
    const running = await watching;
    const last = running.at(-1);
    assert.ok(last.gesture?.gesture === gesture && paw(last), `${gesture}: the paw of leg ${leg} went up`);
    await page.waitForFunction((g) => document.getElementById('gesture').innerText.startsWith(`${g}: active`), gesture, { timeout: 10000 });
    if (gesture === 'G2' || gesture === 'G3') {
      // The lift runs for 1 s first; the extension policy then reaches the target within a
      // fraction of a second: judged from 0.75 s after it takes over (the paw's target appears).
      const held = await stream.collect(`${gesture} pointing`, 3.0);
      const reaching = held.find((s) => s.gesture?.foot_target_body);
      assert.ok(reaching, `${gesture}: the extension policy took over`);
      const judged = held.filter((s) => s.gesture?.foot_target_body && s.t >= reaching.t + 0.75);
      const near = judged.filter((s) => Math.hypot(...s.feet[leg].pos_body.map((v, i) => v - s.gesture.foot_target_body[i])) < 0.03);
      assert.ok(judged.length > 50 && near.length >= 0.9 * judged.length,
        `${gesture}: the paw within 3 cm of its target in ${near.length} of ${judged.length} states`);
      if (gesture === 'G3') assert.ok(judged[0].gesture.foot_target_body[1] < 0, 'G3 points to the right');
    }
    await page.keyboard.press(' ');
    // G5's return holds the wave still for 0.6 s (WAVE_STILL) before the paw is placed: up to 9 s
    // of robot time.
    const after = await stream.collect(`STOP during ${gesture}`, 9, (s) => s.mode === 'standing' && s.gesture === null && fourFeetDown(s));
    assert.ok(fourFeetDown(after.at(-1)) && after.at(-1).mode === 'standing', `${gesture}: four feet down after STOP`);
    assert.ok(after.every((s) => Math.abs(s.base.rpy[0]) < 0.5 && Math.abs(s.base.rpy[1]) < 0.5), `${gesture}: no tipping`);
  }
  await context.close();
});

test('without a joint-level backend the gesture buttons stay disabled', { skip: !SPORT_MODE && 'this backend has the policies' }, async () => {
  const { page, context } = await operatorPage();
  assert.equal(await page.getByRole('button', { name: /Paw lift/ }).isDisabled(), true);
  await context.close();
});

test('no request left the page\'s own origin', () => {
  assert.deepEqual(foreign, []);
});
