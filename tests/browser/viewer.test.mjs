// The 3D viewer in headless Chromium against the real server: the robot is drawn where its
// forward kinematics puts it, in its own colours (pixel checks on screenshots, WebGL2 on
// SwiftShader), lower after SIT, a replayed joint vector puts the paw where hand-computed
// kinematics says, WebGPU draws offscreen, a mesh description with a missing mesh and a broken
// URDF both fall back to primitives with a message, and a silent robot is shown stale.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM, closeContexts, launchChromium, originOnlyContext, standUp, startServer, stopServer } from './harness.mjs';
import { decodePng } from './png.mjs';

const BIN = process.env.PAWLINK_BIN;
const SERVE_ARGS = (process.env.PAWLINK_SERVE_ARGS || '').split(' ').filter(Boolean);
const UNITREE = new URL('../../../shared/go1/reference/unitree_ros_go1_description', import.meta.url).pathname;
let server;
let link;
let browser;

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  ({ server, link } = await startServer(BIN, SERVE_ARGS));
  browser = await launchChromium();
});

// Each test closes its pages whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

async function openViewer(url, b = browser) {
  const { context, foreign } = await originOnlyContext(b, url, { width: 1280, height: 1000 });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.pawlinkViewer?.ready && window.pawlinkViewer.frames > 3, null, { timeout: 60000 })
    .catch(async (e) => {
      const state = await page.evaluate(() => JSON.stringify({ ...window.pawlinkViewer, viewer: undefined }));
      throw new Error(`the viewer did not draw: ${state} ${errors.join('; ')} (${e.message})`);
    });
  return { page, context, foreign, errors };
}

/** The canvas as the user sees it (PNG from the compositor), and its CSS box. */
async function shot(page) {
  const canvas = page.locator('#viewer-canvas');
  await canvas.scrollIntoViewIfNeeded();
  return decodePng(await canvas.screenshot());
}

// The project's Go1: dark grey body and legs, orange head, near-black feet, on a light sky.
const isDark = ([r, g, b]) => Math.max(r, g, b) < 90 && Math.max(r, g, b) - Math.min(r, g, b) < 30;
const isOrange = ([r, g, b]) => r > 140 && r - b > 70 && g > b && r > g;
const isBlack = ([r, g, b]) => Math.max(r, g, b) < 45;
const isTeal = ([r, g, b]) => r < 90 && g > 110 && b > 130 && b - r > 60;

function count(png, test, x0, y0, x1, y1) {
  let n = 0;
  let total = 0;
  for (let y = Math.max(0, Math.floor(y0)); y < Math.min(png.height, y1); y++) {
    for (let x = Math.max(0, Math.floor(x0)); x < Math.min(png.width, x1); x++) {
      total++;
      if (test(png.pixel(x, y))) n++;
    }
  }
  return { n, fraction: total ? n / total : 0 };
}

/** The top of the robot: the row of the 20th robot-dark pixel from the top (inside the canvas's
 * rounded corners). */
function silhouetteTop(png) {
  let seen = 0;
  for (let y = 16; y < png.height - 16; y++) {
    for (let x = 16; x < png.width - 16; x++) {
      if (isDark(png.pixel(x, y)) && ++seen >= 20) return y;
    }
  }
  return null;
}

/** A point of the body frame in the world, from the drawn base pose [x, y, z, w, qx, qy, qz]. */
function bodyToWorld(base, p) {
  const [x, y, z, w, qx, qy, qz] = base;
  // v' = v + 2w (q × v) + 2 q × (q × v)
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const q = [qx, qy, qz];
  const t = cross(q, p).map((c) => 2 * c);
  const u = cross(q, t);
  return [x + p[0] + w * t[0] + u[0], y + p[1] + w * t[1] + u[1], z + p[2] + w * t[2] + u[2]];
}

async function send(page, command) {
  await page.evaluate((c) => window.pawlink.send(c), command);
}

async function waitForMode(page, mode) {
  await page.waitForFunction((m) => document.getElementById('mode').dataset.mode === m, mode, { timeout: 60000 });
}

/** Wait until the viewer has drawn a state at least `seconds` of robot time after now. */
async function waitDrawn(page, seconds) {
  const t0 = await page.evaluate(() => window.pawlinkViewer.lastStateT);
  await page.waitForFunction(([t, s]) => window.pawlinkViewer.lastStateT > t + s, [t0, seconds], { timeout: 30000 });
}

test('the standing robot is drawn where its pose puts it, in its colours; SIT lowers it; overlays switch', async () => {
  const { page, context, foreign, errors } = await openViewer(link);
  assert.equal(await page.evaluate(() => window.pawlinkViewer.backend), 'webgl2', 'headless Chromium has no WebGPU canvas');
  await page.waitForFunction(() => window.pawlink.isOperator(), null, { timeout: 20000 });
  await standUp(page);
  await waitDrawn(page, 1.0);

  const base = await page.evaluate(() => window.pawlinkViewer.drawnBase());
  const centre = await page.evaluate((b) => window.pawlinkViewer.projectPoint(b[0], b[1], b[2]), base);
  const headPoint = bodyToWorld(base, [0.2131 + 0.026, 0, 0.01]);
  const head = await page.evaluate((p) => window.pawlinkViewer.projectPoint(...p), headPoint);
  let png = await shot(page);
  assert.ok(centre[0] > png.width * 0.25 && centre[0] < png.width * 0.75 && centre[1] > png.height * 0.2 && centre[1] < png.height * 0.8,
    `the robot is in the middle of the view (${centre})`);
  const body = count(png, isDark, centre[0] - 40, centre[1] - 25, centre[0] + 40, centre[1] + 25);
  assert.ok(body.fraction > 0.3, `the trunk is drawn dark grey around its projected centre (${(body.fraction * 100).toFixed(0)} % dark)`);
  const headPixels = count(png, isOrange, head[0] - 8, head[1] - 8, head[0] + 8, head[1] + 8);
  assert.ok(headPixels.n >= 10, `the orange head is drawn where the head's projection is (${headPixels.n} orange pixels near ${head})`);
  // (Inside the canvas's rounded corner.)
  const sky = count(png, isDark, 20, 20, 180, 110);
  assert.equal(sky.n, 0, 'the top-left corner is sky');
  for (let leg = 0; leg < 4; leg++) {
    const foot = await page.evaluate((l) => window.pawlinkViewer.projectFoot(l), leg);
    assert.ok(foot && foot[1] > centre[1], `foot ${leg} is drawn below the body`);
  }

  // Force arrows (teal) are on by default; switching the overlay off removes them.
  const teal = count(png, isTeal, 0, 0, png.width, png.height).n;
  assert.ok(teal > 30, `force arrows drawn (${teal} teal pixels)`);
  await page.locator('#viewer-controls input[data-overlay="forces"]').uncheck();
  await waitDrawn(page, 0.1);
  const tealOff = count(await shot(page), isTeal, 0, 0, png.width, png.height).n;
  assert.ok(tealOff < teal / 10, `no force arrows once switched off (${tealOff} teal pixels)`);
  await page.locator('#viewer-controls input[data-overlay="forces"]').check();

  const standingTop = silhouetteTop(png);
  await send(page, 'SIT');
  await waitForMode(page, 'lying');
  await waitDrawn(page, 0.5);
  png = await shot(page);
  const sittingTop = silhouetteTop(png);
  assert.ok(sittingTop > standingTop + 40, `the silhouette is lower after SIT (top row ${standingTop} → ${sittingTop})`);
  assert.deepEqual(foreign, []);
  assert.deepEqual(errors, []);
  await context.close();
});

/** A state message with the given joint vector and foot forces (a replay log line). */
function stateLine(t, q, forces) {
  return JSON.stringify({
    type: 'state', t, mode: 'standing', motion: null, speed: 0.2,
    base: { pos: [0, 0, 0.3], quat: [1, 0, 0, 0], rpy: [0, 0, 0], vel: [0, 0, 0], gyro: [0, 0, 0] },
    joints: { q, dq: Array(12).fill(0), tau: Array(12).fill(0) },
    foot_force: forces,
    feet: Array(4).fill({ pos_body: [0, 0, -0.3], height: 0 }),
    gesture: null, operator_connected: false, robot: 'sim', command_latency_ms: null, health: {},
  });
}

test('a replayed joint vector (front-left thigh raised) puts the paw where forward kinematics does; replay runs at any speed', async () => {
  const { page, context, errors } = await openViewer(new URL('/', link).href);
  assert.ok(await page.locator('#viewer-reset').isEnabled(), "a viewer may use the view's own tools");
  const stand = [0, 0.9, -1.8, 0, 0.9, -1.8, 0, 0.9, -1.8, 0, 0.9, -1.8];
  const raised = [...stand];
  raised[4] = -0.2; // FL thigh forward and up
  raised[5] = -1.2;
  const lines = [];
  for (let i = 0; i <= 100; i++) lines.push(stateLine(i * 0.02, raised, [45, 0, 40, 40]));
  await page.locator('#replay-file').setInputFiles({ name: 'raised.jsonl', mimeType: 'application/x-ndjson', buffer: Buffer.from(lines.join('\n')) });
  await page.locator('#replay-speed').selectOption('10');
  await page.waitForFunction(() => window.pawlinkViewer.lastStateT >= 1.99, null, { timeout: 20000 });

  // The leg by hand: hip at (0.1881, 0.04675, 0), thigh 0.08 m outboard, thigh and calf 0.213 m;
  // a pitch θ about +y turns (0, 0, −l) into (−l sin θ, 0, −l cos θ).
  const [l, th, ca] = [0.213, raised[4], raised[5]];
  const foot = [0.1881 - l * Math.sin(th) - l * Math.sin(th + ca), 0.04675 + 0.08, 0.3 - l * Math.cos(th) - l * Math.cos(th + ca)];
  const expected = await page.evaluate((p) => window.pawlinkViewer.projectPoint(...p), foot);
  const drawn = await page.evaluate(() => window.pawlinkViewer.projectFoot(1));
  assert.ok(Math.hypot(expected[0] - drawn[0], expected[1] - drawn[1]) < 1, `the viewer's FK agrees (${drawn} vs ${expected})`);
  const png = await shot(page);
  const paw = count(png, isBlack, expected[0] - 2, expected[1] - 2, expected[0] + 3, expected[1] + 3);
  assert.ok(paw.fraction > 0.6, `the black paw is drawn at its FK position ${expected} (${(paw.fraction * 100).toFixed(0)} % black)`);
  // And it is drawn raised: above the ground point below it.
  const below = await page.evaluate((p) => window.pawlinkViewer.projectPoint(p[0], p[1], 0), foot);
  assert.ok(expected[1] < below[1] - 10, `the paw is drawn above the ground (${expected[1]} vs ${below[1]})`);
  assert.deepEqual(errors, []);
  await context.close();

  // The same log on the stand-alone replay page, which opens no connection at all.
  const { context: alone, foreign } = await originOnlyContext(browser, link);
  const sockets = [];
  const replay = await alone.newPage();
  replay.on('websocket', (ws) => sockets.push(ws.url()));
  await replay.goto(new URL('/replay.html', link).href);
  await replay.waitForFunction(() => window.pawlinkViewer?.viewer, null, { timeout: 60000 });
  await replay.locator('#replay-file').setInputFiles({ name: 'raised.jsonl', mimeType: 'application/x-ndjson', buffer: Buffer.from(lines.join('\n')) });
  await replay.waitForFunction(() => window.pawlinkViewer.ready && window.pawlinkViewer.frames > 3, null, { timeout: 20000 });
  const alonePaw = await replay.evaluate(() => window.pawlinkViewer.projectFoot(1));
  assert.ok(alonePaw, 'the replay page draws the paw');
  assert.deepEqual(sockets, [], 'the replay page opens no websocket');
  assert.deepEqual(foreign, []);
  await alone.close();
});

test('WebGPU draws the robot offscreen', async () => {
  const gpuBrowser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--enable-unsafe-webgpu', '--enable-features=Vulkan'],
  });
  try {
    const { page, errors } = await openViewer(new URL('/?viewer=offscreen&gpu=webgpu', link).href, gpuBrowser);
    assert.equal(await page.evaluate(() => window.pawlinkViewer.backend), 'webgpu');
    const result = await page.evaluate(async () => {
      const v = window.pawlinkViewer;
      const base = v.drawnBase();
      const [cx, cy] = v.projectPoint(base[0], base[1], base[2]);
      const { width, height, data } = await v.readPixels();
      let dark = 0, total = 0, sky = 0;
      for (let y = 0; y < height; y++) {
        for (let x = 0; x < width; x++) {
          const i = (y * width + x) * 4;
          const m = Math.max(data[i], data[i + 1], data[i + 2]);
          if (Math.abs(x - cx) < 40 && Math.abs(y - cy) < 25) { total++; if (m < 90) dark++; }
          if (x < 160 && y < 90 && m < 90) sky++;
        }
      }
      return { width, height, fraction: dark / total, sky };
    });
    assert.deepEqual([result.width, result.height], [1280, 720]);
    assert.ok(result.fraction > 0.3, `the body is drawn around its projected centre (${(result.fraction * 100).toFixed(0)} % dark)`);
    assert.equal(result.sky, 0);
    assert.deepEqual(errors, []);
  } finally {
    await gpuBrowser.close();
  }
});

/** Start a second server with `--robot-description dir`; resolves with it and its viewer link. */
async function describedServer(dir) {
  const started = await startServer(BIN, ['--robot-description', dir]);
  return { ...started, viewer: new URL('/', started.link).href };
}

test("Unitree's mesh description: meshes drawn, the missing trunk mesh reported and drawn as its collision box; a silent server shows stale", async (t) => {
  if (!existsSync(UNITREE)) {
    t.skip(`../shared is not here (${UNITREE}): the mesh description test needs Unitree's Go1 description`);
    return;
  }
  const described = await describedServer(UNITREE);
  try {
    const { page, context, errors } = await openViewer(described.viewer);
    await page.waitForFunction(() => window.pawlinkViewer.messages.some((m) => m.includes('trunk.dae')), null, { timeout: 60000 });
    const shown = await page.locator('#viewer-messages').innerText();
    assert.match(shown, /trunk\.dae not loaded \(HTTP 404\)/);
    assert.ok(!/hip\.dae|calf\.dae/.test(shown), `the other meshes load (${shown})`);
    await waitDrawn(page, 0.2);
    const png = await shot(page);
    const drawn = count(png, ([r, g, b]) => Math.max(r, g, b) < 150, png.width * 0.3, png.height * 0.25, png.width * 0.7, png.height * 0.85);
    assert.ok(drawn.n > 2000, `the robot is drawn (${drawn.n} non-sky pixels in the middle)`);
    assert.equal(await page.locator('#viewer-stale').isVisible(), false);
    await stopServer(described.server);
    await page.waitForFunction(() => window.pawlinkViewer.stale, null, { timeout: 10000 });
    assert.ok(await page.locator('#viewer-stale').isVisible(), 'the stale badge shows once states stop');
    assert.deepEqual(errors, []);
    await context.close();
  } finally {
    await stopServer(described.server);
  }
});

test('a broken URDF is reported and the built-in model drawn instead', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'pawlink-bad-urdf-'));
  writeFileSync(join(dir, 'robot.urdf'), '<robot name="broken"><link name="a"><visual><geometry><box size="1 1"/></geometry></visual></link><joint name="j"');
  const described = await describedServer(dir);
  try {
    const { page, context } = await openViewer(described.viewer);
    const shown = await page.locator('#viewer-messages').innerText();
    assert.match(shown, /cannot be read.*built-in Go1 model/s);
    const base = await page.evaluate(() => window.pawlinkViewer.drawnBase());
    const head = await page.evaluate((p) => window.pawlinkViewer.projectPoint(...p), bodyToWorld(base, [0.2131 + 0.026, 0, 0.01]));
    const png = await shot(page);
    assert.ok(count(png, isOrange, head[0] - 10, head[1] - 10, head[0] + 10, head[1] + 10).n >= 5, 'the built-in Go1 is drawn');
    await context.close();
  } finally {
    await stopServer(described.server);
  }
});
