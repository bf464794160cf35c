// The operator page in headless Chromium against the real server and simulation: buttons and
// keys drive the robot, the page shows what the state stream says, and nothing leaves loopback.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const BIN = process.env.PAWLINK_BIN;
const SHOTS = process.env.PAWLINK_SCREENSHOTS;
let server;
let operatorLink;
let origin;
let browser;
const foreign = [];

function startServer() {
  return new Promise((resolve, reject) => {
    server = spawn(BIN, ['serve', '--bind', '127.0.0.1:0'], { stdio: ['ignore', 'pipe', 'inherit'], env: {} });
    server.on('error', reject);
    const timer = setTimeout(() => reject(new Error('the server printed no operator link')), 30000);
    const lines = createInterface({ input: server.stdout });
    lines.on('line', (line) => {
      const m = line.match(/^operator \(control\): (\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
  });
}

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  operatorLink = await startServer();
  origin = new URL(operatorLink).origin;
  // Playwright gives every launch a fresh, empty profile.
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
});

after(async () => {
  await browser?.close();
  server?.kill();
});

async function openPage(url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  await context.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if (u.origin === origin) return route.continue();
    foreign.push(route.request().url());
    return route.abort();
  });
  page.on('websocket', (ws) => {
    if (new URL(ws.url()).host !== new URL(origin).host) foreign.push(ws.url());
  });
  await page.goto(url);
  return page;
}

const text = (page, id) => page.locator(`#${id}`).innerText();

async function waitForMode(page, mode) {
  await page.waitForFunction((m) => document.getElementById('mode').dataset.mode === m, mode, { timeout: 30000 });
}

test('the operator page stands, sits, E-stops and resets the simulated dog', async () => {
  const page = await openPage(operatorLink);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  assert.equal(await text(page, 'role'), 'You have control');
  await waitForMode(page, 'damped');

  await page.getByRole('button', { name: /Stand up/ }).click();
  await waitForMode(page, 'standing');
  const standing = Number(await text(page, 'height'));
  assert.ok(standing >= 0.27 && standing <= 0.31, `standing height ${standing}`);
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'operator-standing.png') });

  await page.getByRole('button', { name: /Sit down/ }).click();
  await waitForMode(page, 'lying');
  assert.ok(Number(await text(page, 'height')) < 0.15);

  await page.keyboard.press('u');
  await waitForMode(page, 'standing');

  await page.getByRole('button', { name: /E-STOP/ }).click();
  await waitForMode(page, 'estop');
  await page.getByRole('button', { name: /Stand up/ }).click();
  await page.waitForFunction(() => /STAND: rejected/.test(document.getElementById('last-ack').innerText));
  await page.getByRole('button', { name: /Reset/ }).click();
  await waitForMode(page, 'damped');
  const events = await page.locator('#events li').allInnerTexts();
  assert.ok(events.some((e) => e.includes('estop latched')), events.join('\n'));
  assert.ok(Number(await text(page, 'latency')) >= 0);
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'operator-after-reset.png') });
  await page.context().close();
});

test('the viewer page watches and offers only the E-stop', async () => {
  const page = await openPage(`${origin}/`);
  await page.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 30000 });
  assert.match(await text(page, 'role'), /Watching/);
  assert.equal(await page.getByRole('button', { name: /Stand up/ }).isDisabled(), true);
  assert.equal(await page.getByRole('button', { name: /E-STOP/ }).isEnabled(), true);
  if (SHOTS) await page.screenshot({ path: join(SHOTS, 'viewer.png') });
  await page.context().close();
});

test('no request left the page\'s own origin', () => {
  assert.deepEqual(foreign, []);
});
