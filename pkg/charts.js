// The result plots, drawn with uPlot (vendored by scripts/build-web.sh from
// npm into ./vendor/): ω over time with the gait events (conventions §1,
// thesis 4.2), speed per stride, and one stride's velocity under each error
// model (thesis Fig. 5.2/5.5), and a patient's metrics across visits. Only
// data shaping happens here.

import uPlot from './vendor/uPlot.esm.js';
import { mergeIndices, minMaxIndices } from './decimate.js';

/** Okabe–Ito colours: distinguishable with the common colour-vision deficiencies. */
export const LEG_COLORS = { left: '#0072B2', right: '#D55E00' };
const EVENT_COLORS = { toeOff: '#E69F00', heelStrike: '#009E73', vertical: '#555555' };
const MODEL_COLORS = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9'];
const REJECTED_FILL = 'rgba(213, 94, 0, 0.10)';

/** A chart that follows its container's width. */
function responsiveChart(container, options, data) {
  const width = () => Math.max(280, container.clientWidth);
  // A static legend: live cursor values in the legend distract more than they help here.
  const chart = new uPlot({ legend: { live: false }, ...options, width: width() }, data, container);
  const observer = new ResizeObserver(() => chart.setSize({ width: width(), height: options.height }));
  observer.observe(container);
  return {
    chart,
    destroy() {
      observer.disconnect();
      chart.destroy();
    },
  };
}

/** Index of the trace sample nearest to a time, or -1 outside the trace. */
function sampleIndex(trace, time_s) {
  const index = Math.round((time_s - trace.t0_s) * trace.sample_rate_hz);
  return Number.isFinite(time_s) && index >= 0 && index < trace.omega_dps.length ? index : -1;
}

/**
 * Samples of ω reduced to pixel columns in one task: about 12 ms the first
 * time, before the JIT compiles the loop (0.6 µs a sample interpreted), and
 * well under a millisecond after.
 */
const REDUCED_PER_TASK = 20_000;

/** Diameter of an event marker on the ω plot, CSS px. */
const MARKER_SIZE_PX = 8;

const markerSeries = (label, color) => ({
  label,
  stroke: color,
  fill: color,
  paths: () => null,
  points: { show: true, size: MARKER_SIZE_PX, stroke: color, fill: color },
});

/**
 * ω over time for one leg with toe off, heel strike and shank-vertical events,
 * rejected strides shaded.
 * @param {HTMLElement} container
 * @param {string} leg 'left' | 'right'
 * @param {{t0_s: number, sample_rate_hz: number, omega_dps: Float32Array}} trace
 * @param {object} legResult conventions §4 leg object
 * @param {() => Promise<boolean>} superseded yields to the page between
 *   reducing the trace and drawing it, and says whether the chart is no
 *   longer wanted (then null is returned)
 */
export async function omegaChart(container, leg, trace, legResult, superseded) {
  const { omega_dps: omega, t0_s, sample_rate_hz } = trace;
  const n = omega.length;
  const timeAt = (k) => t0_s + k / sample_rate_hz;
  const strides = legResult.strides;
  const verticals = [...new Set(strides.flatMap((s) => [s.start_s, s.end_s]))];
  const rejected = strides.filter((s) => !s.valid);
  // The events' samples are drawn at every zoom, so that no marker is lost.
  const events = [strides.map((s) => s.toe_off_s), strides.map((s) => s.heel_strike_s), verticals].map(
    (times) => new Set(times.map((time) => sampleIndex(trace, time)).filter((k) => k >= 0)),
  );
  const eventsByKind = events.map((set) => [...set].sort((a, b) => a - b));
  // Samples first..last − 1 reduced to the plot's pixel columns
  // (decimate.js), with the events among them and the trace's two ends (so
  // that resetting the zoom returns to the whole trace). Of the events of
  // one kind, the first of each band half a marker wide is drawn: circles
  // closer than that merge into one on screen anyway (an hour holds 10 000
  // events, which would take a frame's time to draw as circles).
  // The span drawn, and how many samples of it: also on the container, for
  // a test to see the decimation and the zoom at work.
  let drawn = null;
  const record = (span) => {
    drawn = span;
    Object.assign(container.dataset, { samplesDrawn: span.count, samplesFrom: span.first, samplesTo: span.last });
  };
  const dataFor = (first, last, columns, reduced = minMaxIndices(omega, first, last, columns)) => {
    const bands = Math.max(1, Math.floor(columns / (MARKER_SIZE_PX / 2)));
    const columnOf = (k) => Math.floor(((k - first) * bands) / Math.max(1, last - first));
    const shown = eventsByKind.flatMap((indices) =>
      indices.filter((k, i) => k >= first && k < last && (i === 0 || indices[i - 1] < first || columnOf(indices[i - 1]) !== columnOf(k))),
    );
    const ends = n > 0 ? [0, n - 1] : [];
    const indices = mergeIndices(mergeIndices(reduced, [...new Set(shown)].sort((a, b) => a - b)), ends);
    record({ first, last, columns, count: indices.length });
    return [
      indices.map(timeAt),
      // A missing sample breaks the line (uPlot draws null as a gap).
      indices.map((k) => (Number.isNaN(omega[k]) ? null : omega[k])),
      ...events.map((set) => indices.map((k) => (set.has(k) ? omega[k] : null))),
    ];
  };
  const columns = (width) => Math.max(1, Math.round(width));
  let redrawing = false;
  // The whole trace, reduced once for the container's width (a little wider
  // than the plot) and drawn again as it is when a zoom is reset. An hour
  // is reduced REDUCED_PER_TASK samples at a time, the page answering in
  // between.
  const wholeColumns = columns(container.clientWidth);
  const columnsPerTask = Math.max(1, Math.floor((wholeColumns * REDUCED_PER_TASK) / Math.max(1, n)));
  let reduced = [];
  for (let column = 0; column < wholeColumns; column += columnsPerTask) {
    const part = { fromColumn: column, toColumn: Math.min(wholeColumns, column + columnsPerTask) };
    reduced = mergeIndices(reduced, minMaxIndices(omega, 0, n, wholeColumns, part));
    if (column + columnsPerTask < wholeColumns && (await superseded())) return null;
  }
  const whole = dataFor(0, n, wholeColumns, reduced);
  const wholeDrawn = drawn;
  if (await superseded()) return null;
  return responsiveChart(
    container,
    {
      height: 260,
      scales: { x: { time: false } },
      axes: [{ label: 'time (s)' }, { label: 'ω (deg/s)' }],
      series: [
        { label: 'time (s)' },
        { label: `ω ${leg}`, stroke: LEG_COLORS[leg], width: 1.25 },
        markerSeries('toe off', EVENT_COLORS.toeOff),
        markerSeries('heel strike', EVENT_COLORS.heelStrike),
        markerSeries('shank vertical', EVENT_COLORS.vertical),
      ],
      hooks: {
        // A zoom redraws the visible samples at full resolution, down to
        // every sample.
        setScale: [
          (u, key) => {
            if (key !== 'x' || redrawing || n === 0) return;
            const { min, max } = u.scales.x;
            const first = Math.min(n, Math.max(0, Math.floor((min - t0_s) * sample_rate_hz) - 1));
            const last = Math.min(n, Math.max(first, Math.ceil((max - t0_s) * sample_rate_hz) + 2));
            // The span already drawn with at least as many columns (the
            // first draw, made for the container's width, which is wider
            // than the plot): nothing to redraw.
            const wanted = columns(u.bbox.width / uPlot.pxRatio);
            if (drawn.first === first && drawn.last === last && drawn.columns >= wanted) return;
            // After this draw: new data resets the scale to its extent (the
            // whole trace, whose ends it holds), then the zoom is set again,
            // which finds the visible samples in the new data.
            requestAnimationFrame(() => {
              redrawing = true;
              const reset = first === 0 && last === n && wholeDrawn.columns >= wanted;
              if (reset) record(wholeDrawn);
              u.setData(reset ? whole : dataFor(first, last, wanted));
              u.setScale('x', { min, max });
              redrawing = false;
            });
          },
        ],
        drawClear: [
          (u) => {
            const { ctx, bbox } = u;
            ctx.save();
            ctx.fillStyle = REJECTED_FILL;
            for (const stride of rejected) {
              const x0 = u.valToPos(stride.start_s, 'x', true);
              const x1 = u.valToPos(stride.end_s, 'x', true);
              ctx.fillRect(x0, bbox.top, x1 - x0, bbox.height);
            }
            ctx.restore();
          },
        ],
      },
    },
    whole,
  );
}

/**
 * Speed of each valid stride over time, one line per leg.
 * @param {HTMLElement} container
 * @param {object} result conventions §4 result
 */
export function strideSpeedChart(container, result) {
  const legs = ['left', 'right'].filter((leg) => result.legs[leg]);
  const points = legs.flatMap((leg) =>
    result.legs[leg].strides.filter((s) => s.valid).map((s) => ({ leg, t: s.start_s, v: s.speed_mps })),
  );
  points.sort((a, b) => a.t - b.t);
  const data = [points.map((p) => p.t), ...legs.map((leg) => points.map((p) => (p.leg === leg ? p.v : null)))];
  return responsiveChart(
    container,
    {
      height: 220,
      scales: { x: { time: false } },
      axes: [{ label: 'stride start (s)' }, { label: 'speed (m/s)' }],
      series: [
        { label: 'start (s)' },
        ...legs.map((leg) => ({
          label: leg,
          stroke: LEG_COLORS[leg],
          width: 2,
          spanGaps: true,
          points: { show: true, size: 7, fill: LEG_COLORS[leg] },
        })),
      ],
    },
    data,
  );
}

/**
 * One stride's velocity (v_x and v_y) under each error model, as in thesis
 * Fig. 5.2/5.5. Every profile is on the same time grid (the stride's samples).
 * @param {HTMLElement} container
 * @param {Array<{model: string, t_s: Float64Array, vx_mps: Float64Array, vy_mps: Float64Array}>} profiles
 * @param {'vx_mps'|'vy_mps'} component
 */
export function profileChart(container, profiles, component) {
  const axisLabel = component === 'vx_mps' ? 'forward velocity vₓ (m/s)' : 'vertical velocity v_y (m/s)';
  return responsiveChart(
    container,
    {
      height: 220,
      scales: { x: { time: false } },
      axes: [{ label: 'time in stride (s)' }, { label: axisLabel }],
      series: [
        { label: 't (s)' },
        ...profiles.map((p, i) => ({ label: p.model, stroke: MODEL_COLORS[i % MODEL_COLORS.length], width: 2 })),
      ],
    },
    [profiles[0]?.t_s ?? [], ...profiles.map((p) => p[component])],
  );
}

/** Draws a vertical line at x = `value` across the plot area. */
function verticalMark(u, value, color, dash) {
  if (!Number.isFinite(value)) return;
  const { ctx, bbox } = u;
  const x = u.valToPos(value, 'x', true);
  ctx.save();
  ctx.strokeStyle = color;
  ctx.lineWidth = 2 * uPlot.pxRatio;
  ctx.setLineDash(dash.map((d) => d * uPlot.pxRatio));
  ctx.beginPath();
  ctx.moveTo(x, bbox.top);
  ctx.lineTo(x, bbox.top + bbox.height);
  ctx.stroke();
  ctx.restore();
}

/** Dash patterns of the distribution's marks: SV95C solid, the median dashed. */
const MARK_DASHES = { p95: [], median: [6, 4] };

/**
 * The distribution of stride velocity per leg (counts per bin, drawn as a
 * histogram outline), with SV95C and the median of each leg marked.
 * @param {HTMLElement} container
 * @param {{binWidth: number, legs: Array<{leg: string, counts: number[], p95: number|null, median: number|null}>}} data
 *   counts on the shared bins [k·binWidth, (k+1)·binWidth).
 */
export function velocityHistogramChart(container, { binWidth, legs }) {
  const bins = Math.max(1, ...legs.map((l) => l.counts.length));
  // A step outline needs the right edge of the last bin too.
  const edges = Array.from({ length: bins + 1 }, (_, k) => k * binWidth);
  const series = legs.map(({ counts }) => edges.map((_, k) => counts[k] ?? 0));
  return responsiveChart(
    container,
    {
      height: 240,
      scales: { x: { time: false } },
      axes: [{ label: 'stride velocity (m/s)' }, { label: 'strides' }],
      series: [
        { label: 'velocity (m/s)' },
        ...legs.map(({ leg }) => ({
          label: leg,
          stroke: LEG_COLORS[leg],
          fill: `${LEG_COLORS[leg]}22`,
          width: 2,
          paths: uPlot.paths.stepped({ align: 1 }),
          points: { show: false },
        })),
      ],
      hooks: {
        draw: [
          (u) => {
            for (const { leg, p95, median } of legs) {
              verticalMark(u, p95, LEG_COLORS[leg], MARK_DASHES.p95);
              verticalMark(u, median, LEG_COLORS[leg], MARK_DASHES.median);
            }
          },
        ],
      },
    },
    [edges, ...series],
  );
}

/**
 * The walking bouts over time: per bin, a bar as high as the mean speed
 * of the bouts starting in it, one colour per leg.
 * @param {HTMLElement} container
 * @param {{x: number[], absolute: boolean, label: (x: number) => string, legs: Array<{leg: string, speedMps: (number|null)[]}>}} data
 *   `x` are the bins' starts: Unix-like seconds on the recording's clock
 *   when `absolute` (placed as UTC, where that clock's wall time already
 *   is), else hours since the start; `label` words an axis tick.
 */
export function boutTimelineChart(container, { x, absolute, label, legs }) {
  return responsiveChart(
    container,
    {
      height: 220,
      scales: { x: { time: absolute }, y: { range: (u, min, max) => [0, Math.max(max ?? 0, 0.5) * 1.05] } },
      tzDate: (seconds) => uPlot.tzDate(new Date(seconds * 1000), 'Etc/UTC'),
      axes: [
        { label: absolute ? 'clock time of the recording' : 'hours since the start', values: (u, splits) => splits.map(label) },
        { label: 'speed (m/s)' },
      ],
      series: [
        { label: absolute ? 'time' : 'hours' },
        ...legs.map(({ leg }) => ({
          label: leg,
          stroke: LEG_COLORS[leg],
          fill: `${LEG_COLORS[leg]}99`,
          width: 0,
          paths: uPlot.paths.bars({ size: [1, Infinity, 1], align: 1 }),
          points: { show: false },
        })),
      ],
    },
    [x, ...legs.map((l) => l.speedMps)],
  );
}

/** Seconds of one day: a visit's date placed at its UTC midnight. */
const DAY_S = 86_400;
const TREND_COLOR = '#00696b';

/**
 * One metric across a patient's visits (a series of the core's
 * `compareVisits` trend): each visit's mean at its date, with whiskers of
 * ± the between-stride SD.
 * @param {HTMLElement} container
 * @param {{label: string, unit: string, points: Array<{date: string, value: number|null, sd: number|null}>}} series
 */
export function trendChart(container, { label, unit, points }) {
  const x = points.map((point) => Date.parse(`${point.date}T00:00:00Z`) / 1000);
  const values = points.map((point) => point.value);
  const spread = points.flatMap(({ value, sd }) => (value == null ? [] : [value - (sd ?? 0), value + (sd ?? 0)]));
  const low = Math.min(...spread);
  const high = Math.max(...spread);
  const margin = Math.max((high - low) * 0.1, Math.abs(high) * 0.05, 1e-3);
  const drawWhiskers = (u) => {
    const { ctx } = u;
    const cap = 5 * uPlot.pxRatio;
    ctx.save();
    ctx.strokeStyle = TREND_COLOR;
    ctx.lineWidth = 1.5 * uPlot.pxRatio;
    points.forEach(({ value, sd }, i) => {
      if (value == null || sd == null) return;
      const left = u.valToPos(x[i], 'x', true);
      const bottom = u.valToPos(value - sd, 'y', true);
      const top = u.valToPos(value + sd, 'y', true);
      ctx.beginPath();
      ctx.moveTo(left, bottom);
      ctx.lineTo(left, top);
      ctx.moveTo(left - cap, bottom);
      ctx.lineTo(left + cap, bottom);
      ctx.moveTo(left - cap, top);
      ctx.lineTo(left + cap, top);
      ctx.stroke();
    });
    ctx.restore();
  };
  const axisLabel = unit ? `${label} (${unit})` : label;
  return responsiveChart(
    container,
    {
      height: 200,
      scales: {
        x: { time: true, range: () => [Math.min(...x) - 3 * DAY_S, Math.max(...x) + 3 * DAY_S] },
        y: { range: () => (spread.length ? [low - margin, high + margin] : [0, 1]) },
      },
      tzDate: (seconds) => uPlot.tzDate(new Date(seconds * 1000), 'Etc/UTC'),
      axes: [{ label: 'visit date' }, { label: axisLabel }],
      series: [
        { label: 'date' },
        { label: `${label}, mean ± SD`, stroke: TREND_COLOR, width: 2, spanGaps: true, points: { show: true, size: 8, fill: TREND_COLOR } },
      ],
      hooks: { draw: [drawWhiskers] },
    },
    [x, values],
  );
}
