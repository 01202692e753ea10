// Types of the shankgait browser API (index.js). The result shape is
// conventions §4, the same JSON as `shankgait analyze --format json`.

/** Text of a CSV file, or its bytes (CSV, or CSV compressed with gzip: told by content). */
export type InputData = string | Blob | ArrayBuffer | ArrayBufferView;
/** An input with the name used in messages ("left.csv: line 3, column …"). */
export type NamedInput = InputData | { name: string; data: InputData };

export interface Inputs {
  /** One file with `left_…` and `right_…` columns on a shared `time_s`. */
  twoLeg?: NamedInput;
  left?: NamedInput;
  right?: NamedInput;
}

export type LegName = 'left' | 'right';
export type ErrorModel = 'zero-velocity' | 'cabgcs' | 'cabscs' | 'cabscs-sm-analytic' | 'cabscs-sm-numeric';
export type BiasHypothesis = 'equal-axes' | 'shank-axis' | 'tangential-axis';
export type PendulumReference = 'instant' | 'after-before' | 'centred' | 'before-corrected';

/** AnalysisOptions of the core; every field is optional and defaults as on the command line. */
export interface AnalysisOptions {
  /** Sensor-to-ankle distance per leg, m (default 0.25). */
  sensor_to_ankle_m?: { left?: number; right?: number };
  /**
   * Use the sensor position fitted to the recording (`LegResult.ankle.fit`)
   * in the pendulum velocity instead of `sensor_to_ankle_m` (default false).
   */
  ankle_from_data?: { left?: boolean; right?: boolean };
  /**
   * Where the pendulum boundary conditions are taken: 'centred' (default)
   * averages over the foot flat centred on each shank-vertical instant (at
   * most 0.1 s), 'after-before' after the opening and before the closing
   * instant, 'instant' the instant alone (the thesis), 'before-corrected'
   * the foot flat before both instants carried with the stride's own
   * correction. docs/accuracy.md §7–8.
   */
  pendulum_reference?: PendulumReference;
  /**
   * Integrate each stride in 3-D with the gyro's full orientation (default
   * false; needs cabgcs, cabscs or cabscs-sm-numeric with the shank-axis bias).
   */
  three_d_strides?: boolean;
  /** Error model (default 'cabscs-sm-numeric'). */
  model?: ErrorModel;
  /** Bias direction assumed by the cabscs-sm models (default 'shank-axis'). */
  bias?: BiasHypothesis;
  /**
   * Manual mounting per leg, e.g. 'sagittal=-z,up=+x' (the sensor axis to the
   * person's right, the one along the shank ankle → knee); null finds it automatically.
   */
  mounting?: { left?: string | null; right?: string | null };
  /** Paretic side: SLR becomes paretic / non-paretic. */
  paretic?: LegName | null;
  /** Column mapping (from `inspect`), corrected by the caller; one for all files of a trial. */
  mapping?: ColumnMapping | null;
  [advanced: string]: unknown;
}

export interface Progress {
  /** 0 … 1: bytes read of the total. */
  fraction: number;
  stage: string;
  /** Bytes read so far (of the inputs as given: compressed for a gzipped file). */
  bytesRead?: number;
  bytesTotal?: number;
  elapsedSeconds?: number;
  /** Estimated from the smoothed throughput so far; null until it can be. */
  remainingSeconds?: number | null;
}

/** The days completed while a long recording is still being read (`onPartial`). */
export interface PartialResult {
  days: Partial<Record<LegName, DayOutcomes[]>>;
}

export interface AnalyzeControl {
  onProgress?: (progress: Progress) => void;
  /** Days whose outcomes nothing later can change, as they complete (once the core reports them). */
  onPartial?: (partial: PartialResult) => void;
  /** Cancels: the promise rejects with an `AbortError` and the worker is stopped, freeing its memory. */
  signal?: AbortSignal;
  /** Hand ArrayBuffers to the worker instead of copying them (they become unusable to the caller). */
  transfer?: boolean;
}

export interface Stride {
  start_s: number;
  end_s: number;
  duration_s: number;
  speed_mps: number | null;
  stride_length_m: number | null;
  incline_pct: number | null;
  toe_off_s: number | null;
  heel_strike_s: number | null;
  stance_s: number | null;
  swing_s: number | null;
  stance_pct: number | null;
  swing_pct: number | null;
  ssr: number | null;
  valid: boolean;
  reject_reason: string | null;
  /** The heading changed by more than the turning threshold during the stride. */
  turning?: boolean;
  /** Change of heading over the stride, degrees, positive to the left. */
  heading_change_deg?: number | null;
  stairs?: 'up' | 'down' | null;
}

/** A walking bout (conventions §4.1). */
export interface Bout {
  start_s: number;
  end_s: number;
  stride_count: number;
  speed_mps: number | null;
  distance_m: number;
  walking_time_s: number;
  cadence_steps_per_min: number | null;
  incline_pct: number | null;
  turning: boolean;
  turning_strides: number;
  stair_strides: number;
}

/** Counted bouts of one range of durations. */
export interface BoutLengthBin {
  min_s: number;
  /** null for the open last bin. */
  max_s: number | null;
  bout_count: number;
  stride_count: number;
  walking_time_s: number;
}

/** Real-world outcomes over the valid strides of counted bouts (conventions §4.1). */
export interface Outcomes {
  stride_count: number;
  bout_count: number;
  walking_time_s: number;
  distance_m: number;
  /** SV95C: 95th centile of stride velocity, m/s. */
  stride_velocity_p95_mps: number | null;
  stride_velocity_median_mps: number | null;
  stride_length_p95_m: number | null;
  stride_length_median_m: number | null;
  cadence_steps_per_min: number | null;
  turning_stride_count: number;
  stair_stride_count: number;
  /** Recorded and not lying still, s. */
  wear_time_s: number;
  bout_lengths: BoutLengthBin[];
}

export interface DayOutcomes extends Outcomes {
  /** `2026-03-02` with an absolute clock, else `day 1`, `day 2`, … */
  day: string;
  start_s: number;
  end_s: number;
}

export interface RealWorld extends Outcomes {
  min_bout_strides: number;
  per_day: DayOutcomes[];
}

export interface LegSummary {
  stride_count: number;
  speed_mps: number | null;
  speed_sd_mps: number | null;
  stride_length_m: number | null;
  stride_time_s: number | null;
  cadence_steps_per_min: number | null;
  incline_pct: number | null;
  stance_pct: number | null;
  swing_pct: number | null;
  ssr: number | null;
  /** Clinical reading of the speed (thesis 4.4). */
  ambulation: AmbulationCategory | null;
}

/** Where the sensor sits relative to the ankle (shank frame), and the recording's own fit of it. */
export interface AnkleReport {
  /** 'options' (the options' distance), 'data' (the fit) or 'fallback' (fit asked for but refused). */
  source: 'options' | 'data' | 'fallback';
  /** L used, m. */
  sensor_to_ankle_m: number;
  /** d used, m in front of the shank axis. */
  sensor_forward_m: number;
  /** The fit, when the recording determines it (reported whether used or not). */
  fit?: {
    sensor_to_ankle_m: number;
    sensor_forward_m: number;
    standard_error_m: [number, number];
    residual_rms_mps2: number;
    samples: number;
    strides: number;
    /** Lateral offset of the sensor from the shank axis (away from the other leg), m, from the fit in 3-D; null when not determined to a centimetre. */
    lateral_m: number | null;
    /** Its standard error, m; null when the 3-D fit could not be made. */
    lateral_se_m: number | null;
    /** Why the lateral offset is not determined, or null. */
    lateral_refused: string | null;
  };
  /** Why the recording does not determine the fit. */
  refused?: string;
}

export interface LegResult {
  sample_rate_hz: number;
  /** L the strides used, m. */
  sensor_to_ankle_m: number;
  ankle?: AnkleReport;
  model: string;
  /** Whether the strides were integrated in 3-D (`options.three_d_strides`). */
  three_d_strides?: boolean;
  strides: Stride[];
  summary: LegSummary;
  mounting: { tangential: number[]; normal: number[]; sagittal: number[]; gravity_source: string; description: string };
  gaps: { start_s: number; end_s: number; bridged: boolean }[];
  /** Bridged gaps, counted: present only when the recording was analysed in blocks (longer than 2¹⁹ samples per leg). */
  bridged_gaps?: { count: number; span_s: number };
  source: string;
  /** Distance from standing to standing; `distance_m` null with a reason for a recording analysed in blocks. */
  walk: {
    distance_m: number | null;
    initiation_m: number | null;
    strides_m: number;
    termination_m: number | null;
    start_s: number | null;
    end_s: number | null;
    bouts: number;
    bridged_strides: number;
    unavailable_reason: string | null;
  };
  bouts: Bout[];
  real_world: RealWorld;
  /** Stretches where the sensor was not worn, s. */
  non_wear?: { start_s: number; end_s: number }[];
  /** What the analysis worked around (clock faults, cut rows, corrupt sectors). */
  notices?: { time_s: number | null; message: string }[];
  /** ISO 8601 time of the first sample when the clock is absolute; `time_s` are then seconds since 1970-01-01T00:00 on that clock. */
  start_time?: string;
}

export interface AnalysisResult {
  legs: { left?: LegResult; right?: LegResult };
  failed_legs?: { leg: LegName; source: string; message: string }[];
  symmetry: { slr: number | null; paretic: LegName | null; cadence_steps_per_min: number | null };
  version: string;
}

/** One sensor's columns and units (src/io/mapping.rs); `null` units are undecided. */
export interface SensorColumns {
  time:
    | { kind: 'column'; column: string; unit: 's' | 'ms' | 'us' | null }
    | { kind: 'counter'; column: string; rate_hz: number | null }
    | { kind: 'row_index'; rate_hz: number | null };
  acc: { columns: [string, string, string]; unit: 'mps2' | 'g' | null; scale: number };
  gyr: { columns: [string, string, string]; unit: 'dps' | 'rps' | null; scale: number };
}

/** Which columns hold which sensor; pass back as `options.mapping`. */
export interface ColumnMapping {
  separator: ',' | ';' | '\t';
  decimal: '.' | ',';
  left?: SensorColumns;
  right?: SensorColumns;
  single?: SensorColumns;
}

/** What detection found in a file (src/io/layout.rs). */
/** What `inspect` finds: a delimited text file's layout, or a device file's header. */
export type Inspection = TableInspection | DeviceInspection;

/** The header of an Axivity CWA device file (one sensor; nothing to map). */
export interface DeviceInspection {
  device: {
    hardware: 'AX3' | 'AX6' | { Other: number };
    device_id: number;
    session_id: number;
    sample_rate_hz: number;
    accel_range_g: number;
    gyro_range_dps: number;
    magnetometer: boolean;
    firmware_revision: number;
    metadata: string;
  };
}

export interface TableInspection {
  layout: {
    separator: string;
    decimal: string;
    header: string[];
    /** Rows in the part of the file inspected (its first 4 MiB). */
    row_count: number;
    sensors: { role: 'left' | 'right' | 'single'; columns: SensorColumns; sample_rate_hz: number | null }[];
    other_sensors: string[];
    problems: string[];
  };
  mapping: ColumnMapping;
}

/** The low-passed shank angular velocity of one leg, for plotting. */
export interface OmegaTrace {
  t0_s: number;
  sample_rate_hz: number;
  omega_dps: Float32Array;
}

/** Velocity over one stride under one error model (thesis Fig. 5.2/5.5). */
export interface VelocityProfile {
  model: string;
  t_s: Float64Array;
  vx_mps: Float64Array;
  vy_mps: Float64Array;
}

/** Speed-based ambulation category (thesis 4.4, Schmid et al. 2007). */
export type AmbulationCategory = 'household' | 'limited-community' | 'community';

/** Mean, between-stride SD and count of one metric over a visit's valid strides. */
export interface Spread { mean: number | null; sd: number | null; n: number }

export interface LegVisit {
  speed_mps: Spread;
  stride_length_m: Spread;
  stride_time_s: Spread;
  ssr: Spread;
  cadence_steps_per_min: number | null;
  real_world: { stride_velocity_p95_mps: number | null; stride_velocity_median_mps: number | null; walking_time_s: number; stride_count: number } | null;
}

/** What a patient's visit keeps of an analysis (src/longitudinal/ `VisitSummary`). */
export interface VisitSummary {
  summary_version: number;
  left: LegVisit | null;
  right: LegVisit | null;
  /** Over the valid strides of both legs. */
  speed_mps: Spread;
  slr: number | null;
  slr_se: number | null;
  paretic: LegName | null;
}

export interface Visit { id: string; date: string; test: string; summary: VisitSummary }

export type SpeedVerdict =
  | 'improved-beyond-mcid' | 'improved-category' | 'improved-beyond-mdc' | 'no-detectable-change'
  | 'declined-beyond-mdc' | 'declined-category' | 'declined-beyond-mcid';

export interface Comparison {
  from_visit: string; to_visit: string; from_date: string; to_date: string; test: string;
  speed: {
    from_mps: number; to_mps: number; delta_mps: number; mdc_mps: number; mcid_mps: number;
    from_category: AmbulationCategory; to_category: AmbulationCategory;
    verdict: SpeedVerdict; clinically_meaningful: boolean; words: string; sources: string[];
  } | null;
  /** `detectable`: beyond the stride-to-stride variation; null without a spread (SV95C). */
  metrics: { metric: string; label: string; unit: string; from: number; to: number; delta: number; detectable: boolean | null; words: string }[];
}

export interface Trend {
  population: 'stroke';
  thresholds: SpeedThresholds;
  sources: { key: string; citation: string }[];
  series: { metric: string; label: string; unit: string;
            points: { visit_id: string; date: string; test: string; value: number; sd: number | null; se: number | null }[] }[];
  since_previous: Comparison | null;
  since_first: Comparison | null;
}

/** Thresholds of change in walking speed of one population, with the keys of their sources. */
export interface SpeedThresholds {
  /** Minimal clinically important difference, m/s. */
  mcid_mps: number;
  mcid_source: string;
  /** Minimal detectable change (MDC95) for baseline speeds below `below_mps` (null: all above), in increasing speed. */
  mdc_bands: { below_mps: number | null; mdc_mps: number }[];
  mdc_source: string;
  category_source: string;
}

export class ShankGait {
  constructor(options?: { workerUrl?: string | URL });
  defaults(): Promise<{
    options: Required<Pick<AnalysisOptions, 'sensor_to_ankle_m' | 'model' | 'bias'>> & AnalysisOptions;
    models: ErrorModel[];
    biases: BiasHypothesis[];
    references: PendulumReference[];
    /** Published thresholds of change in walking speed after stroke (src/longitudinal/). */
    thresholds: SpeedThresholds;
  }>;
  /** The core's one-line description of a manual mounting; rejects with its message when invalid. */
  describeMounting(spec: string): Promise<string>;
  /** Detect the layout from the file's first 4 MiB of text (unpacked first when gzipped). */
  inspect(input: NamedInput): Promise<Inspection>;
  /**
   * Analyse a recording of any length: each input is streamed into the core
   * in chunks (a File through `Blob.stream()`), a left and a right file in
   * step. `traces` is empty for a recording analysed in blocks.
   */
  analyze(
    inputs: Inputs,
    options?: AnalysisOptions,
    control?: AnalyzeControl,
  ): Promise<{ result: AnalysisResult; traces: Partial<Record<LegName, OmegaTrace>>; visitSummary: VisitSummary | null }>;
  /**
   * Simulate `hours` (1–168) of free living — two shanks at 100 Hz from
   * 2026-03-02 08:00, realistic sensor errors — and analyse it as it is
   * made: a long recording to try the free-living view on.
   */
  analyzeExample(
    hours: number,
    options?: AnalysisOptions,
    control?: Omit<AnalyzeControl, 'transfer'>,
  ): Promise<{ result: AnalysisResult; traces: Partial<Record<LegName, OmegaTrace>>; visitSummary: VisitSummary | null }>;
  /** Rejects for a recording analysed in blocks (no profiles are kept). */
  velocityProfiles(leg: LegName, stride: number): Promise<VelocityProfile[]>;
  /** A patient's visits over time, compared in the core (docs/change-over-time.md). */
  compareVisits(visits: Visit[], population?: 'stroke'): Promise<Trend>;
  terminate(): void;
}

/** One-shot analysis in a temporary worker. */
export function analyze(inputs: Inputs, options?: AnalysisOptions, control?: AnalyzeControl): Promise<AnalysisResult>;
