// The free-living view of <shank-gait-analyzer> (./element.js): for a
// recording of hours or days, the real-world outcomes the core computed
// (conventions §4.1) — a table per leg of each day's wear and walking time,
// strides, bouts, distance, SV95C and the other centiles; the distribution
// of stride velocity with SV95C and the median marked; walking time by day
// and hour; the walking bouts over time; and what the analysis worked
// around (clock faults, non-wear, bridged gaps). Every number shown is the
// core's; the plots bin the core's strides and bouts first (./aggregate.js),
// so a week of walking draws as fast as a morning.

import { boutTimeline, countedStrides, histogram, hourlyWalking, recordingClock } from './aggregate.js';
import { LEG_COLORS, boutTimelineChart, velocityHistogramChart } from './charts.js';
import { download, element, numberSpan } from './dom.js';
import { OUTCOME_COLUMNS, boutCsv, dayCsv, formatDuration, formatNumber, formatOutcome, legsOf } from './report.js';

/**
 * Whether a result gets the free-living view rather than the trial view:
 * some leg was analysed in blocks, or its outcomes span more than one day.
 * A leg analysed in blocks (longer than 2¹⁹ samples, or in several
 * stretches: src/chunked.rs) is one the core keeps no ω trace for
 * (`AnalysisHandle.omegaTrace` is null), so the trial plots cannot be drawn;
 * `traces` are the worker's, one per leg analysed whole. Without `traces`
 * (a result read back from its JSON) only the days decide. A 10-metre walk
 * or a treadmill trial is neither, and keeps the trial view.
 * @param {object} result conventions §4 result.
 * @param {Partial<Record<'left'|'right', object>>} [traces] the ω traces the analysis returned.
 */
export function isFreeLiving(result, traces) {
  return legsOf(result).some(
    ([leg, legResult]) => (traces != null && traces[leg] == null) || (legResult.real_world?.per_day?.length ?? 0) > 1,
  );
}

/**
 * Width of a bin of the stride-velocity distribution, m/s: well under the
 * 0.16 m/s change in walking speed that is clinically important after
 * stroke (src/longitudinal/), so a change that matters moves the peak by
 * about three bins, and
 * wide enough that a day's few thousand strides fill each bin near the peak.
 */
const VELOCITY_BIN_MPS = 0.05;

/** Most bins of the bout timeline: about one per two pixels of a wide chart. */
const TIMELINE_MAX_BINS = 720;

/** What a plot of the counted bouts says when there are none. */
const NO_BOUTS = 'No counted walking bouts in this recording.';

/** Notices, non-wear spans and gaps listed per leg; the rest are in the JSON export. */
const MAX_LISTED = 100;

/** Height of a day's row of the heat map, CSS px. */
const HEAT_ROW_PX = 22;
/** Room for the day labels left of the heat map and the hour labels above it, CSS px. */
const HEAT_LABEL_PX = { left: 96, top: 20 };

/**
 * Sequential colours for walking minutes, light to dark (ColorBrewer GnBu,
 * readable with the common colour-vision deficiencies and in grey print).
 */
const HEAT_COLORS = ['#f0f9e8', '#bae4bc', '#7bccc4', '#43a2ca', '#0868ac'];
const NOT_WORN_COLOR = '#c8c8c8';
const NOT_RECORDED_COLOR = '#ffffff';
/** An hour counts as not worn when the sensor lay unworn for more than half of it. */
const NOT_WORN_FRACTION = 0.5;

const capitalised = (leg) => `${leg[0].toUpperCase()}${leg.slice(1)}`;

/** `#rrggbb` → [r, g, b]. */
const rgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));

/** The colour of `fraction` (0…1) along HEAT_COLORS, interpolated. */
function heatColor(fraction) {
  const position = Math.min(1, Math.max(0, fraction)) * (HEAT_COLORS.length - 1);
  const i = Math.min(HEAT_COLORS.length - 2, Math.floor(position));
  const [a, b] = [rgb(HEAT_COLORS[i]), rgb(HEAT_COLORS[i + 1])];
  const t = position - i;
  return `rgb(${a.map((v, k) => Math.round(v + (b[k] - v) * t)).join(',')})`;
}

/** A day's (or the whole recording's) outcomes as a table row. */
function outcomeRow(label, outcomes, field) {
  const tr = element('tr');
  tr.append(element('th', { scope: 'row', 'data-field': `${field}-day` }, label));
  for (const column of OUTCOME_COLUMNS) {
    const cell = element('td', { class: 'num' });
    const span = numberSpan(outcomes[column.key], column.decimals ?? 0, `${field}-${column.key}`);
    span.textContent = formatOutcome(column, outcomes[column.key]);
    cell.append(span);
    tr.append(cell);
  }
  return tr;
}

/**
 * A leg's per-day table: one row per day, and the whole recording in the
 * foot when given. Fields are `${leg}-day${i}-${key}` and `${leg}-all-${key}`.
 */
export function dayTable(leg, days, whole) {
  const table = element('table', { class: 'days', 'data-table': `days-${leg}` });
  table.append(element('caption', {}, `${capitalised(leg)} leg`));
  const head = element('tr');
  head.append(element('th', { scope: 'col' }, 'Day'));
  for (const column of OUTCOME_COLUMNS) {
    head.append(element('th', { scope: 'col' }, column.unit ? `${column.label} (${column.unit})` : column.label));
  }
  table.createTHead().append(head);
  const body = table.createTBody();
  days.forEach((day, i) => body.append(outcomeRow(day.day, day, `${leg}-day${i}`)));
  if (whole) table.createTFoot().append(outcomeRow('Whole recording', whole, `${leg}-all`));
  return table;
}

/**
 * The days completed so far while a long recording is read, per leg
 * (the worker's 'partial' messages).
 * @param {HTMLElement} container
 * @param {{left?: object[], right?: object[]}} days conventions §4.1 per-day entries.
 */
export function renderPartialDays(container, days) {
  container.replaceChildren(element('h3', {}, 'Days completed so far'));
  for (const leg of ['left', 'right']) {
    if (!days?.[leg]?.length) continue;
    const scroll = element('div', { class: 'table-scroll' });
    scroll.append(dayTable(leg, days[leg]));
    container.append(scroll);
  }
  container.hidden = false;
}

/** The per-day tables and the CSV exports of the days and the bouts. */
function daysCard(result) {
  const card = element('div', { class: 'card free-living-days' });
  const legs = legsOf(result);
  const least = legs[0]?.[1].real_world?.min_bout_strides;
  const bouts = least ? `walking bouts of at least ${least} strides` : 'walking bouts';
  card.append(
    element('h3', {}, 'Day by day'),
    element(
      'p',
      { class: 'hint' },
      `From the valid strides of ${bouts}. SV95C is the 95th centile of stride velocity, the real-world outcome qualified by the European Medicines Agency for ankle-worn sensors. Wear time: recorded and not lying still.`,
    ),
  );
  for (const [leg, legResult] of legs) {
    const realWorld = legResult.real_world ?? {};
    const scroll = element('div', { class: 'table-scroll' });
    scroll.append(dayTable(leg, realWorld.per_day ?? [], realWorld));
    card.append(scroll);
  }
  const exports = element('div', { class: 'row no-print' });
  const daysButton = element('button', { type: 'button', 'data-role': 'export-days' }, 'Export days (CSV)');
  daysButton.addEventListener('click', () => download('gait-days.csv', 'text/csv', dayCsv(result)));
  const boutsButton = element('button', { type: 'button', 'data-role': 'export-bouts' }, 'Export bouts (CSV)');
  boutsButton.addEventListener('click', () => download('gait-bouts.csv', 'text/csv', boutCsv(result)));
  exports.append(daysButton, boutsButton);
  card.append(exports);
  return card;
}

/** The stride-velocity distribution with its marks, named in words beside it. */
function velocityCard(result, charts) {
  const card = element('div', { class: 'card plots' });
  card.append(
    element('h3', {}, 'Stride velocity'),
    element('p', { class: 'hint' }, `Valid strides of the counted bouts, in bins of ${VELOCITY_BIN_MPS} m/s. Solid line: SV95C; dashed: the median.`),
  );
  const legs = legsOf(result).map(([leg, legResult]) => ({
    leg,
    counts: histogram(countedStrides(legResult).map((s) => s.speed_mps), VELOCITY_BIN_MPS).counts,
    p95: legResult.real_world?.stride_velocity_p95_mps ?? null,
    median: legResult.real_world?.stride_velocity_median_mps ?? null,
  }));
  if (legs.every(({ counts }) => counts.every((n) => n === 0))) {
    card.append(element('p', { class: 'hint', 'data-empty': 'velocity-histogram' }, NO_BOUTS));
    return card;
  }
  const box = element('div', {
    class: 'chart',
    'data-chart': 'velocity-histogram',
    role: 'img',
    'aria-label': `Distribution of stride velocity; ${legs.map((l) => `${l.leg}: SV95C ${formatNumber(l.p95, 2)} m/s, median ${formatNumber(l.median, 2)} m/s`).join('; ')}`,
  });
  card.append(box);
  const marks = element('ul', { class: 'marks' });
  for (const { leg, p95, median } of legs) {
    const item = element('li');
    item.style.setProperty('--leg-color', LEG_COLORS[leg]);
    item.append(
      `${capitalised(leg)}: SV95C `,
      numberSpan(p95, 2, `${leg}-mark-p95`),
      ' m/s (solid line), median ',
      numberSpan(median, 2, `${leg}-mark-median`),
      ' m/s (dashed)',
    );
    marks.append(item);
  }
  card.append(marks);
  charts.push(velocityHistogramChart(box, { binWidth: VELOCITY_BIN_MPS, legs }));
  return card;
}

/** Draws one leg's heat map on its canvas at the canvas's CSS width. */
function drawHeatMap(canvas, hourly, maxMinutes) {
  const width = Math.max(320, canvas.parentElement.clientWidth);
  const height = HEAT_LABEL_PX.top + hourly.days.length * HEAT_ROW_PX;
  const ratio = window.devicePixelRatio || 1;
  canvas.width = Math.round(width * ratio);
  canvas.height = Math.round(height * ratio);
  canvas.style.width = `${width}px`;
  canvas.style.height = `${height}px`;
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, width, height);
  const cellWidth = (width - HEAT_LABEL_PX.left) / 24;
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillStyle = '#1d2a33';
  ctx.textBaseline = 'middle';
  ctx.textAlign = 'center';
  for (let hour = 0; hour < 24; hour += 3) ctx.fillText(String(hour), HEAT_LABEL_PX.left + hour * cellWidth + cellWidth / 2, HEAT_LABEL_PX.top / 2);
  hourly.days.forEach((label, day) => {
    const y = HEAT_LABEL_PX.top + day * HEAT_ROW_PX;
    ctx.textAlign = 'left';
    ctx.fillStyle = '#1d2a33';
    ctx.fillText(label, 0, y + HEAT_ROW_PX / 2);
    for (let hour = 0; hour < 24; hour++) {
      const cell = day * 24 + hour;
      const x = HEAT_LABEL_PX.left + hour * cellWidth;
      const recorded = hourly.recordedS[cell];
      if (recorded <= 0) ctx.fillStyle = NOT_RECORDED_COLOR;
      else if (hourly.nonWearS[cell] > NOT_WORN_FRACTION * recorded) ctx.fillStyle = NOT_WORN_COLOR;
      else ctx.fillStyle = heatColor(maxMinutes > 0 ? hourly.walkingS[cell] / 60 / maxMinutes : 0);
      ctx.fillRect(x, y, cellWidth - 1, HEAT_ROW_PX - 1);
      if (recorded <= 0) {
        ctx.strokeStyle = '#e3e8eb';
        ctx.strokeRect(x + 0.5, y + 0.5, cellWidth - 2, HEAT_ROW_PX - 2);
      }
    }
  });
}

/** The heat map's numbers as a table, for screen readers and for reading exact values. */
function heatTable(leg, hourly) {
  const details = element('details', { class: 'heat-table' });
  details.append(element('summary', {}, `${capitalised(leg)} leg: walking minutes by hour, as a table`));
  const table = element('table', { 'data-table': `hours-${leg}` });
  const head = element('tr');
  head.append(element('th', { scope: 'col' }, 'Day'));
  for (let hour = 0; hour < 24; hour++) head.append(element('th', { scope: 'col' }, String(hour)));
  table.createTHead().append(head);
  const body = table.createTBody();
  hourly.days.forEach((label, day) => {
    const tr = element('tr');
    tr.append(element('th', { scope: 'row' }, label));
    for (let hour = 0; hour < 24; hour++) {
      const cell = day * 24 + hour;
      const text = hourly.recordedS[cell] > 0 ? formatNumber(hourly.walkingS[cell] / 60, 0) : '';
      tr.append(element('td', { class: 'num', 'data-cell': `${day}-${hour}` }, text));
    }
    body.append(tr);
  });
  details.append(table);
  return details;
}

/** Walking time per day and hour, one heat map per leg on a canvas. */
function heatMapCard(result, charts) {
  const card = element('div', { class: 'card heat' });
  const legs = legsOf(result);
  const absolute = legs.some(([, leg]) => leg.start_time != null);
  card.append(
    element('h3', {}, 'Walking time by hour'),
    element(
      'p',
      { class: 'hint' },
      absolute
        ? 'Minutes of walking (counted bouts) in each clock hour of the recording’s clock.'
        : 'Minutes of walking (counted bouts) in each hour since the start of the recording (its clock gives no time of day).',
    ),
  );
  const maps = legs.map(([leg, legResult]) => ({ leg, hourly: hourlyWalking(legResult, recordingClock(legResult)) }));
  // One colour scale for both legs, so their maps compare at a glance.
  let maxMinutes = 0;
  for (const { hourly } of maps) for (const seconds of hourly.walkingS) maxMinutes = Math.max(maxMinutes, seconds / 60);
  for (const { leg, hourly } of maps) {
    const figure = element('figure', { class: 'heat-map' });
    const canvas = element('canvas', {
      'data-chart': `heatmap-${leg}`,
      role: 'img',
      'aria-label': `${capitalised(leg)} leg: walking minutes per hour over ${hourly.days.length} day(s); the table below gives the numbers`,
    });
    figure.append(element('figcaption', {}, `${capitalised(leg)} leg · hours ${absolute ? 'of the day' : 'since the start'} →`), canvas);
    card.append(figure, heatTable(leg, hourly));
    let drawnWidth = null;
    const draw = () => {
      // Drawing sets the canvas's height; only a new width needs a redraw.
      if (figure.clientWidth === drawnWidth) return;
      drawnWidth = figure.clientWidth;
      drawHeatMap(canvas, hourly, maxMinutes);
    };
    const observer = new ResizeObserver(draw);
    observer.observe(figure);
    charts.push({ destroy: () => observer.disconnect() });
    draw();
  }
  const legend = element('p', { class: 'heat-legend' });
  const ramp = element('span', { class: 'ramp', 'aria-hidden': 'true' });
  ramp.style.background = `linear-gradient(to right, ${HEAT_COLORS.join(', ')})`;
  const swatch = (color, text) => {
    const box = element('span', { class: 'swatch', 'aria-hidden': 'true' });
    box.style.background = color;
    return [box, text];
  };
  legend.append('0 ', ramp, ` ${formatNumber(maxMinutes, 0)} min of walking · `, ...swatch(NOT_WORN_COLOR, ' not worn · '), ...swatch(NOT_RECORDED_COLOR, ' not recorded'));
  card.append(legend);
  return card;
}

/** A bout-length bin's range in words. */
function boutRange({ min_s: min, max_s: max }) {
  return max == null ? `${min} s or longer` : `${min}–${max} s`;
}

/** The bouts over time, and the counted bouts by duration per leg. */
function boutsCard(result, charts) {
  const card = element('div', { class: 'card plots bouts' });
  const legs = legsOf(result);
  const starts = legs.map(([, leg]) => leg.real_world?.per_day?.[0]?.start_s ?? leg.strides[0]?.start_s ?? 0);
  const ends = legs.map(([, leg]) => leg.real_world?.per_day?.at(-1)?.end_s ?? leg.strides.at(-1)?.end_s ?? 0);
  const [startS, endS] = [Math.min(...starts), Math.max(...ends)];
  const timelines = legs.map(([leg, legResult]) => ({ leg, ...boutTimeline(legResult, startS, endS, TIMELINE_MAX_BINS) }));
  const absolute = legs.some(([, leg]) => leg.start_time != null);
  const binS = timelines[0]?.binS ?? 60;
  card.append(
    element('h3', {}, 'Walking bouts over time'),
    element('p', { class: 'hint' }, `Each bar: the mean stride speed of the bouts starting in ${binS >= 3600 ? `${binS / 3600} h` : `${binS / 60} min`}; no bar, no counted bout.`),
  );
  if (timelines.every(({ speedMps }) => speedMps.every((v) => v == null))) {
    card.append(element('p', { class: 'hint', 'data-empty': 'bouts-timeline' }, NO_BOUTS));
  } else {
    const box = element('div', { class: 'chart', 'data-chart': 'bouts-timeline', role: 'img', 'aria-label': 'Mean walking speed of the bouts over the recording, by time' });
    card.append(box);
    const x = Array.from(timelines[0].starts, (t) => (absolute ? t : (t - startS) / 3600));
    // Ticks in the recording's own words: its date at midnight, else hh:mm.
    const clockLabel = (t) => {
      const iso = new Date(t * 1000).toISOString();
      return iso.slice(11, 16) === '00:00' ? iso.slice(0, 10) : iso.slice(11, 16);
    };
    const label = absolute ? clockLabel : (hours) => `${hours} h`;
    charts.push(boutTimelineChart(box, { x, absolute, label, legs: timelines.map(({ leg, speedMps }) => ({ leg, speedMps })) }));
  }
  for (const [leg, legResult] of legs) {
    const bins = legResult.real_world?.bout_lengths ?? [];
    if (!bins.length) continue;
    const table = element('table', { class: 'days bout-lengths', 'data-table': `bout-lengths-${leg}` });
    table.append(element('caption', {}, `${capitalised(leg)} leg: counted bouts by duration`));
    const head = element('tr');
    for (const label of ['Duration', 'Bouts', 'Strides', 'Walking time (h:min)']) head.append(element('th', { scope: 'col' }, label));
    table.createTHead().append(head);
    const body = table.createTBody();
    for (const bin of bins) {
      const tr = element('tr');
      tr.append(
        element('th', { scope: 'row' }, boutRange(bin)),
        element('td', { class: 'num' }, String(bin.bout_count)),
        element('td', { class: 'num' }, String(bin.stride_count)),
        element('td', { class: 'num' }, formatDuration(bin.walking_time_s)),
      );
      body.append(tr);
    }
    card.append(table);
  }
  return card;
}

/** Up to MAX_LISTED items, then how many more there are. */
function listAtMost(list, items, describe) {
  for (const item of items.slice(0, MAX_LISTED)) list.append(element('li', {}, describe(item)));
  if (items.length > MAX_LISTED) list.append(element('li', { class: 'hint' }, `… and ${items.length - MAX_LISTED} more (in the JSON export)`));
}

/** What the analysis worked around in each leg's input. */
function noticesCard(result) {
  const card = element('div', { class: 'card notices' });
  card.append(element('h3', {}, 'Notices'));
  for (const [leg, legResult] of legsOf(result)) {
    const clock = recordingClock(legResult);
    const at = (t) => (Number.isFinite(t) ? clock.timeLabel(t) : 'time not known');
    const section = element('section', { 'aria-label': `${leg} leg notices`, 'data-notices': leg });
    section.append(element('h4', {}, `${capitalised(leg)} leg · ${legResult.source}`));
    const list = element('ul');
    listAtMost(list, legResult.notices ?? [], (notice) => `${at(notice.time_s)}: ${notice.message}`);
    listAtMost(list, legResult.non_wear ?? [], (span) => `Not worn from ${at(span.start_s)} to ${at(span.end_s)} (${formatDuration(span.end_s - span.start_s)} h:min)`);
    const unbridged = (legResult.gaps ?? []).filter((gap) => !gap.bridged);
    listAtMost(list, unbridged, (gap) => `No data from ${at(gap.start_s)} to ${at(gap.end_s)}`);
    const bridged = legResult.bridged_gaps;
    if (bridged?.count) list.append(element('li', {}, `${bridged.count} short gaps bridged by interpolation, ${formatNumber(bridged.span_s, 1)} s in all`));
    if (!list.children.length) list.append(element('li', { class: 'hint' }, 'Nothing to report.'));
    section.append(list);
    card.append(section);
  }
  return card;
}

/** The free-living part of the results, rendered into one container. */
export class FreeLivingView {
  /** @param {HTMLElement} container emptied and filled by `render`. */
  constructor(container) {
    this.container = container;
    this.charts = [];
  }

  /** Show `result`'s free-living outcomes, or hide the view (null). */
  render(result) {
    this.destroy();
    this.container.replaceChildren();
    this.container.hidden = result == null;
    if (result == null) return;
    this.container.append(
      daysCard(result),
      velocityCard(result, this.charts),
      heatMapCard(result, this.charts),
      boutsCard(result, this.charts),
      noticesCard(result),
    );
  }

  destroy() {
    for (const chart of this.charts) chart.destroy();
    this.charts = [];
  }
}
