// Benchmark rows for the 3D viewer in headless Chromium (WebGL2 on SwiftShader): time per
// viewer.frame() call (scene, kinematics, overlays, GPU commands) and between drawn frames at a
// 1280×720 drawing size with the robot standing, and the wasm module's size.
// Usage: node crates/bench/browser_viewer.mjs PAWLINK_BINARY VIEWER_WASM SECONDS
// Prints Markdown rows `| benchmark | figure | notes |`.
import { readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { launchChromium, startServer, stopServer } from '../../tests/browser/harness.mjs';

const [bin, wasm, seconds = '10'] = process.argv.slice(2);
const { server, link } = await startServer(bin);
const browser = await launchChromium();
const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
const url = new URL(link);
await page.goto(`${url.origin}/?size=1280x720${url.hash}`);
await page.waitForFunction(() => window.pawlinkViewer?.ready && window.pawlink.isOperator(), null, { timeout: 60000 });
await page.evaluate(() => window.pawlink.send('STAND'));
await page.waitForFunction(() => document.getElementById('mode').dataset.mode === 'standing', null, { timeout: 60000 });
await page.evaluate(() => { window.pawlinkViewer.stats.call.length = 0; window.pawlinkViewer.stats.interval.length = 0; });
await page.waitForTimeout(Number(seconds) * 1000);
const { call, interval, backend } = await page.evaluate(() => ({ ...window.pawlinkViewer.stats, backend: window.pawlinkViewer.backend }));
await browser.close();
await stopServer(server);

const percentile = (values, p) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
};
const bytes = readFileSync(wasm);
const fps = 1000 / percentile(interval, 50);
console.log(`| 3D viewer frame, viewer.frame() call, 1280×720 (p50 / p95) | ${percentile(call, 50).toFixed(1)} ms / ${percentile(call, 95).toFixed(1)} ms | ${backend} in headless Chromium (SwiftShader, software), robot standing with every overlay on, ${call.length} frames; the aim is under 8 ms |`);
console.log(`| 3D viewer, time between drawn frames (p50 / p95) | ${percentile(interval, 50).toFixed(1)} ms / ${percentile(interval, 95).toFixed(1)} ms (${fps.toFixed(0)} fps) | requestAnimationFrame pacing with the software rasteriser drawing 1280×720 |`);
console.log(`| 3D viewer wasm module | ${(bytes.length / 1e6).toFixed(2)} MB, ${(gzipSync(bytes, { level: 9 }).length / 1e6).toFixed(2)} MB gzip | wgpu 30 (WebGPU + WebGL2), urdf-rs, glam; profile wasm-viewer (opt-level z, LTO); the aim is under 1 MB gzip |`);
