// Presentation helpers shared by the custom element and the exports: how
// each result number is labelled, rounded and written to CSV. Pure functions
// of the conventions §4 result object; no estimation happens here.

/** Stride columns in table and CSV order: key in the stride object, label, unit, decimals. */
export const STRIDE_COLUMNS = [
  { key: 'start_s', label: 'Start', unit: 's', decimals: 2 },
  { key: 'duration_s', label: 'Duration', unit: 's', decimals: 2 },
  { key: 'speed_mps', label: 'Speed', unit: 'm/s', decimals: 2 },
  { key: 'stride_length_m', label: 'Stride length', unit: 'm', decimals: 2 },
  { key: 'incline_pct', label: 'Incline', unit: '%', decimals: 1 },
  { key: 'toe_off_s', label: 'Toe off', unit: 's', decimals: 2 },
  { key: 'heel_strike_s', label: 'Heel strike', unit: 's', decimals: 2 },
  { key: 'stance_pct', label: 'Stance', unit: '%', decimals: 1 },
  { key: 'swing_pct', label: 'Swing', unit: '%', decimals: 1 },
  { key: 'ssr', label: 'SSR', unit: '', decimals: 2 },
];

/** Decimals shown for the summary numbers (the same everywhere on the page). */
export const SUMMARY_DECIMALS = {
  speed_mps: 2,
  speed_sd_mps: 2,
  stride_length_m: 2,
  stride_time_s: 2,
  cadence_steps_per_min: 0,
  incline_pct: 1,
  stance_pct: 1,
  swing_pct: 1,
  ssr: 2,
  slr: 2,
  distance_m: 2,
};


/** What each ambulation category means for the person (thesis 4.4, Schmid et al.). */
export const AMBULATION_LABELS = {
  household: { title: 'Household ambulation', range: 'below 0.4 m/s' },
  'limited-community': { title: 'Limited community ambulation', range: '0.4–0.8 m/s' },
  community: { title: 'Community ambulation', range: 'above 0.8 m/s' },
};

/**
 * A number for people: fixed decimals, an en dash when there is none.
 * @param {number|null|undefined} value
 * @param {number} decimals
 * @example formatNumber(1.2345, 2) === '1.23'; formatNumber(null, 2) === '–'
 */
export function formatNumber(value, decimals) {
  return Number.isFinite(value) ? value.toFixed(decimals) : '–';
}

/** "0.27 m above the ankle, 3 cm in front of the shank axis" for L and d in m. */
function positionText(aboveM, forwardM) {
  const forwardCm = Math.round(forwardM * 100);
  const offset = forwardCm === 0 ? 'on the shank axis'
    : `${Math.abs(forwardCm)} cm ${forwardCm > 0 ? 'in front of' : 'behind'} the shank axis`;
  return `${formatNumber(aboveM, 2)} m above the ankle, ${offset}`;
}

/**
 * Where a leg's strides took the sensor to sit relative to the ankle, and
 * what the recording's own fit of it says (`LegResult.ankle`,
 * docs/accuracy.md §6): the settings' distance unless the fit was asked
 * for and the recording determines it.
 * @example sensorPosition({ sensor_to_ankle_m: 0.27, ankle: { source: 'data', sensor_to_ankle_m: 0.27,
 *   sensor_forward_m: 0.03, fit: { standard_error_m: [0.004, 0.002] } } })
 *   === '0.27 m above the ankle, 3 cm in front of the shank axis, from the recording (± 0.4 cm)'
 */
export function sensorPosition(legResult) {
  const ankle = legResult.ankle;
  const settings = `${formatNumber(ankle?.sensor_to_ankle_m ?? legResult.sensor_to_ankle_m, 2)} m above the ankle (settings)`;
  if (!ankle) return settings;
  const fit = ankle.fit;
  if (ankle.source === 'data' && fit) {
    const se = Math.max(...fit.standard_error_m) * 100;
    return `${positionText(ankle.sensor_to_ankle_m, ankle.sensor_forward_m)}, from the recording (± ${formatNumber(se, 1)} cm)`;
  }
  if (ankle.source === 'fallback') return `${settings}: the recording does not determine it (${ankle.refused})`;
  if (fit) return `${settings}; the recording’s fit, not used: ${positionText(fit.sensor_to_ankle_m, fit.sensor_forward_m)}`;
  return ankle.refused ? `${settings}; the recording does not determine it (${ankle.refused})` : settings;
}

/** The legs present in a result, left first, as `[leg, legResult]`. */
export function legsOf(result) {
  return ['left', 'right'].filter((leg) => result?.legs?.[leg]).map((leg) => [leg, result.legs[leg]]);
}

/** Every stride of every leg as flat rows `{leg, index, ...stride}`. */
export function strideRows(result) {
  return legsOf(result).flatMap(([leg, legResult]) =>
    legResult.strides.map((stride, index) => ({ leg, index, ...stride })),
  );
}

/** One CSV field, quoted when it holds a separator, quote or line break. */
function csvField(value) {
  if (value == null) return '';
  const text = String(value);
  return /[",\r\n]/.test(text) ? `"${text.replaceAll('"', '""')}"` : text;
}

/** Stride fields in the order of conventions §4, for the CSV export. */
const STRIDE_FIELDS = [
  'start_s', 'end_s', 'duration_s', 'speed_mps', 'stride_length_m', 'incline_pct',
  'toe_off_s', 'heel_strike_s', 'stance_s', 'swing_s', 'stance_pct', 'swing_pct', 'ssr',
  'valid', 'reject_reason',
];

/** Stride marks of the free-living analysis (conventions §4.1), when the result has them. */
const STRIDE_ACTIVITY_FIELDS = ['turning', 'heading_change_deg', 'stairs'];

/** Rows as CSV text: a header, then one line per row, full precision. */
function csvText(header, rows) {
  return `${[header, ...rows].map((cells) => cells.map(csvField).join(',')).join('\n')}\n`;
}

/**
 * The per-stride table as CSV, full precision, one row per stride of each
 * leg; with `turning`, `heading_change_deg` and `stairs` when the result
 * marks them.
 * @example strideCsv(result).startsWith('leg,stride,start_s,end_s')
 */
export function strideCsv(result) {
  const rows = strideRows(result);
  const fields = rows.some((row) => 'turning' in row) ? [...STRIDE_FIELDS, ...STRIDE_ACTIVITY_FIELDS] : STRIDE_FIELDS;
  return csvText(['leg', 'stride', ...fields], rows.map((row) => [row.leg, row.index + 1, ...fields.map((key) => row[key])]));
}

/**
 * A duration in hours and minutes, h:mm (wear and walking time of a day).
 * @example formatDuration(5400) === '1:30'; formatDuration(null) === '–'
 */
export function formatDuration(seconds) {
  if (!Number.isFinite(seconds)) return '–';
  const minutes = Math.round(seconds / 60);
  return `${Math.floor(minutes / 60)}:${String(minutes % 60).padStart(2, '0')}`;
}

/**
 * The real-world outcomes (conventions §4.1, `Outcomes` in src/result.rs) in
 * table order: key, label, unit, decimals (`duration` for h:mm).
 */
export const OUTCOME_COLUMNS = [
  { key: 'wear_time_s', label: 'Wear time', unit: 'h:min', duration: true },
  { key: 'walking_time_s', label: 'Walking time', unit: 'h:min', duration: true },
  { key: 'stride_count', label: 'Strides', unit: '', decimals: 0 },
  { key: 'bout_count', label: 'Bouts', unit: '', decimals: 0 },
  { key: 'distance_m', label: 'Distance', unit: 'm', decimals: 0 },
  { key: 'stride_velocity_p95_mps', label: 'SV95C', unit: 'm/s', decimals: 2 },
  { key: 'stride_velocity_median_mps', label: 'Median stride velocity', unit: 'm/s', decimals: 2 },
  { key: 'stride_length_p95_m', label: 'Stride length, 95th centile', unit: 'm', decimals: 2 },
  { key: 'stride_length_median_m', label: 'Median stride length', unit: 'm', decimals: 2 },
  { key: 'cadence_steps_per_min', label: 'Cadence', unit: 'steps/min', decimals: 0 },
];

/** An outcome for people: h:mm for durations, fixed decimals otherwise. */
export function formatOutcome(column, value) {
  return column.duration ? formatDuration(value) : formatNumber(value, column.decimals);
}

/** The outcome keys of the day CSV, in `Outcomes` order (src/result.rs). */
const OUTCOME_FIELDS = [
  'stride_count', 'bout_count', 'walking_time_s', 'distance_m',
  'stride_velocity_p95_mps', 'stride_velocity_median_mps', 'stride_length_p95_m', 'stride_length_median_m',
  'cadence_steps_per_min', 'turning_stride_count', 'stair_stride_count', 'wear_time_s',
];

/** Label of the row of the whole recording in the day CSV. */
export const WHOLE_RECORDING = 'whole recording';

/** True when some leg of the result has per-day outcomes. */
export function hasDays(result) {
  return legsOf(result).some(([, leg]) => leg.real_world?.per_day?.length > 0);
}

/**
 * The real-world outcomes per day and leg as CSV, full precision, each
 * leg's days followed by a `whole recording` row.
 * @example dayCsv(result).startsWith('leg,day,start_s,end_s,stride_count')
 */
export function dayCsv(result) {
  const rows = legsOf(result).flatMap(([leg, { real_world: realWorld }]) => {
    const days = realWorld?.per_day ?? [];
    if (!days.length) return [];
    const whole = [leg, WHOLE_RECORDING, days[0].start_s, days.at(-1).end_s, ...OUTCOME_FIELDS.map((key) => realWorld[key])];
    return [...days.map((day) => [leg, day.day, day.start_s, day.end_s, ...OUTCOME_FIELDS.map((key) => day[key])]), whole];
  });
  return csvText(['leg', 'day', 'start_s', 'end_s', ...OUTCOME_FIELDS], rows);
}

/** Bout fields in `Bout` order (src/result.rs). */
const BOUT_FIELDS = [
  'start_s', 'end_s', 'stride_count', 'speed_mps', 'distance_m', 'walking_time_s',
  'cadence_steps_per_min', 'incline_pct', 'turning', 'turning_strides', 'stair_strides',
];

/**
 * Every walking bout of each leg as CSV, full precision.
 * @example boutCsv(result).startsWith('leg,bout,start_s,end_s')
 */
export function boutCsv(result) {
  const rows = legsOf(result).flatMap(([leg, { bouts }]) =>
    (bouts ?? []).map((bout, index) => [leg, index + 1, ...BOUT_FIELDS.map((key) => bout[key])]),
  );
  return csvText(['leg', 'bout', ...BOUT_FIELDS], rows);
}
