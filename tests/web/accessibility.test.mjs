// Accessibility of both pages, in the system Chromium: an axe-core audit
// (WCAG 2.1 AA, tests/web/accessibility.mjs) of each view a user meets, the
// size of every control at tablet viewports (WCAG 2.5.5, 44 × 44 CSS px), and
// the tablet screenshots in docs/screenshots/ (portrait and landscape).
// The file page's results come from the real core (the example walk); the
// free-living view from the fixed three-day result of the UI tests
// (fixtures/fake-worker.js); the live page runs fake sensors
// (fixtures/fake-devices.js).

import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { expectAccessible, smallTouchTargets } from './accessibility.mjs';
import { ROOT, startBrowser, startServer } from './harness.mjs';
import { installFakeDevices } from './fixtures/fake-devices.js';

const FIXTURES = join(ROOT, 'tests/web/fixtures');
const fixture = (kind, leg) => JSON.parse(readFileSync(join(FIXTURES, `live-${kind}-${leg}.json`), 'utf8'));
const SCREENSHOTS = join(ROOT, 'docs/screenshots');
/** A 10th-generation iPad in CSS px, the clinic tablet. */
const TABLET = { portrait: { width: 820, height: 1180 }, landscape: { width: 1180, height: 820 } };

let server;
let browser;

before(async () => {
  server = await startServer();
  // Service workers blocked: the test doubles are `page.route`s.
  browser = await startBrowser({ serviceWorkers: 'block' });
});

after(async () => {
  await browser?.close();
  server?.stop();
});

const analyzer = (page, selector) => page.locator(`shank-gait-analyzer ${selector}`);

async function newPage(viewport) {
  const page = await browser.context.newPage();
  if (viewport) await page.setViewportSize(viewport);
  page.on('pageerror', (error) => console.log(`page error: ${error.message}`));
  return page;
}

/** The file page with the example walk analysed by the real core. */
async function filePageWithResults(viewport) {
  const page = await newPage(viewport);
  await page.goto(`${server.origin}/index.html`);
  await analyzer(page, '[data-role=example]').click();
  await analyzer(page, '[data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  await analyzer(page, '[data-chart=omega-left] canvas').waitFor();
  return page;
}

/** The live page with fake open-protocol sensors on both legs, chosen. */
async function livePage(viewport, speed = 4) {
  const page = await newPage(viewport);
  const fixtures = { left: fixture('open-binary', 'left'), right: fixture('open-binary', 'right') };
  await page.addInitScript(installFakeDevices, { fixtures, speed, remember: true });
  await page.goto(`${server.origin}/live.html`);
  for (const leg of ['left', 'right']) {
    await page.selectOption('#transport', fixtures[leg].transport);
    await page.selectOption('#kind', 'open-binary');
    await page.click(`.sensor[data-leg="${leg}"] .pick`);
    await page.locator(`.sensor[data-leg="${leg}"] [data-field=state]`).filter({ hasText: 'chosen' }).waitFor();
  }
  return page;
}

test('axe WCAG 2.1 AA: the file page on load, with a trial’s results, and with the free-living view', async () => {
  const page = await newPage();
  await page.goto(`${server.origin}/index.html`);
  await analyzer(page, '[data-role=example]:not([hidden])').waitFor();
  assert.equal(await page.evaluate(() => document.querySelector('shank-gait-analyzer').shadowRoot?.mode), 'open', 'axe sees into an open shadow root');
  await expectAccessible(page, 'file page on load');
  await page.close();

  const results = await filePageWithResults();
  await expectAccessible(results, 'file page with results');
  await results.close();

  // The free-living view, from the fixed multi-day result (fake worker).
  const freeLiving = await newPage();
  await freeLiving.route('**/pkg/worker.js', (route) =>
    route.fulfill({ contentType: 'text/javascript', body: readFileSync(join(FIXTURES, 'fake-worker.js')) }),
  );
  await freeLiving.route('**/pkg/result.json', (route) => route.fulfill({ path: join(FIXTURES, 'result.json') }));
  await freeLiving.route('**/pkg/free-living-result.json', (route) => route.fulfill({ path: join(FIXTURES, 'free-living-result.json') }));
  await freeLiving.goto(`${server.origin}/index.html`);
  const named = join(tmpdir(), 'free-living-week.csv');
  writeFileSync(named, 'time_s\n');
  await analyzer(freeLiving, 'input[type=file]').setInputFiles(named);
  await analyzer(freeLiving, '[data-role=analyze]:not([disabled])').click();
  await analyzer(freeLiving, '[data-role=free-living]:not([hidden]) table.days').first().waitFor();
  await analyzer(freeLiving, '[data-chart=bouts-timeline] canvas').waitFor();
  await expectAccessible(freeLiving, 'file page, free-living view');
  await freeLiving.close();
});

test('axe WCAG 2.1 AA: the live page on load, recording with fake sensors, and with the walk’s results', { timeout: 120_000 }, async () => {
  const empty = await newPage();
  await empty.goto(`${server.origin}/live.html`);
  await empty.locator('#kind option').first().waitFor({ state: 'attached' });
  await expectAccessible(empty, 'live page on load');
  await empty.close();

  const page = await livePage();
  await page.click('.sensor[data-leg=left] .rename');
  await expectAccessible(page, 'live page, sensors chosen, one being renamed');
  await page.keyboard.press('Escape');
  await page.click('#start');
  await page.waitForFunction(() => document.querySelectorAll('#strides tr.valid').length >= 4, null, { timeout: 60_000 });
  await expectAccessible(page, 'live page while recording');
  await page.waitForFunction(() => window.__fakeDevices.finished(), null, { timeout: 60_000, polling: 250 });
  await page.click('#stop');
  await page.locator('shank-gait-analyzer [data-role=results]:not([hidden])').waitFor({ timeout: 60_000 });
  await page.locator('#sessions li [data-role=export]').first().waitFor();
  await expectAccessible(page, 'live page with the walk’s results');
  await page.close();
});

/** Write a full-page screenshot into docs/screenshots/. */
async function screenshot(page, name) {
  mkdirSync(SCREENSHOTS, { recursive: true });
  await page.evaluate(() => window.scrollTo(0, 0));
  writeFileSync(join(SCREENSHOTS, name), await page.screenshot({ fullPage: true }));
}

/** Assert no control of `page` is under 44 × 44 CSS px; print the smallest. */
async function expectTouchSized(page, label) {
  const { small, smallest, measured } = await smallTouchTargets(page);
  console.log(`touch targets · ${label}: ${measured} controls, the smallest visible ${smallest.width} × ${smallest.height} px (${smallest.what})`);
  assert.deepEqual(small, [], `${label}: controls under 44 × 44 CSS px:\n${small.map((s) => `${s.what} ${s.width} × ${s.height}`).join("\n")}`);
  // No control or text off the side of the screen.
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  assert.ok(overflow <= 0, `${label}: the page is ${overflow} px wider than the screen`);
}

for (const [orientation, viewport] of Object.entries(TABLET)) {
  test(`tablet ${orientation} (${viewport.width} × ${viewport.height}): every control at least 44 × 44 CSS px on the file page with results and the live page; screenshots`, { timeout: 120_000 }, async () => {
    const results = await filePageWithResults(viewport);
    await expectTouchSized(results, `file page with results, ${orientation}`);
    await screenshot(results, `tablet-${orientation}-results.png`);
    await results.close();

    const live = await livePage(viewport, 2);
    await live.click('#start');
    await live.waitForFunction(() => document.querySelectorAll('#strides tr.valid').length >= 6, null, { timeout: 60_000 });
    await expectTouchSized(live, `live page while recording, ${orientation}`);
    await screenshot(live, `tablet-${orientation}-live.png`);
    await live.close();
  });
}
