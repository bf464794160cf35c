// `pawlink serve --lan` on another loopback address (127.0.0.2) over HTTPS: a supervisor's
// browser profile, trusting the server's self-signed certificate by its public key's
// fingerprint only, must pair with the code the operator's page shows; then it sees the robot
// live, cannot move it, and can E-stop it.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { chromium } from 'playwright-core';
import { CHROMIUM, closeContexts, originOnlyContext, robotConnected, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
// Against a Go1 backend the robot is shared with the other test files; this one drives its own.
let server;
let links = {};
let browser;

/** Start `pawlink serve --lan`; resolves once it printed its links and key fingerprint. */
function startLanServer() {
  const tlsDir = mkdtempSync(join(tmpdir(), 'pawlink-tls-'));
  return new Promise((resolve, reject) => {
    const child = spawn(BIN, ['serve', '--lan', '--bind', '127.0.0.2:0', '--tls-dir', tlsDir, '--event-log', join(tlsDir, 'events.sqlite')],
      { stdio: ['ignore', 'pipe', 'inherit'], env: {} });
    child.on('error', reject);
    const timer = setTimeout(() => reject(new Error('the LAN server printed no links')), 30000);
    const found = {};
    createInterface({ input: child.stdout }).on('line', (line) => {
      const op = line.match(/^operator \(control\): (\S+)/);
      const view = line.match(/^viewers \(watch\): +(\S+)/);
      const spki = line.match(/^public key SHA-256 \(base64\): (\S+)/);
      if (op) found.operator = op[1];
      if (view) found.viewer = view[1];
      if (spki) found.spki = spki[1];
      if (found.operator && found.viewer && found.spki) {
        clearTimeout(timer);
        resolve({ child, links: found });
      }
    });
  });
}

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  ({ child: server, links } = await startLanServer());
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', `--ignore-certificate-errors-spki-list=${links.spki}`],
  });
});

// Each test closes its pages whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

test('the LAN server speaks HTTPS on 127.0.0.2 and prints what identifies its certificate', () => {
  assert.match(links.operator, /^https:\/\/127\.0\.0\.2:\d+\/#token=[0-9a-f]{32}$/);
  assert.match(links.viewer, /^https:\/\/127\.0\.0\.2:\d+\/$/);
  assert.match(links.spki, /^[A-Za-z0-9+/]{43}=$/);
});

test('a supervisor pairs with the code on the operator page, watches live, cannot move the robot, and can E-stop it', async () => {
  // The operator, in one browser profile.
  const { context: opContext, foreign: opForeign } = await originOnlyContext(browser, links.operator);
  const op = await opContext.newPage();
  await op.goto(links.operator);
  await op.waitForFunction(() => window.pawlink?.isOperator(), null, { timeout: 30000 });
  await op.waitForFunction(() => /Pairing code \d{3} \d{3}/.test(document.getElementById('pairing-code').textContent), null, { timeout: 10000 });
  const code = (await op.locator('#pairing-code').innerText()).replace(/\D/g, '');
  assert.equal(code.length, 6);
  await robotConnected(op);
  await op.getByRole('button', { name: /Stand up/ }).click();
  await op.waitForFunction(() => document.getElementById('mode').dataset.mode === 'standing', null, { timeout: 30000 });

  // The supervisor, in another profile: no pairing yet, so no robot.
  const { context: supContext, foreign: supForeign } = await originOnlyContext(browser, links.viewer);
  const sup = await supContext.newPage();
  await sup.goto(links.viewer);
  await sup.locator('#pairing-form').waitFor({ state: 'visible', timeout: 20000 });
  assert.equal(await sup.locator('#mode').innerText(), '—', 'no state before pairing');
  await sup.locator('#pairing-input').fill('000000' === code ? '111111' : '000000');
  await sup.getByRole('button', { name: 'Pair this browser' }).click();
  await sup.waitForFunction(() => /wrong or has expired/.test(document.getElementById('pairing-message').textContent));
  await sup.locator('#pairing-input').fill(`${code.slice(0, 3)} ${code.slice(3)}`);
  await sup.getByRole('button', { name: 'Pair this browser' }).click();
  await sup.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 20000 });
  assert.equal(await sup.locator('#pairing-form').isVisible(), false);
  assert.match(await sup.locator('#role').innerText(), /Watching/);

  // Live: the state and the 3D view move on.
  await sup.waitForFunction(() => document.getElementById('mode').dataset.mode === 'standing', null, { timeout: 20000 });
  const t0 = Number(await sup.locator('#time').innerText());
  await sup.waitForFunction((t) => Number(document.getElementById('time').innerText) > t + 1, t0, { timeout: 20000 });
  await sup.waitForFunction(() => window.pawlinkViewer?.ready && window.pawlinkViewer.frames > 3, null, { timeout: 60000 });

  // It cannot move the robot, and it can stop it.
  assert.equal(await sup.getByRole('button', { name: /Stand up/ }).isDisabled(), true);
  assert.equal(await sup.getByRole('button', { name: /Forward/ }).isDisabled(), true);
  await sup.keyboard.press('ArrowUp');
  await sup.waitForTimeout(300);
  assert.equal(await op.evaluate(() => document.getElementById('mode').dataset.mode), 'standing', 'keys move nothing either');
  await sup.getByRole('button', { name: /E-STOP/ }).click();
  await op.waitForFunction(() => document.getElementById('mode').dataset.mode === 'estop', null, { timeout: 10000 });

  // The pairing is kept: a reload connects straight away.
  await sup.reload();
  await sup.waitForFunction(() => document.getElementById('connection').dataset.state === 'connected', null, { timeout: 20000 });
  assert.equal(await sup.locator('#pairing-form').isVisible(), false);

  // The used code no longer pairs anyone else.
  const { context: otherContext } = await originOnlyContext(browser, links.viewer);
  const other = await otherContext.newPage();
  await other.goto(links.viewer);
  await other.locator('#pairing-form').waitFor({ state: 'visible', timeout: 20000 });
  await other.locator('#pairing-input').fill(code);
  await other.getByRole('button', { name: 'Pair this browser' }).click();
  await other.waitForFunction(() => /wrong or has expired/.test(document.getElementById('pairing-message').textContent));

  // The history is for the operator and paired browsers only.
  const history = (page) => page.evaluate(async () => {
    const token = localStorage.getItem('pawlink.pairing');
    const response = await fetch('/history/events.json?category=command', token ? { headers: { Authorization: `Bearer ${token}` } } : {});
    return { status: response.status, body: response.ok ? await response.json() : null };
  });
  assert.equal((await history(other)).status, 401, 'an unpaired browser cannot read the history');
  const seen = await history(sup);
  assert.equal(seen.status, 200);
  assert.ok(seen.body.rows.some((r) => r.kind === 'ESTOP' && r.role === 'viewer' && r.status === 'accepted'), 'the supervisor\'s E-stop is logged');
  // A token is accepted in a header only, never in the request line (logs, proxies, history).
  const inAddress = await sup.evaluate(async (t) => (await fetch(`/history/events.csv?token=${t}`)).status,
    new URL(links.operator).hash.split('token=')[1]);
  assert.equal(inAddress, 401, 'the operator token in a query string opens nothing');

  await op.getByRole('button', { name: /Reset/ }).click();
  assert.deepEqual([...opForeign, ...supForeign], []);
  await opContext.close();
  await supContext.close();
  await otherContext.close();
});
