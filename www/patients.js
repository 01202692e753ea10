// The patients page: the patients kept on this device (search, create,
// delete, export and import: pkg/patients/store.js) and one patient's
// visits with their change over time. The trend, the changes since the
// previous and the first visit and their verdicts, in words, are the core's
// (`ShankGait.compareVisits`); this file only shows them, plots the trend
// (pkg/charts.js `trendChart`) and prints the report (patients.css @media print).
// The open patient is the page's hash (`patients.html#<id>`), so the filing
// panel can link to it.

import { ShankGait } from './pkg/index.js';
import { trendChart } from './pkg/charts.js';
import { download, element } from './pkg/dom.js';
import { PatientStore, POPULATIONS, VISIT_TESTS } from './pkg/patients/store.js';
import { formatNumber } from './pkg/report.js';
import { today } from './filing.js';

const $ = (selector) => document.querySelector(selector);
const storeReady = PatientStore.open();
const gait = new ShankGait();
/** The charts on screen, destroyed before the next patient is drawn. */
let charts = [];

/** Decimals a trend value is shown with, by unit. */
const DECIMALS_BY_UNIT = { 'm/s': 2, m: 2, 'steps/min': 0, s: 2, '%': 1 };
const decimalsFor = (unit) => DECIMALS_BY_UNIT[unit] ?? 2;

function showError(message) {
  $('#error').textContent = message;
  $('#error').hidden = !message;
}

/** Run an action of the page; a failure is shown, never left unhandled. */
const guarded = (action) => (...args) => action(...args).catch((error) => showError(error.message));

const openPatientId = () => decodeURIComponent(window.location.hash.slice(1));

/** Counts the list's redraws, so that a slow one never overwrites a newer search's. */
let listDraw = 0;

async function showList() {
  const draw = ++listDraw;
  const store = await storeReady;
  const patients = await store.patients($('#search').value);
  const items = await Promise.all(
    patients.map(async (patient) => {
      const visits = await store.visits(patient.id);
      const item = element('li', { 'data-patient': patient.id });
      const link = element('a', { href: `#${encodeURIComponent(patient.id)}` }, patient.code);
      if (patient.id === openPatientId()) link.setAttribute('aria-current', 'page');
      const last = visits.at(-1)?.date;
      const details = `${visits.length} visit${visits.length === 1 ? '' : 's'}${last ? `, last ${last}` : ''}${patient.notes ? ` · ${patient.notes}` : ''}`;
      item.append(link, element('span', {}, details));
      return item;
    }),
  );
  if (draw !== listDraw) return;
  $('#patient-list').replaceChildren(...items);
  $('#list-empty').hidden = items.length > 0;
}

/** A citation marker linking to the source in the list at the foot of the report. */
function citations(keys, sources) {
  const span = element('span', { class: 'cite' });
  for (const key of keys) {
    const number = sources.findIndex((source) => source.key === key) + 1;
    span.append(element('a', { href: `#source-${key}`, 'data-source': key }, `[${number || key}]`));
  }
  return span;
}

/** One comparison of the core (since the previous or the first visit of the same test), in its own words. */
function comparisonView(role, title, comparison, sources) {
  const { speed } = comparison;
  const article = element('article', { class: 'comparison', 'data-comparison': role });
  article.append(element('h4', {}, `${title} (${VISIT_TESTS[comparison.test] ?? comparison.test}): ${comparison.from_date} → ${comparison.to_date}`));
  if (speed) {
    article.classList.toggle('meaningful', speed.clinically_meaningful);
    Object.assign(article.dataset, { verdict: speed.verdict, clinicallyMeaningful: String(speed.clinically_meaningful) });
    const meaning = element(
      'p',
      { 'data-field': 'clinically-meaningful' },
      speed.clinically_meaningful ? 'Clinically meaningful change in walking speed.' : 'Not a clinically meaningful change in walking speed.',
    );
    meaning.append(' ', citations(speed.sources, sources));
    article.append(element('p', { class: 'verdict', 'data-field': 'speed-words' }, speed.words), meaning);
  } else {
    article.append(element('p', { class: 'verdict' }, 'Walking speed is missing from one of the two visits.'));
  }
  const metrics = element('ul', { class: 'metrics' });
  for (const metric of comparison.metrics) {
    const item = element('li', { 'data-metric': metric.metric }, metric.words);
    if (typeof metric.detectable === 'boolean') item.dataset.detectable = String(metric.detectable);
    metrics.append(item);
  }
  article.append(metrics);
  return article;
}

/** The core's thresholds of change in walking speed, each with its source. */
function thresholdsView({ mcid_mps, mcid_source, mdc_bands, mdc_source, category_source }, sources) {
  const paragraph = element('p', { 'data-field': 'thresholds' });
  let lower = null;
  const bands = mdc_bands.map(({ below_mps, mdc_mps }) => {
    let range = `at ${formatNumber(lower, 1)}–${formatNumber(below_mps, 1)} m/s`;
    if (lower == null) range = `below ${formatNumber(below_mps, 1)} m/s`;
    if (below_mps == null) range = lower == null ? 'at any speed' : `above ${formatNumber(lower, 1)} m/s`;
    lower = below_mps;
    return `${formatNumber(mdc_mps, 2)} m/s ${range}`;
  });
  paragraph.append(
    `Walking speed: a change is clinically meaningful beyond ${formatNumber(mcid_mps, 2)} m/s (MCID)`,
    citations([mcid_source], sources),
    `, or when it moves the person to another ambulation category`,
    citations([category_source], sources),
    `; it is detectable beyond the MDC for the earlier speed: ${bands.join(', ')}`,
    citations([mdc_source], sources),
    '.',
  );
  return paragraph;
}

/** One trend series: its chart and the numbers plotted, as a table. */
function trendView(series) {
  const figure = element('figure', { class: 'trend', 'data-metric': series.metric });
  const caption = element('figcaption', {}, series.unit ? `${series.label} (${series.unit})` : series.label);
  const plot = element('div', { class: 'plot' });
  const table = element('table', { class: 'trend-values' });
  const decimals = decimalsFor(series.unit);
  table.append(element('thead'));
  table.tHead.append(element('tr'));
  table.tHead.rows[0].append(element('th', {}, 'Visit'), element('th', {}, 'Test'), element('th', {}, 'Mean'), element('th', {}, 'SD'));
  const body = element('tbody');
  for (const point of series.points) {
    const row = element('tr', { 'data-visit': point.visit_id, 'data-value': point.value ?? '', 'data-sd': point.sd ?? '' });
    row.append(
      element('td', {}, point.date),
      element('td', {}, VISIT_TESTS[point.test] ?? point.test),
      element('td', {}, formatNumber(point.value, decimals)),
      element('td', {}, formatNumber(point.sd, decimals)),
    );
    body.append(row);
  }
  table.append(body);
  figure.append(caption, plot, table);
  return { figure, draw: () => trendChart(plot, series) };
}

function visitRow(visit, onDelete) {
  const row = element('tr', { 'data-visit': visit.id });
  const remove = element('button', { type: 'button', 'data-role': 'delete-visit' }, 'Delete visit');
  remove.addEventListener('click', guarded(() => onDelete(visit)));
  const removeCell = element('td', { class: 'no-print' });
  removeCell.append(remove);
  row.append(element('td', {}, visit.date), element('td', {}, VISIT_TESTS[visit.test]), element('td', {}, visit.notes), removeCell);
  return row;
}

/** Counts the patient view's redraws, so that only the newest one draws charts. */
let patientDraw = 0;

async function showPatient() {
  const draw = ++patientDraw;
  const id = openPatientId();
  const card = $('#patient-card');
  for (const chart of charts) chart.destroy();
  charts = [];
  const store = await storeReady;
  const patient = id ? await store.patient(id) : null;
  card.hidden = !patient;
  if (!patient) return;
  card.dataset.patient = patient.id;
  $('[data-field=code]').textContent = patient.code;
  $('[data-field=population]').textContent = `Thresholds: ${POPULATIONS[patient.population]}.`;
  $('#patient-notes').value = patient.notes;
  $('[data-field=notes-printed]').textContent = patient.notes;
  const visits = await store.visits(patient.id);
  const deleteVisit = async (visit) => {
    if (!confirm(`Delete the visit of ${visit.date} from this device?`)) return;
    await store.deleteVisit(visit.id);
    await refresh();
  };
  $('#visits tbody').replaceChildren(...visits.map((visit) => visitRow(visit, deleteVisit)));
  $('#visits-empty').hidden = visits.length > 0;

  const trend = await gait.compareVisits(
    visits.map(({ id: visitId, date, test, summary }) => ({ id: visitId, date, test, summary })),
    patient.population,
  );
  if (draw !== patientDraw) return; // a newer redraw (another patient, an edit) took over
  const comparisons = [
    ['since-previous', 'Since the previous visit', trend.since_previous],
    ['since-first', 'Since the first visit', trend.since_first],
  ].filter(([, , comparison]) => comparison != null);
  $('#changes').replaceChildren(...comparisons.map(([role, title, comparison]) => comparisonView(role, title, comparison, trend.sources)));
  $('#change-empty').hidden = comparisons.length > 0;
  $('#thresholds').replaceChildren(thresholdsView(trend.thresholds, trend.sources));
  const views = trend.series.map(trendView);
  $('#trends').replaceChildren(...views.map((view) => view.figure));
  $('#sources').replaceChildren(
    ...trend.sources.map((source) => element('li', { id: `source-${source.key}`, 'data-source': source.key }, source.citation)),
  );
  // One chart per task, so that a dozen charts never block the page at once.
  for (const view of views) {
    await new Promise((resolve) => setTimeout(resolve));
    if (draw !== patientDraw) return;
    charts.push(view.draw());
  }
}

async function refresh() {
  showError('');
  await Promise.all([showList(), showPatient()]);
}

async function createPatient() {
  const store = await storeReady;
  const patient = await store.createPatient({ code: $('#new-code').value, notes: $('#new-notes').value.trim() });
  $('#new-code').value = '';
  $('#new-notes').value = '';
  window.location.hash = encodeURIComponent(patient.id);
}

async function updatePatient(changes) {
  await (await storeReady).updatePatient(openPatientId(), changes);
  await refresh();
}

async function deletePatient() {
  const code = $('[data-field=code]').textContent;
  if (!confirm(`Delete patient ${code} and every visit of it from this device? This cannot be undone (export first to keep a copy).`)) return;
  await (await storeReady).deletePatient(openPatientId());
  history.replaceState(null, '', window.location.pathname);
  await refresh();
}

async function exportPatients(ids, name) {
  const file = await (await storeReady).exportPatients(ids);
  download(`${name.replace(/[^\w.-]+/g, '_')}-${today()}.json`, 'application/json', JSON.stringify(file, null, 1));
}

async function importFile(input) {
  const [file] = input.files;
  input.value = '';
  if (!file) return;
  const status = $('#import-status');
  status.className = '';
  status.textContent = `Importing ${file.name}…`;
  try {
    const { patients, visitsAdded, visitsPresent } = await (await storeReady).importPatients(await file.text());
    status.textContent = `Imported ${file.name}: ${patients} patient${patients === 1 ? '' : 's'}, ${visitsAdded} visit${visitsAdded === 1 ? '' : 's'} added, ${visitsPresent} already here.`;
  } catch (error) {
    status.className = 'error';
    status.textContent = error.message;
  }
  await refresh();
}

$('#search').addEventListener('input', guarded(showList));
$('#create-patient').addEventListener('click', guarded(createPatient));
$('#patient-notes').addEventListener('change', guarded(() => updatePatient({ notes: $('#patient-notes').value.trim() })));
$('#delete-patient').addEventListener('click', guarded(deletePatient));
$('#export-patient').addEventListener('click', guarded(() => exportPatients([openPatientId()], `patient-${$('[data-field=code]').textContent}`)));
$('#export-all').addEventListener('click', guarded(() => exportPatients(undefined, 'patients')));
$('#import').addEventListener('change', guarded((event) => importFile(event.target)));
$('#print').addEventListener('click', () => window.print());
window.addEventListener('beforeprint', () => ($('[data-field=printed-on]').textContent = `Report printed on ${today()}.`));
window.addEventListener('hashchange', guarded(refresh));
refresh().catch((error) => showError(`The patients’ store is unavailable: ${error.message}`));
