// The live-capture page: pick sensors, record a walk, watch ω and the strides
// as they finish, and read the file analysis' result views once it ends.
// Devices: pkg/live/devices.js; decoding and estimation: pkg/live/worker.js
// (the Rust core); storage: pkg/live/store.js; plots: pkg/live/plot.js.
// This file wires them to the page and presents what they report; the
// walk's result can then be filed under a patient (filing.js).

import './pkg/element.js';
import { BleLink, DEVICE_KINDS, SerialLink, defaultSensorLabels, deviceIdentity, sensorLabelKey, sessionTime } from './pkg/live/devices.js';
import { LiveWorker } from './pkg/live/client.js';
import { LivePlot } from './pkg/live/plot.js';
import { SessionStore } from './pkg/live/store.js';
import { Metronome } from './pkg/live/metronome.js';
import { Stopwatch, TEST_DISTANCE_M, clearTrials, imuSpeed, loadTrials, saveTrial } from './pkg/live/tenmeter.js';
import { formatNumber } from './pkg/report.js';
import { FilingPanel } from './filing.js';

/** Standing still at the start, s: gravity gives the shank's long axis (mounting). */
const CALIBRATION_S = 3;
/** Packets are handed to the worker at most this often, ms (one message per batch). */
const WORKER_BATCH_MS = 40;
/** Streaming settings: seek the mounting right after the calibration standing. */
const STREAMING_OPTIONS = { mounting_after_s: CALIBRATION_S };
const LEGS = ['left', 'right'];

const $ = (selector) => document.querySelector(selector);
const sensorCard = (leg) => document.querySelector(`.sensor[data-leg="${leg}"]`);
const field = (leg, name) => sensorCard(leg).querySelector(`[data-field="${name}"]`);

const worker = new LiveWorker();
const storeReady = SessionStore.open();

/** Chosen devices per leg: `{kind, transport, handle}` (a BluetoothDevice or SerialPort). */
const chosen = {};
/** The session being recorded, or null. */
let session = null;
const metronome = new Metronome();
const stopwatch = new Stopwatch();
/** What the protocol of the session just recorded asks of its results: `{id, stopwatch_s, cadence}`. */
let pendingReport = null;

function showError(message) {
  const box = $('#error');
  box.textContent = message;
  box.hidden = !message;
}

function fillKinds() {
  const transport = $('#transport').value;
  const select = $('#kind');
  const previous = select.value;
  select.replaceChildren(
    ...Object.entries(DEVICE_KINDS)
      .filter(([, config]) => config[transport])
      .map(([kind, config]) => new Option(config.label, kind)),
  );
  if ([...select.options].some((option) => option.value === previous)) select.value = previous;
}

/** Where the device kind and link last chosen are kept, so the page opens with them. */
const LAST_DEVICE_KEY = 'shankgait.live.last-device';

/** The device lists, showing the kind last chosen (a clinic uses one kind of sensor). */
function showLastDevice() {
  let last = null;
  try {
    last = JSON.parse(localStorage.getItem(LAST_DEVICE_KEY));
  } catch {
    // No storage (private browsing) or an unreadable entry: the defaults.
  }
  if (last && DEVICE_KINDS[last.kind]?.[last.transport]) $('#transport').value = last.transport;
  fillKinds();
  if (last && [...$('#kind').options].some((option) => option.value === last.kind)) $('#kind').value = last.kind;
}

function rememberDevice(kind, transport) {
  try {
    localStorage.setItem(LAST_DEVICE_KEY, JSON.stringify({ kind, transport }));
  } catch {
    // Not kept: the page opens with the defaults next time.
  }
}

async function choose(leg) {
  showError('');
  const kind = $('#kind').value;
  const transport = $('#transport').value;
  try {
    const handle = transport === 'ble' ? await BleLink.request(kind) : await SerialLink.request(kind);
    showChosen(leg, { kind, transport, handle }, 'chosen');
    rememberDevice(kind, transport);
  } catch (error) {
    if (error.name !== 'NotFoundError') showError(error.message); // NotFoundError: the user cancelled the chooser
  }
}

/** Labels the user gave sensors, by `sensorLabelKey` (pkg/live/devices.js). */
const SENSOR_LABELS_KEY = 'shankgait.live.sensor-labels';

function storedLabels() {
  try {
    return JSON.parse(localStorage.getItem(SENSOR_LABELS_KEY)) ?? {};
  } catch {
    return {}; // no storage (private browsing) or an unreadable entry
  }
}

/** A chosen sensor's label: the user's, else its name (with the leg when both legs' names are the same). */
function sensorLabel(leg) {
  const given = storedLabels()[sensorLabelKey(deviceIdentity(chosen[leg]), leg)];
  return given ?? defaultSensorLabels(chosen)[leg];
}

function showSensorNames() {
  for (const leg of LEGS.filter((leg) => chosen[leg])) {
    field(leg, 'name').textContent = `${sensorLabel(leg)} · ${DEVICE_KINDS[chosen[leg].kind].label}`;
    sensorCard(leg).querySelector('.rename').hidden = !sensorCard(leg).querySelector('.rename-form').hidden;
  }
}

/** Keep `label` for the sensor on `leg` (the default again when empty). */
function saveLabel(leg, label) {
  const labels = storedLabels();
  const key = sensorLabelKey(deviceIdentity(chosen[leg]), leg);
  if (label && label !== defaultSensorLabels(chosen)[leg]) labels[key] = label;
  else delete labels[key];
  try {
    localStorage.setItem(SENSOR_LABELS_KEY, JSON.stringify(labels));
  } catch {
    showError('The name could not be kept: this browser stores nothing for the page.');
  }
}

/** The card's "Rename" button opens a text field; Enter or Save keeps the name, Escape or Cancel does not. */
function setUpRenaming(leg) {
  const card = sensorCard(leg);
  const button = card.querySelector('.rename');
  const form = card.querySelector('.rename-form');
  const input = form.querySelector('input');
  const close = (save) => {
    if (save) saveLabel(leg, input.value.trim());
    form.hidden = true;
    showSensorNames();
    button.focus();
  };
  button.addEventListener('click', () => {
    input.value = sensorLabel(leg);
    form.hidden = false;
    button.hidden = true;
    input.focus();
    input.select();
  });
  form.querySelector('[data-role=save-name]').addEventListener('click', () => close(true));
  form.querySelector('[data-role=cancel-name]').addEventListener('click', () => close(false));
  input.addEventListener('keydown', (event) => {
    if (event.key !== 'Enter' && event.key !== 'Escape') return;
    // Not on to the Rename button, which has the focus by then: it would open the field again.
    event.preventDefault();
    close(event.key === 'Enter');
  });
}

function showChosen(leg, device, state) {
  chosen[leg] = device;
  showSensorNames();
  field(leg, 'state').textContent = state;
  $('#start').disabled = !!(session?.recording);
}

/**
 * Choose again, without a chooser, the devices a stored session recorded
 * with (matched by Bluetooth device id or USB vendor and product id, where
 * the browser still grants them); the legs still to be chosen by hand.
 */
async function chooseRemembered(stored) {
  const taken = [];
  const missing = [];
  for (const leg of LEGS.filter((leg) => stored.kinds[leg])) {
    const identity = stored.devices?.[leg];
    let handle = null;
    if (identity?.transport === 'ble') handle = await BleLink.remembered(identity);
    else if (identity?.transport === 'serial') handle = await SerialLink.remembered(identity, taken);
    if (!handle) {
      missing.push(leg);
      continue;
    }
    taken.push(handle);
    showChosen(leg, { kind: identity.kind, transport: identity.transport, handle }, 'the same sensor as before');
  }
  return missing;
}

/** Resume a stored session: with the same sensors when the browser remembers them, else after choosing. */
async function resume(stored) {
  showError('');
  session = { ...stored, recording: false };
  $('#start').textContent = 'Continue recording';
  const missing = await chooseRemembered(stored);
  if (missing.length === 0) {
    await startRecording();
    return;
  }
  $('#banner').textContent = `Choose the ${missing.join(' and ')} sensor again, then continue recording.`;
  $('#start').disabled = Object.keys(chosen).length === 0;
}

/** One leg of a recording: its link, plot, worker queue and counters. */
class LegCapture {
  /** `max_bridge_s`: the longest pause the analysis bridges, s; longer ones are gaps. */
  constructor(recording, leg, { kind, transport, handle }, segment, max_bridge_s) {
    Object.assign(this, { recording, leg, kind, transport, max_bridge_s });
    this.rate_hz = DEVICE_KINDS[kind].rate_hz;
    this.segment = segment;
    this.queue = [];
    this.timer = null;
    this.lastTime = null;
    /** Pauses the analysis does not bridge, s: [{start_s, end_s}] (marked on strides). */
    this.gaps = [];
    this.samplesInWindow = [];
    const callbacks = {
      onData: (bytes) => this.onData(bytes),
      onState: (state) => this.onState(state),
      onSegment: () => this.onSegment(),
      // The core plans a Polar sensor's control-point requests from its answers.
      plan: (responses) => worker.request({ op: 'polar-step', responses }),
    };
    this.link = transport === 'ble' ? new BleLink(kind, handle, callbacks) : new SerialLink(kind, handle, callbacks);
    this.firstSegment = true;
  }

  onSegment() {
    this.flushQueue();
    // The first connection continues the stored segment count; each later one is new.
    if (!this.firstSegment) this.segment += 1;
    this.firstSegment = false;
  }

  onData(bytes) {
    const arrival_s = sessionTime(this.recording.started_ms);
    this.recording.store.add(this.recording.id, this.leg, this.segment, bytes, arrival_s);
    this.queue.push({ bytes, arrival_s });
    this.timer ??= setTimeout(() => this.flushQueue(), WORKER_BATCH_MS);
  }

  flushQueue() {
    clearTimeout(this.timer);
    this.timer = null;
    if (this.queue.length === 0) return;
    const packets = this.queue;
    this.queue = [];
    const { leg, segment, kind, rate_hz } = this;
    worker
      .request({ op: 'packets', leg, segment, kind, rate_hz, packets })
      .then((reply) => this.recording.onSamples(this, reply))
      .catch((error) => showError(`${leg} sensor: ${error.message}`));
  }

  onState({ state, attempt, message, battery_pct }) {
    sensorCard(this.leg).dataset.state = state;
    const text = {
      connecting: 'connecting…',
      streaming: 'streaming',
      reconnecting: `reconnecting (attempt ${attempt}${message ? `; ${message}` : ''})`,
      stopped: 'stopped',
    }[state];
    field(this.leg, 'state').textContent = text ?? state;
    if (battery_pct !== undefined) field(this.leg, 'battery').textContent = battery_pct == null ? 'not reported' : `${battery_pct} %`;
  }

  /** Samples decoded by the worker: plot, count, note gaps. */
  showSamples({ time_s, omega_dps, stats, samples }) {
    if (time_s.length > 0) {
      if (this.lastTime !== null && time_s[0] - this.lastTime > this.max_bridge_s) this.gaps.push({ start_s: this.lastTime, end_s: time_s[0] });
      this.lastTime = time_s[time_s.length - 1];
    }
    if (omega_dps) this.plot.append(time_s, omega_dps);
    // Rate over the last second of arrivals.
    const now = performance.now();
    this.samplesInWindow.push([now, time_s.length]);
    while (this.samplesInWindow[0][0] < now - 1000) this.samplesInWindow.shift();
    const perSecond = this.samplesInWindow.reduce((sum, [, n]) => sum + n, 0);
    field(this.leg, 'rate').textContent = `${perSecond} samples/s`;
    field(this.leg, 'link').textContent = `${stats.samples_lost} lost · ${stats.samples_out_of_order} out of order · ${stats.checksum_errors + stats.malformed_frames} bad frames`;
    field(this.leg, 'stored').textContent = `${samples} samples`;
    field(this.leg, 'stored').dataset.samples = samples;
  }

  /** Whether a stride spans one of this leg's link gaps. */
  spansGap(stride) {
    return this.gaps.some((gap) => gap.start_s < stride.end_s && gap.end_s > stride.start_s);
  }
}

/** One recording session (new, or resumed after a reload). */
class Recording {
  constructor(store, stored, nextSegment) {
    Object.assign(this, stored);
    this.store = store;
    this.nextSegment = nextSegment;
    this.legs = {};
    this.recording = false;
    /** Per leg, the end of the stride in "last stride", s. */
    this.lastShownEnd = {};
  }

  async start(replay) {
    const { strides, max_bridge_s } = await worker.request({ op: 'start', options: {}, streaming: STREAMING_OPTIONS, replay });
    $('#live-view').hidden = false;
    $('#strides tbody').replaceChildren();
    for (const leg of LEGS.filter((leg) => chosen[leg])) {
      const capture = new LegCapture(this, leg, chosen[leg], this.nextSegment[leg] ?? 0, max_bridge_s);
      capture.plot = new LivePlot($(`#plot-${leg}`), leg, capture.rate_hz, max_bridge_s);
      this.legs[leg] = capture;
    }
    for (const stride of strides) this.addStride(stride);
    this.recording = true;
    this.store.onCommitted = (packets) => ($('#stop').dataset.committedPackets = packets);
    await Promise.all(Object.values(this.legs).map((capture) => capture.link.start()));
    this.calibrate();
  }

  calibrate() {
    const banner = $('#banner');
    const until = performance.now() + CALIBRATION_S * 1000;
    const tick = () => {
      const left = Math.ceil((until - performance.now()) / 1000);
      if (left > 0 && this.recording) {
        banner.textContent = `Stand still… ${left}`;
        setTimeout(tick, 200);
      } else if (this.recording) {
        banner.textContent = 'Walk now';
      }
    };
    tick();
  }

  onSamples(capture, reply) {
    capture.showSamples(reply);
    if (reply.mounting) this.showMounting(capture.leg, reply.mounting);
    for (const stride of reply.strides) this.addStride(stride);
  }

  showMounting(leg, mounting) {
    const axis = (v) => v.map((x) => formatNumber(x, 2)).join(', ');
    const energy = mounting.sagittal_energy_fraction;
    const list = $('#mounting');
    const term = document.createElement('dt');
    term.textContent = `${leg} mounting`;
    const detail = document.createElement('dd');
    detail.dataset.leg = leg;
    detail.textContent = `along the shank (${axis(mounting.normal)}), rotation axis (${axis(mounting.sagittal)})${
      energy == null ? '' : `, ${formatNumber(100 * energy, 0)} % of the rotation sagittal`
    }`;
    list.append(term, detail);
  }

  /** The mountings as the command line takes them, to re-analyse the export with the live numbers. */
  showMountingSpecs(mounting) {
    for (const leg of LEGS) {
      const detail = $(`#mounting dd[data-leg="${leg}"]`);
      if (!detail || !mounting[leg]) continue;
      detail.dataset.spec = mounting[leg];
      detail.append(document.createElement('br'), `command line: --mounting-${leg} "${mounting[leg]}"`);
    }
  }

  /**
   * Shows a stride of the streaming analysis. A provisional one (an early
   * report, src/streaming.rs) is shown at once in italics; the final report
   * of the same stride replaces it once nothing later in the walk can
   * change it (about 12 s later, or at Stop), and every provisional row of
   * the leg up to a final stride's end goes then.
   */
  addStride({ leg, stride, provisional }) {
    const row = document.createElement('tr');
    const spansGap = this.legs[leg]?.spansGap(stride);
    row.className = [stride.valid ? 'valid' : 'rejected', spansGap ? 'gap' : '', provisional ? 'provisional' : '']
      .join(' ')
      .trim();
    if (provisional) row.title = 'provisional: confirmed by the settled analysis about 12 s later, or at Stop';
    row.dataset.leg = leg;
    row.dataset.start = stride.start_s;
    row.dataset.end = stride.end_s;
    if (stride.speed_mps != null) row.dataset.speed = stride.speed_mps;
    // Latency on screen: from the stride's closing event to this row, s;
    // `shownLatency`: to the first row of this stride, provisional or not.
    if (this.recording) row.dataset.latency = sessionTime(this.started_ms) - stride.end_s;
    if (!provisional) {
      for (const early of document.querySelectorAll(`#strides tbody tr.provisional[data-leg="${leg}"]`)) {
        if (Number(early.dataset.end) > stride.end_s + 1e-6) continue;
        if (Math.abs(Number(early.dataset.start) - stride.start_s) < 1e-6 && early.dataset.latency !== undefined) {
          row.dataset.shownLatency = early.dataset.latency;
        }
        early.remove();
      }
    }
    if (row.dataset.shownLatency === undefined && row.dataset.latency !== undefined) {
      row.dataset.shownLatency = row.dataset.latency;
    }
    const cells = [
      leg,
      formatNumber(stride.start_s, 2),
      formatNumber(stride.duration_s, 2),
      formatNumber(stride.speed_mps, 2),
      formatNumber(stride.stride_length_m, 2),
      formatNumber(stride.stance_pct, 1),
      stride.reject_reason ?? '',
    ];
    for (const text of cells) {
      const cell = document.createElement('td');
      cell.textContent = text;
      row.append(cell);
    }
    // Final rows go before the early ones still waiting (newer strides).
    const tbody = $('#strides tbody');
    tbody.insertBefore(row, provisional ? null : tbody.querySelector('tr.provisional'));
    // Valid strides on screen, early reports included: a final row
    // replaces its early one, so none counts twice.
    $('[data-field="valid-count"]').textContent = tbody.querySelectorAll('tr.valid').length;
    // The newest stride, early report or final: a final report of an older
    // stride (it comes some ten strides later) does not take its place.
    if (stride.valid && stride.end_s >= (this.lastShownEnd[leg] ?? -Infinity)) {
      this.lastShownEnd[leg] = stride.end_s;
      $(`[data-field="${leg}-last"]`).textContent = `${formatNumber(stride.speed_mps, 2)} m/s · ${formatNumber(stride.stride_length_m, 2)} m`;
    }
  }

  async stop() {
    this.recording = false;
    $('#banner').textContent = 'Finishing…';
    await Promise.all(Object.values(this.legs).map((capture) => capture.link.stop()));
    for (const capture of Object.values(this.legs)) capture.flushQueue();
    await this.store.flush();
    const { strides, csv, batch_options } = await worker.request({ op: 'finish' });
    for (const stride of strides) this.addStride(stride);
    // The session's end settled every stride: early reports left over had
    // no final counterpart (the settled filters moved a boundary).
    for (const early of document.querySelectorAll('#strides tbody tr.provisional')) early.remove();
    $('[data-field="valid-count"]').textContent = document.querySelectorAll('#strides tbody tr.valid').length;
    this.showMountingSpecs(batch_options.mounting);
    const protocol = {
      stopwatch_s: $('#protocol').value === 'tenmwt' ? stopwatch.elapsed_s : null,
      cadence: metronome.running ? metronome.cadence : null,
    };
    metronome.stop();
    await this.store.updateSession(this.id, { ended_ms: Date.now(), mounting: batch_options.mounting, ...protocol });
    $('#banner').textContent = 'Recorded. The full analysis of the walk is below.';
    pendingReport = { id: this.id, ...protocol };
    // A one-leg file does not say which leg it is; its name does.
    const legs = Object.keys(this.legs);
    await showResults(csv, legs.length === 1 ? `${this.id}-${legs[0]}` : this.id);
  }
}

/** The batch analysis of a recorded session, in the file analysis' own views. */
async function showResults(csv, name) {
  $('#results').hidden = false;
  const analyzer = $('#analyzer');
  await analyzer.addFiles([new File([csv], `${name}.csv`, { type: 'text/csv' })]);
  await analyzer.analyze();
}

/** The protocol's part of the results: the 10MWT trial, the cadence achieved. */
async function reportProtocol(result) {
  if (!pendingReport) return;
  const { id, stopwatch_s, cadence } = pendingReport;
  pendingReport = null;
  if (cadence) {
    const achieved = ['left', 'right']
      .filter((leg) => result.legs[leg])
      .map((leg) => `${leg} ${formatNumber(result.legs[leg].summary.cadence_steps_per_min, 0)}`);
    $('#cadence-report').textContent = `Metronome at ${cadence} steps/min; cadence achieved: ${achieved.join(', ')} steps/min.`;
  }
  if (stopwatch_s) {
    saveTrial({ session: id, stopwatch_s, imu_mps: imuSpeed(result) });
    await showTrials();
  }
}

/** The 10MWT trials with their agreement (Bland–Altman from the core). */
async function showTrials() {
  const trials = loadTrials();
  $('#trials-card').hidden = trials.length === 0 && $('#protocol').value !== 'tenmwt';
  $('#trials tbody').replaceChildren(
    ...trials.map((trial, i) => {
      const row = document.createElement('tr');
      const reference = TEST_DISTANCE_M / trial.stopwatch_s;
      for (const text of [
        i + 1,
        formatNumber(trial.stopwatch_s, 2),
        formatNumber(reference, 2),
        formatNumber(trial.imu_mps, 2),
        formatNumber(reference - trial.imu_mps, 2),
      ]) {
        const cell = document.createElement('td');
        cell.textContent = text;
        row.append(cell);
      }
      return row;
    }),
  );
  const paired = trials.filter((trial) => Number.isFinite(trial.imu_mps));
  const agreement = $('#agreement');
  if (paired.length < 2) {
    agreement.textContent = 'Agreement needs at least two trials.';
    return;
  }
  const stats = await worker.request({
    op: 'bland-altman',
    estimates: paired.map((trial) => trial.imu_mps),
    references: paired.map((trial) => TEST_DISTANCE_M / trial.stopwatch_s),
  });
  agreement.textContent = `Stopwatch − IMU over ${stats.n} trials: mean ${formatNumber(stats.bias, 3)} m/s, SD ${formatNumber(
    stats.sd,
    3,
  )} m/s, 95 % limits of agreement ${formatNumber(stats.lower_limit, 3)} to ${formatNumber(stats.upper_limit, 3)} m/s.`;
}

function toggleStopwatch() {
  const button = $('#stopwatch');
  if (stopwatch.running) {
    stopwatch.stop();
    button.textContent = 'Restart stopwatch (0 m line)';
  } else {
    stopwatch.start();
    button.textContent = 'Stop stopwatch (10 m line)';
    const show = () => {
      $('#stopwatch-time').textContent = `${formatNumber(stopwatch.reading(), 2)} s`;
      if (stopwatch.running) requestAnimationFrame(show);
    };
    show();
  }
}

async function toggleMetronome() {
  const button = $('#metronome');
  try {
    if (metronome.running) metronome.stop();
    else await metronome.start(Number($('#cadence').value));
    showError('');
  } catch (error) {
    showError(error.message);
  }
  button.textContent = metronome.running ? `Stop metronome (${metronome.cadence} steps/min)` : 'Start metronome';
  button.setAttribute('aria-pressed', String(metronome.running));
}

function showProtocol() {
  $('#stopwatch-row').hidden = $('#protocol').value !== 'tenmwt';
  showTrials().catch((error) => showError(error.message));
}

/** Next segment number per leg of a stored session (one past the last stored). */
function nextSegments(batches) {
  const next = {};
  for (const batch of batches) next[batch.leg] = Math.max(next[batch.leg] ?? 0, batch.segment + 1);
  return next;
}

/** A stored session's bytes in the form the worker replays. */
function replayOf(stored, batches) {
  const rates = Object.fromEntries(Object.entries(stored.kinds).map(([leg, kind]) => [leg, DEVICE_KINDS[kind].rate_hz]));
  return { batches, kinds: stored.kinds, rates };
}

async function startRecording() {
  showError('');
  const store = await storeReady;
  $('#start').disabled = true;
  try {
    let replay = null;
    let next = {};
    if (session && !session.recording) {
      // Resuming a stored session: its bytes first, then new ones.
      const batches = await store.batches(session.id);
      replay = replayOf(session, batches);
      next = nextSegments(batches);
      session = new Recording(store, await store.session(session.id), next);
    } else {
      const started_ms = Date.now();
      const legs = LEGS.filter((leg) => chosen[leg]);
      const kinds = Object.fromEntries(legs.map((leg) => [leg, chosen[leg].kind]));
      const devices = Object.fromEntries(legs.map((leg) => [leg, { ...deviceIdentity(chosen[leg]), label: sensorLabel(leg) }]));
      const stored = await store.createSession({ id: `session-${started_ms}`, started_ms, kinds, devices });
      session = new Recording(store, stored, next);
    }
    $('#stop').disabled = false;
    $('#stopwatch').disabled = false;
    await session.start(replay);
    listSessions();
  } catch (error) {
    showError(error.message);
    $('#start').disabled = false;
  }
}

async function stopRecording() {
  $('#stop').disabled = true;
  try {
    await session.stop();
  } catch (error) {
    showError(error.message);
  }
  session = null;
  $('#stopwatch').disabled = true;
  $('#start').textContent = 'Start recording';
  $('#start').disabled = Object.keys(chosen).length === 0;
  listSessions();
}

function download(name, text) {
  const url = URL.createObjectURL(new Blob([text], { type: 'text/csv' }));
  const link = Object.assign(document.createElement('a'), { href: url, download: name });
  link.click();
  setTimeout(() => URL.revokeObjectURL(url), 0);
}

async function exportSession(stored) {
  const store = await storeReady;
  const { csv } = await worker.request({ op: 'export', ...replayOf(stored, await store.batches(stored.id)) });
  download(`${stored.id}.csv`, csv);
}

async function listSessions() {
  const store = await storeReady;
  const list = $('#sessions');
  const items = [];
  for (const stored of await store.sessions()) {
    const batches = await store.batches(stored.id);
    const packets = batches.reduce((sum, batch) => sum + batch.lengths.length, 0);
    const item = document.createElement('li');
    item.dataset.session = stored.id;
    item.dataset.packets = packets;
    const text = document.createElement('span');
    const legs = Object.entries(stored.kinds)
      .map(([leg, kind]) => `${leg}: ${[stored.devices?.[leg]?.label, DEVICE_KINDS[kind]?.label ?? kind].filter(Boolean).join(' · ')}`)
      .join(', ');
    const recordingNow = session?.recording && session.id === stored.id;
    const state = stored.ended_ms ? '' : recordingNow ? ' · recording now' : ' · not finished';
    text.textContent = `${new Date(stored.started_ms).toLocaleString()} · ${legs}${recordingNow ? '' : ` · ${packets} packets`}${state}`;
    const button = (label, role, action) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = label;
      b.dataset.role = role;
      b.addEventListener('click', action);
      return b;
    };
    item.append(text, button('Export CSV', 'export', () => exportSession(stored).catch((e) => showError(e.message))));
    if (!stored.ended_ms && !session?.recording) {
      item.append(
        button('Resume', 'resume', () => resume(stored).catch((error) => showError(error.message))),
      );
    }
    if (!recordingNow) {
      item.append(
        button('Delete', 'delete', async () => {
          if (!confirm('Delete this recording from this device?')) return;
          await store.deleteSession(stored.id);
          listSessions();
        }),
      );
    }
    items.push(item);
  }
  list.replaceChildren(...items);
}

$('#transport').addEventListener('change', fillKinds);
$('#protocol').addEventListener('change', showProtocol);
$('#stopwatch').addEventListener('click', toggleStopwatch);
$('#metronome').addEventListener('click', toggleMetronome);
$('#clear-trials').addEventListener('click', () => {
  clearTrials();
  showTrials();
});
$('#analyzer').addEventListener('shankgait-result', (event) => reportProtocol(event.detail.result).catch((error) => showError(error.message)));
const filing = new FilingPanel($('#filing'), { testFor: () => ($('#protocol').value === 'tenmwt' ? '10mwt' : 'free-walk') });
$('#analyzer').addEventListener('shankgait-result', (event) => filing.offer(event.detail));
for (const leg of LEGS) sensorCard(leg).querySelector('.pick').addEventListener('click', () => choose(leg));
for (const leg of LEGS) setUpRenaming(leg);
$('#start').addEventListener('click', startRecording);
$('#stop').addEventListener('click', stopRecording);
showLastDevice();
showProtocol();
listSessions().catch((error) => showError(`The recording store is unavailable: ${error.message}`));
