// Benchmark of the in-browser path, CSV bytes → results, through the public
// API (pkg/index.js: worker, copy into WASM, parse, analyse, result back) in
// the system Chromium, for a simulated one-hour two-leg recording; then the
// same file through the page, with its peak memory: the WASM linear memory
// and the JS heaps of the page and of the analysis worker.
// Usage: node bench.mjs [CSV]   (scripts/bench-web.sh makes the file)
// REPEATS (default 3) API runs; UI_TIMEOUT_S (default 120) for the page's.

import { statSync } from 'node:fs';
import { basename } from 'node:path';
import { analyseInPage, mainThreadReport, startBrowser, startServer } from './harness.mjs';

/** How often the JS heaps are sampled during the page's analysis, ms. */
const HEAP_SAMPLE_INTERVAL_MS = 50;

/**
 * Memory probes of a page and of the workers it starts, over the Chrome
 * DevTools Protocol. Must be made before the page is loaded so that its
 * workers are attached as they start.
 *
 * `Runtime.getHeapUsage` is answered even while a worker is busy in
 * WebAssembly (the inspector interrupts it), so heaps can be sampled during
 * the analysis. Reading the WASM memory needs the worker idle; WebAssembly
 * memory never shrinks, so its size after the run is its peak.
 */
async function memoryProbe(context, page) {
  const session = await context.newCDPSession(page);
  const workers = [];
  const waiting = new Map();
  let nextId = 1;
  session.on('Target.attachedToTarget', ({ sessionId, targetInfo }) => {
    if (targetInfo.type === 'worker') workers.push({ sessionId, url: targetInfo.url });
  });
  session.on('Target.receivedMessageFromTarget', ({ message }) => {
    const reply = JSON.parse(message);
    const settle = waiting.get(reply.id);
    if (!settle) return;
    waiting.delete(reply.id);
    if (reply.error) settle.reject(new Error(`${reply.error.message} (${reply.error.code})`));
    else settle.resolve(reply.result);
  });
  // Non-flattened sessions: Playwright's CDPSession cannot address a child
  // session, but it can relay messages to one.
  await session.send('Target.setAutoAttach', { autoAttach: true, waitForDebuggerOnStart: false, flatten: false });
  const inWorker = (worker, method, params = {}) =>
    new Promise((resolve, reject) => {
      const id = nextId++;
      waiting.set(id, { resolve, reject });
      session.send('Target.sendMessageToTarget', { sessionId: worker.sessionId, message: JSON.stringify({ id, method, params }) }).catch(reject);
    });
  const analysisWorker = () => {
    const found = workers.filter((w) => w.url.endsWith('/pkg/worker.js'));
    if (found.length !== 1) throw new Error(`expected one analysis worker, found ${found.length}`);
    return found[0];
  };
  return {
    /**
     * Sample both heaps until `until` settles: peaks in bytes, and the
     * worker's last sample (what it still holds once the analysis is done).
     */
    async peakHeaps(until) {
      let finished = false;
      until.finally(() => (finished = true));
      const worker = analysisWorker();
      const peaks = { page: { used: 0, buffers: 0, total: 0 }, worker: { used: 0, buffers: 0, total: 0 }, workerLast: null, samples: 0 };
      const record = (peak, { usedSize, backingStorageSize = 0 }) => {
        peak.used = Math.max(peak.used, usedSize);
        peak.buffers = Math.max(peak.buffers, backingStorageSize);
        peak.total = Math.max(peak.total, usedSize + backingStorageSize);
      };
      while (!finished) {
        const [page, inWorkerHeap] = await Promise.all([session.send('Runtime.getHeapUsage'), inWorker(worker, 'Runtime.getHeapUsage')]);
        record(peaks.page, page);
        record(peaks.worker, inWorkerHeap);
        peaks.workerLast = inWorkerHeap;
        peaks.samples++;
        await new Promise((wait) => setTimeout(wait, HEAP_SAMPLE_INTERVAL_MS));
      }
      await until;
      return peaks;
    },
    /** Bytes of every WebAssembly.Memory in the analysis worker (idle). */
    async wasmMemoryBytes() {
      const worker = analysisWorker();
      const prototype = await inWorker(worker, 'Runtime.evaluate', { expression: 'WebAssembly.Memory.prototype' });
      const { objects } = await inWorker(worker, 'Runtime.queryObjects', { prototypeObjectId: prototype.result.objectId });
      const { result } = await inWorker(worker, 'Runtime.callFunctionOn', {
        objectId: objects.objectId,
        functionDeclaration: 'function () { return this.reduce((sum, memory) => sum + memory.buffer.byteLength, 0); }',
        returnByValue: true,
      });
      return result.value;
    },
  };
}

const mb = (bytes) => `${(bytes / 1e6).toFixed(1)} MB`;

const file = process.argv[2];
if (!file) throw new Error('usage: node bench.mjs FILE.csv');
const megabytes = statSync(file).size / 1e6;
const server = await startServer();
const browser = await startBrowser({ serviceWorkers: 'block' });
try {
  const page = await browser.context.newPage();
  page.on('crash', () => console.error('the page crashed (out of memory?)'));
  page.on('console', (message) => console.error(`console: ${message.text()}`));
  await page.goto(`${server.origin}/index.html`);
  // The recording reaches the page as a user's file does: through a file
  // input, as a disk-backed File (not copied through the test protocol).
  await page.evaluate(() => document.body.append(Object.assign(document.createElement('input'), { type: 'file', id: 'bench-file' })));
  await page.setInputFiles('#bench-file', file);
  const runs = await page.evaluate(async (repeats) => {
    const { ShankGait } = await import('./pkg/index.js');
    const recording = document.getElementById('bench-file').files[0];
    const gait = new ShankGait();
    await gait.defaults(); // start the worker and compile the module outside the timing
    const seconds = [];
    let strides = 0;
    for (let i = 0; i < repeats; i++) {
      const start = performance.now();
      const { result } = await gait.analyze({ twoLeg: recording });
      seconds.push((performance.now() - start) / 1000);
      strides = result.legs.left.strides.length + result.legs.right.strides.length;
    }
    return { seconds, strides };
  }, Number(process.env.REPEATS ?? 3));
  // The same file through the page: time to results on screen, and the
  // longest main-thread task (what a person feels as a freeze).
  const app = await browser.context.newPage();
  app.on('console', (message) => console.error(`console: ${message.text()}`));
  const probe = await memoryProbe(browser.context, app);
  const { pickedAt, shown } = await analyseInPage(app, server.origin, file, 1000 * Number(process.env.UI_TIMEOUT_S ?? 120));
  const heaps = await probe.peakHeaps(shown);
  const uiSeconds = (Date.now() - pickedAt) / 1000;
  const wasmBytes = await probe.wasmMemoryBytes();
  const mainThread = await mainThreadReport(app);
  // Again where the browser composites on a GPU, as a tablet does (emulated
  // in software): the main thread then no longer rasterises the plots.
  const gpuBrowser = await startBrowser({ serviceWorkers: 'block', gpu: 'swiftshader' });
  let gpuMainThread;
  try {
    const gpuPage = await gpuBrowser.context.newPage();
    await (await analyseInPage(gpuPage, server.origin, file, 1000 * Number(process.env.UI_TIMEOUT_S ?? 120))).shown;
    gpuMainThread = await mainThreadReport(gpuPage);
  } finally {
    await gpuBrowser.close();
  }

  const best = Math.min(...runs.seconds);
  console.log(`file: ${basename(file)}, ${megabytes.toFixed(1)} MB, ${runs.strides} strides`);
  console.log(`runs (s): ${runs.seconds.map((s) => s.toFixed(2)).join(', ')}`);
  console.log(`best: ${best.toFixed(2)} s = ${(megabytes / best).toFixed(1)} MB/s`);
  console.log(`page: file picked → results on screen in ${uiSeconds.toFixed(1)} s`);
  console.log(`  software compositing (--disable-gpu): ${mainThread.line}`);
  console.log(`  GPU compositing (SwiftShader): ${gpuMainThread.line}`);
  const bytes = megabytes * 1e6;
  const workerPeak = wasmBytes + heaps.worker.total;
  console.log(`memory of the page's analysis (${heaps.samples} samples every ${HEAP_SAMPLE_INTERVAL_MS} ms):`);
  console.log(`  WASM linear memory after the run (its peak): ${mb(wasmBytes)} = ${(wasmBytes / bytes).toFixed(2)} × the CSV`);
  for (const [name, peak] of [['worker', heaps.worker], ['page', heaps.page]]) {
    console.log(`  ${name} JS heap peak: ${mb(peak.used)} objects, ${mb(peak.buffers)} array buffers, ${mb(peak.total)} together`);
  }
  const held = heaps.workerLast;
  console.log(`  worker JS heap at the last sample: ${mb(held.usedSize)} objects, ${mb(held.backingStorageSize)} array buffers`);
  console.log(`  worker, WASM peak + JS peak (an upper bound: the JS peak is the file's bytes before they are copied in): ${mb(workerPeak)} = ${(workerPeak / bytes).toFixed(2)} × the CSV`);
} finally {
  await browser.close().catch(() => undefined); // already gone if the page crashed
  server.stop();
}
