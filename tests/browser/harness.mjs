// What every browser test (and the browser benchmark) needs: the real server started from its
// binary, and Debian's Chromium launched with the flags that work offline as root here.
import { spawn } from 'node:child_process';
import { createServer } from 'node:net';
import { createInterface } from 'node:readline';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

/** Start `pawlink serve` on a free loopback port; resolves with the process and operator link. */
export function startServer(bin, extraArgs = []) {
  return new Promise((resolve, reject) => {
    const server = spawn(bin, ['serve', '--bind', '127.0.0.1:0', ...extraArgs], { stdio: ['ignore', 'pipe', 'inherit'], env: {} });
    server.on('error', reject);
    const timer = setTimeout(() => reject(new Error('the server printed no operator link')), 30000);
    server.lines = [];
    createInterface({ input: server.stdout }).on('line', (line) => {
      server.lines.push(line);
      server.emit('line', line);
      const m = line.match(/^operator \(control\): (\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ server, link: m[1] });
      }
    });
  });
}

/** Debian's Chromium, started at a lower CPU priority (nice 10) and without the right to raise
 * it (CAP_SYS_NICE dropped from its bounding set). Run as root, Chromium otherwise moves its
 * browser and GPU processes to nice -8 ("display critical"), and on a 2-core machine the GPU
 * process's software rendering then kept a virtual Go1's loop off the processor for 230 ms
 * (measured from its schedstat), past the driver's 100 ms link deadline. setpriv is util-linux's
 * (on every Debian); without it, plain nice. */
export const CHROMIUM = (() => {
  const dir = mkdtempSync(join(tmpdir(), 'pawlink-chromium-'));
  const wrapper = join(dir, 'chromium');
  writeFileSync(wrapper, `#!/bin/sh
if command -v setpriv >/dev/null 2>&1; then
  exec setpriv --bounding-set -sys_nice --inh-caps -sys_nice nice -n 10 /usr/bin/chromium "$@"
fi
exec nice -n 10 /usr/bin/chromium "$@"
`, { mode: 0o755 });
  return wrapper;
})();

/** Headless Chromium with no background traffic; `camera` (a y4m file) becomes its webcam.
 * Playwright gives every launch a fresh, empty profile. */
export function launchChromium(camera) {
  const args = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'];
  if (camera) {
    args.push('--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${camera}`);
  }
  return chromium.launch({ executablePath: CHROMIUM, args });
}

/** The first line the server printed (or prints within 30 s) that matches `pattern`: its match. */
export function printedLine(server, pattern) {
  const seen = server.lines.map((line) => line.match(pattern)).find(Boolean);
  if (seen) return Promise.resolve(seen);
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`the server printed no line like ${pattern}`)), 30000);
    const listener = (line) => {
      const m = line.match(pattern);
      if (!m) return;
      clearTimeout(timer);
      server.off('line', listener);
      resolve(m);
    };
    server.on('line', listener);
  });
}

/** Stop a server started by `startServer` and wait until it has exited, so that the next test
 * file's server is the only one talking to a shared (virtual) robot. */
export async function stopServer(server) {
  if (!server || server.exitCode !== null || server.signalCode !== null) return;
  const exited = new Promise((resolve) => server.once('exit', resolve));
  server.kill();
  await exited;
}

/** A browser context for the page at `link` whose requests off the page's origin are blocked and
 * recorded in `foreign` (the page must never make one). */
export async function originOnlyContext(browser, link, viewport = { width: 1280, height: 1000 }) {
  const origin = new URL(link).origin;
  const context = await browser.newContext({ viewport });
  const foreign = [];
  await context.route('**/*', (route) => {
    if (new URL(route.request().url()).origin === origin) return route.continue();
    foreign.push(route.request().url());
    return route.abort();
  });
  return { context, foreign };
}

/** Close every page of `browser` (after each test, whatever its outcome): an operator page that
 * a failed test left open would keep control and fail the next test too. */
export async function closeContexts(browser) {
  for (const context of browser?.contexts() ?? []) {
    for (const page of context.pages()) await reportHeartbeat(page);
    await context.close().catch(() => {});
  }
}

/** Print how steadily a page's script beat (its heartbeat's longest gap, and how many gaps
 * passed the server's 500 ms): the figure docs/security.md keeps for slow machines. */
export async function reportHeartbeat(page) {
  const beats = await page.evaluate(() => window.pawlinkHeartbeat).catch(() => null);
  if (beats?.sent) {
    const gap = Math.round(beats.longestGapMs);
    process.stderr.write(`heartbeat of ${new URL(page.url()).pathname}: ${beats.sent} beats, longest gap ${gap} ms, ${beats.gapsOver500} over 500 ms\n`);
  }
}

/** Wait until `ready()` holds in the test's own process (for instance until the frames the
 * test copies from a page have caught up), polling every 20 ms; fail naming `what`. */
export async function until(ready, timeoutMs, what) {
  const end = Date.now() + timeoutMs;
  while (!ready()) {
    if (Date.now() > end) throw new Error(`timed out waiting until ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 20));
  }
}

/** Wait until the page shows the robot's link up (a real or virtual Go1 is "connecting" for its
 * first second of states, and motion waits until then). */
export async function robotConnected(page) {
  await page.waitForFunction(() => document.getElementById('robot').dataset.state === 'connected', null, { timeout: 30000 });
}

/** Bring the robot to a stand from the page of an operator, whatever earlier tests left: once
 * the robot's link is up, a latched E-stop or fault is reset first, then STAND. */
export async function standUp(page) {
  await robotConnected(page);
  const mode = () => page.evaluate(() => document.getElementById('mode').dataset.mode);
  for (let attempt = 0; attempt < 3; attempt++) {
    const now = await mode();
    if (now === 'standing') return;
    if (now === 'estop' || now === 'fault') await page.evaluate(() => window.pawlink.send('RESET'));
    await page.evaluate(() => window.pawlink.send('STAND'));
    await page.waitForFunction(() => ['standing', 'fault'].includes(document.getElementById('mode').dataset.mode), null, { timeout: 30000 })
      .catch(() => {});
  }
  if ((await mode()) !== 'standing') throw new Error(`the robot did not stand (mode ${await mode()})`);
}

/** A loopback TCP port free at the moment of asking (for a listener the test gives a port). */
export function freePort() {
  return new Promise((resolve, reject) => {
    const probe = createServer();
    probe.on('error', reject);
    probe.listen(0, '127.0.0.1', () => {
      const { port } = probe.address();
      probe.close(() => resolve(port));
    });
  });
}
