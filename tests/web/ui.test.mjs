// UI tests of <shank-gait-analyzer> alone, with the worker replaced by a test
// double (fixtures/fake-worker.js) that answers from a fixed result: table
// sorting, exports and the print layout, independent of the WASM core; the
// free-living view from a three-day result written from the types
// (fixtures/free-living-result.json); progress, days filling in and Cancel.

import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { hourlyWalking } from '../../pkg/aggregate.js';
import { mergeIndices, minMaxIndices } from '../../pkg/decimate.js';
import { OUTCOME_COLUMNS, boutCsv, dayCsv, formatOutcome } from '../../pkg/report.js';
import { smallTouchTargets } from './accessibility.mjs';
import { ROOT, startBrowser, startServer } from './harness.mjs';

const FIXTURES = join(ROOT, 'tests/web/fixtures');
const fixture = JSON.parse(readFileSync(join(FIXTURES, 'result.json'), 'utf8'));
const freeLiving = JSON.parse(readFileSync(join(FIXTURES, 'free-living-result.json'), 'utf8'));

let server;
let browser;

before(async () => {
  server = await startServer();
  // The service worker would answer from its cache and bypass the test double.
  browser = await startBrowser({ serviceWorkers: 'block' });
});

after(async () => {
  await browser?.close();
  server?.stop();
});

async function pageWithFixture(path = 'embed-example.html') {
  const page = await browser.context.newPage();
  await page.route('**/pkg/worker.js', (route) =>
    route.fulfill({ contentType: 'text/javascript', body: readFileSync(join(FIXTURES, 'fake-worker.js')) }),
  );
  await page.route('**/pkg/result.json', (route) => route.fulfill({ path: join(FIXTURES, 'result.json') }));
  await page.route('**/pkg/free-living-result.json', (route) => route.fulfill({ path: join(FIXTURES, 'free-living-result.json') }));
  await page.route('**/examples/two-leg-walk.csv', (route) => route.fulfill({ contentType: 'text/csv', body: 'time_s\n' }));
  page.on('console', (message) => process.env.DEBUG && console.log(message.text()));
  page.on('pageerror', (error) => process.env.DEBUG && console.log(error.message));
  await page.goto(`${server.origin}/${path}`);
  await page.locator('shank-gait-analyzer [data-role=example]').click();
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor();
  return page;
}

const analyzer = (page, selector) => page.locator(`shank-gait-analyzer ${selector}`);

test('a long trace is drawn from the extremes of each pixel column: every peak kept, a gap still breaks the line', () => {
  const n = 360_000;
  const values = Float32Array.from({ length: n }, (_, k) => Math.sin(k / 50));
  values[123_457] = 9; // a one-sample spike
  values[200_001] = -9;
  const columns = 1000;
  const kept = minMaxIndices(values, 0, n, columns);
  assert.ok(kept.length <= 2 * columns + 2, `${kept.length} samples kept`);
  assert.ok(kept.every((k, i) => i === 0 || k > kept[i - 1]), 'ascending, no repeats');
  assert.equal(kept[0], 0);
  assert.equal(kept.at(-1), n - 1);
  assert.ok(kept.includes(123_457) && kept.includes(200_001), 'both spikes kept');
  // The drawn line reaches each column's extremes.
  for (let column = 0; column < columns; column += 97) {
    const [start, end] = [Math.floor((column * n) / columns), Math.floor(((column + 1) * n) / columns)];
    const inColumn = kept.filter((k) => k >= start && k < end).map((k) => values[k]);
    const slice = values.subarray(start, end);
    assert.equal(Math.max(...inColumn), Math.max(...slice));
    assert.equal(Math.min(...inColumn), Math.min(...slice));
  }
  // Reduced a few columns at a time (the page answering in between), the
  // merged pieces are the same list.
  let inPieces = [];
  for (let from = 0; from < columns; from += 333) {
    inPieces = mergeIndices(inPieces, minMaxIndices(values, 0, n, columns, { fromColumn: from, toColumn: Math.min(columns, from + 333) }));
  }
  assert.deepEqual(inPieces, kept);
  // Zoomed to few samples, every sample is drawn.
  assert.deepEqual(minMaxIndices(values, 10, 30, 10), Array.from({ length: 20 }, (_, k) => 10 + k));
  values.fill(Number.NaN, 50_000, 50_100);
  assert.ok(minMaxIndices(values, 0, n, columns).some((k) => Number.isNaN(values[k])), 'a missing run keeps a missing sample');
  assert.deepEqual(mergeIndices([0, 4, 9], [2, 4, 12]), [0, 2, 4, 9, 12]);
});

test('headline numbers, ambulation and the per-leg table come from the result', async () => {
  const page = await pageWithFixture();
  const left = fixture.legs.left.summary;
  assert.equal(await analyzer(page, '[data-field="left-speed_mps"]').textContent(), left.speed_mps.toFixed(2));
  assert.match(await analyzer(page, '[data-field="left-ambulation"]').textContent(), /Community ambulation/);
  assert.equal(await analyzer(page, '[data-field=slr]').textContent(), fixture.symmetry.slr.toFixed(2));
  await page.close();
});

test('the stride table sorts by a column, both ways, and marks rejected strides', async () => {
  const page = await pageWithFixture();
  const header = analyzer(page, 'th button').filter({ hasText: /^Speed/ });
  await header.click();
  const firstSpeed = () => analyzer(page, '[data-role=strides] tbody tr:first-child td:nth-child(5)').textContent();
  const speeds = ['left', 'right'].flatMap((leg) => fixture.legs[leg].strides.map((s) => s.speed_mps)).filter((v) => v != null);
  assert.equal(await firstSpeed(), Math.min(...speeds).toFixed(2));
  assert.equal(await analyzer(page, 'th[aria-sort=ascending]').count(), 1);
  await header.click();
  assert.equal(await firstSpeed(), Math.max(...speeds).toFixed(2));
  const rejected = ['left', 'right'].flatMap((leg) => fixture.legs[leg].strides).filter((s) => !s.valid).length;
  assert.equal(await analyzer(page, '[data-role=strides] tr.rejected').count(), rejected);
  await page.close();
});

test('exports: the stride CSV has one row per stride, the JSON is the result', async () => {
  const page = await pageWithFixture();
  const [csvDownload] = await Promise.all([page.waitForEvent('download'), analyzer(page, '[data-role=export-csv]').click()]);
  const csv = readFileSync(await csvDownload.path(), 'utf8').trim().split('\n');
  assert.equal(csv[0], 'leg,stride,start_s,end_s,duration_s,speed_mps,stride_length_m,incline_pct,toe_off_s,heel_strike_s,stance_s,swing_s,stance_pct,swing_pct,ssr,valid,reject_reason');
  assert.equal(csv.length - 1, fixture.legs.left.strides.length + fixture.legs.right.strides.length);
  const [jsonDownload] = await Promise.all([page.waitForEvent('download'), analyzer(page, '[data-role=export-json]').click()]);
  assert.deepEqual(JSON.parse(readFileSync(await jsonDownload.path(), 'utf8')), fixture);
  await page.close();
});

test('the landing page leads to live capture with a link at the top, and every control on it is touch-sized', async () => {
  const page = await pageWithFixture('index.html');
  const link = page.locator('main .live-entry a[href="live.html"]');
  assert.ok(await link.isVisible());
  const box = await link.boundingBox();
  // The link and every other control: at least 44 × 44 CSS px (tablets:
  // accessibility.test.mjs).
  const { small } = await smallTouchTargets(page);
  assert.deepEqual(small, [], 'controls under 44 × 44 CSS px');
  const analyzer = await page.locator('shank-gait-analyzer').boundingBox();
  assert.ok(box.y < analyzer.y, 'above the file analysis');
  await page.close();
});

test('the print layout hides the controls and fits the report on one page', async () => {
  const page = await pageWithFixture('index.html');
  await page.emulateMedia({ media: 'print' });
  assert.equal(await analyzer(page, '.settings').isVisible(), false);
  assert.equal(await analyzer(page, '[data-role=export-csv]').isVisible(), false);
  assert.equal(await analyzer(page, '[data-role=headline]').isVisible(), true);
  const pdf = await page.pdf({ format: 'A4' });
  const pages = (pdf.toString('latin1').match(/\/Type\s*\/Page[^s]/g) ?? []).length;
  assert.equal(pages, 1, 'the report fits on one page');
  await page.close();
});

test('after an internal error (a panic) the worker is replaced and the next analysis works', async () => {
  const page = await pageWithFixture();
  const [failing] = page.workers();
  const failingClosed = new Promise((resolve) => failing.once('close', resolve));
  const panicking = join(tmpdir(), 'panic.csv');
  writeFileSync(panicking, 'time_s\n');
  await analyzer(page, 'input[type=file]').setInputFiles(panicking);
  await analyzer(page, '[data-role=analyze]:not([disabled])').click();
  await analyzer(page, '[data-role=error]', { hasText: 'test panic' }).waitFor();
  assert.match(await analyzer(page, '[data-role=error]').textContent(), /internal error .* test panic/);
  await failingClosed; // the trapped worker was terminated, not reused
  // Playwright reports a new worker asynchronously, so wait for the event
  // rather than counting workers once the page has redrawn.
  const [fresh] = await Promise.all([page.waitForEvent('worker'), analyzer(page, '[data-role=example]').click()]);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  await analyzer(page, '[data-role=error]').waitFor({ state: 'hidden' });
  assert.notEqual(fresh, failing, 'a fresh worker was started after the failed one');
  await page.close();
});

/** Pick a file by name (the fake worker answers by name; the content is never read). */
async function analyseNamed(page, name) {
  const path = join(tmpdir(), name);
  writeFileSync(path, 'time_s\n');
  await analyzer(page, 'input[type=file]').setInputFiles(path);
  await analyzer(page, '[data-role=analyze]:not([disabled])').click();
}

/** Pixels of a canvas in the element's shadow root that are not blank or white. */
function inkedPixels(page, chart) {
  return page.evaluate((selector) => {
    const canvas = document.querySelector('shank-gait-analyzer').shadowRoot.querySelector(selector);
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let inked = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i + 3] > 0 && (data[i] < 250 || data[i + 1] < 250 || data[i + 2] < 250)) inked++;
    return inked;
  }, chart);
}

test('a multi-day result gets the free-living view: per-day tables, plots, notices and exports from the result', async () => {
  const page = await pageWithFixture();
  await analyseNamed(page, 'free-living-week.csv');
  await analyzer(page, '[data-role=free-living]:not([hidden]) table.days').first().waitFor();
  for (const card of await analyzer(page, '[data-view=trial]').all()) assert.equal(await card.isHidden(), true, 'the trial plots are hidden');

  for (const leg of ['left', 'right']) {
    const realWorld = freeLiving.legs[leg].real_world;
    const rows = [...realWorld.per_day.map((day, i) => [`${leg}-day${i}`, day]), [`${leg}-all`, realWorld]];
    for (const [field, outcomes] of rows) {
      for (const column of OUTCOME_COLUMNS) {
        const cell = analyzer(page, `[data-field="${field}-${column.key}"]`);
        assert.equal(Number(await cell.getAttribute('data-value')), outcomes[column.key], `${field} ${column.key}`);
        assert.equal(await cell.textContent(), formatOutcome(column, outcomes[column.key]), `${field} ${column.key} (shown)`);
      }
    }
    assert.deepEqual(
      await analyzer(page, `[data-table=days-${leg}] tbody th[scope=row]`).allTextContents(),
      realWorld.per_day.map((day) => day.day),
    );
    assert.equal(Number(await analyzer(page, `[data-field=${leg}-mark-p95]`).getAttribute('data-value')), realWorld.stride_velocity_p95_mps);
    assert.equal(Number(await analyzer(page, `[data-field=${leg}-mark-median]`).getAttribute('data-value')), realWorld.stride_velocity_median_mps);
    // The heat map's table holds the binned minutes, blank where nothing was recorded.
    const hourly = hourlyWalking(freeLiving.legs[leg]);
    const shown = await analyzer(page, `[data-table=hours-${leg}] td`).allTextContents();
    assert.equal(shown.length, 3 * 24);
    assert.equal(shown[7], '', '07:00 on the first day is before the recording');
    assert.equal(shown[9], (hourly.walkingS[9] / 60).toFixed(0));
    assert.ok(Number(shown[9]) > 0, 'the 09:15 bout is in the 09:00 hour');
    assert.ok((await inkedPixels(page, `[data-chart=heatmap-${leg}]`)) > 1000, `${leg} heat map drawn`);
  }
  await analyzer(page, '[data-chart=velocity-histogram] canvas').waitFor();
  await analyzer(page, '[data-chart=bouts-timeline] canvas').waitFor();
  // Keyboard: the heat map's table opens from its summary.
  await analyzer(page, '.heat-table summary').first().focus();
  await page.keyboard.press('Enter');
  assert.equal(await analyzer(page, '[data-table=hours-left]').isVisible(), true);

  const notices = analyzer(page, '[data-notices=left]');
  const text = await notices.textContent();
  assert.match(text, /2026-03-03 14:30:00: the clock went back by 2\.0 s/);
  assert.match(text, /Not worn from 2026-03-02 22:30:00 to 2026-03-03 07:00:00 \(8:30 h:min\)/);
  assert.match(text, /No data from 2026-03-03 13:02:10 to 2026-03-03 13:04:40/);
  assert.match(text, /412 short gaps bridged by interpolation, 9\.3 s in all/);

  const strideCount = freeLiving.legs.left.strides.length + freeLiving.legs.right.strides.length;
  assert.equal(await analyzer(page, '[data-role=strides] tbody tr').count(), 200);
  assert.equal(await analyzer(page, '[data-role=more-strides]').textContent(), `Show all ${strideCount} strides`);
  assert.equal(await analyzer(page, '[data-role=profile-leg] option').count(), 0, 'no velocity profiles offered');

  const [days] = await Promise.all([page.waitForEvent('download'), analyzer(page, '[data-role=export-days]').click()]);
  assert.equal(readFileSync(await days.path(), 'utf8'), dayCsv(freeLiving));
  const [bouts] = await Promise.all([page.waitForEvent('download'), analyzer(page, '[data-role=export-bouts]').click()]);
  assert.equal(readFileSync(await bouts.path(), 'utf8'), boutCsv(freeLiving));

  // Printed: the per-day tables and the plots, not the buttons.
  await page.emulateMedia({ media: 'print' });
  assert.equal(await analyzer(page, '[data-table=days-left]').isVisible(), true);
  assert.equal(await analyzer(page, '[data-chart=heatmap-left]').isVisible(), true);
  assert.equal(await analyzer(page, '[data-role=export-days]').isVisible(), false);
  await page.close();
});

test('progress shows bytes, elapsed and time left, days fill in, and Cancel frees the page at once', async () => {
  const page = await pageWithFixture();
  const [busy] = page.workers();
  const busyClosed = new Promise((resolve) => busy.once('close', resolve));
  await analyseNamed(page, 'never-ends.csv');
  await analyzer(page, '[data-role=stage]').filter({ hasText: '2.1 of 8.0 GB · 0:41 elapsed · about 1:54 left' }).waitFor();
  assert.equal(Number(await analyzer(page, '[data-role=progress] progress').getAttribute('value')), 0.2625);
  // The first day, reported while the rest is still being read.
  const firstDay = freeLiving.legs.left.real_world.per_day[0];
  const partialStrides = analyzer(page, '[data-role=partial] [data-field="left-day0-stride_count"]');
  await partialStrides.waitFor();
  assert.equal(Number(await partialStrides.getAttribute('data-value')), firstDay.stride_count);

  await analyzer(page, '[data-role=cancel]').click();
  await analyzer(page, '[data-role=status]').filter({ hasText: 'Analysis cancelled' }).waitFor();
  await busyClosed; // the worker was terminated, its memory with it
  assert.equal(await analyzer(page, '[data-role=progress]').isHidden(), true);
  assert.equal(await analyzer(page, '[data-role=partial]').isHidden(), true);
  assert.equal(await analyzer(page, '[data-role=error]').isHidden(), true, 'cancelling is not an error');

  // The page works at once: a trial analysed next gets the trial view.
  await analyseNamed(page, 'free-living-week.csv');
  await analyzer(page, '[data-role=free-living]:not([hidden])').waitFor();
  await analyzer(page, '[data-role=example]').click();
  await analyzer(page, '[data-role=free-living][hidden]').waitFor({ state: 'attached' });
  await analyzer(page, '[data-chart=omega-left] canvas').waitFor();
  assert.equal(await analyzer(page, '[data-view=trial]').first().isVisible(), true);
  await page.close();
});
