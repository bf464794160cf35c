// `pawlink hub --lan` on another loopback address (127.0.0.2) over HTTPS: the staff page (the
// hub's link) shows a pairing code; a second browser profile, trusting the hub's self-signed
// certificate by its public key's fingerprint only, sees nothing until it pairs with that code,
// then sees the dog's tile and can E-STOP it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { chromium } from 'playwright-core';
import { CHROMIUM, closeContexts, freePort, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
const SKIP = process.env.PAWLINK_SERVE_ARGS ? 'the fleet test runs on simulated dogs only (the sim run has it)' : false;
let hub;
let found = {};
let dog;
let browser;

function startLanHub(zenoh) {
  const tlsDir = mkdtempSync(join(tmpdir(), 'pawlink-hub-tls-'));
  return new Promise((resolve, reject) => {
    const args = ['hub', '--lan', '--bind', '127.0.0.2:0', '--tls-dir', tlsDir, '--zenoh-listen', zenoh];
    const child = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'inherit'], env: {} });
    child.on('error', reject);
    const timer = setTimeout(() => reject(new Error('the LAN hub printed no link')), 30000);
    const seen = {};
    createInterface({ input: child.stdout }).on('line', (line) => {
      const link = line.match(/^staff page: (\S+)/);
      const spki = line.match(/^public key SHA-256 \(base64\): (\S+)/);
      if (link) seen.link = link[1];
      if (spki) seen.spki = spki[1];
      if (seen.link && seen.spki) {
        clearTimeout(timer);
        resolve({ child, found: seen });
      }
    });
  });
}

before(async () => {
  if (SKIP) return;
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  const zenoh = `tcp/127.0.0.1:${await freePort()}`;
  ({ child: hub, found } = await startLanHub(zenoh));
  ({ server: dog } = await startServer(BIN, ['--no-event-log', '--no-recordings', '--fleet', 'lounge', '--zenoh-connect', zenoh]));
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', `--ignore-certificate-errors-spki-list=${found.spki}`],
  });
});

after(async () => {
  await closeContexts(browser);
  await browser?.close();
  await stopServer(dog);
  await stopServer(hub);
});

test('a LAN hub serves HTTPS, and another browser must pair with the staff page\'s code', { skip: SKIP }, async () => {
  assert.match(found.link, /^https:\/\/127\.0\.0\.2:\d+\/#token=[0-9a-f]{32}$/);
  const origin = new URL(found.link).origin;
  const staff = await (await browser.newContext()).newPage();
  await staff.goto(found.link);
  await staff.waitForSelector('.tile[data-dog="lounge"][data-status="live"]', { timeout: 30000 });
  const pill = staff.locator('#pairing-code');
  await pill.waitFor({ state: 'visible', timeout: 10000 });
  const code = (await pill.textContent()).replace(/\D/g, '');
  assert.match(code, /^\d{6}$/);

  const other = await (await browser.newContext()).newPage();
  await other.goto(`${origin}/`);
  await other.waitForSelector('#pairing-form:not([hidden])', { timeout: 10000 });
  assert.equal(await other.locator('.tile').count(), 0, 'nothing shown before pairing');
  const unpaired = await other.evaluate(async () => (await fetch('/fleet.json')).status);
  assert.equal(unpaired, 401);
  const wrong = code === '000000' ? '111111' : '000000';
  await other.fill('#pairing-input', wrong);
  await other.click('#pairing-form button');
  await other.locator('#pairing-message', { hasText: 'wrong or expired' }).waitFor({ timeout: 10000 });
  // A wrong code counts against the current one but does not replace it (ten do).
  await other.fill('#pairing-input', code);
  await other.click('#pairing-form button');
  await other.waitForSelector('.tile[data-dog="lounge"][data-status="live"]', { timeout: 30000 });
  assert.equal(await other.locator('#pairing-form').isHidden(), true);
  await other.locator('.tile[data-dog="lounge"] button.estop').click();
  await other.waitForSelector('.tile[data-dog="lounge"][data-mode="estop"]', { timeout: 30000 });
  // The code was used: the staff page shows a new one.
  await staff.waitForFunction((old) => document.getElementById('pairing-code').textContent.replace(/\D/g, '') !== old, code, { timeout: 10000 });
});
