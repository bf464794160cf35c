// The staff's hub page over a fleet on loopback: three simulated dogs (`pawlink serve --fleet`)
// and `pawlink hub`, over Zenoh with no multicast. The page shows three live tiles; its E-STOP
// stops one dog (the others run on), ALL-STOP the rest; a dog whose server stops turns lost, and
// live again when it starts again.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { closeContexts, freePort, launchChromium, originOnlyContext, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
// The fleet runs simulated dogs; the runs against a virtual Go1 change nothing here.
const SKIP = process.env.PAWLINK_SERVE_ARGS ? 'the fleet test runs on simulated dogs only (the sim run has it)' : false;
const NAMES = ['floor-1', 'floor-2', 'lounge'];
let hub;
let hubLink;
let zenoh;
const dogs = new Map();
let browser;

function startHub(port) {
  return new Promise((resolve, reject) => {
    const args = ['hub', '--bind', '127.0.0.1:0', '--name', 'office', '--zenoh-listen', `tcp/127.0.0.1:${port}`];
    const child = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'inherit'], env: {} });
    child.on('error', reject);
    const timer = setTimeout(() => reject(new Error('the hub printed no staff link')), 30000);
    createInterface({ input: child.stdout }).on('line', (line) => {
      const m = line.match(/^staff page: (\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, link: m[1] });
      }
    });
  });
}

async function startDog(name) {
  const { server, link } = await startServer(BIN, ['--no-event-log', '--no-recordings', '--fleet', name, '--zenoh-connect', zenoh]);
  dogs.set(name, { server, page: `${new URL(link).origin}/` });
}

before(async () => {
  if (SKIP) return;
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  const port = await freePort();
  zenoh = `tcp/127.0.0.1:${port}`;
  ({ child: hub, link: hubLink } = await startHub(port));
  for (const name of NAMES) await startDog(name);
  browser = await launchChromium();
});

after(async () => {
  await closeContexts(browser);
  await browser?.close();
  for (const { server } of dogs.values()) await stopServer(server);
  await stopServer(hub);
});

const tile = (name) => `.tile[data-dog="${name}"]`;

async function waitTile(page, name, check, what) {
  await page.waitForFunction(
    ([selector, check]) => {
      const el = document.querySelector(selector);
      return !!el && Object.entries(check).every(([key, value]) => (value.startsWith('!') ? el.dataset[key] !== value.slice(1) : el.dataset[key] === value));
    },
    [tile(name), check],
    { timeout: 30000 },
  ).catch((e) => { throw new Error(`${name}: ${what}: ${e.message}`); });
}

test('the hub page shows every dog, stops one, then all, and tells lost from live', { skip: SKIP }, async () => {
  const { context, foreign } = await originOnlyContext(browser, hubLink);
  const page = await context.newPage();
  await page.goto(hubLink);
  for (const name of NAMES) await waitTile(page, name, { status: 'live' }, 'live');
  assert.deepEqual(await page.$$eval('.tile', (tiles) => tiles.map((t) => t.dataset.dog)), NAMES, 'one tile per dog, by name');
  // Each tile draws its dog from the shared 3D viewer: not a blank canvas.
  await page.waitForFunction(() => window.pawlinkHub.views >= 3, null, { timeout: 30000 })
    .catch(async (e) => { throw new Error(`no 3D views drawn (${await page.evaluate(() => window.pawlinkHub.viewError)}): ${e.message}`); });
  const colours = await page.$eval(`${tile('lounge')} canvas.view`, (c) => {
    const { data } = c.getContext('2d').getImageData(0, 0, c.width, c.height);
    const seen = new Set();
    for (let i = 0; i < data.length; i += 4 * 97) seen.add(`${data[i]},${data[i + 1]},${data[i + 2]},${data[i + 3]}`);
    return seen.size;
  });
  assert.ok(colours > 5, `the lounge's 3D view shows a dog (${colours} colours sampled)`);
  const red = await page.$eval('#all-stop', (b) => getComputedStyle(b).backgroundColor);
  assert.equal(red, 'rgb(196, 0, 0)', 'the style sheet loads under the page\'s Content-Security-Policy');
  const lounge = page.locator(tile('lounge'));
  assert.equal(await lounge.locator('a.page').getAttribute('href'), dogs.get('lounge').page, 'the tile links the dog\'s own page');
  assert.equal(await lounge.locator('a.history').getAttribute('href'), `${dogs.get('lounge').page}history`);

  await page.fill('#user', 'nurse Ann');
  await page.dispatchEvent('#user', 'change');
  await lounge.locator('button.estop').click();
  await waitTile(page, 'lounge', { mode: 'estop' }, 'stopped by its E-STOP');
  await lounge.locator('.answer', { hasText: 'confirmed by the dog' }).waitFor({ timeout: 10000 });
  for (const name of ['floor-1', 'floor-2']) {
    assert.notEqual(await page.locator(tile(name)).getAttribute('data-mode'), 'estop', `${name} runs on`);
  }

  await page.click('#all-stop');
  for (const name of NAMES) await waitTile(page, name, { mode: 'estop' }, 'stopped by ALL-STOP');
  await page.locator('#all-stop-answer', { hasText: 'ALL-STOP confirmed by every dog' }).waitFor({ timeout: 10000 });

  await stopServer(dogs.get('floor-2').server);
  await waitTile(page, 'floor-2', { status: 'lost' }, 'lost once its server stopped');
  assert.equal(await page.locator(`${tile('floor-2')} .badge`).textContent(), 'LOST');
  for (const name of ['floor-1', 'lounge']) {
    assert.equal(await page.locator(tile(name)).getAttribute('data-status'), 'live', `${name} stays live`);
  }
  await startDog('floor-2');
  await waitTile(page, 'floor-2', { status: 'live', mode: '!estop' }, 'back, a new run');
  assert.deepEqual(foreign, [], 'the page asks nothing of any other origin');
});
