// End-to-end tests of the page on a recording longer than one block of the
// core (2¹⁹ = 524 288 samples per leg, src/chunked.rs): it is streamed into
// the core, analysed in blocks, and shown in the free-living view with the
// CLI's numbers; the progress bar counts the bytes; Cancel stops it and the
// page works at once after. An hour's walk, analysed whole, is drawn without
// freezing the page.
//
// The recording is made in the setup with the CLI's simulator (a 22-minute
// walk at 500 Hz) and split into a gzipped left file and a plain right file,
// so the page reads two files in step and one of them through the core's
// gzip intake.

import assert from 'node:assert/strict';
import { createReadStream, createWriteStream } from 'node:fs';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { once } from 'node:events';
import { after, before, test } from 'node:test';
import { createGzip } from 'node:zlib';
import { OUTCOME_COLUMNS } from '../../pkg/report.js';
import { analyseInPage, cli, mainThreadReport, scratchDir, startBrowser, startServer } from './harness.mjs';

/** Samples per leg the core analyses whole; the recording must exceed it. */
const BLOCK_SAMPLES = 2 ** 19;

/**
 * Equal up to floating-point rounding: the WASM build uses Rust's own libm
 * where the native CLI uses the system's, so the last bits can differ (as
 * in e2e.test.mjs).
 */
function assertSameNumber(actual, expected, what) {
  if (expected == null) {
    assert.equal(actual, expected, what);
    return;
  }
  assert.ok(Math.abs(actual - expected) <= 1e-12 * Math.max(1, Math.abs(expected)), `${what}: page ${actual}, CLI ${expected}`);
}

/** Two results equal leaf by leaf, numbers up to rounding; `source` names the file as each was given. */
function assertSameResult(actual, expected, path = 'result') {
  if (typeof expected === 'number') return assertSameNumber(actual, expected, path);
  if (expected === null || typeof expected !== 'object') return assert.equal(actual, expected, path);
  assert.equal(typeof actual, 'object', path);
  assert.deepEqual(Object.keys(actual ?? {}).sort(), Object.keys(expected).sort(), `${path}: keys`);
  for (const key of Object.keys(expected)) {
    if (key === 'source') continue;
    assertSameResult(actual[key], expected[key], `${path}.${key}`);
  }
}

/**
 * Split a canonical two-leg CSV into one-leg files (conventions §2): each
 * leg's columns, without the rows where that leg has no sample (the
 * simulator drops samples of each leg independently). Streams, so the
 * 140 MB file is never whole in memory here either.
 */
async function splitLegs(twoLeg, outputs) {
  const lines = createInterface({ input: createReadStream(twoLeg), crlfDelay: Infinity });
  let columns = null;
  for await (const line of lines) {
    const cells = line.split(',');
    if (!columns) {
      columns = Object.fromEntries(
        Object.keys(outputs).map((leg) => [leg, cells.flatMap((name, i) => (name.startsWith(`${leg}_`) ? [i] : []))]),
      );
      for (const [leg, { stream }] of Object.entries(outputs)) {
        stream.write(`time_s,${columns[leg].map((i) => cells[i].slice(leg.length + 1)).join(',')}\n`);
      }
      continue;
    }
    for (const [leg, { stream }] of Object.entries(outputs)) {
      const values = columns[leg].map((i) => cells[i]);
      if (values.some((value) => value === '')) continue;
      if (!stream.write(`${cells[0]},${values.join(',')}\n`)) await once(stream, 'drain');
    }
  }
  await Promise.all(Object.values(outputs).map(({ stream, done }) => (stream.end(), done)));
}

let server;
let browser;
let scratch;
let leftFile;
let rightFile;
let shortWalk;
let expected;

before(async () => {
  scratch = scratchDir();
  const twoLeg = join(scratch.dir, 'long-walk.csv');
  const made = cli('simulate', '--seed', '5', '--strides', '1100', '--rate', '500', '--out', twoLeg);
  const samples = Number(made.match(/\((\d+) samples per leg/)[1]);
  assert.ok(samples > BLOCK_SAMPLES, `the recording must exceed one block: ${samples} samples per leg`);
  leftFile = join(scratch.dir, 'long-left.csv.gz');
  rightFile = join(scratch.dir, 'long-right.csv');
  const gzip = createGzip({ level: 1 });
  const leftOut = createWriteStream(leftFile);
  gzip.pipe(leftOut);
  const rightOut = createWriteStream(rightFile);
  await splitLegs(twoLeg, {
    left: { stream: gzip, done: once(leftOut, 'finish') },
    right: { stream: rightOut, done: once(rightOut, 'finish') },
  });
  expected = JSON.parse(cli('analyze', '--left', leftFile, '--right', rightFile, '--format', 'json'));
  shortWalk = join(scratch.dir, 'short-walk.csv');
  cli('simulate', '--seed', '11', '--strides', '30', '--out', shortWalk);
  server = await startServer();
  browser = await startBrowser();
});

after(async () => {
  await browser?.close();
  server?.stop();
  scratch?.remove();
});

const analyzer = (page, selector) => page.locator(`shank-gait-analyzer ${selector}`);

/**
 * A page that records every text the progress line shows and every value
 * of its bar, and the analysis worker it started.
 */
async function openApp() {
  const page = await browser.context.newPage();
  const workerStarted = page.waitForEvent('worker', (worker) => worker.url().endsWith('/pkg/worker.js'));
  await page.goto(`${server.origin}/`);
  const worker = await workerStarted;
  await page.evaluate(() => {
    const element = document.querySelector('shank-gait-analyzer');
    window.progressTexts = [];
    window.progressValues = [];
    const stage = element.shadowRoot.querySelector('[data-role=stage]');
    const bar = element.shadowRoot.querySelector('[data-role=progress] progress');
    new MutationObserver((records) => {
      for (const record of records) for (const node of record.addedNodes) window.progressTexts.push(node.data);
      window.progressValues.push(bar.value);
    }).observe(stage, { childList: true });
  });
  return { page, worker };
}

async function pickAndAnalyse(page, files) {
  await analyzer(page, 'input[type=file]').setInputFiles(files);
  // The left file is named so, and gzipped: its columns are found in the unpacked head.
  await analyzer(page, '.file-head select').first().waitFor();
  await analyzer(page, '[data-role=analyze]:not([disabled])').click();
}

test('a recording longer than one block, as a gzipped left and a plain right file, gives the CLI’s numbers in the free-living view', async () => {
  // The CLI analysed it in blocks: no ω trace, gaps tallied.
  for (const leg of ['left', 'right']) assert.ok(expected.legs[leg].bridged_gaps, `${leg}: analysed in blocks`);
  const { page } = await openApp();
  await pickAndAnalyse(page, [leftFile, rightFile]);
  assert.deepEqual(await analyzer(page, '.file-head select').evaluateAll((selects) => selects.map((s) => s.value)), ['left', 'right']);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor({ timeout: 300_000 });

  const result = await page.evaluate(() => document.querySelector('shank-gait-analyzer').result);
  assertSameResult(result, expected);
  for (const leg of ['left', 'right']) {
    const summary = expected.legs[leg].summary;
    for (const [key, field] of [
      ['speed_mps', 'speed_mps'], ['stride_length_m', 'stride_length_m'], ['cadence_steps_per_min', 'cadence_steps_per_min'],
      ['incline_pct', 'incline_pct'], ['speed_sd_mps', 'speed_sd_mps'], ['stride_time_s', 'table-stride_time_s'],
      ['stance_pct', 'table-stance_pct'], ['swing_pct', 'swing_pct'], ['ssr', 'table-ssr'],
    ]) {
      assertSameNumber(Number(await analyzer(page, `[data-field="${leg}-${field}"]`).getAttribute('data-value')), summary[key], `${leg} ${key}`);
    }
    const realWorld = expected.legs[leg].real_world;
    // Days exist once the core counts strides into outcomes.
    if (realWorld.stride_count > 0) assert.ok(realWorld.per_day.length >= 1, `${leg}: the CLI gives per-day outcomes`);
    const rows = [...realWorld.per_day.map((day, i) => [`${leg}-day${i}`, day]), [`${leg}-all`, realWorld]];
    for (const [field, outcomes] of rows) {
      for (const { key } of OUTCOME_COLUMNS) {
        const shown = await analyzer(page, `[data-field="${field}-${key}"]`).getAttribute('data-value');
        assertSameNumber(shown === '' ? null : Number(shown), outcomes[key], `${field} ${key}`);
      }
    }
  }
  assert.equal(await analyzer(page, '[data-role=free-living]').isVisible(), true);
  assert.equal(await analyzer(page, '[data-view=trial]').first().isHidden(), true);
  // The plots of the bouts, or a word that there are none.
  const hasBouts = ['left', 'right'].some((leg) => expected.legs[leg].bouts.length > 0);
  for (const chart of ['velocity-histogram', 'bouts-timeline']) {
    await analyzer(page, hasBouts ? `[data-chart=${chart}] canvas` : `[data-empty=${chart}]`).waitFor();
  }
  await analyzer(page, '[data-chart=heatmap-left]').waitFor();

  // Progress: the bytes counted from the first message to the last.
  const texts = await page.evaluate(() => window.progressTexts);
  assert.equal(texts[0], 'starting');
  assert.match(texts[1], /^0\.0 of \d+\.\d MB · 0:00 elapsed · estimating the time left$/);
  assert.match(texts.at(-2), /^estimating the last strides and the outcomes · \d+:\d\d elapsed$/);
  // Then the page's own last step, the result drawn piece by piece.
  assert.equal(texts.at(-1), 'drawing the results');
  for (const text of texts.slice(2, -2)) {
    assert.match(text, /^\d+\.\d of \d+\.\d MB · \d+:\d\d elapsed · (estimating the time left|about \d+:\d\d left)$/);
  }
  const values = await page.evaluate(() => window.progressValues);
  assert.deepEqual(values, [...values].sort((a, b) => a - b), 'the bar never goes back');
  assert.equal(values.at(-1), 1);
  await page.close();
});

test('Cancel stops the analysis of a long recording, and the page analyses a trial right after', async () => {
  const { page, worker: busy } = await openApp();
  const busyClosed = new Promise((resolve) => busy.once('close', resolve));
  await pickAndAnalyse(page, [leftFile, rightFile]);
  await analyzer(page, '[data-role=stage]').filter({ hasText: 'elapsed' }).waitFor();
  await analyzer(page, '[data-role=cancel]').click();
  await analyzer(page, '[data-role=status]').filter({ hasText: 'Analysis cancelled' }).waitFor();
  await busyClosed;
  assert.equal(await analyzer(page, '[data-role=progress]').isHidden(), true);
  assert.equal(await analyzer(page, '[data-role=results]').isHidden(), true, 'no result from a cancelled analysis');

  const trial = JSON.parse(cli('analyze', shortWalk, '--format', 'json'));
  await analyzer(page, 'input[type=file]').setInputFiles(shortWalk);
  await analyzer(page, '.file-head strong').filter({ hasText: 'short-walk.csv' }).waitFor();
  await analyzer(page, '[data-role=analyze]:not([disabled])').click();
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  assertSameNumber(Number(await analyzer(page, '[data-field=left-speed_mps]').getAttribute('data-value')), trial.legs.left.summary.speed_mps, 'left speed');
  // A trial keeps the trial view.
  await analyzer(page, '[data-chart=omega-left] canvas').waitFor();
  assert.equal(await analyzer(page, '[data-role=free-living]').isHidden(), true);
  await page.close();
});

test('“Try an example day” simulates and analyses free living in the core and shows it in the free-living view', async () => {
  // The simulation itself is checked against its truth natively
  // (tests/free_living.rs); WebAssembly's own libm makes its samples differ
  // from the native simulator's in the last bits, and so its plan, so the
  // CLI is no reference here: the page must show the core's result.
  const hours = 2;
  const { page } = await openApp();
  await page.evaluate((h) => document.querySelector('shank-gait-analyzer').setAttribute('example-day', String(h)), hours);
  await analyzer(page, '[data-role=example-day]').click();
  // A running example day is work in progress although no file is picked:
  // the page must not reload itself for an app update meanwhile (www/app.js).
  await analyzer(page, '[data-role=progress]:not([hidden])').waitFor();
  assert.equal(await page.evaluate(() => document.querySelector('shank-gait-analyzer').inUse), true);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor({ timeout: 300_000 });
  const result = await page.evaluate(() => document.querySelector('shank-gait-analyzer').result);
  for (const leg of ['left', 'right']) {
    const legResult = result.legs[leg];
    assert.equal(legResult.start_time.slice(0, 10), '2026-03-02', leg);
    assert.ok(legResult.bridged_gaps, `${leg}: ${hours} h at 100 Hz is analysed in blocks`);
    const realWorld = legResult.real_world;
    assert.equal(realWorld.per_day.length, 1, leg);
    assert.equal(realWorld.per_day[0].day, '2026-03-02', leg);
    // About an hour of walking a day: minutes of it in two hours.
    assert.ok(realWorld.stride_count > 100 && realWorld.walking_time_s > 120, `${leg}: ${realWorld.stride_count} strides`);
    for (const [field, outcomes] of [[`${leg}-day0`, realWorld.per_day[0]], [`${leg}-all`, realWorld]]) {
      for (const { key } of OUTCOME_COLUMNS) {
        const shown = await analyzer(page, `[data-field="${field}-${key}"]`).getAttribute('data-value');
        assertSameNumber(shown === '' ? null : Number(shown), outcomes[key], `${field} ${key}`);
      }
    }
  }
  assert.equal(await analyzer(page, '[data-role=free-living]').isVisible(), true);
  await page.close();
});

test('an hour of walking (6 600 strides, 360 000 samples per leg) is drawn from what the screen can show, and the main thread is reported', async () => {
  // The page as on a tablet, which composites on its GPU (emulated in
  // software here): with no GPU at all the browser rasterises and hands the
  // plots over on the main thread, 120 ms here whatever the page's own code
  // does. The main thread's figure is printed, not asserted (a timed test
  // is a flaky test; docs/benchmarks.md records it from tests/web/bench.mjs);
  // asserted is what keeps each piece of drawing small.
  const hour = join(scratch.dir, 'one-hour.csv');
  cli('simulate', '--seed', '3', '--strides', '3300', '--out', hour);
  const gpuBrowser = await startBrowser({ serviceWorkers: 'block', gpu: 'swiftshader' });
  try {
    const page = await gpuBrowser.context.newPage();
    await (await analyseInPage(page, server.origin, hour)).shown;
    console.log(`one hour in the page: ${(await mainThreadReport(page)).line}`);
    const result = await page.evaluate(() => document.querySelector('shank-gait-analyzer').result);
    for (const leg of ['left', 'right']) {
      const chart = analyzer(page, `[data-chart=omega-${leg}]`);
      const drawn = Number(await chart.getAttribute('data-samples-drawn'));
      const { width } = await chart.locator('.u-over').boundingBox();
      // Two samples per pixel column of the container (a little wider than
      // the plot), three event markers per 4-px band, the two ends.
      const container = (await chart.boundingBox()).width;
      const bound = 2 * Math.round(container) + 3 * Math.ceil(container / 4) + 2;
      assert.ok(drawn <= bound && drawn >= width, `${leg}: ${drawn} of 359 681 samples drawn (bound ${bound})`);
    }
    // The velocity profile's stride is a number within the leg's valid strides, not a list of 6 600.
    const valid = result.legs.left.strides.filter((stride) => stride.valid).length;
    assert.equal(await analyzer(page, '[data-role=profile-stride]').getAttribute('max'), String(valid));
    assert.equal(await analyzer(page, '[data-role=profile-leg] option').count(), 2);
  } finally {
    await gpuBrowser.close();
  }
});
