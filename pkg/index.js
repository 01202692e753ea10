// shankgait for the browser: a Promise API over the analysis running in a
// Web Worker (pkg/worker.js), so callers never block their page.
//
//   import { ShankGait } from 'shankgait';
//   const gait = new ShankGait();
//   const { result } = await gait.analyze({ twoLeg: csvText }, { model: 'cabscs-sm-numeric' });
//   console.log(result.legs.left.summary.speed_mps);
//
// `result` is the conventions §4 object, the same as `shankgait analyze --format json`.
// Every input is streamed into the core chunk by chunk (a File through
// `Blob.stream()`), so recordings of any length — days of free living, many
// gigabytes — are analysed in bounded memory; `signal` cancels.

import { WorkerClient } from './worker-client.js';

/** @typedef {string | Blob | ArrayBuffer | ArrayBufferView} InputData */

const SLOTS = { twoLeg: 'two_leg', left: 'left', right: 'right' };

/**
 * Normalise one input to `{name, data}` where data can be posted to the
 * worker. Text becomes a Blob, which the worker streams like a File.
 */
function toMessageFile(input, fallbackName, transfer, transferBuffers) {
  const { name, data } =
    input && typeof input === 'object' && 'data' in input ? input : { name: input?.name, data: input };
  const file = { name: name ?? fallbackName, data };
  if (typeof data === 'string') {
    file.data = new Blob([data], { type: 'text/csv' });
  } else if (transferBuffers && data instanceof ArrayBuffer) {
    transfer.push(data);
  } else if (transferBuffers && ArrayBuffer.isView(data)) {
    transfer.push(data.buffer);
  }
  return file;
}

/**
 * One analysis worker. Requests are answered in order; a worker that hits an
 * internal error (a Rust panic) is replaced before the next request.
 */
export class ShankGait extends WorkerClient {
  /**
   * @param {{workerUrl?: string | URL}} [options] where `worker.js` is served,
   *   by default beside this module.
   */
  constructor({ workerUrl = new URL('./worker.js', import.meta.url) } = {}) {
    super(workerUrl, 'analysis');
  }

  /**
   * The core's default options and the names of the error models, of the
   * bias hypotheses (`options.bias`) and of the pendulum references
   * (`options.pendulum_reference`).
   * @returns {Promise<{options: object, models: string[], biases: string[], references: string[], thresholds: object}>}
   */
  defaults() {
    return this.request({ op: 'defaults' });
  }

  /**
   * Check a manual mounting for `options.mounting.left` / `.right` with the
   * core: resolves with its one-line description, rejects with the core's
   * message (the one the analysis would fail with).
   * @param {string} spec e.g. `"sagittal=-z,up=+x"`: the sensor axis pointing
   *   to the person's right and the one along the shank, ankle → knee.
   * @returns {Promise<string>}
   */
  describeMounting(spec) {
    return this.request({ op: 'mounting', spec });
  }

  /**
   * Detect the columns, units and sampling rate of a file (from its first
   * 4 MiB). `mapping` in the answer can be edited and passed back as
   * `options.mapping` (one mapping for all the files of a trial).
   * @param {InputData | {name: string, data: InputData}} input
   */
  inspect(input) {
    const transfer = [];
    const file = toMessageFile(input, 'input.csv', transfer, false);
    return this.request({ op: 'inspect', ...file }, { transfer });
  }

  /**
   * Analyse one two-leg file or a left and/or a right file (CSV, or CSV
   * compressed with gzip), of any length: each is streamed into the core
   * chunk by chunk; a left and a right file are read in step.
   * @param {{twoLeg?: InputData, left?: InputData, right?: InputData}} inputs
   *   each a CSV string, File/Blob, ArrayBuffer or Uint8Array, optionally
   *   wrapped as `{name, data}`; the name appears in messages.
   * @param {object} [options] AnalysisOptions (conventions §3 defaults when omitted).
   * @param {{onProgress?: (p: object) => void, onPartial?: (p: {days: object}) => void,
   *   signal?: AbortSignal, transfer?: boolean}} [control]
   *   `onProgress` gets `{fraction, stage, bytesRead, bytesTotal,
   *   elapsedSeconds, remainingSeconds}` (remainingSeconds null until
   *   estimated). `onPartial` gets the days completed so far, once the core
   *   reports them. `signal` cancels: the promise rejects with an
   *   `AbortError` and the worker is stopped, freeing its memory.
   *   `transfer: true` hands ArrayBuffers to the worker instead of copying
   *   them (they become unusable to the caller); Files and Blobs are never
   *   copied.
   * @returns {Promise<{result: object, traces: object, visitSummary: object|null}>}
   *   `visitSummary`: what a patient's visit keeps of it (null without a valid stride).
   */
  analyze(inputs, options = {}, { onProgress, onPartial, signal, transfer: transferBuffers = false } = {}) {
    const transfer = [];
    const files = {};
    for (const [key, slot] of Object.entries(SLOTS)) {
      if (inputs[key] != null) files[slot] = toMessageFile(inputs[key], `${slot}.csv`, transfer, transferBuffers);
    }
    return this.request({ op: 'analyze', files, options }, { transfer, onProgress, onPartial, signal });
  }

  /**
   * Simulate `hours` of free living (two shanks, 100 Hz, realistic sensor
   * errors, from 2026-03-02 08:00) and analyse it as it is made: a long
   * recording to try the free-living view on, with nothing stored.
   * @param {number} hours 1 to 168.
   * @param {object} [options] AnalysisOptions.
   * @param {{onProgress?: (p: object) => void, onPartial?: (p: {days: object}) => void,
   *   signal?: AbortSignal}} [control] as for `analyze`.
   * @returns {Promise<{result: object, traces: object, visitSummary: object|null}>}
   */
  analyzeExample(hours, options = {}, { onProgress, onPartial, signal } = {}) {
    return this.request({ op: 'example', hours, options }, { onProgress, onPartial, signal });
  }

  /**
   * A patient's visits over time, compared in the core (src/longitudinal/):
   * a series per metric, and the latest visit against the previous and the
   * first of its test with walking speed judged against the MDC and MCID.
   * @param {{id: string, date: string, test: string, summary: object}[]} visits
   *   `summary` as `analyze` returned it as `visitSummary`.
   * @param {'stroke'} [population]
   */
  compareVisits(visits, population = 'stroke') {
    return this.request({ op: 'compareVisits', visits, population });
  }

  /**
   * Velocity over one stride under every error model (thesis Fig. 5.2/5.5),
   * for the last analysis.
   * @param {'left'|'right'} leg
   * @param {number} stride index into `result.legs[leg].strides`
   */
  velocityProfiles(leg, stride) {
    return this.request({ op: 'profiles', leg, stride });
  }
}

/**
 * One-shot analysis in a temporary worker.
 * @param {{twoLeg?: InputData, left?: InputData, right?: InputData}} inputs
 * @param {object} [options]
 * @param {object} [control] as for `ShankGait.analyze`.
 */
export async function analyze(inputs, options = {}, control = {}) {
  const gait = new ShankGait();
  try {
    return (await gait.analyze(inputs, options, control)).result;
  } finally {
    gait.terminate();
  }
}
