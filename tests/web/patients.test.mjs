// Patients and visits (#10): the store's search, import validation and
// idempotent import, run in the browser against IndexedDB; then, in the
// pages, three simulated walks (0.6, 0.7 and 0.85 m/s, a week apart) filed
// under one patient give a trend whose last change the core calls clinically
// meaningful; the export restores every visit on a fresh browser profile;
// deleting the patient leaves no record of it in any IndexedDB database;
// a live session (fake sensors, tests/web/fixtures) is filed after Stop; a
// free-living recording keeps its summary and days, not its strides.

import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { expectAccessible, smallTouchTargets } from './accessibility.mjs';
import { ROOT, cli, scratchDir, startBrowser, startServer } from './harness.mjs';
import { installFakeDevices } from './fixtures/fake-devices.js';

const CODE = 'P-017';
const WALKS = [
  { speed: '0.6', seed: '31', date: '2026-03-02', notes: 'first session after discharge' },
  { speed: '0.7', seed: '32', date: '2026-03-09', notes: 'with a cane' },
  { speed: '0.85', seed: '33', date: '2026-03-16', notes: 'without the cane' },
];
const MEANINGFUL_VERDICTS = ['improved-category', 'improved-beyond-mcid'];

let server;
let browser;
let scratch;
/** Errors of any page, asserted empty at the end of each page test. */
const pageErrors = [];

before(async () => {
  scratch = scratchDir();
  for (const walk of WALKS) {
    walk.csv = join(scratch.dir, `walk-${walk.speed}.csv`);
    cli('simulate', '--speed', walk.speed, '--seed', walk.seed, '--out', walk.csv);
  }
  server = await startServer();
  // Service workers off: each test sees the files as they are on disk.
  browser = await startBrowser({ serviceWorkers: 'block' });
});

after(async () => {
  await browser?.close();
  server?.stop();
  scratch?.remove();
});

async function openPage(context, path) {
  const page = await context.newPage();
  page.on('pageerror', (error) => pageErrors.push(error.message));
  page.on('console', (message) => message.type() === 'error' && pageErrors.push(message.text()));
  page.on('dialog', (dialog) => dialog.accept());
  await page.goto(`${server.origin}/${path}`);
  return page;
}

/**
 * Run `body(store, module, clear, visit, arg)` in the page with the page's
 * PatientStore open (`module` is pkg/patients/store.js, `clear` deletes every
 * patient, `visit` makes a visit record); returns what it returns.
 */
async function inStore(page, body, arg) {
  // A string expression: the pages' CSP forbids `new Function` in them.
  return page.evaluate(`(async () => {
    const module = await import('/pkg/patients/store.js');
    const store = await module.PatientStore.open();
    const clear = async () => {
      for (const patient of await store.patients()) await store.deletePatient(patient.id);
    };
    const visit = (patient, date, notes = '') => ({ patient, date, test: '10mwt', notes, summary: { summary_version: 1, marker: date } });
    return (${body})(store, module, clear, visit, ${JSON.stringify(arg ?? null)});
  })()`);
}

test('search finds patients by code or notes, in any case, and a code is used once', async () => {
  const page = await openPage(browser.context, 'patients.html');
  await audit(page, 'patients page on load');
  const found = await inStore(page, async (store, module, clear, visit) => {
    await clear();
    const a = await store.createPatient({ code: 'A-1', notes: 'Left hemiparesis' });
    const b = await store.createPatient({ code: 'B-2' });
    await store.createPatient({ code: 'C-3' });
    await store.addVisit(visit(b.id, '2026-01-05', 'walks with a Cane'));
    const codes = async (query) => (await store.patients(query)).map((patient) => patient.code);
    let duplicate = '';
    await store.createPatient({ code: ' A-1 ' }).catch((error) => (duplicate = error.message));
    let empty = '';
    await store.createPatient({ code: '  ' }).catch((error) => (empty = error.message));
    return {
      all: await codes(''),
      byCode: await codes('a-1'),
      byPatientNotes: await codes('HEMIPARESIS'),
      byVisitNotes: await codes('cane'),
      none: await codes('zzz'),
      duplicate,
      empty,
      aId: a.id,
    };
  });
  assert.deepEqual(found.all, ['A-1', 'B-2', 'C-3']);
  assert.deepEqual(found.byCode, ['A-1']);
  assert.deepEqual(found.byPatientNotes, ['A-1']);
  assert.deepEqual(found.byVisitNotes, ['B-2']);
  assert.deepEqual(found.none, []);
  assert.match(found.duplicate, /already exists/);
  assert.match(found.empty, /Enter a patient code/);
  await page.close();
});

test('deleting a visit removes it and only it', async () => {
  const page = await openPage(browser.context, 'patients.html');
  const left = await inStore(page, async (store, module, clear, visit) => {
    await clear();
    const patient = await store.createPatient({ code: 'V-1' });
    const { visit: first } = await store.addVisit(visit(patient.id, '2026-01-05'));
    await store.addVisit(visit(patient.id, '2026-01-12'));
    await store.deleteVisit(first.id);
    const dates = (await store.visits(patient.id)).map((v) => v.date);
    await clear();
    return dates;
  });
  assert.deepEqual(left, ['2026-01-12']);
  await page.close();
});

test('a visit that cannot be stored is not filed, and the new patient filed with it is not created either', async () => {
  const page = await openPage(browser.context, 'patients.html');
  const outcome = await inStore(page, async (store, module, clear, visit) => {
    await clear();
    const unstorable = { ...visit(undefined, '2026-01-05'), result: { legs: {}, read: () => 1 } };
    const message = await store.addVisit(unstorable, { code: 'Q-1' }).then(
      () => 'filed',
      (error) => error.message,
    );
    return { message, patients: (await store.patients()).length };
  });
  assert.match(outcome.message, /could not be cloned/);
  assert.equal(outcome.patients, 0);
  await page.close();
});

test('a full disk is said in words, and nothing of the filing is kept', async () => {
  // A fresh profile whose quota is cut before the page first stores anything
  // (Chromium reads an origin's quota when its storage is first used).
  const fresh = await startBrowser({ serviceWorkers: 'block' });
  try {
    const page = await fresh.context.newPage();
    const cdp = await fresh.context.newCDPSession(page);
    await cdp.send('Storage.overrideQuotaForOrigin', { origin: server.origin, quotaSize: 2 * 1024 * 1024 });
    await page.goto(`${server.origin}/patients.html`);
    const outcome = await inStore(page, async (store, module, clear, visit) => {
      // Random bytes: IndexedDB compresses large values, a repeated letter would fit.
      const padding = new Uint8Array(8 * 1024 * 1024);
      for (let i = 0; i < padding.length; i += 65536) crypto.getRandomValues(padding.subarray(i, i + 65536));
      const big = { ...visit(undefined, '2026-01-05'), result: { legs: {}, padding } };
      const message = await store.addVisit(big, { code: 'FULL-1' }).then(
        () => 'filed',
        (error) => error.message,
      );
      return { message, patients: (await store.patients()).length };
    });
    assert.match(outcome.message, /no room left for the patients’ records: nothing was saved/);
    assert.equal(outcome.patients, 0);
  } finally {
    await fresh.close();
  }
});

test('a bad import file is refused with a message naming the problem, and nothing of it is written', async () => {
  const page = await openPage(browser.context, 'patients.html');
  const outcome = await inStore(page, async (store, module, clear) => {
    await clear();
    const good = { id: 'p-good', code: 'GOOD', visits: [{ id: 'v1', date: '2026-02-01', test: '10mwt', summary: { summary_version: 1 } }] };
    const bad = {
      id: 'p-bad',
      code: 'BAD',
      visits: [
        { id: 'v2', date: '2026-02-30', test: '10mwt', summary: { summary_version: 1 } },
        { id: 'v3', date: '2026-02-03', test: 'sprint', summary: { summary_version: 1 } },
        { id: 'v4', date: '2026-02-04', test: 'treadmill', summary: { speed_mps: 1 } },
      ],
    };
    const file = (fields) => JSON.stringify({ format: module.EXPORT_FORMAT, version: 1, ...fields });
    const cases = {
      notJson: '{"format": "shankgait-patients", ',
      otherFormat: JSON.stringify({ format: 'something-else', version: 1, patients: [] }),
      futureVersion: file({ version: module.EXPORT_VERSION + 1, patients: [] }),
      noList: file({}),
      badVisits: file({ patients: [good, bad] }),
      repeatedVisit: file({ patients: [good, { ...good, id: 'p-again', code: 'AGAIN' }] }),
    };
    const messages = {};
    for (const [name, text] of Object.entries(cases)) {
      messages[name] = await store.importPatients(text).then(
        () => 'imported',
        (error) => error.message,
      );
    }
    return { messages, left: (await store.patients()).length };
  });
  const { messages } = outcome;
  assert.match(messages.notJson, /not valid JSON/);
  assert.match(messages.otherFormat, /not a shankgait patients file/);
  assert.match(messages.futureVersion, /version 2.*Update the app/);
  assert.match(messages.noList, /no "patients" list/);
  assert.match(messages.badVisits, /nothing was changed/);
  assert.match(messages.badVisits, /patients\[1\]\.visits\[0\]\.date must be a date written YYYY-MM-DD \(found "2026-02-30"\)/);
  assert.match(messages.badVisits, /patients\[1\]\.visits\[1\]\.test must be one of 10mwt, free-walk, treadmill, free-living \(found "sprint"\)/);
  assert.match(messages.badVisits, /patients\[1\]\.visits\[2\]\.summary is not a shankgait visit summary/);
  assert.match(messages.repeatedVisit, /visit id "v1" appears more than once/);
  // The valid first patient of the bad file was not written either.
  assert.equal(outcome.left, 0);
  await page.close();
});

test('importing the same export twice adds its visits once; a patient already here by code gains only what it lacks', async () => {
  const page = await openPage(browser.context, 'patients.html');
  const outcome = await inStore(page, async (store, module, clear, visit) => {
    await clear();
    const patient = await store.createPatient({ code: 'D-4', notes: 'right hemiparesis' });
    await store.addVisit(visit(patient.id, '2026-01-05'));
    await store.addVisit(visit(patient.id, '2026-01-12'));
    const text = JSON.stringify(await store.exportPatients([patient.id]));
    const again = await store.importPatients(text);
    await store.deletePatient(patient.id);
    const first = await store.importPatients(text);
    const second = await store.importPatients(text);
    const [restored] = await store.patients();
    // The same code under another id (filed on another tablet): merged.
    const other = JSON.parse(text);
    other.patients[0].id = 'from-another-tablet';
    other.patients[0].visits.push({ id: 'v-new', date: '2026-01-19', test: 'treadmill', summary: { summary_version: 1 } });
    const merged = await store.importPatients(JSON.stringify(other));
    return {
      again,
      first,
      second,
      merged,
      patients: (await store.patients()).length,
      visits: (await store.visits(restored.id)).map((v) => v.date),
      notes: restored.notes,
      sameId: restored.id === patient.id,
    };
  });
  assert.deepEqual(outcome.again, { patients: 1, visitsAdded: 0, visitsPresent: 2 });
  assert.deepEqual(outcome.first, { patients: 1, visitsAdded: 2, visitsPresent: 0 });
  assert.deepEqual(outcome.second, { patients: 1, visitsAdded: 0, visitsPresent: 2 });
  assert.deepEqual(outcome.merged, { patients: 1, visitsAdded: 1, visitsPresent: 2 });
  assert.equal(outcome.patients, 1);
  assert.deepEqual(outcome.visits, ['2026-01-05', '2026-01-12', '2026-01-19']);
  assert.equal(outcome.notes, 'right hemiparesis');
  assert.ok(outcome.sameId);
  await page.close();
});

/** Press "File visit"; resolves with the panel's answer ("Filed under …" or "Not filed: …"). */
async function fileVisit(panel) {
  await panel.locator('[data-role=file-visit]').click();
  const status = panel.locator('[data-role=filing-status]').filter({ hasText: /^(Filed|Not filed)/ });
  await status.waitFor();
  return status.textContent();
}

/** Analyse a file in the page and file its result under the patient. */
/**
 * The WCAG 2.1 AA audit of `page`. axe itself sets inline styles while it
 * measures, which the pages' CSP reports: those reports are the tool's, not
 * page errors.
 */
async function audit(page, label) {
  const before = pageErrors.length;
  await expectAccessible(page, label);
  const during = pageErrors.splice(before);
  pageErrors.push(...during.filter((message) => !message.includes("violates the following Content Security Policy directive 'style-src")));
}

async function analyseAndFile(page, walk, { newPatient }) {
  await page.locator('shank-gait-analyzer input[type=file]').setInputFiles(walk.csv);
  await page.locator('shank-gait-analyzer [data-role=analyze]:not([disabled])').click();
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor();
  const panel = page.locator('#filing');
  await panel.locator('[data-role=file-visit]:not([disabled])').waitFor();
  if (newPatient) {
    // The file page with its results and the filing panel: audited and touch-sized.
    await audit(page, 'file page with the filing panel');
    assert.deepEqual((await smallTouchTargets(page)).small, [], 'controls under 44 px');
  }
  if (newPatient) {
    await panel.getByLabel('Patient', { exact: true }).selectOption({ label: 'New patient…' });
    await panel.getByLabel('New patient code (a pseudonym, no name)').fill(CODE);
  } else {
    await panel.getByLabel('Patient', { exact: true }).selectOption({ label: CODE });
  }
  await panel.getByLabel('Visit date').fill(walk.date);
  await panel.getByLabel('Test').selectOption('10mwt');
  await panel.getByLabel('Notes').fill(walk.notes);
  assert.match(await fileVisit(panel), new RegExp(`^Filed under ${CODE} \\(${walk.date}\\)`));
}

/** The open patient's visits as the store holds them. */
const storedVisits = (page) =>
  inStore(page, async (store) => {
    const [patient] = await store.patients('P-017');
    return { patient, visits: await store.visits(patient.id) };
  });

let exported;

test('three walks a week apart filed under one patient: the trend shows each, and the last change is clinically meaningful', async () => {
  const page = await openPage(browser.context, 'index.html');
  await inStore(page, async (store, module, clear) => clear());
  for (const [i, walk] of WALKS.entries()) await analyseAndFile(page, walk, { newPatient: i === 0 });

  // The patients page's main-thread tasks, from its first script on.
  await page.addInitScript(() => {
    window.__longTasks = [];
    new PerformanceObserver((list) => window.__longTasks.push(...list.getEntries().map((entry) => entry.duration))).observe({ type: 'longtask' });
  });
  await page.locator('#filing a', { hasText: 'See the patient’s visits' }).click();
  await page.locator('#patient-card:not([hidden]) [data-comparison=since-previous]').waitFor();
  await page.locator('.trend canvas').last().waitFor();
  const longTasks = await page.evaluate(() => window.__longTasks);
  console.log(`patients page long tasks: ${JSON.stringify(longTasks)}`);
  assert.deepEqual(longTasks, [], 'no main-thread task over 50 ms while the patient and a dozen trend charts are drawn');
  assert.equal(await page.locator('[data-field=code]').textContent(), CODE);
  assert.deepEqual(await page.locator('#visits tbody td:first-child').allTextContents(), WALKS.map((walk) => walk.date));

  const sincePrevious = page.locator('[data-comparison=since-previous]');
  const verdict = await sincePrevious.getAttribute('data-verdict');
  assert.ok(MEANINGFUL_VERDICTS.includes(verdict), `verdict since the previous visit: ${verdict}`);
  assert.equal(await sincePrevious.getAttribute('data-clinically-meaningful'), 'true');
  assert.match(await sincePrevious.locator('[data-field=clinically-meaningful]').textContent(), /^Clinically meaningful/);
  assert.ok((await sincePrevious.locator('[data-field=speed-words]').textContent()).length > 0);
  assert.ok(MEANINGFUL_VERDICTS.includes(await page.locator('[data-comparison=since-first]').getAttribute('data-verdict')));

  // Every source cited (by the verdicts and the thresholds) is listed with its citation.
  assert.ok((await sincePrevious.locator('a[data-source]').count()) > 0);
  assert.match(await page.locator('[data-field=thresholds]').textContent(), /beyond 0\.\d+ m\/s \(MCID\)/);
  const cited = await page.locator('#changes a[data-source], #thresholds a[data-source]').evaluateAll((links) => links.map((link) => link.dataset.source));
  assert.ok(cited.length >= 4, cited.join(', '));
  for (const key of cited) assert.ok((await page.locator(`#sources [data-source="${key}"]`).textContent()).length > 10, key);

  // The trend: a chart and a value per visit, for speed, stride length and cadence at least.
  const { visits } = await storedVisits(page);
  const metrics = await page.locator('.trend').evaluateAll((figures) => figures.map((figure) => figure.dataset.metric));
  assert.ok(metrics.includes('speed_both'), metrics.join(', '));
  assert.ok(metrics.length >= 3, metrics.join(', '));
  await page.locator('.trend[data-metric=speed_both] canvas').waitFor();
  const speeds = await page
    .locator('.trend[data-metric=speed_both] .trend-values tbody tr')
    .evaluateAll((rows) => rows.map((row) => ({ visit: row.dataset.visit, value: Number(row.dataset.value), sd: Number(row.dataset.sd) })));
  assert.deepEqual(speeds.map((point) => point.visit), visits.map((visit) => visit.id));
  WALKS.forEach((walk, i) => assert.ok(Math.abs(speeds[i].value - Number(walk.speed)) < 0.1, `visit ${i + 1}: ${speeds[i].value} m/s`));
  assert.ok(speeds.every((point) => point.sd > 0));

  // A shared clinic tablet: the patient's page with its trend passes the
  // WCAG 2.1 AA audit and every control is touch-sized.
  await audit(page, 'patient page with visits, changes and trends');
  assert.deepEqual((await smallTouchTargets(page)).small, [], 'controls under 44 px');
  // How it looks on a clinic tablet, held upright.
  await page.setViewportSize({ width: 820, height: 1180 });
  assert.deepEqual((await smallTouchTargets(page)).small, [], 'controls under 44 px on a tablet');
  await page.locator('#patient-card').scrollIntoViewIfNeeded();
  await page.evaluate(() => document.getElementById('patient-card').scrollIntoView());
  writeFileSync(join(ROOT, 'docs/screenshots/tablet-portrait-patient.png'), await page.screenshot());
  await page.setViewportSize({ width: 1280, height: 900 });

  // The printed report keeps the patient, the changes and the trend, not the list and buttons.
  await page.emulateMedia({ media: 'print' });
  assert.equal(await page.locator('#list-card').isVisible(), false);
  assert.equal(await page.locator('#print').isVisible(), false);
  assert.ok(await sincePrevious.isVisible());
  assert.ok(await page.locator('.trend[data-metric=speed_both] canvas').isVisible());
  await page.emulateMedia({ media: 'screen' });

  // A trial-length walk keeps its whole result beside the summary.
  assert.ok(visits.every((visit) => visit.summary && visit.result?.legs?.left && !visit.days));

  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#export-patient').click()]);
  exported = { path: await download.path(), visits };
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('the export restores the patient with every visit on a fresh browser profile', async () => {
  assert.ok(exported, 'needs the export of the previous test');
  const fresh = await startBrowser({ serviceWorkers: 'block' });
  try {
    const page = await openPage(fresh.context, 'patients.html');
    await page.locator('#import').setInputFiles(exported.path);
    await page.locator('#import-status', { hasText: '3 visits added, 0 already here' }).waitFor();
    const { patient, visits } = await storedVisits(page);
    assert.equal(patient.code, CODE);
    assert.equal(visits.length, exported.visits.length);
    exported.visits.forEach((visit, i) => {
      for (const field of Object.keys(visit)) assert.deepEqual(visits[i][field], visit[field], `visit ${i + 1}, ${field}`);
      assert.deepEqual(Object.keys(visits[i]).sort(), Object.keys(visit).sort());
    });
    // The same file again: nothing added.
    await page.locator('#import').setInputFiles(exported.path);
    await page.locator('#import-status', { hasText: '0 visits added, 3 already here' }).waitFor();
    assert.equal((await storedVisits(page)).visits.length, 3);
    // A file that is not an export: its message, and the patient still there.
    await page.locator('#import').setInputFiles({ name: 'notes.json', mimeType: 'application/json', buffer: Buffer.from('[1, 2]') });
    await page.locator('#import-status.error', { hasText: 'not a shankgait patients file' }).waitFor();
    await page.locator('#patient-list li', { hasText: CODE }).waitFor();
    assert.deepEqual(pageErrors, []);
  } finally {
    await fresh.close();
  }
});

test('deleting the patient leaves no record of it in any IndexedDB database', async () => {
  const page = await openPage(browser.context, 'patients.html');
  const { patient, visits } = await storedVisits(page);
  await page.locator('#patient-list a', { hasText: CODE }).click();
  await page.locator('#patient-card:not([hidden])').waitFor();
  await page.locator('#delete-patient').click();
  await page.locator('#patient-card[hidden]').waitFor({ state: 'attached' });
  await page.locator('#list-empty:not([hidden])').waitFor();
  // Every record of every object store of every database, as text.
  const everything = await page.evaluate(async () => {
    const dump = [];
    for (const { name, version } of await indexedDB.databases()) {
      const db = await new Promise((resolve, reject) => {
        const request = indexedDB.open(name, version);
        request.onsuccess = () => resolve(request.result);
        request.onerror = () => reject(request.error);
      });
      for (const storeName of db.objectStoreNames) {
        const records = await new Promise((resolve, reject) => {
          const request = db.transaction(storeName).objectStore(storeName).getAll();
          request.onsuccess = () => resolve(request.result);
          request.onerror = () => reject(request.error);
        });
        dump.push({ name, storeName, records: JSON.stringify(records) });
      }
      db.close();
    }
    return dump;
  });
  assert.ok(everything.some((entry) => entry.name === 'shankgait-patients'), 'the patients database was enumerated');
  for (const { name, storeName, records } of everything) {
    for (const trace of [patient.id, CODE, ...visits.map((visit) => visit.id), ...WALKS.map((walk) => walk.notes)]) {
      assert.ok(!records.includes(trace), `${name}/${storeName} still holds ${trace}`);
    }
  }
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('a live 10-metre walk is filed after Stop as a 10MWT visit with its whole result', { timeout: 180_000 }, async () => {
  const page = await browser.context.newPage();
  page.on('pageerror', (error) => pageErrors.push(error.message));
  const fixtures = Object.fromEntries(
    ['left', 'right'].map((leg) => [leg, JSON.parse(readFileSync(join(ROOT, `tests/web/fixtures/live-open-binary-${leg}.json`), 'utf8'))]),
  );
  await page.addInitScript(installFakeDevices, { fixtures, speed: 4, remember: true });
  await page.goto(`${server.origin}/live.html`);
  await inStore(page, async (store, module, clear) => clear());
  for (const leg of ['left', 'right']) {
    await page.selectOption('#transport', fixtures[leg].transport);
    await page.selectOption('#kind', 'open-binary');
    await page.click(`.sensor[data-leg="${leg}"] .pick`);
    await page.locator(`.sensor[data-leg="${leg}"] [data-field=state]`).filter({ hasText: 'chosen' }).waitFor();
  }
  await page.selectOption('#protocol', 'tenmwt');
  assert.ok(await page.locator('#filing').isHidden(), 'no filing before a result');
  await page.click('#start');
  await page.waitForFunction(() => window.__fakeDevices.finished(), null, { timeout: 120_000, polling: 250 });
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const panel = page.locator('#filing');
  await panel.locator('[data-role=file-visit]:not([disabled])').waitFor();
  assert.equal(await panel.getByLabel('Test').inputValue(), '10mwt');
  await panel.getByLabel('New patient code (a pseudonym, no name)').fill('L-1');
  assert.match(await fileVisit(panel), /^Filed under L-1/);
  const { visits } = await inStore(page, async (store) => {
    const [patient] = await store.patients('L-1');
    return { visits: await store.visits(patient.id) };
  });
  assert.equal(visits.length, 1);
  assert.equal(visits[0].test, '10mwt');
  assert.ok(visits[0].summary && visits[0].result.legs.left.strides.length > 0);
  await inStore(page, async (store, module, clear) => clear());
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('an hour of free living is filed with its summary and per-day outcomes only, not its strides', { timeout: 120_000 }, async () => {
  const csv = join(scratch.dir, 'free-living.csv');
  cli('simulate', '--free-living', '--hours', '1', '--rate', '50', '--seed', '34', '--out', csv);
  const page = await openPage(browser.context, 'index.html');
  await inStore(page, async (store, module, clear) => clear());
  await page.locator('shank-gait-analyzer input[type=file]').setInputFiles(csv);
  await page.locator('shank-gait-analyzer [data-role=analyze]:not([disabled])').click();
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  const panel = page.locator('#filing');
  await panel.locator('[data-role=file-visit]:not([disabled])').waitFor();
  await panel.getByLabel('New patient code (a pseudonym, no name)').fill('F-1');
  await panel.getByLabel('Test').selectOption('free-living');
  assert.match(await fileVisit(panel), /^Filed under F-1/);
  const [visit] = await inStore(page, async (store) => store.visits((await store.patients('F-1'))[0].id));
  const shown = await page.evaluate(() => document.querySelector('shank-gait-analyzer').result);
  assert.equal(visit.test, 'free-living');
  assert.equal(visit.result, undefined);
  assert.ok(visit.summary.speed_mps.n > 0);
  for (const leg of ['left', 'right']) {
    assert.ok(shown.legs[leg].real_world.per_day.length > 0);
    assert.deepEqual(visit.days[leg], shown.legs[leg].real_world.per_day, leg);
  }
  await inStore(page, async (store, module, clear) => clear());
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('the patients page and the filing panel are in the offline cache and the package', () => {
  const sw = readFileSync(join(ROOT, 'www/sw.js'), 'utf8');
  for (const file of ['patients.html', 'patients.js', 'patients.css', 'filing.js', 'pkg/patients/store.js']) {
    assert.ok(sw.includes(`'${file}'`), file);
  }
  const { files } = JSON.parse(readFileSync(join(ROOT, 'pkg/package.json'), 'utf8'));
  assert.ok(files.includes('patients/'));
});
