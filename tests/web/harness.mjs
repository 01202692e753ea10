// Shared by the end-to-end tests and the browser benchmark: serve www/ with
// the same static server scripts/serve.sh uses, start the system Chromium
// through playwright-core (no downloaded browser), and run the CLI.

import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const CLI = join(ROOT, 'target/release/shankgait');

/** Chromium flags for root in a container without network (toolchain.md). */
const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-dev-shm-usage',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
];

async function freePort() {
  return new Promise((done, fail) => {
    const server = createServer();
    server.once('error', fail);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => done(port));
    });
  });
}

/** `python3 -m http.server` on www/, resolved once it answers. */
export async function startServer() {
  const port = await freePort();
  const child = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', join(ROOT, 'www')], {
    stdio: 'ignore',
  });
  const origin = `http://127.0.0.1:${port}`;
  for (let attempt = 0; attempt < 100; attempt++) {
    try {
      if ((await fetch(`${origin}/index.html`)).ok) return { origin, stop: () => child.kill() };
    } catch {
      // not listening yet
    }
    await new Promise((wait) => setTimeout(wait, 100));
  }
  child.kill();
  throw new Error('the static server did not start');
}

/**
 * How the browser draws: `none` (no GPU: software compositing, which
 * rasterises and hands every canvas over on the page's main thread, the
 * toolchain's verified setting), or `swiftshader` (the GPU path a tablet
 * takes, its GPU emulated in software: compositing and raster off the main
 * thread).
 */
const GPU_ARGS = {
  none: ['--disable-gpu'],
  swiftshader: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
};

/**
 * A fresh Chromium profile per run, removed on close.
 * @param {{serviceWorkers?: 'allow'|'block', gpu?: 'none'|'swiftshader'}} [options]
 *   block service workers when requests must reach `page.route` test
 *   doubles; `gpu` as in GPU_ARGS.
 */
export async function startBrowser({ serviceWorkers = 'allow', gpu = 'none' } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'shankgait-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: [...CHROMIUM_ARGS, ...GPU_ARGS[gpu]],
    viewport: { width: 1280, height: 900 },
    deviceScaleFactor: 1,
    serviceWorkers,
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/** Run the CLI and return its standard output. */
export function cli(...args) {
  return execFileSync(CLI, args, { encoding: 'utf8', maxBuffer: 1 << 28 });
}

/** A directory for generated recordings, removed by the returned function. */
export function scratchDir() {
  const dir = mkdtempSync(join(tmpdir(), 'shankgait-e2e-'));
  return { dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

/**
 * In the page (`page.evaluate(observeMainThread)` before the work): record
 * every main-thread task over 50 ms (Long Tasks API) and, per long animation
 * frame, the scripts that ran in it (Long Animation Frames API), to tell a
 * piece of the page's own code from the browser's layout, painting and
 * compositing.
 */
export function observeMainThread() {
  const record = { tasks: [], scripts: [] };
  window.mainThreadRecord = record;
  // Only what starts from now: a frame still open when observing starts can
  // report the page's loading (its module scripts) as well.
  const since = performance.now();
  new PerformanceObserver((list) => {
    record.tasks.push(...list.getEntries().filter((task) => task.startTime >= since).map((task) => task.duration));
  }).observe({ type: 'longtask' });
  new PerformanceObserver((list) => {
    for (const frame of list.getEntries()) {
      for (const script of frame.scripts.filter((entry) => entry.startTime >= since)) {
        const source = `${script.sourceURL.split('/').pop()}${script.sourceFunctionName ? ` ${script.sourceFunctionName}` : ''}`;
        record.scripts.push({ ms: script.duration, what: `${script.invoker} (${source})` });
      }
    }
  }).observe({ type: 'long-animation-frame' });
}

/**
 * What `observeMainThread` saw: `{tasks, longestTaskMs, longestScript, line}`,
 * `line` a one-line summary for the test output and the benchmark.
 */
export async function mainThreadReport(page) {
  const { tasks, scripts } = await page.evaluate(() => window.mainThreadRecord);
  const longestTaskMs = Math.round(Math.max(0, ...tasks));
  const longestScript = scripts.reduce((longest, script) => (script.ms > longest.ms ? script : longest), { ms: 0, what: 'none' });
  const line =
    `main thread: ${tasks.length} tasks over 50 ms (${tasks.map(Math.round).join(', ') || 'none'}), longest ${longestTaskMs} ms; ` +
    `longest script in a long frame ${Math.round(longestScript.ms)} ms: ${longestScript.what}`;
  return { tasks, longestTaskMs, longestScript, line };
}

/**
 * Open the file page, pick `file` and analyse it, watching the main thread
 * (`observeMainThread`) from the pick on. Returns `{pickedAt}` (Date.now()
 * at the pick) and `shown`, the promise of the end: the element's
 * `shankgait-result` event, after its last piece is drawn
 * (waiting for visibility instead would make the test tool force layouts
 * of its own into the page's tasks).
 */
export async function analyseInPage(page, origin, file, timeoutMs = 120_000) {
  await page.goto(`${origin}/index.html`);
  await page.locator('shank-gait-analyzer [data-role=models] option').first().waitFor({ state: 'attached' }); // worker started
  await page.evaluate(observeMainThread);
  const pickedAt = Date.now();
  await page.locator('shank-gait-analyzer input[type=file]').setInputFiles(file);
  const shown = page.evaluate(
    (timeout) =>
      new Promise((resolve, reject) => {
        document.querySelector('shank-gait-analyzer').addEventListener('shankgait-result', () => resolve(), { once: true });
        setTimeout(() => reject(new Error('no result in time')), timeout);
      }),
    timeoutMs,
  );
  await page.locator('shank-gait-analyzer [data-role=analyze]:not([disabled])').click();
  return { pickedAt, shown };
}
