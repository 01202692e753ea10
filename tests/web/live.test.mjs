// End-to-end tests of the live-capture page (www/live.html) with fake
// Bluetooth and serial sensors (fixtures/fake-devices.js) replaying the
// simulated walk as each device kind sends it (tests/live_fixtures.rs):
// the live view fills in, a dropped link reconnects and the strides over the
// gap are marked, a reload loses no byte, and the exported CSV re-analyses
// (command line) to the strides shown live.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { ROOT, cli, scratchDir, startBrowser, startServer } from './harness.mjs';
import { installFakeDevices } from './fixtures/fake-devices.js';

const FIXTURES = join(ROOT, 'tests/web/fixtures');
const fixture = (kind, leg) => JSON.parse(readFileSync(join(FIXTURES, `live-${kind}-${leg}.json`), 'utf8'));

let server;
let browser;
let scratch;

before(async () => {
  server = await startServer();
  browser = await startBrowser({ serviceWorkers: 'block' });
  scratch = scratchDir();
});

after(async () => {
  await browser?.close();
  server?.stop();
  scratch?.remove();
});

/**
 * The live page with fake sensors chosen for `legs`, all of `kind` unless
 * `kinds` gives one per leg, each over its fixture's transport. `remember`:
 * whether the fake browser grants the chosen devices again after a reload.
 */
async function livePage({ kind, kinds = {}, legs, speed, remember = true }) {
  const page = await browser.context.newPage();
  const kindOf = (leg) => kinds[leg] ?? kind;
  const fixtures = Object.fromEntries(legs.map((leg) => [leg, fixture(kindOf(leg), leg)]));
  await page.addInitScript(installFakeDevices, { fixtures, speed, remember });
  page.on('pageerror', (error) => console.log(`page error: ${error.message}`));
  if (process.env.DEBUG) page.on('console', (message) => console.log(message.text()));
  await page.goto(`${server.origin}/live.html`);
  for (const leg of legs) {
    await page.selectOption('#transport', fixtures[leg].transport);
    await page.selectOption('#kind', kindOf(leg));
    await page.click(`.sensor[data-leg="${leg}"] .pick`);
    await page.locator(`.sensor[data-leg="${leg}"] [data-field=state]`).filter({ hasText: 'chosen' }).waitFor();
  }
  return page;
}

const rows = (page) =>
  page.$$eval('#strides tbody tr', (trs) =>
    trs.map((tr) => ({
      leg: tr.dataset.leg,
      start_s: Number(tr.dataset.start),
      end_s: Number(tr.dataset.end),
      valid: tr.classList.contains('valid'),
      gap: tr.classList.contains('gap'),
      provisional: tr.classList.contains('provisional'),
      latency_s: tr.dataset.latency === undefined ? null : Number(tr.dataset.latency),
      shown_latency_s: tr.dataset.shownLatency === undefined ? null : Number(tr.dataset.shownLatency),
      speed_mps: tr.dataset.speed === undefined ? null : Number(tr.dataset.speed),
      reason: tr.children[6].textContent,
    })),
  );

/**
 * Packets stored for the newest session once it has ended. The session list
 * is redrawn after Stop (its line then closes with the packet count); until
 * then it still shows the count of before.
 */
async function endedSessionPackets(page) {
  await page.waitForFunction(() => / packets$/.test(document.querySelector('#sessions li span')?.textContent ?? ''), null, { timeout: 30_000 });
  return Number(await page.locator('#sessions li').first().getAttribute('data-packets'));
}

const waitForReplay = (page) => page.waitForFunction(() => window.__fakeDevices.finished(), null, { timeout: 120_000, polling: 250 });

async function exportedCsv(page) {
  const download = page.waitForEvent('download').catch(async (error) => {
    throw new Error(`${error.message}; the page says: ${await page.textContent('#error')}`);
  });
  await page.locator('#sessions li').first().locator('[data-role=export]').click();
  const path = join(scratch.dir, `${Date.now()}.csv`);
  await (await download).saveAs(path);
  return path;
}

test('open protocol over Bluetooth, two legs in real time: live strides, a dropped link reconnects, the gap is marked, the export re-analyses to the same strides', { timeout: 180_000 }, async () => {
  const page = await livePage({ kind: 'open-binary', legs: ['left', 'right'], speed: 1 });
  // A mid-range tablet: the CPU four times slower than this machine's.
  const cdp = await browser.context.newCDPSession(page);
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 4 });
  await page.evaluate(() => {
    // Frame pacing and long main-thread tasks while the live view runs.
    window.__frames = { count: 0, late: 0, longTasks: 0, last: performance.now() };
    const frame = (now) => {
      const frames = window.__frames;
      frames.count += 1;
      if (now - frames.last > 50) frames.late += 1;
      frames.last = now;
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
    new PerformanceObserver((list) => (window.__frames.longTasks += list.getEntries().length)).observe({ type: 'longtask' });
  });
  await page.click('#start');
  await page.locator('#banner').filter({ hasText: 'Stand still' }).waitFor();
  await page.locator('#mounting dd[data-leg=left]').waitFor({ timeout: 30_000 });
  // Mid-walk (about 6 strides in), the left link drops for 1.5 s.
  await page.waitForFunction(() => document.querySelectorAll('#strides tr[data-leg=left].valid').length >= 4, null, { timeout: 60_000 });
  await page.evaluate(() => window.__fakeDevices.drop('left', 1.5));
  await page.locator('.sensor[data-leg=left] [data-field=state]').filter({ hasText: 'reconnecting' }).waitFor();
  await page.locator('.sensor[data-leg=left] [data-field=state]').filter({ hasText: 'streaming' }).waitFor({ timeout: 10_000 });
  await waitForReplay(page);
  // Let the last strides come out of the stream before stopping.
  await page.waitForTimeout(4000);
  const live = await rows(page);
  // The count beside the table counts each valid stride on screen once,
  // early or final.
  const validCount = Number(await page.textContent('[data-field=valid-count]'));
  assert.equal(validCount, live.filter((row) => row.valid).length, 'valid strides counted');
  const frames = await page.evaluate(() => window.__frames);
  console.log(`live view at 4× CPU throttling: ${frames.count} frames, ${frames.late} later than 50 ms, ${frames.longTasks} long tasks`);
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });

  const liveValid = live.filter((row) => row.valid && !row.provisional);
  const shownRight = live.filter((row) => row.valid && row.leg === 'right').length;
  assert.ok(shownRight >= 18, `right: ${shownRight} valid strides live`);
  const gapRows = live.filter((row) => row.leg === 'left' && row.gap);
  assert.ok(gapRows.length >= 1, 'a left stride spans the link gap');
  for (const row of gapRows) assert.ok(!row.valid, `the stride over the gap (${row.start_s}–${row.end_s} s) is rejected: ${row.reason}`);

  // Each stride is on screen first as a provisional row (src/streaming.rs:
  // 0.55 s after its closing event natively at 1.1 m/s), later replaced
  // by its final, batch-identical row once its decision cannot change
  // (12.4 s natively: the detector's 11 s decision reach, the filter's
  // 2.76 s settling and up to a 0.5 s final-pass interval, at most 14.3 s).
  const sortedMedian = (values) => {
    const sorted = [...values].sort((a, b) => a - b);
    return { median: sorted[Math.floor(sorted.length / 2)], worst: sorted.at(-1) };
  };
  const final = sortedMedian(liveValid.map((row) => row.latency_s));
  const shown = sortedMedian(liveValid.map((row) => row.shown_latency_s));
  console.log(
    `live: stride on screen a median ${shown.median.toFixed(2)} s (worst ${shown.worst.toFixed(2)} s) after its closing event, ` +
      `final row ${final.median.toFixed(2)} s (worst ${final.worst.toFixed(2)} s)`,
  );
  assert.ok(final.median < 14.0, `median latency of the final rows ${final.median} s`);
  assert.ok(shown.median < 1.0, `median latency to the first row of a stride ${shown.median} s`);
  // The page's hint states these latencies, rounded (the first to 0.5 s,
  // the other to 1 s): it must say what is measured.
  const stated = await page.$$eval('#latency-hint [data-latency-s]', (spans) =>
    Object.fromEntries(spans.map((span) => [span.dataset.latencyS, Number(span.textContent)])),
  );
  assert.ok(Math.abs(shown.median - stated.provisional) <= 0.25, `hint says ${stated.provisional} s to the first row, measured ${shown.median} s`);
  assert.ok(Math.abs(final.median - stated.final) <= 1.0, `hint says ${stated.final} s to the final row, measured ${final.median} s`);

  // The export, analysed by the command line under the mountings found
  // live, gives the strides shown live (streaming equals batch).
  const csv = await exportedCsv(page);
  const mountings = await page.$$eval('#mounting [data-spec]', (dds) => Object.fromEntries(dds.map((dd) => [dd.dataset.leg, dd.dataset.spec])));
  const batch = JSON.parse(
    cli('analyze', csv, '--format', 'json', '--mounting-left', mountings.left, '--mounting-right', mountings.right),
  );
  for (const row of liveValid) {
    const stride = batch.legs[row.leg].strides.find((s) => Math.abs(s.start_s - row.start_s) < 1e-9);
    assert.ok(stride, `the ${row.leg} stride at ${row.start_s} s is in the batch analysis`);
    // Full precision: the export round-trips every f64 and the mounting is
    // the stream's own, so the numbers agree to rounding. Not bit for bit:
    // the page's WebAssembly uses Rust's own libm where the CLI uses the
    // system's, and a last-place difference in a sine grows through the
    // stride's integration and a gap's shape fill (measured up to 1.5e-12
    // relative). 1e-9 still tells an export that rounds its samples to
    // float32's 7 digits (measured on a simulated walk: 5e-8).
    const rounding = 1e-9 * Math.abs(stride.speed_mps);
    assert.ok(Math.abs(stride.speed_mps - row.speed_mps) <= rounding, `${row.leg} ${row.start_s} s: ${stride.speed_mps} batch, ${row.speed_mps} live`);
  }
  // And no stride is missing: with the strides the end of the session flushed,
  // the live table holds as many valid strides per leg as the batch analysis.
  const all = await rows(page);
  for (const leg of ['left', 'right']) {
    const liveCount = all.filter((row) => row.leg === leg && row.valid).length;
    assert.equal(liveCount, batch.legs[leg].summary.stride_count, `${leg} valid strides, live vs batch`);
  }
  const samples = readFileSync(csv, 'utf8').trim().split('\n').length - 1;
  assert.ok(samples > 2900, `${samples} rows exported`);
  await page.close();
});

test('Movella DOT over Bluetooth: a reload in the middle of a session loses no byte, and the session exports', { timeout: 120_000 }, async () => {
  // Real time: a replay faster than that would run the fake's clock ahead of
  // the host's, and the resumed part would start before the first one ends.
  // A browser that keeps no device permission: Resume falls back to the chooser.
  const page = await livePage({ kind: 'movella-dot', legs: ['left'], speed: 1, remember: false });
  await page.click('#start');
  await page.locator('.sensor[data-leg=left] [data-field=state]').filter({ hasText: 'streaming' }).waitFor();
  await page.waitForTimeout(3000);
  await page.reload();
  const delivered = await page.evaluate(() => Number(sessionStorage.getItem('fake-delivered-left')));
  const item = page.locator('#sessions li').first();
  await item.waitFor();
  const stored = Number(await item.getAttribute('data-packets'));
  console.log(`reload: ${delivered} notifications delivered, ${stored} stored`);
  assert.ok(delivered > 100, `${delivered} delivered`);
  assert.equal(stored, delivered);
  const csv = await exportedCsv(page);
  const samples = readFileSync(csv, 'utf8').trim().split('\n').length - 1;
  assert.equal(samples, delivered, 'one DOT notification carries one sample');

  // Resume: the sensor chosen again (the reload restarted the fake's
  // replay, so its clock starts over), the session continues after a gap.
  await item.locator('[data-role=resume]').click();
  await page.selectOption('#kind', 'movella-dot');
  await page.click('.sensor[data-leg=left] .pick');
  await page.click('#start');
  assert.equal(await page.textContent('#start'), 'Continue recording');
  await waitForReplay(page);
  await page.waitForTimeout(1000);
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const total = await page.evaluate(() => Number(sessionStorage.getItem('fake-delivered-left')));
  assert.equal(await endedSessionPackets(page), total);
  const resumed = readFileSync(await exportedCsv(page), 'utf8').trim().split('\n');
  assert.equal(resumed.length - 1, total, 'every sample of both parts is exported');
  const times = resumed.slice(1).map((line) => Number(line.split(',')[0]));
  assert.ok(times.every((t, i) => i === 0 || t > times[i - 1]), 'one increasing time axis across the reload');
  await page.close();
});

test('the live page opens with the device kind and link last chosen', async () => {
  const page = await livePage({ kind: 'witmotion-serial', legs: ['right'], speed: 1 });
  await page.reload();
  assert.equal(await page.inputValue('#transport'), 'serial');
  assert.equal(await page.inputValue('#kind'), 'witmotion-serial');
  await page.close();
});

test('two adapters with the same USB ids get distinct names; a sensor renamed from its card keeps its name after a reload and in the recorded session', { timeout: 60_000 }, async () => {
  // The fake serial ports are all CH340s (USB 1a86:7523), like two adapters of one make.
  const page = await livePage({ kind: 'witmotion-serial', legs: ['left', 'right'], speed: 1 });
  const name = (leg) => page.locator(`.sensor[data-leg=${leg}] [data-field=name]`).textContent();
  assert.equal(await name('left'), 'USB 1a86:7523 (left) · WitMotion (serial / USB)');
  assert.equal(await name('right'), 'USB 1a86:7523 (right) · WitMotion (serial / USB)');
  // Renamed with the keyboard alone: the card's Rename button, type, Enter.
  await page.locator('.sensor[data-leg=left] .rename').focus();
  await page.keyboard.press('Enter');
  assert.equal(await page.locator('.sensor[data-leg=left] .rename-form input').evaluate((input) => input === document.activeElement), true);
  assert.equal(await page.inputValue('.sensor[data-leg=left] .rename-form input'), 'USB 1a86:7523 (left)');
  await page.keyboard.type('Blue strap');
  await page.keyboard.press('Enter');
  assert.equal(await name('left'), 'Blue strap · WitMotion (serial / USB)');
  assert.equal(await page.locator('.sensor[data-leg=left] .rename').evaluate((button) => button === document.activeElement), true, 'focus back on Rename');
  // Escape leaves the name as it was.
  await page.click('.sensor[data-leg=right] .rename');
  await page.fill('.sensor[data-leg=right] .rename-form input', 'not kept');
  await page.keyboard.press('Escape');
  assert.equal(await name('right'), 'USB 1a86:7523 (right) · WitMotion (serial / USB)');

  await page.reload();
  for (const leg of ['left', 'right']) {
    await page.click(`.sensor[data-leg="${leg}"] .pick`);
    await page.locator(`.sensor[data-leg="${leg}"] [data-field=state]`).filter({ hasText: 'chosen' }).waitFor();
  }
  assert.equal(await name('left'), 'Blue strap · WitMotion (serial / USB)', 'the name is remembered');
  assert.equal(await name('right'), 'USB 1a86:7523 (right) · WitMotion (serial / USB)');
  // The session records the names the cards showed.
  await page.click('#start');
  for (const leg of ['left', 'right']) await page.locator(`.sensor[data-leg=${leg}] [data-field=state]`).filter({ hasText: 'streaming' }).waitFor();
  await page.locator('#sessions li span').filter({ hasText: 'recording now' }).waitFor();
  assert.match(
    await page.textContent('#sessions li span'),
    /left: Blue strap · WitMotion \(serial \/ USB\), right: USB 1a86:7523 \(right\) · WitMotion \(serial \/ USB\)/,
  );
  await page.close();
});

test('WitMotion over a serial port: the live view fills in, a lost port is reopened, and the walk ends in the file analysis views', { timeout: 120_000 }, async () => {
  // Real time: WitMotion sends no time stamps, so its samples are placed by
  // count from each connection's first arrival, which only matches the
  // sample count's time when the fake streams at the real rate.
  const page = await livePage({ kind: 'witmotion-serial', legs: ['right'], speed: 1 });
  // The card names the adapter by its USB ids (the fake is a CH340), so two
  // legs' adapters of different makes can be told apart.
  assert.equal(await page.locator('.sensor[data-leg=right] [data-field=name]').textContent(), 'USB 1a86:7523 · WitMotion (serial / USB)');
  await page.click('#start');
  // The port is lost for 1.5 s and reopened.
  await page.waitForFunction(() => document.querySelectorAll('#strides tr.valid').length >= 3, null, { timeout: 30_000 });
  await page.evaluate(() => window.__fakeDevices.drop('right', 1.5));
  await page.locator('.sensor[data-leg=right] [data-field=state]').filter({ hasText: 'reconnecting' }).waitFor();
  await page.locator('.sensor[data-leg=right] [data-field=state]').filter({ hasText: 'streaming' }).waitFor({ timeout: 10_000 });
  await waitForReplay(page);
  await page.waitForFunction(() => document.querySelectorAll('#strides tr.valid').length >= 10, null, { timeout: 30_000 });
  assert.ok((await rows(page)).some((row) => row.gap && !row.valid), 'a stride over the serial gap is marked and rejected');
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const speed = Number(await page.locator('shank-gait-analyzer [data-field="right-speed_mps"]').textContent());
  assert.ok(Math.abs(speed - 1.1) < 0.1, `right speed ${speed} m/s (walk simulated at 1.1 m/s)`);
  await page.close();
});

test('Movesense on the left, WitMotion BLE on the right: two device kinds in one session, both legs analysed', { timeout: 120_000 }, async () => {
  // Real time: WitMotion samples are timed by their arrival (src/arrival_time.rs),
  // and a replay faster than the device's rate is refused as a wrong rate.
  const page = await livePage({ kinds: { left: 'movesense', right: 'witmotion-ble' }, legs: ['left', 'right'], speed: 1 });
  await page.click('#start');
  await waitForReplay(page);
  await page.waitForTimeout(1500);
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const live = await rows(page);
  for (const leg of ['left', 'right']) {
    const valid = live.filter((row) => row.leg === leg && row.valid).length;
    assert.ok(valid >= 18, `${leg}: ${valid} valid strides live (20 simulated)`);
    const speed = Number(await page.locator(`shank-gait-analyzer [data-field="${leg}-speed_mps"]`).textContent());
    assert.ok(Math.abs(speed - 1.1) < 0.1, `${leg} speed ${speed} m/s (walk simulated at 1.1 m/s)`);
  }
  await page.close();
});

/** The analysis of an exported session by the command line, under the mountings found live. */
async function batchOfExport(page) {
  const csv = await exportedCsv(page);
  const mountings = await page.$$eval('#mounting [data-spec]', (dds) => Object.fromEntries(dds.map((dd) => [dd.dataset.leg, dd.dataset.spec])));
  const options = Object.entries(mountings).flatMap(([leg, spec]) => [`--mounting-${leg}`, spec]);
  return { csv, batch: JSON.parse(cli('analyze', csv, '--format', 'json', ...options)) };
}

const resultSpeed = async (page, leg) => Number(await page.locator(`shank-gait-analyzer [data-field="${leg}-speed_mps"]`).textContent());

test('Polar Verity Sense over Bluetooth, two legs: settings asked, ACC and GYRO started at their shared rate, factors from the answers, live strides, a dropped link set up again, the export decodes the same', { timeout: 150_000 }, async () => {
  // Real time: a faster replay runs the fake's clock ahead of the host's, and
  // a new connection's samples would be placed before the last ones.
  const page = await livePage({ kind: 'polar-verity-sense', legs: ['left', 'right'], speed: 1 });
  await page.click('#start');
  // The left link drops for 1.5 s: the control point is set up again on reconnection.
  await page.waitForFunction(() => document.querySelectorAll('#strides tr[data-leg=left].valid').length >= 4, null, { timeout: 60_000 });
  await page.evaluate(() => window.__fakeDevices.drop('left', 1.5));
  await page.locator('.sensor[data-leg=left] [data-field=state]').filter({ hasText: 'reconnecting' }).waitFor();
  await page.locator('.sensor[data-leg=left] [data-field=state]').filter({ hasText: 'streaming' }).waitFor({ timeout: 10_000 });
  await waitForReplay(page);
  await page.waitForTimeout(1500);
  const stats = await page.textContent('.sensor[data-leg=left] [data-field=link]');
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const live = await rows(page);
  // The control-point answers went to the decoder: no frame lacked its factor.
  assert.match(stats, /0 bad frames/, `left link: ${stats}`);
  const answers = await page.evaluate(() => Number(sessionStorage.getItem('fake-control-left')));
  assert.equal(answers, 4 + 4 + 2, 'four answers on each connection, two to the stops');
  const { batch } = await batchOfExport(page);
  for (const leg of ['left', 'right']) {
    const valid = live.filter((row) => row.leg === leg && row.valid).length;
    console.log(`Polar ${leg}: ${valid} valid strides live at 52 Hz (20 simulated), speed ${await resultSpeed(page, leg)} m/s`);
    // The stored answers decode the export the same way: as many strides.
    assert.equal(batch.legs[leg].summary.stride_count, valid, `${leg}: export vs live`);
    // The left leg loses the strides around its gap, checked below.
    if (leg === 'right') assert.ok(valid >= 18, `${leg}: ${valid} valid strides live (20 simulated)`);
    const speed = await resultSpeed(page, leg);
    assert.ok(Math.abs(speed - 1.1) < 0.1, `${leg} speed ${speed} m/s (walk simulated at 1.1 m/s)`);
  }
  const gapRows = live.filter((row) => row.leg === 'left' && row.gap);
  assert.ok(gapRows.length >= 1 && gapRows.every((row) => !row.valid), 'the left strides over the gap are marked and rejected');
  // Decoding goes on after the new connection's set-up: the drop comes about
  // 11 s into the 30 s walk and costs some 1.8 s of it (back-off 0.25 + 0.5 + 1 s),
  // which leaves about 12 strides after the gap.
  const gapEnd = Math.max(...gapRows.map((row) => row.end_s));
  const after = live.filter((row) => row.leg === 'left' && row.valid && row.start_s >= gapEnd).length;
  console.log(`Polar left: ${after} valid strides after the gap`);
  assert.ok(after >= 6, `${after} valid left strides after the gap`);
  await page.close();
});

test('MicroStrain MIP on the left, Inertia-Link on the right, over serial ports: the published start commands are written, both legs analysed', { timeout: 120_000 }, async () => {
  const page = await livePage({ kinds: { left: 'microstrain-mip', right: 'inertia-link' }, legs: ['left', 'right'], speed: 4 });
  await page.click('#start');
  await waitForReplay(page);
  await page.waitForTimeout(1500);
  const written = await page.evaluate(() => window.__fakeDevices.written);
  assert.deepEqual(written.left, fixture('microstrain-mip', 'left').start_commands, 'MIP: idle, IMU format, enable stream, resume');
  assert.deepEqual(written.right, fixture('inertia-link', 'right').start_commands, 'Inertia-Link: continuous mode of C2');
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const stopped = await page.evaluate(() => window.__fakeDevices.written);
  assert.deepEqual(stopped.left.at(-1), [0x75, 0x65, 0x01, 0x02, 0x02, 0x02, 0xe1, 0xc7], 'MIP set to idle at the end');
  assert.deepEqual(stopped.right.at(-1), [0xfa, 0x75, 0xb4], 'Inertia-Link continuous mode stopped');
  const live = await rows(page);
  for (const leg of ['left', 'right']) {
    const valid = live.filter((row) => row.leg === leg && row.valid).length;
    assert.ok(valid >= 18, `${leg}: ${valid} valid strides live (20 simulated)`);
    const speed = await resultSpeed(page, leg);
    assert.ok(Math.abs(speed - 1.1) < 0.1, `${leg} speed ${speed} m/s (walk simulated at 1.1 m/s)`);
  }
  await page.close();
});

test('resume after a reload reconnects to the same Polar and Inertia-Link sensors without a chooser, and the session continues', { timeout: 180_000 }, async () => {
  const page = await livePage({ kinds: { left: 'polar-verity-sense', right: 'inertia-link' }, legs: ['left', 'right'], speed: 1 });
  const choosers = () => page.evaluate(() => Number(sessionStorage.getItem('fake-choosers')));
  assert.equal(await choosers(), 2);
  await page.click('#start');
  for (const leg of ['left', 'right']) await page.locator(`.sensor[data-leg=${leg}] [data-field=state]`).filter({ hasText: 'streaming' }).waitFor();
  await page.waitForTimeout(4000);
  await page.reload();
  const item = page.locator('#sessions li').first();
  await item.waitFor();
  await item.locator('[data-role=resume]').click();
  for (const leg of ['left', 'right']) await page.locator(`.sensor[data-leg=${leg}] [data-field=state]`).filter({ hasText: 'streaming' }).waitFor({ timeout: 15_000 });
  assert.equal(await choosers(), 2, 'no chooser opened to resume');
  assert.equal(await page.textContent('#start'), 'Continue recording');
  await waitForReplay(page);
  await page.waitForTimeout(1500);
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  // Every notification, serial chunk and control-point answer of both parts is stored.
  const counts = await page.evaluate(() => ['fake-delivered-left', 'fake-control-left', 'fake-delivered-right'].map((key) => Number(sessionStorage.getItem(key))));
  const stored = await endedSessionPackets(page);
  const polarPackets = counts[0] + counts[1];
  console.log(`resume: ${polarPackets} Polar packets (${counts[1]} control-point answers), ${counts[2]} Inertia-Link writes delivered; ${stored} packets stored`);
  // Serial writes arrive split in two reads, each stored as one packet.
  assert.equal(stored, polarPackets + 2 * counts[2]);
  assert.equal(counts[1], 10, 'four control-point answers on each of the two connections, two to the stops');
  const { csv, batch } = await batchOfExport(page);
  const times = readFileSync(csv, 'utf8').trim().split('\n').slice(1).map((line) => Number(line.split(',')[0]));
  assert.ok(times.every((t, i) => i === 0 || t > times[i - 1]), 'one increasing time axis across the reload');
  for (const leg of ['left', 'right']) assert.ok(batch.legs[leg].summary.stride_count >= 10, `${leg}: ${batch.legs[leg].summary.stride_count} strides after resuming`);
  await page.close();
});

test('throughput: bytes through the decoders and the streaming estimator in the worker', { timeout: 120_000 }, async () => {
  const page = await browser.context.newPage();
  await page.goto(`${server.origin}/live.html`);
  const legs = ['left', 'right'];
  const fixtures = Object.fromEntries(legs.map((leg) => [leg, fixture('open-binary', leg)]));
  const { samples, seconds, strides } = await page.evaluate(async (fixtures) => {
    const { LiveWorker } = await import('./pkg/live/client.js');
    const worker = new LiveWorker();
    // Batches of 0.02 s of walk: the streaming estimator re-analyses a leg's
    // window every 0.02 s of samples (StreamingOptions.update_interval_s), so
    // this costs what live capture does.
    const batches = [];
    for (const [leg, fixture] of Object.entries(fixtures)) {
      const capture = Uint8Array.from(atob(fixture.capture_base64), (c) => c.charCodeAt(0));
      let batch = null;
      for (let offset = 0, k = 0; offset + 2 <= capture.length; k++) {
        const length = capture[offset] | (capture[offset + 1] << 8);
        const arrival_s = 5 + k * fixture.packet_period_s;
        if (!batch || arrival_s - batch.arrivals[0] >= 0.02 - 1e-9) {
          batch = { leg, segment: 0, arrivals: [], lengths: [], chunks: [] };
          batches.push(batch);
        }
        batch.arrivals.push(arrival_s);
        batch.lengths.push(length);
        batch.chunks.push(capture.slice(offset + 2, offset + 2 + length));
        offset += 2 + length;
      }
    }
    const stored = batches.map((b) => {
      const bytes = new Uint8Array(b.lengths.reduce((sum, n) => sum + n, 0));
      b.chunks.reduce((offset, chunk) => (bytes.set(chunk, offset), offset + chunk.length), 0);
      return { leg: b.leg, segment: 0, arrival_s: Float64Array.from(b.arrivals), lengths: Uint16Array.from(b.lengths), bytes };
    });
    const replay = { batches: stored, kinds: { left: 'open-binary', right: 'open-binary' }, rates: { left: 100, right: 100 } };
    await worker.request({ op: 'bland-altman', estimates: [1, 2], references: [1, 2] }); // module compiled outside the timing
    const started = performance.now();
    const replayed = await worker.request({ op: 'start', options: {}, streaming: { mounting_after_s: 3 }, replay });
    const finished = await worker.request({ op: 'finish' });
    const strides = replayed.strides.length + finished.strides.length;
    const seconds = (performance.now() - started) / 1000;
    worker.terminate();
    return { samples: Object.values(fixtures).reduce((sum, f) => sum + f.samples, 0), seconds, strides };
  }, fixtures);
  const perSecond = samples / seconds;
  console.log(`live throughput: ${samples} samples (two legs) decoded and analysed in ${seconds.toFixed(2)} s: ${Math.round(perSecond)} samples/s, ${strides} strides`);
  assert.ok(strides >= 40, `${strides} strides out of the replay`);
  // Two sensors at 100 Hz send 200 samples/s; the worker must keep far ahead.
  assert.ok(perSecond > 2000, `${perSecond} samples/s`);
  await page.close();
});

test('10-metre walk test: stopwatch beside the IMU speed, Bland–Altman over trials from the core, the metronome cadence reported', { timeout: 180_000 }, async () => {
  for (const trial of [1, 2]) {
    const page = await livePage({ kind: 'open-binary', legs: ['left', 'right'], speed: 4 });
    await page.selectOption('#protocol', 'tenmwt');
    if (trial === 1) {
      await page.fill('#cadence', '110');
      await page.click('#metronome');
      assert.match(await page.textContent('#metronome'), /Stop metronome \(110 steps\/min\)/);
    }
    await page.click('#start');
    await page.click('#stopwatch');
    await page.waitForTimeout(1500 + 500 * trial);
    await page.click('#stopwatch');
    await waitForReplay(page);
    await page.click('#stop');
    await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
    await page.locator('#trials tbody tr').nth(trial - 1).waitFor();
    if (trial === 1) assert.match(await page.textContent('#cadence-report'), /Metronome at 110 steps\/min; cadence achieved: left \d+, right \d+ steps\/min/);
    if (trial === 2) {
      const table = await page.$$eval('#trials tbody tr', (trs) => trs.map((tr) => [...tr.children].map((td) => Number(td.textContent))));
      const differences = table.map((row) => row[2] - row[3]);
      const bias = (differences[0] + differences[1]) / 2;
      const text = await page.textContent('#agreement');
      const shown = Number(/mean (-?[\d.]+) m\/s/.exec(text)?.[1]);
      // The table shows two decimals of each speed; the core's bias uses them unrounded.
      assert.ok(Math.abs(shown - bias) < 0.011, `bias ${shown} shown, ${bias} from the table (${text})`);
      assert.match(text, /over 2 trials/);
    }
    await page.close();
  }
});
