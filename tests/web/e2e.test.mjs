// End-to-end tests of the static page in the system Chromium: the numbers the
// page shows equal the CLI's on the same file, bad input gives a clear
// message and the page keeps working, nothing is fetched from another
// origin, and the app reloads and analyses with the network cut.
// Also writes docs/screenshots/results.png.

import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { CLI, ROOT, cli, scratchDir, startBrowser, startServer } from './harness.mjs';

const SUMMARY_FIELDS = {
  speed_mps: 2,
  stride_length_m: 2,
  cadence_steps_per_min: 0,
  incline_pct: 1,
};

/**
 * The page's value equals the CLI's up to floating-point rounding: the WASM
 * build uses Rust's own libm where the native CLI uses the system's, so the
 * last bits can differ (measured: 3e-15 relative on an incline).
 */
function assertSameNumber(actual, expected, what) {
  assert.ok(Math.abs(actual - expected) <= 1e-12 * Math.max(1, Math.abs(expected)), `${what}: page ${actual}, CLI ${expected}`);
}

let server;
let browser;
let scratch;
let walkCsv;
/** Every URL the browser asked for, to check they are all same-origin. */
const requested = [];
/** Console errors and CSP violations seen on any page. */
const consoleErrors = [];

before(async () => {
  scratch = scratchDir();
  walkCsv = join(scratch.dir, 'e2e-walk.csv');
  cli('simulate', '--seed', '11', '--strides', '30', '--out', walkCsv);
  server = await startServer();
  browser = await startBrowser();
  browser.context.on('request', (request) => requested.push(request.url()));
  browser.context.on('console', (message) => {
    if (message.type() === 'error') consoleErrors.push(message.text());
  });
});

after(async () => {
  await browser?.close();
  server?.stop();
  scratch?.remove();
});

async function openApp() {
  const page = await browser.context.newPage();
  page.on('pageerror', (error) => consoleErrors.push(error.message));
  await page.goto(`${server.origin}/`);
  return page;
}

const analyzer = (page, selector) => page.locator(`shank-gait-analyzer ${selector}`);

async function analyseFile(page, path) {
  await analyzer(page, 'input[type=file]').setInputFiles(path);
  await analyzer(page, '[data-role=analyze]:not([disabled])').click();
}

test('the page shows the same numbers as the CLI for a simulated two-leg walk', async () => {
  const expected = JSON.parse(cli('analyze', walkCsv, '--format', 'json'));
  const page = await openApp();
  await analyseFile(page, walkCsv);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  for (const leg of ['left', 'right']) {
    const summary = expected.legs[leg].summary;
    for (const [key, decimals] of Object.entries(SUMMARY_FIELDS)) {
      const field = analyzer(page, `[data-field="${leg}-${key}"]`);
      assertSameNumber(Number(await field.getAttribute('data-value')), summary[key], `${leg} ${key}`);
      assert.equal(await field.textContent(), summary[key].toFixed(decimals), `${leg} ${key} (shown)`);
    }
    for (const key of ['stance_pct', 'swing_pct', 'ssr']) {
      const field = analyzer(page, `[data-field="${leg}-${key === 'swing_pct' ? key : `table-${key}`}"]`);
      assertSameNumber(Number(await field.getAttribute('data-value')), summary[key], `${leg} ${key}`);
    }
    assert.equal(
      await analyzer(page, `[data-field="${leg}-ambulation"]`).getAttribute('class'),
      `ambulation ${summary.ambulation}`,
    );
    // The distance the strides used, and the recording's own fit beside it.
    const fit = expected.legs[leg].ankle.fit;
    assert.ok(
      (await analyzer(page, `[data-field=${leg}-ankle]`).textContent())
        .startsWith(`0.25 m above the ankle (settings); the recording’s fit, not used: ${fit.sensor_to_ankle_m.toFixed(2)} m above the ankle, `),
    );
  }
  assertSameNumber(Number(await analyzer(page, '[data-field=slr]').getAttribute('data-value')), expected.symmetry.slr, 'SLR');
  // The reading of a change between visits quotes the core's thresholds (src/longitudinal/).
  assert.match(await analyzer(page, '[data-role=mcid]').textContent(), /of 0\.16 m\/s or more .* below 0\.10–0\.18 m\/s/);
  const strideCount = expected.legs.left.strides.length + expected.legs.right.strides.length;
  assert.equal(await analyzer(page, '[data-role=strides] tbody tr').count(), strideCount);
  // Plots: ω per leg, speed per stride, the velocity profile under every model.
  for (const chart of ['omega-left', 'omega-right', 'speed', 'profile-vx', 'profile-vy']) {
    await analyzer(page, `[data-chart=${chart}] canvas`).waitFor();
  }
  assert.deepEqual(
    await analyzer(page, '[data-chart=profile-vx] .u-series .u-label').allTextContents(),
    ['zero-velocity', 'cabgcs', 'cabscs', 'cabscs-sm-analytic', 'cabscs-sm-numeric'],
  );

  // Sorting the stride table by speed puts the fastest stride first when descending.
  const speedHeader = analyzer(page, '[data-role=strides] th button', { hasText: 'Speed' }).filter({ hasText: 'Speed' });
  await speedHeader.click();
  await speedHeader.click();
  const speeds = expected.legs.left.strides.concat(expected.legs.right.strides).map((s) => s.speed_mps).filter((v) => v != null);
  assert.equal(
    await analyzer(page, '[data-role=strides] tbody tr:first-child td:nth-child(5)').textContent(),
    Math.max(...speeds).toFixed(2),
  );

  // The screenshot: results at a glance, per-leg table and the event plot.
  mkdirSync(join(ROOT, 'docs/screenshots'), { recursive: true });
  await page.evaluate(() => window.scrollTo(0, 0)); // bounding boxes are then page coordinates
  const top = await analyzer(page, '[data-role=results]').boundingBox();
  const plots = await analyzer(page, '.plots').first().boundingBox();
  writeFileSync(
    join(ROOT, 'docs/screenshots/results.png'),
    await page.screenshot({ fullPage: true, clip: { x: 0, y: top.y - 16, width: 1280, height: plots.y + plots.height - top.y + 32 } }),
  );
  await page.close();
});

test('a bias hypothesis and manual mountings chosen in the page give the CLI’s numbers with the same flags', async () => {
  const mounting = { left: 'sagittal=-z,up=+x', right: 'sagittal=+z,up=+x' };
  const flags = ['--bias', 'equal-axes', '--mounting-left', mounting.left, '--mounting-right', mounting.right];
  const expected = JSON.parse(cli('analyze', walkCsv, '--format', 'json', ...flags));
  const automatic = JSON.parse(cli('analyze', walkCsv, '--format', 'json'));
  // The flags must change the result, or the comparison would prove nothing.
  assert.notEqual(expected.legs.left.summary.incline_pct, automatic.legs.left.summary.incline_pct);

  const page = await openApp();
  await analyzer(page, 'details.advanced summary').click();
  const bias = analyzer(page, '[data-option=bias]');
  assert.match(await bias.locator('option:checked').textContent(), /^shank-axis \(default\) — /);
  await bias.selectOption('equal-axes');
  // A spec the core refuses is explained beside its field, and blocks the analysis.
  await analyzer(page, '[data-role=mounting-mode-left]').selectOption('manual');
  const leftField = analyzer(page, '[data-option="mounting.left"]');
  await leftField.fill('sagittal=x,up=x');
  await analyzer(page, '[data-role=mounting-note-left].file-error', { hasText: 'only 0.0° apart' }).waitFor();
  assert.equal(await leftField.getAttribute('aria-invalid'), 'true');
  for (const leg of ['left', 'right']) {
    await analyzer(page, `[data-role=mounting-mode-${leg}]`).selectOption('manual');
    await analyzer(page, `[data-option="mounting.${leg}"]`).fill(mounting[leg]);
    await analyzer(page, `[data-role=mounting-note-${leg}]:not(.file-error)`, { hasText: 'given by hand' }).waitFor();
  }
  await analyseFile(page, walkCsv);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  for (const leg of ['left', 'right']) {
    const summary = expected.legs[leg].summary;
    for (const key of [...Object.keys(SUMMARY_FIELDS), 'stance_pct', 'ssr']) {
      const field = analyzer(page, `[data-field="${leg}-${key in SUMMARY_FIELDS ? key : `table-${key}`}"]`);
      assertSameNumber(Number(await field.getAttribute('data-value')), summary[key], `${leg} ${key}`);
    }
    assert.equal(await analyzer(page, `[data-field=${leg}-mounting]`).textContent(), expected.legs[leg].mounting.description);
  }
  assertSameNumber(Number(await analyzer(page, '[data-field=slr]').getAttribute('data-value')), expected.symmetry.slr, 'SLR');
  assert.match(await analyzer(page, '[data-role=meta]').textContent(), /model cabscs-sm-numeric \(bias equal-axes\)/);
  await page.close();
});

test('the sensor position fitted to the recording, the boundary conditions and 3-D strides chosen in the page give the CLI’s numbers', async () => {
  const flags = ['--ankle-from-data', '--pendulum-reference', 'instant', '--strides-3d'];
  const expected = JSON.parse(cli('analyze', walkCsv, '--format', 'json', ...flags));
  const defaults = JSON.parse(cli('analyze', walkCsv, '--format', 'json'));
  // The flags must change the result, or the comparison would prove nothing.
  assert.notEqual(expected.legs.left.summary.speed_mps, defaults.legs.left.summary.speed_mps);
  assert.equal(expected.legs.left.ankle.source, 'data');

  const page = await openApp();
  await analyzer(page, 'details.advanced summary').click();
  const reference = analyzer(page, '[data-option=pendulum_reference]');
  assert.match(await reference.locator('option:checked').textContent(), /^centred \(default\) — /);
  await reference.selectOption('instant');
  for (const leg of ['left', 'right']) await analyzer(page, `[data-option="ankle_from_data.${leg}"]`).check();
  await analyzer(page, '[data-option=three_d_strides]').check();
  await analyseFile(page, walkCsv);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  for (const leg of ['left', 'right']) {
    const summary = expected.legs[leg].summary;
    for (const key of Object.keys(SUMMARY_FIELDS)) {
      // The incline as the ratio it is (up / forward, of order 1 like the
      // other numbers), not in per cent: near level, a percentage's last
      // bits are a hundred times those of the velocities it comes from.
      const scale = key === 'incline_pct' ? 100 : 1;
      const shown = Number(await analyzer(page, `[data-field="${leg}-${key}"]`).getAttribute('data-value'));
      assertSameNumber(shown / scale, summary[key] / scale, `${leg} ${key}`);
    }
    const { sensor_to_ankle_m: above, sensor_forward_m: forward } = expected.legs[leg].ankle;
    const position = await analyzer(page, `[data-field=${leg}-ankle]`).textContent();
    assert.match(position, /from the recording \(± \d\.\d cm\)$/);
    assert.ok(position.startsWith(`${above.toFixed(2)} m above the ankle, `), position);
    assert.ok(position.includes(Math.round(forward * 100) === 0 ? 'on the shank axis' : 'cm '), position);
  }
  await page.close();
});

test('a malformed CSV shows a clear message naming file, line and column, and the page keeps working', async () => {
  // The simulated walk with one number spoilt on line 4.
  const lines = readFileSync(walkCsv, 'utf8').split('\n');
  const cells = lines[3].split(',');
  cells[2] = '0.12.3';
  lines[3] = cells.join(',');
  const broken = join(scratch.dir, 'broken.csv');
  writeFileSync(broken, lines.join('\n'));
  const cli = spawnSync(CLI, ['analyze', broken], { encoding: 'utf8' });
  assert.notEqual(cli.status, 0);

  const page = await openApp();
  await analyseFile(page, broken);
  const message = analyzer(page, '[data-role=error]:not([hidden])');
  await message.waitFor();
  const text = await message.textContent();
  assert.match(text, /broken\.csv: line 4, column/);
  assert.ok(cli.stderr.includes(text), `the page says what the CLI says: ${text} / ${cli.stderr}`);
  // The same page then analyses a good file.
  await analyseFile(page, walkCsv);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  assert.equal(await analyzer(page, '[data-role=error]').isHidden(), true);
  await page.close();
});

test('a dead sensor on one leg is said so, and the other leg is still shown', async () => {
  // The simulated walk with the right sensor reading a constant.
  const [header, ...rows] = readFileSync(walkCsv, 'utf8').trimEnd().split('\n');
  const names = header.split(',');
  const dead = { right_acc_x_mps2: '0', right_acc_y_mps2: '9.81', right_acc_z_mps2: '0' };
  const spoilt = rows.map((row) => row.split(',').map((cell, i) => {
    const name = names[i];
    if (!name.startsWith('right_') || cell === '') return cell;
    return dead[name] ?? '0';
  }).join(','));
  const file = join(scratch.dir, 'dead-right.csv');
  writeFileSync(file, [header, ...spoilt].join('\n') + '\n');
  const cli = JSON.parse(spawnSync(CLI, ['analyze', file, '--format', 'json'], { encoding: 'utf8' }).stdout);
  assert.equal(cli.failed_legs.length, 1);
  assert.equal(cli.failed_legs[0].leg, 'right');

  const page = await openApp();
  await analyseFile(page, file);
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  const failure = analyzer(page, '[data-field=right-failure]');
  assert.equal(await failure.textContent(), cli.failed_legs[0].message);
  assert.match(await analyzer(page, '.leg-card.failed h3').textContent(), /Right leg — not analysed/);
  const leftSpeed = await analyzer(page, '[data-field=left-speed_mps]').getAttribute('data-value');
  assert.equal(Number(leftSpeed), cli.legs.left.summary.speed_mps);
  await page.close();
});

test('the ω plot draws a long trace from its pixel columns, and a zoom draws every sample of the visible part', async () => {
  const page = await openApp();
  await analyzer(page, '[data-role=example]').click();
  const chart = analyzer(page, '[data-chart=omega-left]');
  const over = chart.locator('.u-over');
  await over.waitFor();
  await over.scrollIntoViewIfNeeded();
  const drawn = async () => {
    const { samplesDrawn, samplesFrom, samplesTo } = await chart.evaluate((box) => ({ ...box.dataset }));
    return { count: Number(samplesDrawn), from: Number(samplesFrom), to: Number(samplesTo) };
  };
  // Canvas columns in which the left leg's line is drawn.
  const lineColumns = () =>
    chart.evaluate((element) => {
      const canvas = element.querySelector('canvas');
      const pixels = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
      const columns = new Set();
      for (let i = 0; i < pixels.length; i += 4) {
        const [r, g, b] = [pixels[i], pixels[i + 1], pixels[i + 2]];
        if (r < 40 && Math.abs(g - 114) < 40 && Math.abs(b - 178) < 40) columns.add((i / 4) % canvas.width);
      }
      return columns.size;
    });
  const frame = () => page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  const box = await over.boundingBox();
  const whole = await drawn();
  const wholeLine = await lineColumns();
  // The example walk's 3 047 samples, two per pixel column at most (plus
  // the events, which are always drawn).
  assert.equal(whole.from, 0);
  assert.ok(whole.to > 3000 && whole.count < whole.to, `${whole.count} of ${whole.to} samples drawn`);
  assert.ok(whole.count <= 2 * Math.ceil(box.width) + 300, `${whole.count} samples for ${box.width} px`);
  // Drag over a sixth of the plot: every sample of that part is drawn.
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.47, box.y + box.height / 2, { steps: 10 });
  await page.mouse.up();
  await page.waitForFunction((element) => Number(element.dataset.samplesFrom) > 0, await chart.elementHandle());
  const zoomed = await drawn();
  const span = zoomed.to - zoomed.from;
  assert.ok(span > 300 && span < 1000, `zoomed to samples ${zoomed.from}–${zoomed.to}`);
  assert.ok(zoomed.count >= span, `${zoomed.count} samples drawn for the ${span} visible`);
  // And drawn: the walk's line crosses the zoomed plot from edge to edge.
  await frame();
  const zoomedLine = await lineColumns();
  assert.ok(zoomedLine > 0.9 * box.width, `line in ${zoomedLine} of ${box.width} columns`);
  // Resetting the zoom (double click) draws the whole trace as before.
  await page.mouse.dblclick(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForFunction((element) => Number(element.dataset.samplesFrom) === 0, await chart.elementHandle());
  assert.deepEqual(await drawn(), whole);
  await frame();
  assert.equal(await lineColumns(), wholeLine);
  await page.close();
});

test('the app reloads and analyses the example with the network cut (service worker)', async () => {
  const page = await openApp();
  await page.locator('#offline-status', { hasText: 'Ready offline' }).waitFor();
  await browser.context.setOffline(true);
  try {
    await page.reload();
    await analyzer(page, '[data-role=example]').click();
    await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
    const speed = await analyzer(page, '[data-field="left-speed_mps"]').textContent();
    assert.match(speed, /^\d+\.\d\d$/);
  } finally {
    await browser.context.setOffline(false);
  }
  await page.close();
});

/**
 * A second origin serving what `upstream` serves, except the paths in
 * `overrides` (path → text): a new release of the app without touching www/.
 */
async function startReleaseServer(upstream) {
  const overrides = new Map();
  const server = createServer(async (request, response) => {
    const { pathname } = new URL(request.url, upstream);
    if (overrides.has(pathname)) {
      const type = pathname.endsWith('.js') ? 'text/javascript' : 'text/html';
      response.writeHead(200, { 'content-type': type, 'last-modified': new Date().toUTCString() });
      response.end(overrides.get(pathname));
      return;
    }
    try {
      const answer = await fetch(new URL(request.url, upstream));
      const headers = {};
      for (const name of ['content-type', 'last-modified']) if (answer.headers.has(name)) headers[name] = answer.headers.get(name);
      response.writeHead(answer.status, headers);
      response.end(Buffer.from(await answer.arrayBuffer()));
    } catch (error) {
      response.writeHead(502);
      response.end(String(error));
    }
  });
  await new Promise((listening) => server.listen(0, '127.0.0.1', listening));
  return { origin: `http://127.0.0.1:${server.address().port}`, overrides, stop: () => server.close() };
}

test('a new release is in use on the visit that finds it, and the app still starts offline', async () => {
  const release = await startReleaseServer(server.origin);
  // A browser of its own: this origin is not the one the other tests watch.
  const own = await startBrowser();
  const sw = readFileSync(join(ROOT, 'www/sw.js'), 'utf8');
  const [, cacheA] = sw.match(/const CACHE = '([^']+)';/);
  const html = readFileSync(join(ROOT, 'www/index.html'), 'utf8');
  /** Release `name`: a changed page and a new cache version. */
  const publish = (name) => {
    release.overrides.set('/sw.js', sw.replace(`'${cacheA}'`, `'${cacheA}-${name}'`));
    const page = html.replace('<title>', `<meta name="release" content="${name}"><title>`);
    release.overrides.set('/', page);
    release.overrides.set('/index.html', page);
  };
  const showsRelease = (page, name) => page.locator(`meta[name=release][content=${name}]`).waitFor({ state: 'attached' });
  try {
    const page = await own.context.newPage();
    await page.goto(`${release.origin}/`);
    await page.locator('#offline-status', { hasText: 'Ready offline' }).waitFor();
    await page.waitForFunction(() => navigator.serviceWorker.controller !== null);

    // The next visit is answered from the old cache, finds release B, and
    // shows B without a further visit (nothing on screen: it reloads itself).
    publish('b');
    await page.goto(`${release.origin}/`);
    await showsRelease(page, 'b');
    assert.deepEqual(await page.evaluate(() => caches.keys()), [`${cacheA}-b`]);

    // Release C while results are on screen: offered, not forced.
    await analyzer(page, '[data-role=example]').click();
    await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
    publish('c');
    await page.evaluate(async () => (await navigator.serviceWorker.getRegistration()).update());
    await page.locator('#update-notice:not([hidden])').waitFor();
    assert.equal(await analyzer(page, '[data-role=results]').isVisible(), true, 'the results stay until the person reloads');
    await page.locator('#update-notice button').click();
    await showsRelease(page, 'c');

    // Offline, the new version starts and analyses from its cache.
    await own.context.setOffline(true);
    await page.reload();
    await showsRelease(page, 'c');
    await analyzer(page, '[data-role=example]').click();
    await analyzer(page, '[data-role=results]:not([hidden])').waitFor();
  } finally {
    await own.close();
    release.stop();
  }
});

test('the embedding example works and hands the result to the portal', async () => {
  const page = await browser.context.newPage();
  await page.goto(`${server.origin}/embed-example.html`);
  await analyzer(page, '[data-role=example]').click();
  await page.locator('#record', { hasText: 'Walking speed left' }).waitFor();
  await page.close();
});

test('the page asks nothing of other origins and breaks no CSP rule', () => {
  assert.ok(requested.length > 10, 'requests were recorded');
  const foreign = requested.filter((url) => !url.startsWith(`${server.origin}/`) && !/^(data|blob):/.test(url));
  assert.deepEqual(foreign, []);
  assert.deepEqual(consoleErrors.filter((text) => /Content Security Policy|Refused to/i.test(text)), []);
});
