// The history page against a server keeping an event log and a recording: the operator's button
// presses appear with their source, the CSV link exports them, and the run's recording (MCAP)
// is listed and replays in the 3D viewer.
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { closeContexts, launchChromium, originOnlyContext, robotConnected, startServer, stopServer } from './harness.mjs';

const BIN = process.env.PAWLINK_BIN;
let server;
let link;
let browser;

before(async () => {
  assert.ok(BIN, 'PAWLINK_BIN names the pawlink binary (cargo xtask test sets it)');
  const dir = mkdtempSync(join(tmpdir(), 'pawlink-history-'));
  // Its own simulated robot: the history of this run only.
  ({ server, link } = await startServer(BIN, ['--event-log', join(dir, 'events.sqlite'), '--recordings', join(dir, 'recordings')]));
  browser = await launchChromium();
});

// Each test closes its pages whatever its outcome, so that its control cannot outlive it.
afterEach(() => closeContexts(browser));

after(async () => {
  await browser?.close();
  await stopServer(server);
});

/** Visible texts (links included) whose colour has under 4.5:1 contrast with the background
 * they are drawn on (the nearest ancestor with an opaque background). */
function lowContrast(page) {
  return page.evaluate(() => {
    const rgb = (c) => c.match(/[\d.]+/g).map(Number);
    const lum = ([r, g, b]) => [r, g, b].map((v) => { const c = v / 255; return c <= 0.03928 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4; })
      .reduce((sum, c, i) => sum + c * [0.2126, 0.7152, 0.0722][i], 0);
    const background = (el) => {
      for (let e = el; e; e = e.parentElement) {
        const c = rgb(getComputedStyle(e).backgroundColor);
        if (c.length < 4 || c[3] > 0.9) return c.slice(0, 3);
      }
      return [255, 255, 255];
    };
    const low = [];
    for (const el of document.querySelectorAll('a, p, li, td, th, dt, dd, label, span, h1, h2, h3, button:not([disabled])')) {
      const text = [...el.childNodes].filter((n) => n.nodeType === 3).map((n) => n.textContent).join('').trim();
      if (!text || !el.getClientRects().length) continue;
      const [a, b] = [lum(rgb(getComputedStyle(el).color)), lum(background(el))];
      const ratio = (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
      if (ratio < 4.5) low.push(`${el.tagName.toLowerCase()}#${el.id} "${text.slice(0, 30)}" ${ratio.toFixed(2)}`);
    }
    return low;
  });
}

test('button presses are logged with their source, exported as CSV, and the run replays from its recording', async () => {
  const { context, foreign } = await originOnlyContext(browser, link);
  const page = await context.newPage();
  await page.goto(link);
  await page.waitForFunction(() => window.pawlink?.isOperator(), null, { timeout: 30000 });
  await robotConnected(page);
  await page.getByRole('button', { name: /Stand up/ }).click();
  await page.waitForFunction(() => document.getElementById('mode').dataset.mode === 'standing', null, { timeout: 30000 });
  // A few seconds of states, so that the recording has complete chunks.
  await page.waitForTimeout(5000);

  const historyLink = await page.locator('#history-link').getAttribute('href');
  assert.match(historyLink, /^\/history#token=[0-9a-f]{32}$/, 'the operator opens the history with its token');
  const history = await context.newPage();
  await history.goto(new URL(historyLink, link).href);
  // The row whose kind column says STAND (the command, not the stand_up motion events).
  const standRow = () => {
    const tr = [...document.querySelectorAll('#history tbody tr')].find((r) => r.cells[3]?.textContent === 'STAND');
    return tr ? [...tr.cells].map((c) => c.textContent) : null;
  };
  await history.waitForFunction(standRow, null, { timeout: 20000 });
  const stand = await history.evaluate(standRow);
  assert.deepEqual([stand[2], stand[3], stand[5], stand[6]], ['command', 'STAND', 'button', 'accepted'], stand.join(' | '));
  const csvHref = await history.locator('#csv').getAttribute('href');
  assert.doesNotMatch(csvHref, /token/, 'no token in a link');
  const csv = await history.evaluate(async (href) => (await fetch(href)).text(), csvHref);
  assert.match(csv.split('\n')[0], /^id,session,time_utc,robot_t,category,kind/);
  assert.ok(csv.includes(',command,STAND,'), csv.slice(0, 400));

  await history.locator('#recordings a', { hasText: 'session-1.mcap' }).waitFor({ timeout: 20000 });
  for (const [name, shown] of [['history', history], ['operator', page]]) {
    assert.deepEqual(await lowContrast(shown), [], `every text and link on the ${name} page reads at WCAG AA (4.5:1)`);
  }
  const [replay] = await Promise.all([context.waitForEvent('page'), history.getByRole('link', { name: 'replay in 3D' }).first().click()]);
  await replay.waitForFunction(() => window.pawlinkViewer?.replaying && window.pawlinkViewer.ready && window.pawlinkViewer.frames > 3, null, { timeout: 60000 });
  assert.match(await replay.locator('#viewer-status').innerText(), /Replaying the recording: \d+ states/);
  assert.deepEqual(foreign, []);
  await context.close();
});
