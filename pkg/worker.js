// The Web Worker that owns the WebAssembly module, so that parsing and
// estimation never block the page (the squoosh pattern: WASM behind a worker,
// a small message protocol, a thin UI boundary). No estimation happens here:
// this file only moves bytes into the core and results out of it.
//
// Protocol (every request carries an `id`; replies echo it):
//   → {id, op: 'defaults'}                         ← {id, kind: 'done', value: {options, models, biases, references, thresholds}}
//   → {id, op: 'mounting', spec}                   ← {id, kind: 'done', value: description}
//   → {id, op: 'inspect', name, data}              ← {id, kind: 'done', value: {layout, mapping}}
//   → {id, op: 'analyze', files: {two_leg?, left?, right?}, options}
//        files[slot] = {name, data}; data is a Blob, ArrayBuffer or Uint8Array
//                                                  ← {id, kind: 'progress', fraction, stage,
//                                                       bytesRead, bytesTotal, elapsedSeconds, remainingSeconds} …
//                                                  ← {id, kind: 'partial', value: {days}} … (see gatherCompletedDays)
//                                                  ← {id, kind: 'done', value: {result, traces}}
//   → {id, op: 'example', hours, options}           ← progress, partial and done as for 'analyze':
//                                                    a simulated free-living recording, made and analysed in the core
//   → {id, op: 'profiles', leg, stride}            ← {id, kind: 'done', value: [profile…]}
//   any failure                                    ← {id, kind: 'error', message, fatal}
// `fatal: true` means the module trapped (a panic); the client then replaces
// this worker, so one bad input never leaves a dead module behind.
//
// Every input is read as a stream — a Blob through `Blob.stream()`, a buffer
// in slices — and pushed into the core's `FileAnalysis` chunk by chunk, so a
// recording of any length (a week of free living, gigabytes) is analysed in
// the core's bounded memory and never held whole on either side. Cancelling
// is terminating this worker (`WorkerClient.request`'s signal), which frees
// its memory at once.

import init, * as core from './shankgait.js';
import { ReadProgress } from './progress.js';

const ready = init();
/** Global the panic hook in src/wasm.rs writes the panic message to (read
 * here without calling into the trapped module again). */
const PANIC_MESSAGE_GLOBAL = '__shankgaitPanicMessage';
/** The last analysis, kept so a stride's velocity profiles can be asked for later. */
let analysis = null;

/** A Uint8Array over an ArrayBuffer or a view, without a copy. */
function bufferView(data) {
  if (data instanceof ArrayBuffer) return new Uint8Array(data);
  if (ArrayBuffer.isView(data)) return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  throw new Error('an input must be a File/Blob, an ArrayBuffer or a Uint8Array');
}

/**
 * Slices a buffer input is read in, bytes: `Blob.stream()` gives chunks of
 * its own size (64 KiB in Chromium); each push and `readSoFar` crosses into
 * WebAssembly, so larger slices cost less.
 */
const BUFFER_CHUNK_BYTES = 1 << 20;

/** An input's bytes as a stream: a Blob's own, or slices (views, not copies) of a buffer. */
function streamOf(data) {
  if (data instanceof Blob) return data.stream();
  const bytes = bufferView(data);
  let start = 0;
  return new ReadableStream({
    pull(controller) {
      if (start >= bytes.length) {
        controller.close();
        return;
      }
      controller.enqueue(bytes.subarray(start, start + BUFFER_CHUNK_BYTES));
      start += BUFFER_CHUNK_BYTES;
    },
  });
}

const sizeOf = (data) => (data instanceof Blob ? data.size : bufferView(data).byteLength);

/**
 * Free the worker's copy of a buffer input once the core has read it.
 * Detaching the buffer releases it at once; merely dropping the reference
 * left it to a garbage collection that does not come while the analysis
 * runs (measured: the whole 89 MB of the one-hour file held to the end).
 * The buffer is the worker's own — a copy or transfer of the caller's — so
 * nobody else sees it detached. A SharedArrayBuffer is the caller's too and
 * is left alone.
 */
function release(data) {
  if (data instanceof Blob) return;
  const { buffer } = bufferView(data);
  if (buffer instanceof ArrayBuffer) buffer.transfer(0);
}

/**
 * A reader that fills one buffer of BUFFER_CHUNK_BYTES over and over (a
 * BYOB reader), so reading a file allocates nothing per chunk: with the
 * default reader every chunk was a new buffer left to the garbage
 * collector, and the worker held 36 MB of them for a 147 MB file, 86 MB
 * for 320 MB (measured). Null when the stream cannot be read so.
 */
function ownBufferReader(stream) {
  try {
    const reader = stream.getReader({ mode: 'byob' });
    let buffer = new ArrayBuffer(BUFFER_CHUNK_BYTES);
    return {
      async read() {
        const next = await reader.read(new Uint8Array(buffer));
        if (!next.done) buffer = next.value.buffer;
        return next;
      },
    };
  } catch {
    return null;
  }
}

/**
 * One input's bytes, chunk by chunk; a buffer is released once read. A
 * chunk is valid until the next is asked for (the core copies it in).
 */
async function* chunksOf(data) {
  const stream = streamOf(data);
  const reader = (data instanceof Blob && ownBufferReader(stream)) || stream.getReader();
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    yield value;
  }
  release(data);
}

/** Detection reads the first 20 000 rows; 4 MiB holds them for any usual layout. */
const INSPECT_BYTES = 4 * 1024 * 1024;

/** The gzip magic bytes (RFC 1952). */
const GZIP_MAGIC = [0x1f, 0x8b];

/**
 * The first INSPECT_BYTES of a stream (fewer when it ends first); the
 * stream is then cancelled, so the rest of the file is never read.
 */
async function firstBytes(stream) {
  const head = new Uint8Array(INSPECT_BYTES);
  let length = 0;
  const reader = stream.getReader();
  while (length < INSPECT_BYTES) {
    const { value, done } = await reader.read();
    if (done) break;
    const take = Math.min(value.length, INSPECT_BYTES - length);
    head.set(value.subarray(0, take), length);
    length += take;
  }
  await reader.cancel();
  return head.subarray(0, length);
}

/**
 * The first whole lines of a file, up to INSPECT_BYTES of its text. A
 * gzipped file (told by its content, as the core tells it) is unpacked
 * here for detection only, with the browser's own DecompressionStream: the
 * analysis hands the compressed bytes to the core, which unpacks them itself.
 */
async function headOf(data) {
  let bytes = await firstBytes(streamOf(data));
  if (GZIP_MAGIC.every((byte, i) => bytes[i] === byte)) {
    bytes = await firstBytes(streamOf(data).pipeThrough(new DecompressionStream('gzip')));
  }
  if (bytes.length < INSPECT_BYTES) return bytes;
  return bytes.subarray(0, bytes.lastIndexOf(10) + 1);
}

/** A plain, transferable copy of a trace object built by the binding. */
function collectTraces(handle, transfer) {
  const traces = {};
  for (const leg of ['left', 'right']) {
    const trace = handle.omegaTrace(leg);
    if (trace) {
      traces[leg] = trace;
      transfer.push(trace.omega_dps.buffer);
    }
  }
  return traces;
}

/**
 * The file to read next: with a left and a right file, the one whose leg the
 * core has read less far (by the time of its newest sample), so both legs
 * advance together and neither leg's samples pile up in the core's window
 * waiting for the other's. A leg not started yet is behind every other.
 */
function fileToRead(open, soFar) {
  const newest = (input) => (input.leg ? soFar[input.leg]?.newest_s ?? -Infinity : -Infinity);
  return open.reduce((behind, input) => (newest(input) < newest(behind) ? input : behind));
}

/** Progress messages at most this often, ms: often enough for a live clock. */
const PROGRESS_INTERVAL_MS = 250;
/** Partial results at most this often, ms: a day takes far longer to read. */
const PARTIAL_INTERVAL_MS = 2000;

/**
 * The place for results filling in as days complete. The core's
 * `FileAnalysis.completedDays()` returns every day completed so far — days
 * whose outcomes nothing later in the recording can change — as
 * `{left, right}`, each an array of conventions §4.1 `real_world.per_day`
 * entries; they replace those in `days`.
 * @returns {boolean} whether new days came.
 */
function gatherCompletedDays(run, days) {
  const fresh = run.completedDays();
  let added = false;
  for (const leg of ['left', 'right']) {
    const completed = fresh?.[leg] ?? [];
    if (completed.length > (days[leg]?.length ?? 0)) {
      days[leg] = completed;
      added = true;
    }
  }
  return added;
}

/** The next chunk of an input; a failed read names the file, as the core's messages do. */
async function nextChunk(input) {
  try {
    return await input.chunks.next();
  } catch (error) {
    throw new Error(`${input.name}: the file could not be read (${error?.message ?? error})`);
  }
}

/**
 * Stream every input into one FileAnalysis and finish it.
 * @param {object} files `{two_leg?, left?, right?}`, each `{name, data}`.
 * @param {object} options AnalysisOptions.
 * @param {(message: object) => void} reply posts progress and partial messages.
 */
async function analyzeStreamed(files, options, reply) {
  const run = new core.FileAnalysis(options);
  try {
    const inputs = Object.entries(files)
      .filter(([, file]) => file)
      .map(([slot, file]) => ({
        index: run.open(slot, file.name),
        name: file.name,
        leg: slot === 'two_leg' ? null : slot,
        chunks: chunksOf(file.data),
        size: sizeOf(file.data),
      }));
    const meter = new ReadProgress(inputs.reduce((sum, input) => sum + input.size, 0));
    let bytesRead = 0;
    let lastProgress = -Infinity;
    let lastPartial = performance.now();
    const days = {};
    const reportProgress = (stage) => {
      const measured = meter.update(bytesRead);
      const fraction = measured.bytesTotal > 0 ? bytesRead / measured.bytesTotal : 0;
      reply({ kind: 'progress', fraction, stage, ...measured });
    };
    reportProgress('reading and analysing');
    let open = inputs;
    while (open.length) {
      const input = open.length === 1 ? open[0] : fileToRead(open, run.readSoFar());
      const { value, done } = await nextChunk(input);
      if (done) {
        run.endFile(input.index);
        open = open.filter((other) => other !== input);
        continue;
      }
      run.push(input.index, value);
      bytesRead += value.byteLength;
      const now = performance.now();
      if (now - lastProgress >= PROGRESS_INTERVAL_MS) {
        lastProgress = now;
        reportProgress('reading and analysing');
      }
      if (now - lastPartial >= PARTIAL_INTERVAL_MS) {
        lastPartial = now;
        if (gatherCompletedDays(run, days)) reply({ kind: 'partial', value: { days } });
      }
    }
    reportProgress('estimating the last strides and the outcomes');
    const handle = run.finish();
    run.free();
    return handle;
  } catch (error) {
    // A trapped module is never called again, not even to free.
    if (!(error instanceof WebAssembly.RuntimeError)) run.free();
    throw error;
  }
}

/**
 * What a patient's visit keeps of the analysis (src/longitudinal/), or
 * null when it has no valid stride and so nothing to keep.
 */
function visitSummaryOf(analysis) {
  try {
    return analysis.visitSummary();
  } catch {
    return null;
  }
}

async function handle(request, reply) {
  await ready;
  switch (request.op) {
    case 'defaults':
      return {
        value: {
          options: core.defaultOptions(),
          models: core.errorModels(),
          biases: core.biasHypotheses(),
          references: core.pendulumReferences(),
          thresholds: core.changeThresholds('stroke'),
        },
      };
    case 'mounting':
      return { value: core.describeMounting(request.spec) };
    case 'inspect': {
      return { value: core.inspect(request.name, await headOf(request.data)) };
    }
    case 'analyze': {
      analysis?.free();
      analysis = null;
      analysis = await analyzeStreamed(request.files, request.options ?? {}, reply);
      const transfer = [];
      const traces = collectTraces(analysis, transfer);
      return { value: { result: analysis.result(), traces, visitSummary: visitSummaryOf(analysis) }, transfer };
    }
    case 'example': {
      // The example day is simulated and analysed by the core as it is
      // made (src/wasm.rs analyzeExampleDay): no file is stored or read.
      analysis?.free();
      analysis = null;
      const onProgress = (fraction, stage) => reply({ kind: 'progress', fraction, stage });
      const onDays = (days) => reply({ kind: 'partial', value: { days } });
      analysis = core.analyzeExampleDay(request.hours, request.options ?? {}, onProgress, onDays);
      const transfer = [];
      const traces = collectTraces(analysis, transfer);
      return { value: { result: analysis.result(), traces, visitSummary: visitSummaryOf(analysis) }, transfer };
    }
    case 'compareVisits':
      return { value: core.compareVisits(request.visits, request.population) };
    case 'profiles': {
      if (!analysis) throw new Error('analyse a recording before asking for a stride’s velocity profile');
      const profiles = analysis.velocityProfiles(request.leg, request.stride);
      return { value: profiles, transfer: profiles.flatMap((p) => [p.t_s.buffer, p.vx_mps.buffer, p.vy_mps.buffer]) };
    }
    default:
      throw new Error(`unknown request '${request.op}'`);
  }
}

self.addEventListener('message', async (event) => {
  const request = event.data;
  const reply = (message, transfer = []) => self.postMessage({ id: request.id, ...message }, transfer);
  try {
    const { value, transfer } = await handle(request, reply);
    reply({ kind: 'done', value }, transfer);
  } catch (error) {
    // A trap (RuntimeError) means Rust panicked; the panic hook left its message.
    const fatal = error instanceof WebAssembly.RuntimeError;
    const message = fatal
      ? `internal error in the analysis (please report it): ${self[PANIC_MESSAGE_GLOBAL] ?? error.message}`
      : String(error?.message ?? error);
    reply({ kind: 'error', message, fatal });
  }
});
