// <shank-gait-analyzer>: the whole gait analysis as one custom element, used
// by the static page (www/index.html) and droppable into any portal page.
// Pick or drop CSV files, check the detected columns, set the sensor-to-ankle
// distance, paretic side and error model, and read the results: headline
// numbers with their clinical reading (thesis 4.4), plots, the stride table,
// CSV/JSON export and a printable report. Files of any length are streamed
// into the core (progress with the time left, and a Cancel button); a
// recording of hours or days gets the free-living view (./free-living.js)
// instead of the trial plots. The estimation itself runs in the Rust core in
// a Web Worker (./index.js); this file only presents it.
//
// Attributes:
//   example      URL of a two-leg CSV offered as "Try the example walk".
//   example-day  hours (1–168) of free living the core simulates and
//                analyses, offered as "Try an example day": a long recording
//                one click away, with nothing stored or downloaded.
//   worker   URL of worker.js, when it is not served beside this module.
// Events (bubbling, composed):
//   shankgait-result  detail: {result, visitSummary}   after every successful analysis;
//                     visitSummary is what a patient's visit keeps of it (null without a valid stride)
//   shankgait-error   detail: {message}  when a file cannot be read or analysed
// Properties: `result` (the last result shown), `inUse` (an analysis running, files picked or a
// result shown, so the host page should not reload on its own).

import { ShankGait } from './index.js';
import { LEG_COLORS, omegaChart, profileChart, strideSpeedChart } from './charts.js';
import { describeSensor, mappingEditor } from './mapping.js';
import { download, element, nextTask, numberSpan } from './dom.js';
import { FreeLivingView, isFreeLiving, renderPartialDays } from './free-living.js';
import { formatBytes, formatClock, formatProgress } from './progress.js';
import { getPath, labelFor, numericLeaves, setPath } from './options-form.js';
import {
  AMBULATION_LABELS,
  STRIDE_COLUMNS,
  SUMMARY_DECIMALS,
  formatNumber,
  legsOf,
  sensorPosition,
  strideCsv,
  strideRows,
} from './report.js';

const LEGS = ['left', 'right'];

const TEMPLATE = `
<link rel="stylesheet" href="${new URL('./vendor/uPlot.min.css', import.meta.url)}">
<link rel="stylesheet" href="${new URL('./element.css', import.meta.url)}">
<section class="card input" aria-labelledby="sg-input-title">
  <h2 id="sg-input-title">1 · Recordings</h2>
  <div class="drop" data-role="drop">
    <p class="drop-text">Drop one two-leg CSV, or a left and a right file, here</p>
    <p class="hint">Any length — a trial or days of free living; gzipped files (.csv.gz) and Axivity AX6 device files (.cwa) too. Files are read piece by piece, never whole.</p>
    <div class="row">
      <button type="button" class="primary" data-role="choose">Choose files…</button>
      <button type="button" data-role="example" hidden>Try the example walk</button>
      <button type="button" data-role="example-day" hidden>Try an example day</button>
    </div>
    <input type="file" data-role="file" accept=".csv,.txt,.gz,.cwa,text/csv,text/plain,application/gzip" multiple hidden>
  </div>
  <ul class="files" data-role="files" aria-live="polite"></ul>
</section>
<section class="card settings" aria-labelledby="sg-settings-title">
  <h2 id="sg-settings-title">2 · Settings</h2>
  <div class="grid">
    <label>Sensor to ankle, left (m)<input type="number" inputmode="decimal" step="0.01" min="0.05" max="0.6" data-option="sensor_to_ankle_m.left"></label>
    <label>Sensor to ankle, right (m)<input type="number" inputmode="decimal" step="0.01" min="0.05" max="0.6" data-option="sensor_to_ankle_m.right"></label>
    <label>Paretic side<select data-option="paretic">
      <option value="">none / not known</option><option value="left">left</option><option value="right">right</option>
    </select></label>
    <label>Error model<select data-option="model" data-role="models"></select></label>
  </div>
  <details class="advanced">
    <summary>Advanced</summary>
    <p class="hint">Cut-offs and thresholds of the method (thesis 4.2, 5.2, Appendix B). The defaults are the command line's; change them only with a reason.</p>
    <fieldset>
      <legend>bias hypothesis</legend>
      <label>Accelerometer bias direction (cabscs-sm models, thesis 5.2)<select data-option="bias" data-role="biases"></select></label>
    </fieldset>
    <fieldset>
      <legend>pendulum velocity</legend>
      <p class="hint">The pendulum velocity v = ω × r at each end of a stride corrects its drift (thesis Eq. 5.5); r is where the sensor sits relative to the ankle. Each result shows under “Sensor position” what the recording’s foot flat says about r. Using that fit instead of the distance above is off by default: it finds the sensor within 1.1 cm on simulated walks, but on the stroke patients’ recordings it made speeds worse (docs/accuracy.md §6). A leg whose recording does not determine it keeps the distance, with a notice.</p>
      <div class="grid">
        ${LEGS.map((leg) => `<label class="inline"><input type="checkbox" data-option="ankle_from_data.${leg}">${leg[0].toUpperCase()}${leg.slice(1)}: sensor position from the recording</label>`).join('')}
        <label>Boundary conditions taken<select data-option="pendulum_reference" data-role="references"></select></label>
        <label class="inline"><input type="checkbox" data-option="three_d_strides">3-D strides (needs the cabgcs, cabscs or cabscs-sm-numeric model with the shank-axis bias)</label>
      </div>
      <p class="hint">3-D strides follow the shank out of the sagittal plane: on simulated free living, turning strides’ speed error falls from 2.5–6.7 % to 0.9–1.7 %; their boundary conditions are at the instants, so straight walking reads as with “instant” (docs/accuracy.md §2).</p>
    </fieldset>
    <fieldset>
      <legend>sensor mounting</legend>
      <p class="hint">Automatic finds the shank axis from standing still or mid-stance and the sagittal axis from the swing. A manual mounting names the sensor axis pointing to the person's right and the one along the shank from ankle to knee, e.g. <code>sagittal=-z,up=+x</code> (axes ±x, ±y, ±z or three numbers).</p>
      <div class="grid">
        ${LEGS.map((leg) => `
        <div class="mounting-field">
          <label>${leg[0].toUpperCase()}${leg.slice(1)} sensor<select data-role="mounting-mode-${leg}">
            <option value="automatic">automatic</option><option value="manual">manual</option>
          </select></label>
          <label>Axes, ${leg}<input type="text" spellcheck="false" autocapitalize="off" autocomplete="off" placeholder="sagittal=-z,up=+x" data-option="mounting.${leg}" aria-describedby="sg-mounting-note-${leg}" disabled></label>
          <p class="field-note" id="sg-mounting-note-${leg}" data-role="mounting-note-${leg}" aria-live="polite"></p>
        </div>`).join('')}
      </div>
    </fieldset>
    <div data-role="advanced"></div>
  </details>
  <div class="row">
    <button type="button" class="primary big" data-role="analyze" disabled>Analyse</button>
    <div class="progress" data-role="progress" hidden>
      <progress max="1" value="0" aria-label="analysis progress"></progress><span data-role="stage"></span>
      <button type="button" data-role="cancel">Cancel</button>
    </div>
  </div>
  <p class="status" data-role="status" role="status" hidden></p>
  <div class="partial" data-role="partial" aria-live="polite" hidden></div>
  <div class="error" data-role="error" role="alert" hidden></div>
</section>
<section class="results" data-role="results" hidden aria-labelledby="sg-results-title">
  <header class="report-head">
    <h2 id="sg-results-title">Results</h2>
    <p class="meta" data-role="meta"></p>
    <div class="row no-print">
      <button type="button" data-role="export-csv">Export strides (CSV)</button>
      <button type="button" data-role="export-json">Export results (JSON)</button>
      <button type="button" data-role="print">Print report</button>
    </div>
  </header>
  <div class="headline" data-role="headline"></div>
  <p class="mcid" data-role="mcid"></p>
  <div class="card">
    <h3>Per leg</h3>
    <table class="legs" data-role="legs"></table>
  </div>
  <div data-role="free-living" hidden></div>
  <div class="card plots" data-view="trial">
    <h3>Shank angular velocity and gait events</h3>
    <p class="hint">Toe off, heel strike and mid-stance (shank vertical) on the low-passed ω; shaded strides were rejected.</p>
    <div data-role="omega"></div>
    <h3>Speed per stride</h3>
    <div data-role="speed"></div>
  </div>
  <div class="card plots profiles" data-view="trial">
    <h3>Velocity over one stride, by error model</h3>
    <div class="row">
      <label class="inline">Leg <select data-role="profile-leg"></select></label>
      <label class="inline">Valid stride no. <input type="number" data-role="profile-stride" min="1" step="1" inputmode="numeric" aria-describedby="sg-profile-of"></label>
      <span class="hint" id="sg-profile-of" data-role="profile-of"></span>
    </div>
    <div data-role="profile-vx"></div>
    <div data-role="profile-vy"></div>
  </div>
  <div class="card strides">
    <h3>Strides</h3>
    <div class="table-scroll"><table data-role="strides"></table></div>
    <button type="button" data-role="more-strides" hidden></button>
  </div>
</section>
`;

/** Stride-table rows rendered before the reader asks for more. */
const STRIDE_ROWS_AT_FIRST = 200;
/**
 * Rows the "more" button adds at a time when more than this are left: laying
 * out 6 600 rows took 1.5 s (docs/benchmarks.md), a week's 100 000 would
 * freeze the page for half a minute; the CSV export has them all.
 */
const STRIDE_ROWS_PER_PAGE = 5000;
const ROLE_LABELS = { two_leg: 'both legs (one file)', left: 'left leg', right: 'right leg' };
/** Option keys that have their own controls; every other numeric default goes under "Advanced". */
const MAIN_OPTIONS = new Set(['sensor_to_ankle_m', 'model', 'paretic', 'mapping', 'bias', 'mounting', 'ankle_from_data', 'pendulum_reference', 'three_d_strides']);
/**
 * One line per bias hypothesis of the cabscs-sm models (`BiasHypothesis` in
 * src/error_models.rs, where the reasons are measured); the core lists the names.
 */
const BIAS_EXPLANATIONS = {
  'equal-axes': 'the same bias on both axes, the thesis’ assumption (before Eq. 5.20)',
  'shank-axis': 'along the shank only: the scale error on the gravity axis acts as one; best inclination on the simulator',
  'tangential-axis': 'along the tangential axis only; nearly collinear with θ₀, so most strides are rejected',
};

/**
 * One line per place the pendulum boundary conditions are taken
 * (`PendulumReference` in src/stride.rs, measured in docs/accuracy.md §7);
 * the core lists the names.
 */
const REFERENCE_EXPLANATIONS = {
  centred: 'averaged over the foot flat centred on each shank-vertical instant (at most 0.1 s)',
  'after-before': 'over the foot flat after the opening and before the closing instant',
  instant: 'at the shank-vertical instant alone, the thesis’ choice',
  'before-corrected': 'over the foot flat before each instant, carried to it with the stride’s own correction (closest on the stroke treadmill walks, but a worse SLR)',
};

/**
 * The core's names for a choice as options of `select`, the default marked
 * and each with its line from `explanations` when it has one.
 */
function appendChoices(select, names, defaultName, explanations) {
  for (const name of names) {
    const label = name === defaultName ? `${name} (default)` : name;
    const why = explanations[name];
    select.append(element('option', { value: name }, why ? `${label} — ${why}` : label));
  }
}

/** What a device file's header says, for the file list. */
function devicePreview(device) {
  const box = element('div', { class: 'layout' });
  const found = element('ul', { class: 'layout-summary' });
  found.append(
    element('li', {}, `Axivity ${device.hardware} device ${device.device_id}, session ${device.session_id}: ${device.sample_rate_hz} Hz, ±${device.accel_range_g} g, ±${device.gyro_range_dps} °/s`),
  );
  if (device.metadata) found.append(element('li', { class: 'hint' }, `Metadata: ${decodeURIComponent(device.metadata.replace(/\+/g, ' '))}`));
  box.append(found);
  return box;
}

/** What a change in walking speed between visits means after stroke, from the core's thresholds (src/longitudinal/). */
function mcidSentence({ mcid_mps, mdc_bands }) {
  const mdcs = mdc_bands.map((band) => band.mdc_mps);
  const speed = (mps) => mps.toFixed(2);
  return `After stroke, a change in walking speed of ${speed(mcid_mps)} m/s or more between visits is clinically important (Tilson et al. 2010); `
    + `a change below ${speed(Math.min(...mdcs))}–${speed(Math.max(...mdcs))} m/s, depending on the speed, may be day-to-day variation (Lewek & Sykes 2019).`;
}

export class ShankGaitAnalyzer extends HTMLElement {
  constructor() {
    super();
    this.root = this.attachShadow({ mode: 'open' });
    this.root.innerHTML = TEMPLATE;
    /** Files picked, each `{file, slot, layout, mapping, error}`. */
    this.files = [];
    this.charts = [];
    this.profileCharts = [];
    this.sort = { key: null, ascending: true };
    this.result = null;
    /** The options `result` was computed with. */
    this.resultOptions = null;
  }

  /**
   * True while an analysis runs, or once a file is picked or a result shown:
   * replacing the page now would lose the person's work (an example day
   * being analysed has no file, yet reloading would throw it away).
   */
  get inUse() {
    return this.cancelAnalysis != null || this.files.length > 0 || this.result != null;
  }

  $(role) {
    return this.root.querySelector(`[data-role="${role}"]`);
  }

  connectedCallback() {
    if (this.gait) return;
    this.gait = new ShankGait(this.hasAttribute('worker') ? { workerUrl: this.getAttribute('worker') } : {});
    const input = this.$('file');
    this.$('choose').addEventListener('click', () => input.click());
    input.addEventListener('change', () => this.addFiles([...input.files]).finally(() => (input.value = '')));
    const drop = this.$('drop');
    drop.addEventListener('dragover', (event) => {
      event.preventDefault();
      drop.classList.add('over');
    });
    drop.addEventListener('dragleave', () => drop.classList.remove('over'));
    drop.addEventListener('drop', (event) => {
      event.preventDefault();
      drop.classList.remove('over');
      this.addFiles([...event.dataTransfer.files]);
    });
    const example = this.$('example');
    if (this.hasAttribute('example')) {
      example.hidden = false;
      example.addEventListener('click', () => this.loadExample());
    }
    const exampleDay = this.$('example-day');
    if (this.hasAttribute('example-day')) {
      const hours = Number(this.getAttribute('example-day'));
      exampleDay.hidden = false;
      exampleDay.textContent = hours === 24 ? 'Try an example day' : `Try an example of ${hours} hours`;
      exampleDay.title = `The core simulates ${hours} hours of free living (two shanks, 100 Hz) and analyses them as they are made.`;
      // Read when clicked, so a host may change it.
      exampleDay.addEventListener('click', () => this.analyzeExampleDay(Number(this.getAttribute('example-day'))));
    }
    this.$('analyze').addEventListener('click', () => this.analyze());
    this.$('export-csv').addEventListener('click', () => download('strides.csv', 'text/csv', strideCsv(this.result)));
    this.$('export-json').addEventListener('click', () =>
      download('gait-result.json', 'application/json', `${JSON.stringify(this.result, null, 2)}\n`),
    );
    this.$('print').addEventListener('click', () => window.print());
    this.$('more-strides').addEventListener('click', () => {
      this.stridesShown = this.nextStrideCount();
      this.renderStrideTable();
    });
    this.$('cancel').addEventListener('click', () => this.cancelAnalysis?.abort());
    this.freeLiving = new FreeLivingView(this.$('free-living'));
    this.$('profile-leg').addEventListener('change', () => this.chooseProfile());
    this.$('profile-stride').addEventListener('change', () => this.chooseProfile());
    for (const leg of LEGS) {
      const mode = this.$(`mounting-mode-${leg}`);
      const field = this.mountingField(leg);
      mode.addEventListener('change', () => {
        // A switched-off field keeps its text, so switching back restores it.
        field.disabled = mode.value !== 'manual';
        if (!field.disabled) field.focus();
        this.checkMounting(leg);
      });
      field.addEventListener('input', () => this.checkMounting(leg));
    }
    this.loadDefaults();
  }

  disconnectedCallback() {
    this.freeLiving.destroy();
    this.gait?.terminate();
    this.gait = null;
  }

  async loadDefaults() {
    try {
      const { options, models, biases, references, thresholds } = await this.gait.defaults();
      this.defaults = options;
      this.$('mcid').textContent = mcidSentence(thresholds);
      const select = this.$('models');
      for (const model of models) select.append(element('option', { value: model }, model));
      appendChoices(this.$('biases'), biases, options.bias, BIAS_EXPLANATIONS);
      appendChoices(this.$('references'), references, options.pendulum_reference, REFERENCE_EXPLANATIONS);
      for (const control of this.root.querySelectorAll('[data-option]')) {
        const value = getPath(options, control.dataset.option);
        if (control.type === 'checkbox') control.checked = value === true;
        else control.value = value ?? '';
      }
      // Every other numeric option, grouped as the core groups them.
      const advanced = this.$('advanced');
      const groups = new Map();
      for (const [path, value] of numericLeaves(options).filter(([p]) => !MAIN_OPTIONS.has(p.split('.')[0]))) {
        const group = path.split('.')[0];
        if (!groups.has(group)) {
          const fieldset = element('fieldset');
          fieldset.append(element('legend', {}, group.replaceAll('_', ' ')));
          groups.set(group, element('div', { class: 'grid' }));
          fieldset.append(groups.get(group));
          advanced.append(fieldset);
        }
        const control = element('input', { type: 'number', step: 'any', inputmode: 'decimal', 'data-option': path });
        control.value = value;
        const label = element('label', {}, labelFor(path));
        label.append(control);
        groups.get(group).append(label);
      }
    } catch (error) {
      this.showError(error.message);
    }
  }

  /** The options as the form shows them, starting from the core's defaults. */
  currentOptions() {
    const options = structuredClone(this.defaults ?? {});
    for (const control of this.root.querySelectorAll('[data-option]')) {
      const path = control.dataset.option;
      if (control.type === 'checkbox') {
        setPath(options, path, control.checked);
      } else if (control.type === 'number') {
        const value = control.valueAsNumber;
        if (!Number.isFinite(value)) throw new Error(`“${control.closest('label').firstChild.textContent}” needs a number`);
        setPath(options, path, value);
      } else {
        // Empty or switched off (a manual mounting set back to automatic): the core decides.
        setPath(options, path, control.disabled || control.value === '' ? null : control.value);
      }
    }
    return options;
  }

  mountingField(leg) {
    return this.root.querySelector(`[data-option="mounting.${leg}"]`);
  }

  /**
   * Have the core check a leg's manual mounting and say beside the field
   * what it understood (its one-line description) or the core's message.
   * @param {'left'|'right'} leg
   * @returns {Promise<string|null>} the problem, or null when the leg is
   *   automatic or its mounting is valid.
   */
  async checkMounting(leg) {
    const field = this.mountingField(leg);
    const note = this.$(`mounting-note-${leg}`);
    let problem = null;
    let description = '';
    if (!field.disabled) {
      const spec = field.value.trim();
      if (!spec) {
        problem = 'Give the two axes, e.g. sagittal=-z,up=+x, or choose automatic.';
      } else {
        try {
          description = await this.gait.describeMounting(spec);
        } catch (error) {
          problem = error.message;
        }
      }
    }
    note.textContent = problem ?? description;
    note.classList.toggle('file-error', problem != null);
    field.setAttribute('aria-invalid', String(problem != null));
    return problem;
  }

  async loadExample() {
    const url = new URL(this.getAttribute('example'), document.baseURI);
    try {
      const response = await fetch(url);
      if (!response.ok) throw new Error(`the example could not be loaded (${response.status})`);
      const name = url.pathname.split('/').pop();
      await this.addFiles([new File([await response.blob()], name, { type: 'text/csv' })]);
      await this.analyze();
    } catch (error) {
      this.showError(error.message);
    }
  }

  /**
   * Add picked or dropped files. Each is inspected first; what the core
   * detects decides its place: a file with both legs replaces everything, a
   * one-leg file joins at most one other one-leg file as left or right.
   * @param {File[]} files
   */
  async addFiles(files) {
    if (!files.length) return;
    this.hideError();
    // Until the new files are placed, Analyse would analyse the old ones.
    this.$('analyze').disabled = true;
    const added = await Promise.all(
      files.map(async (file) => {
        const entry = { file, slot: null, layout: null, mapping: undefined, error: null };
        try {
          entry.layout = await this.gait.inspect(file);
        } catch (error) {
          entry.error = error.message;
        }
        return entry;
      }),
    );
    for (const entry of added) this.place(entry);
    this.renderFiles();
  }

  /** Put one inspected file in the list and give it its slot. */
  place(entry) {
    // A device file (Axivity CWA) holds one sensor, like a one-leg CSV.
    const mapping = entry.layout?.device ? {} : entry.layout?.mapping;
    if (!mapping || (mapping.left && mapping.right)) {
      // Two-leg files, and files that could not be read, stand alone.
      entry.slot = 'two_leg';
      this.files = [entry];
      return;
    }
    const others = this.files.filter((other) => other.slot !== 'two_leg').slice(-1);
    const named = (word) => new RegExp(`(^|[^a-z])${word}([^a-z]|$)`, 'i').test(entry.file.name);
    const detected = mapping.left ? 'left' : mapping.right ? 'right' : named('right') ? 'right' : named('left') ? 'left' : null;
    const taken = others[0]?.slot;
    entry.slot = detected && detected !== taken ? detected : taken === 'left' ? 'right' : 'left';
    this.files = [...others.filter((other) => other.slot !== entry.slot), entry];
  }

  renderFiles() {
    const list = this.$('files');
    list.replaceChildren();
    for (const entry of this.files) {
      const item = element('li', { class: 'file' });
      const head = element('div', { class: 'file-head' });
      head.append(element('strong', {}, entry.file.name), element('span', { class: 'size' }, formatBytes(entry.file.size)));
      const slot = element('select', { 'aria-label': `which leg ${entry.file.name} holds` });
      for (const [value, label] of Object.entries(ROLE_LABELS)) slot.append(element('option', { value }, label));
      slot.value = entry.slot;
      slot.addEventListener('change', () => {
        entry.slot = slot.value;
        this.updateAnalyzeButton();
      });
      const remove = element('button', { type: 'button', class: 'quiet', 'aria-label': `remove ${entry.file.name}` }, 'Remove');
      remove.addEventListener('click', () => {
        this.files = this.files.filter((other) => other !== entry);
        this.renderFiles();
      });
      head.append(slot, remove);
      item.append(head);
      if (entry.error) item.append(element('p', { class: 'file-error' }, entry.error));
      if (entry.layout) item.append(this.layoutPreview(entry));
      list.append(item);
    }
    this.updateAnalyzeButton();
  }

  /** The detected columns, units and rate, with the mapping open to correction. */
  layoutPreview(entry) {
    if (entry.layout.device) return devicePreview(entry.layout.device);
    const { layout, mapping } = entry.layout;
    const box = element('div', { class: 'layout' });
    const found = element('ul', { class: 'layout-summary' });
    for (const sensor of layout.sensors) found.append(element('li', {}, describeSensor(sensor)));
    for (const problem of layout.problems) found.append(element('li', { class: 'file-error' }, problem));
    if (layout.other_sensors.length) found.append(element('li', { class: 'hint' }, `Not read: ${layout.other_sensors.join(', ')}`));
    box.append(found);
    const details = element('details', { class: 'mapping' });
    details.append(element('summary', {}, 'Check or correct the column mapping'));
    const edited = entry.mapping ?? structuredClone(mapping);
    // Only a mapping the person changed is sent; otherwise the core detects
    // the layout itself, exactly as the command line does.
    details.append(mappingEditor(layout.header, edited, () => (entry.mapping = edited)));
    box.append(details);
    return box;
  }

  updateAnalyzeButton() {
    const slots = this.files.map((entry) => entry.slot);
    const valid =
      this.files.length > 0 &&
      new Set(slots).size === slots.length &&
      !(slots.includes('two_leg') && slots.length > 1) &&
      this.files.every((entry) => !entry.error);
    this.$('analyze').disabled = !valid;
  }

  async analyze() {
    await this.runAnalysis(async (options) => {
      const problems = [];
      for (const leg of LEGS) {
        const problem = await this.checkMounting(leg);
        if (problem) problems.push(`${leg} sensor mounting: ${problem}`);
      }
      if (problems.length) {
        this.root.querySelector('details.advanced').open = true;
        throw new Error(problems.join(' '));
      }
      const inputs = {};
      const key = { two_leg: 'twoLeg', left: 'left', right: 'right' };
      for (const entry of this.files) inputs[key[entry.slot]] = entry.file;
      // The core takes one mapping for all the files of a trial.
      const edited = [...new Set(this.files.map((entry) => entry.mapping).filter(Boolean).map((m) => JSON.stringify(m)))];
      if (edited.length > 1) throw new Error('The two files have different corrected mappings; one mapping applies to both. Correct them the same way.');
      if (edited.length) options.mapping = JSON.parse(edited[0]);
      return (control) => this.gait.analyze(inputs, options, control);
    });
  }

  /** The example day: simulated and analysed by the core, nothing read. */
  async analyzeExampleDay(hours) {
    await this.runAnalysis(async (options) => (control) => this.gait.analyzeExample(hours, options, control));
  }

  /**
   * One analysis with the progress bar, Cancel and the days filling in:
   * `prepare(options)` checks what it needs and returns the call that
   * analyses, given `{signal, onProgress, onPartial}`.
   */
  async runAnalysis(prepare) {
    this.hideError();
    this.$('status').hidden = true;
    const progress = this.$('progress');
    const partial = this.$('partial');
    const button = this.$('analyze');
    const cancel = new AbortController();
    try {
      const options = this.currentOptions();
      const run = await prepare(options);
      button.disabled = true;
      progress.querySelector('progress').value = 0;
      this.$('stage').textContent = 'starting';
      progress.hidden = false;
      this.cancelAnalysis = cancel;
      this.setAttribute('aria-busy', 'true');
      const { result, traces, visitSummary } = await run({
        signal: cancel.signal,
        onProgress: (step) => this.showProgress(step),
        onPartial: ({ days }) => renderPartialDays(partial, days),
      });
      this.result = result;
      this.resultOptions = options;
      this.stridesShown = STRIDE_ROWS_AT_FIRST;
      this.$('stage').textContent = 'drawing the results';
      await this.renderResults(result, traces);
      this.dispatchEvent(new CustomEvent('shankgait-result', { detail: { result, visitSummary }, bubbles: true, composed: true }));
    } catch (error) {
      if (cancel.signal.aborted) this.showStatus('Analysis cancelled. The worker was stopped and its memory freed; the page is ready for another analysis.');
      else this.showError(error.message);
    } finally {
      this.cancelAnalysis = null;
      progress.hidden = true;
      partial.hidden = true;
      partial.replaceChildren();
      this.removeAttribute('aria-busy');
      this.updateAnalyzeButton();
    }
  }

  /**
   * The progress bar and its line: bytes read of the total, elapsed time and
   * the time left while reading ("2.1 of 8.0 GB · 0:41 elapsed · about 1:54
   * left"), the stage once everything is read.
   */
  showProgress({ fraction, stage, bytesRead, bytesTotal, elapsedSeconds, remainingSeconds }) {
    this.$('progress').querySelector('progress').value = fraction;
    let text = `${stage} · ${Math.round(fraction * 100)} %`;
    if (bytesTotal != null && bytesRead < bytesTotal) text = formatProgress({ bytesRead, bytesTotal, elapsedSeconds, remainingSeconds });
    else if (bytesTotal != null) text = `${stage} · ${formatClock(elapsedSeconds)} elapsed`;
    this.$('stage').textContent = text;
  }

  /** A message that is not an error (a cancelled analysis). */
  showStatus(message) {
    const status = this.$('status');
    status.textContent = message;
    status.hidden = false;
  }

  showError(message) {
    const box = this.$('error');
    box.textContent = message;
    box.hidden = false;
    this.dispatchEvent(new CustomEvent('shankgait-error', { detail: { message }, bubbles: true, composed: true }));
  }

  hideError() {
    this.$('error').hidden = true;
  }

  /**
   * Show `result`, one piece per task: the numbers, the free-living view,
   * the stride table, each plot's data, each plot and the stride choice in
   * tasks of their own, so that the page answers between them (an hour of
   * walking draws 12 000 points and 10 000 event markers; at once that froze
   * the page for half a second). The numbers and tables appear together
   * (laid out invisibly, `rendering`, until the stride table is in), so a
   * reader never meets a headline without its table; each plot then
   * appears as it is drawn.
   */
  async renderResults(result, traces) {
    const rendering = Symbol('rendering');
    this.rendering = rendering;
    const results = this.$('results');
    results.classList.add('rendering');
    results.hidden = false;
    const superseded = async () => {
      await nextTask();
      return this.rendering !== rendering;
    };
    // The result's arrival (its copy out of the worker's message) was a task's work already.
    if (await superseded()) return;
    const legs = legsOf(result);
    const sources = legs.map(([, legResult]) => legResult.source);
    const model = legs[0]?.[1].model ?? '–';
    // The bias hypothesis only changes the cabscs-sm models' numbers.
    const bias = model.startsWith('cabscs-sm') ? ` (bias ${this.resultOptions.bias})` : '';
    this.$('meta').textContent = `${[...new Set(sources)].join(', ')} · model ${model}${bias} · analysed ${new Date().toLocaleString()} · shankgait ${result.version}`;
    this.renderHeadline(result);
    this.renderLegTable(result);
    // Hours or days of recording: the free-living outcomes replace the
    // trial plots (ω over a day, one stride's profile among 100 000).
    const freeLiving = isFreeLiving(result, traces);
    for (const card of this.root.querySelectorAll('[data-view=trial]')) card.hidden = freeLiving;
    if (await superseded()) return;
    this.freeLiving.render(freeLiving ? result : null);
    if (await superseded()) return;
    this.renderStrideTable();
    results.classList.remove('rendering');
    if (!(await this.renderCharts(freeLiving ? null : result, traces, superseded))) return;
    this.renderProfileChoices(freeLiving ? null : result);
  }

  renderHeadline(result) {
    const headline = this.$('headline');
    headline.replaceChildren();
    for (const [leg, legResult] of legsOf(result)) {
      const { summary } = legResult;
      const card = element('article', { class: `leg-card ${leg}`, 'data-leg': leg });
      card.style.setProperty('--leg-color', LEG_COLORS[leg]);
      card.append(element('h3', {}, `${leg[0].toUpperCase()}${leg.slice(1)} leg`));
      const speed = element('p', { class: 'big-number' });
      speed.append(this.number(summary.speed_mps, 'speed_mps', `${leg}-speed_mps`), element('span', { class: 'unit' }, ' m/s'));
      card.append(speed, element('p', { class: 'caption' }, 'walking speed'));
      const category = AMBULATION_LABELS[summary.ambulation];
      if (category) {
        const reading = element('p', { class: `ambulation ${summary.ambulation}`, 'data-field': `${leg}-ambulation` });
        reading.append(element('strong', {}, category.title), ` · ${category.range}`);
        card.append(reading);
      }
      const facts = element('dl', { class: 'facts' });
      const fact = (label, key, unit) => {
        const value = element('dd');
        value.append(this.number(summary[key], key, `${leg}-${key}`), unit);
        facts.append(element('dt', {}, label), value);
      };
      fact('Stride length', 'stride_length_m', ' m');
      fact('Cadence', 'cadence_steps_per_min', ' steps/min');
      fact('Inclination', 'incline_pct', ' %');
      if (legResult.walk?.distance_m != null) {
        const value = element('dd');
        value.append(this.number(legResult.walk.distance_m, 'distance_m', `${leg}-distance_m`), ' m');
        facts.append(element('dt', {}, 'Distance walked'), value);
      }
      card.append(facts);
      headline.append(card);
    }
    // A leg whose sensor gave nothing usable is said so, not left out.
    for (const failure of result.failed_legs ?? []) {
      const card = element('article', { class: `leg-card failed ${failure.leg}`, 'data-leg': failure.leg, role: 'status' });
      card.append(
        element('h3', {}, `${failure.leg[0].toUpperCase()}${failure.leg.slice(1)} leg — not analysed`),
        element('p', { class: 'caption', 'data-field': `${failure.leg}-failure` }, failure.message),
      );
      headline.append(card);
    }
    const both = element('article', { class: 'leg-card symmetry' });
    both.append(element('h3', {}, 'Both legs'));
    const slr = element('p', { class: 'big-number' });
    slr.append(this.number(result.symmetry.slr, 'slr', 'slr'));
    const paretic = result.symmetry.paretic;
    const ratio = paretic ? `paretic (${paretic}) / non-paretic` : 'left / right';
    both.append(slr, element('p', { class: 'caption' }, `stride-length ratio, ${ratio}; 1.00 is symmetric`));
    const facts = element('dl', { class: 'facts' });
    const cadence = element('dd');
    cadence.append(this.number(result.symmetry.cadence_steps_per_min, 'cadence_steps_per_min', 'cadence'), ' steps/min');
    facts.append(element('dt', {}, 'Cadence'), cadence);
    both.append(facts);
    headline.append(both);
  }

  /** A rounded number whose exact value stays readable for tests and tools. */
  number(value, key, field) {
    return numberSpan(value, SUMMARY_DECIMALS[key], field);
  }

  renderLegTable(result) {
    const table = this.$('legs');
    table.replaceChildren();
    const rows = [
      ['Valid strides', 'stride_count', (v) => String(v)],
      ['Speed (m/s, mean ± SD)', 'speed_mps', null],
      ['Stride length (m)', 'stride_length_m', null],
      ['Stride time (s)', 'stride_time_s', null],
      ['Stance / swing (%)', 'stance_pct', null],
      ['Stance/swing ratio (SSR)', 'ssr', null],
    ];
    const legs = legsOf(result);
    const head = element('tr');
    head.append(element('th', { scope: 'col' }, ''), ...legs.map(([leg]) => element('th', { scope: 'col' }, leg)));
    table.append(element('thead'), element('tbody'));
    table.tHead.append(head);
    for (const [label, key, format] of rows) {
      const tr = element('tr');
      tr.append(element('th', { scope: 'row' }, label));
      for (const [leg, { summary }] of legs) {
        const cell = element('td');
        if (format) cell.textContent = format(summary[key]);
        else cell.append(this.number(summary[key], key, `${leg}-table-${key}`));
        if (key === 'speed_mps') cell.append(' ± ', this.number(summary.speed_sd_mps, 'speed_sd_mps', `${leg}-speed_sd_mps`));
        if (key === 'stance_pct') cell.append(' / ', this.number(summary.swing_pct, 'swing_pct', `${leg}-swing_pct`));
        tr.append(cell);
      }
      table.tBodies[0].append(tr);
    }
    // Found or given: a wrong mounting is easier to see here than in the numbers.
    const mounting = element('tr');
    mounting.append(element('th', { scope: 'row' }, 'Sensor mounting'));
    for (const [leg, legResult] of legs) {
      mounting.append(element('td', { class: 'mounting', 'data-field': `${leg}-mounting` }, legResult.mounting.description));
    }
    table.tBodies[0].append(mounting);
    // What the pendulum velocity assumed, and what the recording says (docs/accuracy.md §6).
    const position = element('tr');
    position.append(element('th', { scope: 'row' }, 'Sensor position'));
    for (const [leg, legResult] of legs) {
      position.append(element('td', { class: 'mounting', 'data-field': `${leg}-ankle` }, sensorPosition(legResult)));
    }
    table.tBodies[0].append(position);
  }

  /**
   * The trial plots of `result`, each in tasks of its own; none for null.
   * `superseded()` yields to the page and says whether a newer result
   * replaced this one meanwhile; false is returned then.
   */
  async renderCharts(result, traces, superseded) {
    for (const chart of this.charts) chart.destroy();
    this.charts = [];
    const omega = this.$('omega');
    omega.replaceChildren();
    this.$('speed').replaceChildren();
    if (!result) return true;
    for (const [leg, legResult] of legsOf(result)) {
      if (!traces[leg]) continue;
      if (await superseded()) return false;
      const box = element('div', { class: 'chart', 'data-chart': `omega-${leg}` });
      omega.append(box);
      const chart = await omegaChart(box, leg, traces[leg], legResult, superseded);
      if (!chart) return false;
      this.charts.push(chart);
    }
    if (await superseded()) return false;
    const speed = this.$('speed');
    const box = element('div', { class: 'chart', 'data-chart': 'speed' });
    speed.append(box);
    this.charts.push(strideSpeedChart(box, result));
    return !(await superseded());
  }

  renderStrideTable() {
    const table = this.$('strides');
    table.replaceChildren();
    const columns = [{ key: 'leg', label: 'Leg', unit: '' }, { key: 'index', label: '#', unit: '' }, ...STRIDE_COLUMNS, { key: 'reject_reason', label: 'Status', unit: '' }];
    const head = element('tr');
    for (const column of columns) {
      const th = element('th', { scope: 'col' });
      const active = this.sort.key === column.key;
      th.setAttribute('aria-sort', active ? (this.sort.ascending ? 'ascending' : 'descending') : 'none');
      const button = element('button', { type: 'button', class: 'sort' }, column.unit ? `${column.label} (${column.unit})` : column.label);
      button.addEventListener('click', () => {
        this.sort = { key: column.key, ascending: active ? !this.sort.ascending : true };
        this.renderStrideTable();
        this.root.querySelector(`th[aria-sort]:not([aria-sort="none"]) button`)?.focus();
      });
      th.append(button);
      head.append(th);
    }
    table.append(element('thead'), element('tbody'));
    table.tHead.append(head);
    const rows = strideRows(this.result);
    if (this.sort.key) {
      const { key, ascending } = this.sort;
      const direction = ascending ? 1 : -1;
      rows.sort((a, b) => {
        const [x, y] = [a[key], b[key]];
        if (x == null || y == null) return (x == null) - (y == null);
        return (x < y ? -1 : x > y ? 1 : 0) * direction;
      });
    }
    // Thousands of rows (an hour of walking) take seconds to lay out; show
    // the first ones and let the reader ask for the rest.
    const shown = rows.slice(0, this.stridesShown);
    for (const row of shown) {
      const tr = element('tr', { class: row.valid ? 'valid' : 'rejected' });
      tr.append(element('td', {}, row.leg), element('td', {}, String(row.index + 1)));
      for (const column of STRIDE_COLUMNS) tr.append(element('td', { class: 'num' }, formatNumber(row[column.key], column.decimals)));
      tr.append(element('td', {}, row.valid ? 'valid' : `rejected: ${row.reject_reason ?? 'no reason given'}`));
      table.tBodies[0].append(tr);
    }
    const more = this.$('more-strides');
    more.hidden = shown.length === rows.length;
    const next = this.nextStrideCount();
    more.textContent = next >= rows.length ? `Show all ${rows.length} strides` : `Show ${STRIDE_ROWS_PER_PAGE} more of ${rows.length} strides`;
  }

  /** Stride rows to show after the next press of "more": all, or one page more. */
  nextStrideCount() {
    const total = legsOf(this.result).reduce((sum, [, legResult]) => sum + legResult.strides.length, 0);
    return total - this.stridesShown <= STRIDE_ROWS_PER_PAGE ? total : this.stridesShown + STRIDE_ROWS_PER_PAGE;
  }

  /**
   * The choice of a stride whose velocity profile is shown: a leg and the
   * number of one of its valid strides. A number, not a list: an hour of
   * walking has 6 600 strides, which no one scrolls through and which took
   * the page 200 ms per thousand to list. None for null.
   */
  renderProfileChoices(result) {
    for (const chart of this.profileCharts) chart.destroy();
    this.profileCharts = [];
    this.profileStrides = {};
    const legSelect = this.$('profile-leg');
    legSelect.replaceChildren();
    if (!result) return;
    for (const [leg, legResult] of legsOf(result)) {
      const valid = legResult.strides.flatMap((stride, index) => (stride.valid ? [index] : []));
      if (valid.length === 0) continue;
      this.profileStrides[leg] = valid;
      legSelect.append(new Option(leg, leg));
    }
    this.$('profile-stride').value = '1';
    if (legSelect.options.length) this.chooseProfile();
  }

  /** Show the profile of the stride the leg and number fields name (clamped to the leg's valid strides). */
  chooseProfile() {
    const leg = this.$('profile-leg').value;
    const valid = this.profileStrides[leg];
    if (!valid) return;
    const field = this.$('profile-stride');
    const number = Math.min(valid.length, Math.max(1, Math.round(Number(field.value)) || 1));
    field.max = String(valid.length);
    field.value = String(number);
    const index = valid[number - 1];
    const start = this.result.legs[leg].strides[index].start_s;
    this.$('profile-of').textContent = `of ${valid.length} · stride #${index + 1}, from ${formatNumber(start, 2)} s`;
    this.showProfile(leg, index);
  }

  /** The velocity profiles of stride `index` of `leg` under every model. */
  async showProfile(leg, index) {
    try {
      const profiles = await this.gait.velocityProfiles(leg, index);
      for (const chart of this.profileCharts) chart.destroy();
      this.profileCharts = [];
      for (const [role, component] of [['profile-vx', 'vx_mps'], ['profile-vy', 'vy_mps']]) {
        const box = element('div', { class: 'chart', 'data-chart': role });
        this.$(role).replaceChildren(box);
        this.profileCharts.push(profileChart(box, profiles, component));
      }
    } catch (error) {
      this.showError(error.message);
    }
  }
}

if (!customElements.get('shank-gait-analyzer')) customElements.define('shank-gait-analyzer', ShankGaitAnalyzer);
