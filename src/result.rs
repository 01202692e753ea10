//! The analysis result (conventions §4): per-leg stride lists and summaries
//! plus left/right symmetry. This is the JSON of `--format json`, the object
//! the WASM API returns and what the web page shows, so every consumer reads
//! the same numbers.

use serde::{Deserialize, Serialize};

use crate::recording::{Gap, Leg};

/// One stride, from a mid-stance shank-vertical event to the next of the
/// same leg. Rejected strides carry no estimate (`null` in JSON) and say why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrideResult {
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
    /// |mean sensor velocity| over the stride, m/s.
    pub speed_mps: Option<f64>,
    /// speed × duration, m.
    pub stride_length_m: Option<f64>,
    /// 100·v̄_y/v̄_x, % grade.
    pub incline_pct: Option<f64>,
    pub toe_off_s: Option<f64>,
    pub heel_strike_s: Option<f64>,
    pub stance_s: Option<f64>,
    pub swing_s: Option<f64>,
    pub stance_pct: Option<f64>,
    pub swing_pct: Option<f64>,
    /// Stance/swing ratio.
    pub ssr: Option<f64>,
    pub valid: bool,
    pub reject_reason: Option<String>,
    /// The walker turned during the stride: its heading changed by more
    /// than the turning threshold (see [`crate::activity`]).
    #[serde(default)]
    pub turning: bool,
    /// Change of heading over the stride, degrees, positive to the left
    /// (anticlockwise seen from above); `None` when not measured.
    #[serde(default)]
    pub heading_change_deg: Option<f64>,
    /// A stride on stairs, told from its inclination (see
    /// [`crate::activity`]); `None` on level ground and slopes.
    #[serde(default)]
    pub stairs: Option<StairDirection>,
}

impl StrideResult {
    /// Takes the stride's numbers away for `reason`, keeping its events:
    /// for decisions made once the stride is measured (a flight phase seen
    /// with the other leg's strides).
    pub fn reject(&mut self, reason: String) {
        self.valid = false;
        self.speed_mps = None;
        self.stride_length_m = None;
        self.incline_pct = None;
        self.stairs = None;
        self.reject_reason = Some(reason);
    }
}

/// Which way a stride on stairs went.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StairDirection {
    Up,
    Down,
}

/// Averages over a leg's valid strides. Numbers are `None` when the leg has
/// no valid stride.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LegSummary {
    pub stride_count: usize,
    pub speed_mps: Option<f64>,
    pub speed_sd_mps: Option<f64>,
    pub stride_length_m: Option<f64>,
    pub stride_time_s: Option<f64>,
    pub cadence_steps_per_min: Option<f64>,
    pub incline_pct: Option<f64>,
    pub stance_pct: Option<f64>,
    pub swing_pct: Option<f64>,
    pub ssr: Option<f64>,
    /// Clinical reading of the speed (thesis 4.4, Schmid et al.).
    pub ambulation: Option<AmbulationCategory>,
}

/// Ambulation category of a walking speed (thesis 4.4); the thresholds
/// are in [`crate::trial`] ([`AmbulationCategory::of_speed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AmbulationCategory {
    Household,
    LimitedCommunity,
    Community,
}

impl AmbulationCategory {
    pub fn label(self) -> &'static str {
        match self {
            AmbulationCategory::Household => "household ambulation (< 0.4 m/s)",
            AmbulationCategory::LimitedCommunity => "limited community ambulation (0.4–0.8 m/s)",
            AmbulationCategory::Community => "community ambulation (> 0.8 m/s)",
        }
    }
}

/// What alignment found for a leg, for reports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MountingReport {
    /// Unit vectors of the shank frame in sensor axes.
    pub tangential: [f64; 3],
    pub normal: [f64; 3],
    pub sagittal: [f64; 3],
    /// Where the gravity direction came from (standing, mid-stance, manual).
    pub gravity_source: String,
    /// One line for people.
    pub description: String,
}

/// The distance one leg walked, with its pieces (all horizontal, m);
/// computed by [`crate::walk::walk_distance`], whose documentation gives
/// the rules.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WalkDistance {
    /// Initiation + strides + termination, m; `None` when
    /// [`WalkDistance::unavailable_reason`] says why it cannot be trusted.
    pub distance_m: Option<f64>,
    /// Gait initiation segments (standing → first SV event), summed over
    /// bouts, m.
    pub initiation_m: Option<f64>,
    /// Complete strides, bridged ones included, m.
    pub strides_m: f64,
    /// Gait termination segments (last SV event → standing), summed over
    /// bouts, m.
    pub termination_m: Option<f64>,
    /// Standing instant the first bout starts from, s (input time axis).
    pub start_s: Option<f64>,
    /// Standing instant the last bout ends in, s.
    pub end_s: Option<f64>,
    /// Walking bouts (standing → walking → standing) found.
    pub bouts: usize,
    /// Rejected strides replaced by their neighbours' mean length.
    pub bridged_strides: usize,
    /// Why `distance_m` is `None`.
    pub unavailable_reason: Option<String>,
}

/// Everything computed for one leg.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LegResult {
    pub sample_rate_hz: f64,
    /// The sensor-to-ankle distance L the strides were estimated with, m
    /// (from `ankle` when the data gave it).
    pub sensor_to_ankle_m: f64,
    /// Where the sensor sits relative to the ankle and where that came
    /// from ([`AnkleReport`], [`crate::ankle`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ankle: Option<AnkleReport>,
    pub model: String,
    /// Whether the strides were integrated in 3-D
    /// (`AnalysisOptions::three_d_strides`, the command line's
    /// `--strides-3d`) rather than in the sagittal plane.
    #[serde(default)]
    pub three_d_strides: bool,
    pub strides: Vec<StrideResult>,
    pub summary: LegSummary,
    pub mounting: MountingReport,
    /// Stretches of missing samples in the input; for a recording analysed
    /// in blocks ([`crate::chunked`]), the unbridged ones only.
    pub gaps: Vec<Gap>,
    /// The bridged gaps of a recording analysed in blocks, counted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridged_gaps: Option<GapTally>,
    /// Input file the leg was read from.
    pub source: String,
    /// Distance walked from standing to standing: initiation + strides +
    /// termination, horizontal, m (`walk.distance_m`; `None` with
    /// `walk.unavailable_reason` when the recording does not allow it). See
    /// [`crate::walk`] for the rules.
    #[serde(default)]
    pub walk: WalkDistance,
    /// Walking bouts (conventions §4.1).
    #[serde(default)]
    pub bouts: Vec<Bout>,
    /// Real-world outcomes, over the whole recording and per day
    /// (conventions §4.1).
    #[serde(default)]
    pub real_world: RealWorld,
    /// Stretches where the sensor was not worn (lying still), s.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub non_wear: Vec<TimeSpan>,
    /// What the analysis worked around in this leg's input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notices: Vec<RecordingNotice>,
    /// Calendar time of the leg's first sample (ISO 8601, the clock's own
    /// zone) when the input's clock is absolute; `time_s` values are then
    /// seconds since 1970-01-01T00:00 on that clock.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_time: Option<String>,
}

/// The sensor's position relative to the ankle joint the pendulum
/// velocity ω × (d, L) used, in the shank frame (conventions §1: L along
/// the shank, d forward of its axis; the lateral component is not used,
/// its fit is in `fit`), its source, and the recording's own fit of it
/// ([`crate::ankle`]), reported whether used or not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnkleReport {
    /// `"data"` (the fit, [`crate::pipeline::AnalysisOptions::ankle_from_data`]),
    /// `"options"` (the options' sensor-to-ankle distance: the one the
    /// user gave, or the default) or `"fallback"` (the fit was asked for
    /// but refused, `refused` says why; the options' distance is used).
    pub source: String,
    /// L, m.
    pub sensor_to_ankle_m: f64,
    /// d, m (0 unless found from the data).
    pub sensor_forward_m: f64,
    /// The recording's fit, when the data determine it (used or not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<crate::ankle::AnkleEstimate>,
    /// Why the recording does not determine the fit, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
}

/// A stretch of the time axis, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeSpan {
    pub start_s: f64,
    pub end_s: f64,
}

/// Gaps bridged by interpolation, counted: a long recording's bridged
/// gaps (wireless links drop a few per cent of samples: hundreds of
/// thousands of gaps a week) are tallied rather than listed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GapTally {
    pub count: usize,
    /// Summed time between the samples either side of each gap, s.
    pub span_s: f64,
}

impl GapTally {
    pub fn add(&mut self, gap: &crate::recording::Gap) {
        self.count += 1;
        self.span_s += gap.end_s - gap.start_s;
    }
}

/// Something about the recording the analysis worked around (a clock that
/// went back, a row cut off at the end, a corrupt device sector), in words,
/// with where on the time axis it happened when known.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingNotice {
    pub time_s: Option<f64>,
    pub message: String,
}

/// A walking bout of one leg (conventions §4.1): a run of valid strides
/// with no pause longer than [`crate::bouts::BoutParams::max_pause_s`]
/// between one and the next, counted when it holds at least
/// [`crate::bouts::BoutParams::min_bout_strides`] of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bout {
    /// Start of its first valid stride, s.
    pub start_s: f64,
    /// End of its last valid stride, s.
    pub end_s: f64,
    /// Valid strides in it.
    pub stride_count: usize,
    /// Mean speed of its valid strides, m/s.
    pub speed_mps: Option<f64>,
    /// Summed stride length of its valid strides, m.
    pub distance_m: f64,
    /// Summed duration of its valid strides, s.
    pub walking_time_s: f64,
    /// Steps per minute while walking: 2 · 60 · strides / walking time.
    pub cadence_steps_per_min: Option<f64>,
    /// Mean inclination of its valid strides, % grade.
    pub incline_pct: Option<f64>,
    /// It holds at least one turning stride.
    pub turning: bool,
    pub turning_strides: usize,
    pub stair_strides: usize,
}

/// Bouts of one range of durations, for the bout-length distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoutLengthBin {
    /// Shortest bout duration in the bin, s (inclusive).
    pub min_s: f64,
    /// Longest, s (exclusive); `None` for the open last bin.
    pub max_s: Option<f64>,
    pub bout_count: usize,
    pub stride_count: usize,
    pub walking_time_s: f64,
}

/// Real-world walking outcomes over some stretch of a recording (all of
/// it, or one day), from the valid strides of the counted bouts
/// (conventions §4.1). Centiles interpolate linearly between order
/// statistics (numpy's default).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Outcomes {
    pub stride_count: usize,
    pub bout_count: usize,
    /// Summed stride duration, s.
    pub walking_time_s: f64,
    /// Summed stride length, m.
    pub distance_m: f64,
    /// 95th centile of stride velocity: SV95C, the outcome the European
    /// Medicines Agency qualified for ankle-worn sensors, m/s. `None` below
    /// [`crate::real_world::MIN_CENTILE_STRIDES`] strides; the qualified
    /// measure is over weeks of wear (see [`crate::real_world`]).
    pub stride_velocity_p95_mps: Option<f64>,
    /// Median stride velocity, m/s; `None` without strides.
    pub stride_velocity_median_mps: Option<f64>,
    /// 95th centile of stride length, m; `None` below
    /// [`crate::real_world::MIN_CENTILE_STRIDES`] strides.
    pub stride_length_p95_m: Option<f64>,
    /// Median stride length, m; `None` without strides.
    pub stride_length_median_m: Option<f64>,
    /// Steps per minute while walking: 2 · 60 · strides / walking time.
    pub cadence_steps_per_min: Option<f64>,
    pub turning_stride_count: usize,
    pub stair_stride_count: usize,
    /// Time the sensor was worn (recorded, outside gaps and non-wear), s.
    pub wear_time_s: f64,
    /// Counted bouts by duration (first stride's start to last stride's
    /// end), in the bins of [`crate::real_world::BOUT_LENGTH_EDGES_S`].
    pub bout_lengths: Vec<BoutLengthBin>,
}

/// The outcomes of one day: of the strides that start in it and of the
/// bouts that start in it ([`crate::real_world`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DayOutcomes {
    /// The calendar date (`2026-03-02`) when the recording's clock is
    /// absolute, else `day 1`, `day 2`, … counted from the first sample.
    pub day: String,
    /// The part of the day the recording covers, s.
    pub start_s: f64,
    pub end_s: f64,
    #[serde(flatten)]
    pub outcomes: Outcomes,
}

/// A leg's real-world outcomes: over the whole recording and per day.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RealWorld {
    #[serde(flatten)]
    pub all: Outcomes,
    /// Fewest valid strides of a counted bout.
    pub min_bout_strides: usize,
    pub per_day: Vec<DayOutcomes>,
}

/// Both legs; either may be absent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Legs {
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub left: Option<LegResult>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub right: Option<LegResult>,
}

impl Legs {
    pub fn get(&self, leg: Leg) -> Option<&LegResult> {
        match leg {
            Leg::Left => self.left.as_ref(),
            Leg::Right => self.right.as_ref(),
        }
    }

    pub fn get_mut(&mut self, leg: Leg) -> &mut Option<LegResult> {
        match leg {
            Leg::Left => &mut self.left,
            Leg::Right => &mut self.right,
        }
    }

    /// The legs present, left first.
    pub fn iter(&self) -> impl Iterator<Item = (Leg, &LegResult)> {
        Leg::BOTH
            .into_iter()
            .filter_map(move |leg| self.get(leg).map(|r| (leg, r)))
    }
}

/// Gait asymmetry between the legs (thesis 4.2.5).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Symmetry {
    /// Paretic / non-paretic stride length when `paretic` is set, else left / right.
    pub slr: Option<f64>,
    pub paretic: Option<Leg>,
    /// Cadence over both legs, steps per minute.
    pub cadence_steps_per_min: Option<f64>,
}

/// A leg whose file was read but whose data could not be analysed (a dead
/// or unstrapped sensor, no walking in it). The other leg's result is kept
/// and this says, in words, what is wrong with this one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegFailure {
    pub leg: Leg,
    /// Input file the leg was read from.
    pub source: String,
    /// What is wrong and what to check.
    pub message: String,
}

impl LegFailure {
    /// The failure as the error a one-leg analysis would have returned.
    pub fn to_error(&self) -> crate::error::Error {
        crate::error::Error::Analysis {
            leg: format!("{} leg ({})", self.leg, self.source),
            message: self.message.clone(),
        }
    }
}

impl std::fmt::Display for LegFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} leg ({}) not analysed: {}",
            self.leg, self.source, self.message
        )
    }
}

/// The whole analysis (conventions §4).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AnalysisResult {
    pub legs: Legs,
    /// Legs given but not analysed, with the reason; absent from `legs`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub failed_legs: Vec<LegFailure>,
    pub symmetry: Symmetry,
    /// The crate version that computed it.
    pub version: String,
}
