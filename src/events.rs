//! Gait events and stride segmentation from the sagittal shank angular rate ω
//! (thesis 3.2.5, 4.2.3–4.2.5 and Fig. 4.2; Li et al., J Biomech 2010).
//!
//! A stride runs from one mid-stance *shank vertical* (SV) event to the next
//! of the same leg (conventions §4). The detection works on two zero-phase
//! second-order Butterworth versions of ω, as in the thesis (4.2.3):
//!
//! 1. **Swings** on ω low-passed at 2.5 Hz: local maxima above a threshold
//!    relative to the typical swing peak of the 3 s around them
//!    ([`EventParams::statistics_window_s`]; with an absolute floor),
//!    whose positive lobe turns the shank by at least a minimum angle (so that
//!    fidgets while standing are not swings). Peaks sharing one positive lobe
//!    belong to one swing.
//! 2. **Shank vertical** between two consecutive swings, also at 2.5 Hz: the
//!    stance maximum of ω (ω closest to zero) between the first ω minimum
//!    after the earlier swing (heel-strike trough) and the last minimum before
//!    the later one (toe-off trough). Taking the highest point between the
//!    outermost troughs keeps working when stiff gait shows several stance
//!    minima — the failure of the original algorithm (thesis Fig. 4.6).
//!    Where the smoothed stance has a single trough (slow paretic gait),
//!    the SV event is the flattest point of its flank.
//! 3. **Toe off and heel strike** on ω low-passed at 10 Hz: the first clearly
//!    negative ω minimum before (TO) and after (HS) the swing peak, inside the
//!    stride, refined to sub-sample time by a parabola through the extremum
//!    and its two neighbours.
//!
//! Swings closer than [`EventParams::max_stride_s`] form a *walking bout*.
//! Every complete SV→SV stride inside a bout is reported; the movement before
//! a bout's first SV event and after its last one is reported as a stride
//! rejected for [`RejectReason::GaitInitiation`] /
//! [`RejectReason::GaitTermination`] (so a plot can mark it), one median
//! stride long. A stride whose duration is far from the median of the
//! bout's strides around it (the last 30 s and the next 3 s) is rejected;
//! these local statistics, rather than the whole recording's, let the live
//! analysis decide each stride as batch does ([`crate::streaming`]) and
//! follow a walk whose pace changes. When the bout's first swing begins
//! within one median stride of the recording's start, the walk was already under way (a treadmill
//! recording started mid-walk) and the recording simply starts at its first
//! SV event; likewise at the end. Strides whose events are ambiguous are
//! rejected with a reason instead of carrying numbers that look valid.
//!
//! **Event timing correction.** The 10 Hz ω minima do not coincide with
//! foot contact. Measured against heel and toe pressure insoles in the
//! Marpino data set (`tests/real_events.rs`: young and elderly cohorts, 35
//! subjects, ≈200 events of each kind; pressure events at 20 % of each
//! loading's local range), the raw HS minimum comes a median 4 ms before
//! heel contact (detected − true: young −18 ms, elderly +4 ms; IQR 38 ms)
//! and the raw TO minimum 47 ms before toe off (young −40 ms, elderly
//! −61 ms; IQR 40 ms) — the ω minimum
//! falls in the fast toe unloading, before the toe leaves the ground. The
//! defaults [`EventParams::heel_strike_offset_s`] = +0.004 s and
//! [`EventParams::toe_off_offset_s`] = +0.047 s add those constant offsets
//! to the reported times, which lengthens stance by about 43 ms per stride.
//! They do not remove the stride-to-stride spread, and cohorts differ: after
//! correction the single "Additional" subject's TO is 37 ms late. The TO
//! offset depends on what counts as toe off, because the toe unloads over
//! ~100 ms: with the pressure threshold at 10 / 20 / 30 / 50 % of the local
//! range the raw TO minimum leads by 85 / 47 / 28 / 3 ms (HS: 0 / 4 / 8 /
//! 18 ms). 20 % was chosen as "the toe has left the ground".
//!
//! ```
//! use shankgait::events::{detect_strides, EventParams};
//! use shankgait::SagittalSignals;
//! // Ten seconds of standing still: no strides.
//! let still = SagittalSignals {
//!     t0_s: 0.0,
//!     sample_rate_hz: 100.0,
//!     omega_rps: vec![0.0; 1000],
//!     acc_t_mps2: vec![0.0; 1000],
//!     acc_n_mps2: vec![9.81; 1000],
//!     off_plane_rps: vec![],
//!     acc_z_mps2: vec![],
//!     gaps: vec![],
//! };
//! assert!(detect_strides(&still, &EventParams::default()).unwrap().is_empty());
//! ```

use crate::error::{Error, Result};
use crate::filter::{ZeroPhaseLowPass, EDGE_PADDING};
use crate::recording::{Gap, SagittalSignals};
use crate::stats::median;

/// How long after its last peak a swing's positive lobe is assumed to end,
/// s, where the detector must know how far the signal can reach into a
/// decision ([`EventParams::decision_reach_s`]): swings last 0.3–0.8 s.
pub const SWING_LOBE_REACH_S: f64 = 1.0;

/// Thresholds of the detector. Every field has a unit and a reason; the
/// defaults hold for normal, slow hemiparetic and stiff gait at 100 Hz.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct EventParams {
    /// Low-pass cut-off for swing and shank-vertical detection, Hz
    /// (thesis 4.2.3: 2.5 Hz, "less time sensitive" and simpler to segment).
    pub segmentation_cutoff_hz: f64,
    /// Low-pass cut-off for toe off, heel strike and the swing peak time, Hz
    /// (thesis 4.2.3: 10 Hz keeps the event minima sharp).
    pub event_cutoff_hz: f64,
    /// A swing peak must reach this fraction of the typical (median) swing
    /// peak of the 2.5 Hz ω around it (see [`EventParams::statistics_window_s`]),
    /// dimensionless. 0.4 accepts a paretic leg whose peaks are a third
    /// smaller than usual and rejects stance wiggles.
    pub swing_peak_relative: f64,
    /// Absolute floor for a swing peak of the 2.5 Hz ω, rad/s. Severely
    /// hemiparetic legs swing with peaks of only 0.8–1.1 rad/s at 2.5 Hz
    /// (MovingReality MR003), so the floor is 0.5 rad/s.
    pub swing_peak_floor_rps: f64,
    /// Minimum shank rotation of a swing: the integral of the positive ω lobe,
    /// rad. The weakest real swings seen turn the shank by about 0.25 rad
    /// (14°); 0.12 rad (7°) still excludes fidgets and weight shifts.
    pub min_swing_excursion_rad: f64,
    /// TO and HS are the first ω minima at or below minus this depth, rad/s,
    /// so a wiggle around zero is not taken for an event.
    pub min_event_depth_rps: f64,
    /// An event minimum must also rise by this much on its outer side (away
    /// from the swing peak, before ω falls lower again), rad/s, so that
    /// filter ripple on the swing's flank is not taken for it. Kept small:
    /// toe off often shows two minima (push-off, then toe lift) only
    /// 0.1–0.3 rad/s apart, and the toe pressure says the later one is TO.
    pub min_event_prominence_rps: f64,
    /// The shank-vertical stance maximum of the 2.5 Hz ω must not exceed this,
    /// rad/s: ω at mid-stance is near zero or negative (the shank rotates
    /// forward over the foot); a clearly positive maximum means the stance
    /// is not the inverted pendulum the stride model needs.
    pub max_shank_vertical_rps: f64,
    /// Where the 2.5 Hz ω has a single stance trough, the shank-vertical
    /// event is the flattest point of its flank (a shoulder) if the slope
    /// there is at most this, rad/s². Real shoulders are nearly flat
    /// (0–1.5 rad/s² in MovingReality); the descent into the toe-off trough
    /// is 6–9 rad/s².
    pub max_shank_vertical_slope_rps2: f64,
    /// Two 10 Hz maxima inside one swing count as two swing peaks when ω
    /// between them drops below this fraction of the smaller one,
    /// dimensionless (stiff gait, thesis Fig. 4.6).
    pub double_peak_dip_fraction: f64,
    /// The shank-vertical event found on the 2.5 Hz ω is moved to the
    /// highest 10 Hz ω within this many seconds of it, when there is a
    /// local maximum there. The 2.5 Hz smoothing shifts the stance maximum
    /// when stance is asymmetric (heel-strike trough deeper than the
    /// toe-off one): 10 ms on the simulator's ideal walks, which tilts the
    /// pendulum reference by ω·10 ms and costs 0.2 grade points of incline.
    /// 0 keeps the thesis' 2.5 Hz event.
    pub shank_vertical_refine_s: f64,
    /// Shortest plausible stride, s (brisk walking is about 0.9 s).
    pub min_stride_s: f64,
    /// Longest plausible stride, s; swings further apart start a new bout
    /// (slow hemiparetic strides last up to about 2.5 s).
    pub max_stride_s: f64,
    /// A stride whose duration differs from the median of the strides
    /// around it (see [`EventParams::statistics_window_s`]) by more than
    /// this fraction of the median is rejected, dimensionless (stride time
    /// varies by a few per cent even after stroke; a missed or extra swing
    /// changes it by about half or more).
    pub max_median_deviation: f64,
    /// Reach of the detector's statistics, s. A swing's peak threshold
    /// comes from the candidate peaks (maxima above the floor in lobes that
    /// turn the shank far enough) within this many seconds of its first
    /// peak, on either side; the median a stride's duration is checked
    /// against, from the valid strides of its bout that end up to this many
    /// seconds after its end (and [`EventParams::stride_time_history_s`]
    /// before it). Local statistics follow a walk whose pace changes, and
    /// they bound how far past a stride the signal can change its decision
    /// ([`EventParams::decision_reach_s`]), so that a live analysis
    /// ([`crate::streaming`]) decides every stride as the batch analysis of
    /// the whole recording does. 3 s hold two or three strides at a normal
    /// pace: enough to tell a walk's swings from the fidgets before it.
    pub statistics_window_s: f64,
    /// How far back the median stride time of
    /// [`EventParams::max_median_deviation`] reaches, s: the valid strides
    /// of the bout that end up to this many seconds before a stride's end
    /// count. Half a minute holds 15–30 strides, so that gait alternating
    /// between short and long strides (a circumducting leg after stroke,
    /// MovingReality MR001) keeps a stable median; a few strides would
    /// flip between the two and accept or reject strides at random.
    pub stride_time_history_s: f64,
    /// Added to the 10 Hz HS minimum time to estimate heel contact, s
    /// (measured against heel pressure, see the module documentation).
    pub heel_strike_offset_s: f64,
    /// Added to the 10 Hz TO minimum time to estimate toe off, s
    /// (measured against toe pressure, see the module documentation).
    pub toe_off_offset_s: f64,
}

impl Default for EventParams {
    fn default() -> Self {
        EventParams {
            segmentation_cutoff_hz: 2.5,
            event_cutoff_hz: 10.0,
            swing_peak_relative: 0.4,
            swing_peak_floor_rps: 0.5,
            min_swing_excursion_rad: 0.12,
            min_event_depth_rps: 0.05,
            min_event_prominence_rps: 0.05,
            max_shank_vertical_rps: 0.5,
            max_shank_vertical_slope_rps2: 2.0,
            double_peak_dip_fraction: 0.75,
            shank_vertical_refine_s: 0.06,
            min_stride_s: 0.5,
            max_stride_s: 4.0,
            max_median_deviation: 0.4,
            statistics_window_s: 3.0,
            stride_time_history_s: 30.0,
            heel_strike_offset_s: 0.004,
            toe_off_offset_s: 0.047,
        }
    }
}

impl EventParams {
    /// Checks that every threshold is finite and in its meaningful range.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("segmentation cut-off (Hz)", self.segmentation_cutoff_hz),
            ("event cut-off (Hz)", self.event_cutoff_hz),
            ("swing peak floor (rad/s)", self.swing_peak_floor_rps),
            ("minimum stride duration (s)", self.min_stride_s),
            ("maximum median deviation", self.max_median_deviation),
            ("statistics window (s)", self.statistics_window_s),
            ("stride-time history (s)", self.stride_time_history_s),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::Option(format!(
                    "{name} must be positive, got {value}"
                )));
            }
        }
        let non_negative = [
            (
                "minimum swing excursion (rad)",
                self.min_swing_excursion_rad,
            ),
            ("minimum event depth (rad/s)", self.min_event_depth_rps),
            (
                "shank-vertical refinement window (s)",
                self.shank_vertical_refine_s,
            ),
            (
                "minimum event prominence (rad/s)",
                self.min_event_prominence_rps,
            ),
            (
                "shank-vertical slope limit (rad/s²)",
                self.max_shank_vertical_slope_rps2,
            ),
            ("swing peak relative threshold", self.swing_peak_relative),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::Option(format!(
                    "{name} must not be negative, got {value}"
                )));
            }
        }
        if !(self.double_peak_dip_fraction > 0.0 && self.double_peak_dip_fraction <= 1.0) {
            return Err(Error::Option(format!(
                "double-peak dip fraction must be in (0, 1], got {}",
                self.double_peak_dip_fraction
            )));
        }
        if !(self.max_stride_s.is_finite() && self.max_stride_s > self.min_stride_s) {
            return Err(Error::Option(format!(
                "maximum stride duration {} s must exceed the minimum {} s",
                self.max_stride_s, self.min_stride_s
            )));
        }
        for (name, value) in [
            (
                "shank-vertical maximum (rad/s)",
                self.max_shank_vertical_rps,
            ),
            ("heel-strike offset (s)", self.heel_strike_offset_s),
            ("toe-off offset (s)", self.toe_off_offset_s),
        ] {
            if !value.is_finite() {
                return Err(Error::Option(format!("{name} must be finite, got {value}")));
            }
        }
        Ok(())
    }

    /// How far past a stride's end the signal can still change its events
    /// or its decision, s, assuming a swing's positive lobe ends within
    /// [`SWING_LOBE_REACH_S`] of its peaks. A stride's closing SV event
    /// waits for the next swing (up to [`EventParams::max_stride_s`] away),
    /// whose threshold looks [`EventParams::statistics_window_s`] further;
    /// its duration check looks at strides ending up to that far past it,
    /// which depend on the signal as far again.
    pub fn decision_reach_s(&self) -> f64 {
        2.0 * self.statistics_window_s + self.max_stride_s + SWING_LOBE_REACH_S
    }
}

/// Why a stride carries no numbers. `Display` gives the words used for the
/// JSON `reject_reason` (conventions §4).
#[derive(Debug, Clone, PartialEq)]
pub enum RejectReason {
    /// The movement from standing to the first shank-vertical event of a bout.
    GaitInitiation,
    /// The movement from the last shank-vertical event of a bout to standing.
    GaitTermination,
    /// The stride overlaps a data gap too long to bridge.
    OverGap { gap_start_s: f64, gap_end_s: f64 },
    /// The stride is shorter or longer than any walking stride.
    ImplausibleDuration {
        duration_s: f64,
        min_s: f64,
        max_s: f64,
    },
    /// The swing shows more than one ω peak (stiff gait), so its middle and
    /// its events are ambiguous.
    MultipleSwingPeaks { count: usize },
    /// A bounding shank-vertical event is not a clear stance maximum of ω.
    UnclearShankVertical { time_s: f64, why: String },
    /// No clear negative ω minimum before the swing peak.
    NoToeOff,
    /// No clear negative ω minimum after the swing peak.
    NoHeelStrike,
    /// The duration is far from the median of the bout's strides around it
    /// ([`EventParams::statistics_window_s`]).
    DurationOutlier { duration_s: f64, median_s: f64 },
}

impl std::fmt::Display for RejectReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RejectReason::GaitInitiation => f.write_str("gait initiation"),
            RejectReason::GaitTermination => f.write_str("gait termination"),
            RejectReason::OverGap {
                gap_start_s,
                gap_end_s,
            } => write!(
                f,
                "overlaps a data gap from {gap_start_s:.2} s to {gap_end_s:.2} s too long to bridge"
            ),
            RejectReason::ImplausibleDuration {
                duration_s,
                min_s,
                max_s,
            } => write!(
                f,
                "stride duration {duration_s:.2} s is outside the plausible {min_s:.2}–{max_s:.2} s"
            ),
            RejectReason::MultipleSwingPeaks { count } => write!(
                f,
                "the swing has {count} angular-rate peaks, so its events are ambiguous"
            ),
            RejectReason::UnclearShankVertical { time_s, why } => write!(
                f,
                "no clear mid-stance shank-vertical event at {time_s:.2} s: {why}"
            ),
            RejectReason::NoToeOff => {
                f.write_str("no clear toe-off minimum of the angular rate before the swing")
            }
            RejectReason::NoHeelStrike => {
                f.write_str("no clear heel-strike minimum of the angular rate after the swing")
            }
            RejectReason::DurationOutlier {
                duration_s,
                median_s,
            } => {
                let percent = 100.0 * (duration_s - median_s) / median_s;
                let (amount, word) = if percent >= 0.0 {
                    (percent, "longer")
                } else {
                    (-percent, "shorter")
                };
                write!(
                    f,
                    "stride duration {duration_s:.2} s is {amount:.0}% {word} than the median {median_s:.2} s of the strides around it"
                )
            }
        }
    }
}

/// One stride (or a rejected initiation/termination segment) and its events.
#[derive(Debug, Clone, PartialEq)]
pub struct StrideEvents {
    /// Sample index of the first shank-vertical event (the stride is
    /// `start..=end`; for a gait-initiation segment, where movement starts).
    pub start: usize,
    /// Sample index of the closing shank-vertical event (for a termination
    /// segment, where movement has ended).
    pub end: usize,
    /// Time of `start`, s, on the input's time axis.
    pub start_s: f64,
    /// Time of `end`, s.
    pub end_s: f64,
    /// Toe off, s: the refined 10 Hz ω minimum plus
    /// [`EventParams::toe_off_offset_s`]; `None` when there is none.
    pub toe_off_s: Option<f64>,
    /// Heel strike, s: the refined 10 Hz ω minimum plus
    /// [`EventParams::heel_strike_offset_s`]; `None` when there is none.
    pub heel_strike_s: Option<f64>,
    /// Mid-swing ω peak (10 Hz, refined), s.
    pub swing_peak_s: f64,
    /// `None` for a stride to be measured; otherwise why it must not be.
    pub rejection: Option<RejectReason>,
}

impl StrideEvents {
    /// Stride duration, s.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }

    /// Whether the stride is to be measured.
    pub fn is_valid(&self) -> bool {
        self.rejection.is_none()
    }
}

/// Segments `signals` into strides and finds each stride's gait events.
///
/// Returns the strides of all walking bouts in time order, including the
/// rejected ones (each with its reason). A signal too short to filter, or
/// without walking, gives an empty list. Errors: non-finite ω samples, a
/// sampling rate too low for [`EventParams::event_cutoff_hz`], invalid
/// parameters.
pub fn detect_strides(
    signals: &SagittalSignals,
    params: &EventParams,
) -> Result<Vec<StrideEvents>> {
    params.validate()?;
    let omega = &signals.omega_rps;
    if let Some(bad) = omega.iter().position(|w| !w.is_finite()) {
        return Err(Error::Input {
            file: "angular rate".into(),
            message: format!(
                "sample {bad} (t = {:.3} s) is not a finite number; fill or cut missing data before gait event detection",
                signals.time_at(bad)
            ),
        });
    }
    if omega.len() <= EDGE_PADDING {
        return Ok(Vec::new());
    }
    let filtered = DetectionSignals::new(omega, signals.sample_rate_hz, params)?;
    let axis = SignalAxis {
        t0_s: signals.t0_s,
        sample_rate_hz: signals.sample_rate_hz,
        gaps: &signals.gaps,
        continues: false,
    };
    detect_in_filtered(&axis, &filtered.coarse_rps, &filtered.fine_rps, params)
}

/// ω low-passed for detection (thesis 4.2.3): `coarse_rps` at
/// [`EventParams::segmentation_cutoff_hz`] for swings and shank vertical,
/// `fine_rps` at [`EventParams::event_cutoff_hz`] for toe off, heel strike
/// and swing peaks, both rad/s.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionSignals {
    pub coarse_rps: Vec<f64>,
    pub fine_rps: Vec<f64>,
}

impl DetectionSignals {
    /// Filters `omega_rps` (rad/s, sampled at `sample_rate_hz`, Hz) with
    /// the detector's two zero-phase low-passes. Errors on a signal too
    /// short to filter or a cut-off the rate cannot carry.
    pub fn new(omega_rps: &[f64], sample_rate_hz: f64, params: &EventParams) -> Result<Self> {
        Ok(DetectionSignals {
            coarse_rps: ZeroPhaseLowPass::new(params.segmentation_cutoff_hz, sample_rate_hz)?
                .apply(omega_rps)?,
            fine_rps: ZeroPhaseLowPass::new(params.event_cutoff_hz, sample_rate_hz)?
                .apply(omega_rps)?,
        })
    }
}

/// Where the samples handed to [`detect_in_filtered`] sit in time: sample
/// k is at `t0_s + k / sample_rate_hz` (s, Hz), and the gaps of the
/// recording they come from.
#[derive(Debug, Clone, Copy)]
pub struct SignalAxis<'a> {
    pub t0_s: f64,
    pub sample_rate_hz: f64,
    pub gaps: &'a [Gap],
    /// The signal goes on past its last sample (a live window that ends
    /// "now"). A positive lobe still rising at the end then counts as a
    /// swing whose peak is yet to come once it already turns the shank by
    /// [`EventParams::min_swing_excursion_rad`] and has risen past
    /// [`EventParams::swing_peak_floor_rps`] (the relative threshold needs
    /// the peak): it closes the stance before it, so the stride ending
    /// there is found before the next swing peaks. `false` for a whole
    /// recording.
    ///
    /// Closing the stance earlier, as soon as ω rises out of the toe-off
    /// trough by 2 rad/s, was tried: 0.08 s sooner on the real treadmill
    /// recordings, but stance wiggles then close strides that are not there
    /// (89 % of the early reports equal to batch instead of 97.7 %).
    pub continues: bool,
}

impl SignalAxis<'_> {
    fn time_at(&self, index: usize) -> f64 {
        self.t0_s + index as f64 / self.sample_rate_hz
    }
}

/// [`detect_strides`] on ω already filtered (`coarse` and `fine` as in
/// [`DetectionSignals`], the same length, rad/s). A streaming caller
/// filters a window and hands over only the part the filters' edge
/// transients no longer reach; indices in the result count from its start.
///
/// Errors on invalid parameters, signals of different lengths or
/// non-finite samples.
pub fn detect_in_filtered(
    axis: &SignalAxis,
    coarse: &[f64],
    fine: &[f64],
    params: &EventParams,
) -> Result<Vec<StrideEvents>> {
    params.validate()?;
    if coarse.len() != fine.len() {
        return Err(Error::Option(format!(
            "the 2.5 Hz and 10 Hz angular rates differ in length ({} and {} samples)",
            coarse.len(),
            fine.len()
        )));
    }
    if coarse.iter().chain(fine).any(|w| !w.is_finite()) {
        return Err(Error::Option(
            "the filtered angular rate holds a NaN or infinite value".into(),
        ));
    }
    // The detector compares each sample with its neighbours.
    if coarse.len() < 3 {
        return Ok(Vec::new());
    }
    let swings = find_swings(coarse, axis.sample_rate_hz, axis.continues, params);
    let detector = Detector {
        axis,
        coarse,
        fine,
        params,
    };
    Ok(detector.strides(&swings))
}

/// Finds the swings: 2.5 Hz ω maxima above the local threshold whose
/// positive lobe turns the shank far enough, grouped by lobe; when the
/// signal `continues`, also a last lobe still rising at the end, with its
/// last sample as the peak so far (see [`SignalAxis::continues`]).
///
/// The candidates are the maxima above the floor in lobes that turn the
/// shank far enough; a lobe's threshold comes from the candidates within
/// [`EventParams::statistics_window_s`] of its first one (only complete
/// peaks count), and the lobe keeps the peaks that reach it.
fn find_swings(w: &[f64], sample_rate_hz: f64, continues: bool, p: &EventParams) -> Vec<Swing> {
    let dt = 1.0 / sample_rate_hz;
    // Each run of positive ω is one lobe, visited once (linear time even
    // when a biased ω stays positive for the whole recording).
    let last = w.len().saturating_sub(1);
    let mut lobes: Vec<Swing> = Vec::new();
    let mut k = 0;
    while k < w.len() {
        if w[k] <= 0.0 {
            k += 1;
            continue;
        }
        let lobe_start = k;
        let lobe_end = (k..w.len()).find(|&j| w[j] <= 0.0).map_or(w.len(), |j| j) - 1;
        k = lobe_end + 1;
        let excursion_rad = w[lobe_start..=lobe_end].iter().sum::<f64>() * dt;
        let mut peaks: Vec<usize> = (lobe_start.max(1)..=lobe_end.min(w.len() - 2))
            .filter(|&i| w[i] > w[i - 1] && w[i] >= w[i + 1] && w[i] >= p.swing_peak_floor_rps)
            .collect();
        let rising_at_end = continues
            && peaks.is_empty()
            && lobe_end == last
            && last > lobe_start
            && w[last] > w[last - 1]
            && w[last] >= p.swing_peak_floor_rps;
        if rising_at_end {
            peaks.push(last);
        }
        if excursion_rad >= p.min_swing_excursion_rad && !peaks.is_empty() {
            lobes.push(Swing {
                lobe_start,
                lobe_end,
                peaks,
                threshold_rps: p.swing_peak_floor_rps,
            });
        }
    }
    let candidates: Vec<usize> = lobes
        .iter()
        .flat_map(|l| l.peaks.iter().copied())
        .filter(|&i| !(continues && i == last))
        .collect();
    let reach = (p.statistics_window_s * sample_rate_hz).round() as usize;
    for lobe in &mut lobes {
        let centre = lobe.first_peak();
        let from = candidates.partition_point(|&i| i.saturating_add(reach) < centre);
        let to = candidates.partition_point(|&i| i <= centre.saturating_add(reach));
        let around: Vec<f64> = candidates[from..to].iter().map(|&i| w[i]).collect();
        let typical = median(&around).unwrap_or(0.0);
        let threshold = p.swing_peak_floor_rps.max(p.swing_peak_relative * typical);
        lobe.threshold_rps = threshold;
        lobe.peaks
            .retain(|&i| (continues && i == last) || w[i] >= threshold);
    }
    lobes.retain(|lobe| !lobe.peaks.is_empty());
    lobes
}

/// One swing: the positive lobe of the 2.5 Hz ω and the peaks inside it.
#[derive(Debug, Clone)]
struct Swing {
    lobe_start: usize,
    lobe_end: usize,
    /// Sample indices of the peaks, in time order; never empty.
    peaks: Vec<usize>,
    /// The swing-peak threshold of the 2.5 Hz ω around this swing, rad/s.
    threshold_rps: f64,
}

impl Swing {
    fn first_peak(&self) -> usize {
        self.peaks[0]
    }

    fn last_peak(&self) -> usize {
        self.peaks[self.peaks.len() - 1]
    }
}

/// A shank-vertical event between two swings; `why` says what makes it
/// unclear, if anything.
#[derive(Debug, Clone)]
struct ShankVertical {
    index: usize,
    why: Option<String>,
}

/// The filtered signals and parameters shared by the detection steps.
struct Detector<'a> {
    axis: &'a SignalAxis<'a>,
    coarse: &'a [f64],
    fine: &'a [f64],
    params: &'a EventParams,
}

impl Detector<'_> {
    /// All strides of all bouts: swings closer than the longest stride
    /// belong to one bout.
    fn strides(&self, swings: &[Swing]) -> Vec<StrideEvents> {
        let max_stride = self.params.max_stride_s * self.axis.sample_rate_hz;
        let mut strides: Vec<StrideEvents> = Vec::new();
        let mut bout_start = 0;
        for i in 1..=swings.len() {
            let bout_continues = i < swings.len()
                && ((swings[i].first_peak() - swings[i - 1].first_peak()) as f64) <= max_stride;
            if !bout_continues {
                self.push_bout(&swings[bout_start..i], &mut strides);
                bout_start = i;
            }
        }
        strides
    }

    /// The shank-vertical event between two consecutive swings (thesis
    /// Fig. 4.2): the highest ω between the first stance trough after the
    /// `earlier` swing (heel strike) and the last one before the `later`
    /// swing (toe off). When the 2.5 Hz ω shows a single stance trough — the
    /// heel-strike minimum is brief and slow paretic gait often has none
    /// left after 2.5 Hz smoothing — the stance maximum has become a
    /// shoulder: the flattest point of a flank of the trough, accepted when
    /// its slope is below [`EventParams::max_shank_vertical_slope_rps2`].
    fn shank_vertical(&self, earlier: &Swing, later: &Swing) -> ShankVertical {
        let w = self.coarse;
        let after = earlier.last_peak();
        let before = later.first_peak();
        let heel_trough = (after + 1..before).find(|&k| w[k + 1] > w[k]);
        let toe_trough = (after + 1..before).rev().find(|&k| w[k - 1] > w[k]);
        let (Some(first), Some(last)) = (heel_trough, toe_trough) else {
            return ShankVertical {
                index: (after + before) / 2,
                why: Some("the angular rate has no stance minimum".into()),
            };
        };
        let index = if first < last {
            argmax(w, first, last)
        } else {
            match self.flattest_flank(earlier.lobe_end, first, later.lobe_start) {
                Some(index) => index,
                None => {
                    return ShankVertical {
                        index: first,
                        why: Some(format!(
                            "the stance shows a single angular-rate trough without a flat part (steeper than {:.1} rad/s²)",
                            self.params.max_shank_vertical_slope_rps2
                        )),
                    }
                }
            }
        };
        let index = self.refined_shank_vertical(index);
        let why = (w[index] > self.params.max_shank_vertical_rps).then(|| {
            format!(
                "the stance maximum of the angular rate is {:.2} rad/s, above {:.2} rad/s",
                w[index], self.params.max_shank_vertical_rps
            )
        });
        ShankVertical { index, why }
    }

    /// The highest 10 Hz ω within [`EventParams::shank_vertical_refine_s`]
    /// of the 2.5 Hz event, if it is a local maximum inside that window;
    /// else the 2.5 Hz event itself.
    fn refined_shank_vertical(&self, coarse_index: usize) -> usize {
        let reach =
            (self.params.shank_vertical_refine_s * self.axis.sample_rate_hz).round() as usize;
        let fine = self.fine;
        if reach == 0 || fine.len() < 3 {
            return coarse_index;
        }
        let from = coarse_index.saturating_sub(reach).max(1);
        let to = (coarse_index + reach).min(fine.len() - 2);
        if from > to {
            return coarse_index;
        }
        let best = argmax(fine, from, to);
        let is_local_maximum = best > from
            && best < to
            && fine[best] >= fine[best - 1]
            && fine[best] >= fine[best + 1];
        if is_local_maximum {
            best
        } else {
            coarse_index
        }
    }

    /// The flattest interior point on either flank of the single stance
    /// `trough` (between the end of one swing lobe and the start of the
    /// next), if its slope is within the shank-vertical limit.
    fn flattest_flank(&self, lobe_end: usize, trough: usize, lobe_start: usize) -> Option<usize> {
        let w = self.coarse;
        let half_rate = 0.5 * self.axis.sample_rate_hz;
        let slope = |k: usize| (w[k + 1] - w[k - 1]) * half_rate;
        // Interior extrema of the slope: where the descent (or rise) pauses.
        let is_pause = |k: usize| {
            let (before, here, after) = (slope(k - 1).abs(), slope(k).abs(), slope(k + 1).abs());
            here < before && here <= after
        };
        let descent = (lobe_end.max(2) + 1)..trough.saturating_sub(1);
        let rise = (trough + 2)..lobe_start.min(w.len() - 2).saturating_sub(1);
        descent
            .chain(rise)
            .filter(|&k| is_pause(k) && slope(k).abs() <= self.params.max_shank_vertical_slope_rps2)
            .min_by(|&a, &b| slope(a).abs().total_cmp(&slope(b).abs()))
    }

    /// Adds one bout's strides (complete ones, then initiation and
    /// termination) to `out`.
    fn push_bout(&self, bout: &[Swing], out: &mut Vec<StrideEvents>) {
        // A bout needs two shank-vertical events for one complete stride.
        if bout.len() < 3 {
            return;
        }
        let verticals: Vec<ShankVertical> = bout
            .windows(2)
            .map(|pair| self.shank_vertical(&pair[0], &pair[1]))
            .collect();
        let mut complete: Vec<StrideEvents> = verticals
            .windows(2)
            .zip(&bout[1..])
            .map(|(ends, swing)| self.complete_stride(&ends[0], &ends[1], swing))
            .collect();
        let medians = self.local_medians(&complete);
        for (stride, median_s) in complete.iter_mut().zip(&medians) {
            let duration_s = self.duration_s(stride);
            match median_s {
                Some(median_s)
                    if stride.is_valid()
                        && (duration_s - median_s).abs()
                            > self.params.max_median_deviation * median_s =>
                {
                    stride.rejection = Some(RejectReason::DurationOutlier {
                        duration_s,
                        median_s: *median_s,
                    });
                }
                _ => {}
            }
        }
        // Standing before the first swing (or after the last) means the
        // walk starts (ends) inside the recording; a swing within one
        // stride of the recording's edge means it was already under way.
        // Each segment is one median stride of the bout's edge long.
        let samples = |median_s: f64| (median_s * self.axis.sample_rate_hz).round() as usize;
        let n = self.fine.len();
        let (first, last) = (&bout[0], &bout[bout.len() - 1]);
        let first_sv = verticals[0].index;
        let last_sv = verticals[verticals.len() - 1].index;
        let previous_end = out.last().map_or(0, |s| s.end);
        if let Some(median) = medians[0].map(samples) {
            let start = first_sv.saturating_sub(median).max(previous_end);
            if first.lobe_start >= median && start < first_sv {
                out.push(self.stride(start, first_sv, first, Some(RejectReason::GaitInitiation)));
            }
        }
        out.extend(complete);
        if let Some(median) = medians[medians.len() - 1].map(samples) {
            if last.lobe_end + median < n {
                let end = last_sv + median;
                out.push(self.stride(last_sv, end, last, Some(RejectReason::GaitTermination)));
            }
        }
    }

    /// A stride's duration from its sample count, s: the same bits in a
    /// live window as in the whole recording, whose time axes start
    /// elsewhere (so no decision flips on a rounding difference).
    fn duration_s(&self, stride: &StrideEvents) -> f64 {
        (stride.end - stride.start) as f64 / self.axis.sample_rate_hz
    }

    /// For each complete stride of a bout, the median duration of the
    /// valid ones that end at most [`EventParams::stride_time_history_s`]
    /// before and [`EventParams::statistics_window_s`] after its end, s
    /// (`None` when there is none).
    fn local_medians(&self, complete: &[StrideEvents]) -> Vec<Option<f64>> {
        // In samples, so that a live window, whose time axis starts
        // elsewhere, draws the same line.
        let samples = |s: f64| (s * self.axis.sample_rate_hz).round() as usize;
        let (history, reach) = (
            samples(self.params.stride_time_history_s),
            samples(self.params.statistics_window_s),
        );
        let valid: Vec<&StrideEvents> = complete.iter().filter(|s| s.is_valid()).collect();
        complete
            .iter()
            .map(|stride| {
                let around: Vec<f64> = valid
                    .iter()
                    .filter(|other| {
                        other.end.saturating_add(history) >= stride.end
                            && other.end <= stride.end.saturating_add(reach)
                    })
                    .map(|other| self.duration_s(other))
                    .collect();
                median(&around)
            })
            .collect()
    }

    /// A complete SV→SV stride around `swing`, with the first reason (in
    /// order of severity) that makes it unusable.
    fn complete_stride(
        &self,
        start: &ShankVertical,
        end: &ShankVertical,
        swing: &Swing,
    ) -> StrideEvents {
        let mut stride = self.stride(start.index, end.index, swing, None);
        let p = self.params;
        let duration_s = self.duration_s(&stride);
        let over_gap = self
            .axis
            .gaps
            .iter()
            .find(|g| !g.bridged && g.start_s < stride.end_s && g.end_s > stride.start_s);
        let swing_peaks = swing
            .peaks
            .len()
            .max(self.fine_swing_peak_count(swing, &stride));
        let unclear = [start, end].into_iter().find_map(|sv| {
            sv.why
                .as_ref()
                .map(|why| (self.axis.time_at(sv.index), why.clone()))
        });
        stride.rejection = if let Some(gap) = over_gap {
            Some(RejectReason::OverGap {
                gap_start_s: gap.start_s,
                gap_end_s: gap.end_s,
            })
        } else if duration_s < p.min_stride_s || duration_s > p.max_stride_s {
            Some(RejectReason::ImplausibleDuration {
                duration_s,
                min_s: p.min_stride_s,
                max_s: p.max_stride_s,
            })
        } else if swing_peaks > 1 {
            Some(RejectReason::MultipleSwingPeaks { count: swing_peaks })
        } else if let Some((time_s, why)) = unclear {
            Some(RejectReason::UnclearShankVertical { time_s, why })
        } else if stride.toe_off_s.is_none() {
            Some(RejectReason::NoToeOff)
        } else if stride.heel_strike_s.is_none() {
            Some(RejectReason::NoHeelStrike)
        } else {
            None
        };
        stride
    }

    /// The stride `start..=end` with the events of `swing` and `rejection`.
    fn stride(
        &self,
        start: usize,
        end: usize,
        swing: &Swing,
        rejection: Option<RejectReason>,
    ) -> StrideEvents {
        let w = self.fine;
        let depth = -self.params.min_event_depth_rps;
        // The swing's lobe lies inside its stride except on odd input.
        let (from, to) = (swing.lobe_start.max(start), swing.lobe_end.min(end));
        let peak = if from <= to {
            argmax(w, from, to)
        } else {
            argmax(w, start, end)
        };
        let prominence = self.params.min_event_prominence_rps;
        let is_event_minimum = |k: usize, outward: &mut dyn Iterator<Item = usize>| {
            w[k] <= depth
                && w[k] < w[k - 1]
                && w[k] <= w[k + 1]
                && outer_rise(w, k, outward) >= prominence
        };
        let toe_off = (start.max(1)..peak)
            .rev()
            .find(|&k| is_event_minimum(k, &mut (start..k).rev()));
        let last = end.min(w.len() - 1);
        let heel_strike = (peak + 1..last).find(|&k| is_event_minimum(k, &mut (k + 1..=last)));
        let time = |k: usize| {
            self.axis.time_at(k) + refine_extremum(w, k) * (1.0 / self.axis.sample_rate_hz)
        };
        StrideEvents {
            start,
            end,
            start_s: self.axis.time_at(start),
            end_s: self.axis.time_at(end),
            toe_off_s: toe_off.map(|k| time(k) + self.params.toe_off_offset_s),
            heel_strike_s: heel_strike.map(|k| time(k) + self.params.heel_strike_offset_s),
            swing_peak_s: time(peak),
            rejection,
        }
    }

    /// Number of distinct 10 Hz ω peaks above the swing threshold between
    /// toe off and heel strike: consecutive maxima are distinct when ω
    /// between them falls below `double_peak_dip_fraction` of the smaller.
    fn fine_swing_peak_count(&self, swing: &Swing, stride: &StrideEvents) -> usize {
        let w = self.fine;
        let from = swing.lobe_start.max(stride.start).max(1);
        let to = swing.lobe_end.min(stride.end).min(w.len() - 2);
        let mut count = 0;
        let mut last_peak: Option<f64> = None;
        let mut dip_since_last = f64::INFINITY;
        for k in from..=to {
            dip_since_last = dip_since_last.min(w[k]);
            let is_peak = w[k] > w[k - 1] && w[k] >= w[k + 1] && w[k] >= swing.threshold_rps;
            if !is_peak {
                continue;
            }
            match last_peak {
                Some(previous)
                    if dip_since_last
                        >= self.params.double_peak_dip_fraction * previous.min(w[k]) =>
                {
                    last_peak = Some(previous.max(w[k]));
                }
                _ => {
                    count += 1;
                    last_peak = Some(w[k]);
                }
            }
            dip_since_last = f64::INFINITY;
        }
        count
    }
}

/// How far `w` rises above the minimum at `k` along `outward` (indices
/// moving away from `k`) before it falls below `w[k]` again, rad/s.
fn outer_rise(w: &[f64], k: usize, outward: &mut dyn Iterator<Item = usize>) -> f64 {
    outward
        .map(|j| w[j])
        .take_while(|&v| v >= w[k])
        .fold(0.0, |rise, v| rise.max(v - w[k]))
}

/// Index of the largest value of `w[from..=to]` (the first on ties).
fn argmax(w: &[f64], from: usize, to: usize) -> usize {
    (from..=to).fold(from, |best, k| if w[k] > w[best] { k } else { best })
}

/// Sub-sample offset of the extremum at `k`, in samples within ±0.5, from the
/// parabola through `w[k-1], w[k], w[k+1]` (0 at the ends or when flat).
fn refine_extremum(w: &[f64], k: usize) -> f64 {
    if k == 0 || k + 1 >= w.len() {
        return 0.0;
    }
    let curvature = w[k - 1] - 2.0 * w[k] + w[k + 1];
    if curvature.abs() < 1e-12 {
        return 0.0;
    }
    (0.5 * (w[k - 1] - w[k + 1]) / curvature).clamp(-0.5, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::Gap;
    use proptest::prelude::*;

    const FS: f64 = 100.0;

    /// A raised-cosine bump of height 1 at `centre_s`, zero beyond
    /// ±`half_width_s`: compact, so the extrema of a trace built from
    /// non-overlapping bumps are exactly where they are put.
    fn bump(t: f64, centre_s: f64, half_width_s: f64) -> f64 {
        let x = (t - centre_s) / half_width_s;
        if x.abs() >= 1.0 {
            0.0
        } else {
            0.5 * (1.0 + (std::f64::consts::PI * x).cos())
        }
    }

    /// The shape of one stride of ω, times relative to its SV event.
    #[derive(Clone, Copy)]
    struct Gait {
        stride_s: f64,
        /// SV→TO (= HS→next SV, so the stance is symmetric about SV).
        to_s: f64,
        stance_rps: f64,
        sv_rps: f64,
        swing_peak_rps: f64,
        swing_half_width_s: f64,
        event_depth_rps: f64,
    }

    const NORMAL: Gait = Gait {
        stride_s: 1.1,
        to_s: 0.3,
        stance_rps: -1.0,
        sv_rps: -0.2,
        swing_peak_rps: 5.0,
        swing_half_width_s: 0.15,
        event_depth_rps: 1.5,
    };

    const HEMIPARETIC: Gait = Gait {
        stride_s: 1.8,
        to_s: 0.55,
        stance_rps: -0.6,
        sv_rps: -0.1,
        swing_peak_rps: 1.8,
        swing_half_width_s: 0.2,
        event_depth_rps: 0.6,
    };

    /// True events of one stride starting at SV time `sv_s`.
    struct Truth {
        sv_s: f64,
        to_s: f64,
        peak_s: f64,
        hs_s: f64,
    }

    impl Gait {
        fn truth(&self, sv_s: f64) -> Truth {
            let hs = self.stride_s - self.to_s;
            Truth {
                sv_s,
                to_s: sv_s + self.to_s,
                peak_s: sv_s + 0.5 * (self.to_s + hs),
                hs_s: sv_s + hs,
            }
        }

        /// ω at time `t` for a walk whose SV events are at `first_sv_s` +
        /// k·stride for k in 0..=`strides`; standing still (ω = 0) outside,
        /// with the half strides before the first and after the last SV
        /// completing the initiation and termination swings.
        fn omega(&self, t: f64, first_sv_s: f64, strides: usize) -> f64 {
            let walk_start = first_sv_s - self.stride_s + self.to_s - 0.1;
            let walk_end =
                first_sv_s + strides as f64 * self.stride_s + self.stride_s - self.to_s + 0.1;
            if t < walk_start || t > walk_end {
                return 0.0;
            }
            let k = ((t - first_sv_s) / self.stride_s).floor();
            let sv = first_sv_s + k * self.stride_s;
            let mut w = self.stance_rps;
            for sv_s in [sv, sv + self.stride_s] {
                let e = self.truth(sv_s);
                let stance_half = self.to_s - 0.15;
                w += (self.sv_rps - self.stance_rps) * bump(t, e.sv_s, stance_half);
                w -= self.event_depth_rps * bump(t, e.to_s, 0.06);
                w -= self.event_depth_rps * bump(t, e.hs_s - self.stride_s, 0.06);
                w += (self.swing_peak_rps - self.stance_rps)
                    * bump(t, e.peak_s, self.swing_half_width_s);
            }
            w
        }
    }

    fn signals(omega: Vec<f64>) -> SagittalSignals {
        let n = omega.len();
        SagittalSignals {
            t0_s: 0.0,
            sample_rate_hz: FS,
            omega_rps: omega,
            acc_t_mps2: vec![0.0; n],
            acc_n_mps2: vec![crate::GRAVITY_MPS2; n],
            off_plane_rps: Vec::new(),
            acc_z_mps2: Vec::new(),
            gaps: vec![],
        }
    }

    fn walk(gait: Gait, first_sv_s: f64, strides: usize, total_s: f64) -> SagittalSignals {
        let n = (total_s * FS) as usize;
        signals(
            (0..n)
                .map(|i| gait.omega(i as f64 / FS, first_sv_s, strides))
                .collect(),
        )
    }

    fn valid(strides: &[StrideEvents]) -> Vec<&StrideEvents> {
        strides.iter().filter(|s| s.is_valid()).collect()
    }

    /// Detected events are within `tol_s` of the truth for every valid stride.
    fn assert_events(gait: Gait, first_sv_s: f64, strides: &[StrideEvents], tol_s: f64) {
        let p = EventParams::default();
        for s in valid(strides) {
            let k = ((s.start_s - first_sv_s) / gait.stride_s).round();
            let truth = gait.truth(first_sv_s + k * gait.stride_s);
            let to = s.toe_off_s.unwrap() - p.toe_off_offset_s;
            let hs = s.heel_strike_s.unwrap() - p.heel_strike_offset_s;
            assert!(
                (s.start_s - truth.sv_s).abs() <= tol_s,
                "SV {} vs {}",
                s.start_s,
                truth.sv_s
            );
            assert!(
                (s.end_s - truth.sv_s - gait.stride_s).abs() <= tol_s,
                "end {}",
                s.end_s
            );
            assert!(
                (to - truth.to_s).abs() <= tol_s,
                "TO {to} vs {}",
                truth.to_s
            );
            assert!(
                (hs - truth.hs_s).abs() <= tol_s,
                "HS {hs} vs {}",
                truth.hs_s
            );
            assert!(
                (s.swing_peak_s - truth.peak_s).abs() <= tol_s,
                "peak {}",
                s.swing_peak_s
            );
        }
    }

    #[test]
    fn normal_gait_events_within_two_samples() {
        let sig = walk(NORMAL, 3.0, 8, 15.0);
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        assert_eq!(valid(&strides).len(), 8, "{strides:#?}");
        assert_events(NORMAL, 3.0, &strides, 2.0 / FS);
        assert_eq!(strides[0].rejection, Some(RejectReason::GaitInitiation));
        assert_eq!(
            strides.last().unwrap().rejection,
            Some(RejectReason::GaitTermination)
        );
    }

    /// A live window ending while the next swing is rising: left open, it
    /// closes the stride before that swing with the events the whole walk
    /// gives; read as a finished recording, it does not.
    #[test]
    fn an_open_window_closes_the_stride_before_a_rising_swing() {
        let sig = walk(NORMAL, 3.0, 8, 15.0);
        let params = EventParams::default();
        let whole = detect_strides(&sig, &params).unwrap();
        let filtered = DetectionSignals::new(&sig.omega_rps, FS, &params).unwrap();
        let truth = NORMAL.truth(3.0 + 4.0 * NORMAL.stride_s);
        let closing = whole
            .iter()
            .find(|s| (s.end_s - truth.sv_s).abs() < 2.0 / FS)
            .unwrap();
        let strides_in = |end_s: f64, continues: bool| {
            let n = (end_s * FS) as usize;
            let axis = SignalAxis {
                t0_s: 0.0,
                sample_rate_hz: FS,
                gaps: &[],
                continues,
            };
            detect_in_filtered(
                &axis,
                &filtered.coarse_rps[..n],
                &filtered.fine_rps[..n],
                &params,
            )
            .unwrap()
        };
        // Rising to the next swing's peak, 30 ms before it (by then the
        // lobe has turned the shank by the minimum swing excursion).
        let rising_s = truth.peak_s - 0.03;
        let open = strides_in(rising_s, true);
        assert!(open.contains(closing), "{closing:#?} in {:#?}", open.last());
        let closed = strides_in(rising_s, false);
        assert!(closed.iter().all(|s| s.end < closing.end), "{closed:#?}");
        assert!(strides_in(truth.to_s, true)
            .iter()
            .all(|s| s.end < closing.end));
    }

    #[test]
    fn slow_hemiparetic_gait_events_within_two_samples() {
        let sig = walk(HEMIPARETIC, 4.0, 6, 20.0);
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        assert_eq!(valid(&strides).len(), 6, "{strides:#?}");
        assert_events(HEMIPARETIC, 4.0, &strides, 2.0 / FS);
    }

    #[test]
    fn walk_already_under_way_has_no_initiation_or_termination() {
        // The walk covers the whole recording: swings begin right at both ends.
        let sig = walk(NORMAL, 0.5, 12, 12.0);
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        assert!(strides.len() >= 8, "{strides:#?}");
        assert!(strides.iter().all(|s| s.is_valid()), "{strides:#?}");
        assert_events(NORMAL, 0.5, &strides, 2.0 / FS);
    }

    #[test]
    fn double_swing_peak_is_rejected_and_neighbours_kept() {
        let mut sig = walk(NORMAL, 3.0, 8, 15.0);
        // Stiff gait: the swing of the fourth stride has two peaks.
        let peak_s = NORMAL.truth(3.0 + 3.0 * NORMAL.stride_s).peak_s;
        for (i, w) in sig.omega_rps.iter_mut().enumerate() {
            let t = i as f64 / FS;
            if (t - peak_s).abs() < 0.2 {
                *w = NORMAL.stance_rps
                    + 6.0 * (bump(t, peak_s - 0.07, 0.11) + bump(t, peak_s + 0.07, 0.11));
            }
        }
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        let stiff: Vec<&StrideEvents> = strides
            .iter()
            .filter(|s| {
                s.start_s < peak_s
                    && peak_s < s.end_s
                    && s.rejection != Some(RejectReason::GaitInitiation)
            })
            .collect();
        assert_eq!(stiff.len(), 1, "{strides:#?}");
        assert_eq!(
            stiff[0].rejection,
            Some(RejectReason::MultipleSwingPeaks { count: 2 })
        );
        assert_eq!(valid(&strides).len(), 7);
        assert_events(NORMAL, 3.0, &strides, 2.0 / FS);
    }

    #[test]
    fn missed_swing_makes_a_duration_outlier() {
        let mut sig = walk(NORMAL, 3.0, 10, 18.0);
        // A swing too weak to count (dragged foot): one stride spans two.
        let peak_s = NORMAL.truth(3.0 + 4.0 * NORMAL.stride_s).peak_s;
        for (i, w) in sig.omega_rps.iter_mut().enumerate() {
            if (i as f64 / FS - peak_s).abs() < 0.35 {
                *w = NORMAL.stance_rps;
            }
        }
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        let long: Vec<&StrideEvents> = strides.iter().filter(|s| s.duration_s() > 2.0).collect();
        assert_eq!(long.len(), 1, "{strides:#?}");
        let Some(RejectReason::DurationOutlier {
            duration_s,
            median_s,
        }) = &long[0].rejection
        else {
            panic!("expected a duration outlier: {:?}", long[0].rejection);
        };
        assert!(
            (duration_s - 2.0 * NORMAL.stride_s).abs() < 0.05
                && (median_s - NORMAL.stride_s).abs() < 0.02
        );
        assert!(long[0]
            .rejection
            .as_ref()
            .unwrap()
            .to_string()
            .contains("100% longer"));
    }

    #[test]
    fn the_median_stride_time_follows_a_change_of_pace() {
        // 40 strides of 1.1 s, a moment's pause, then 35 of 1.7 s: one bout.
        let slow = Gait {
            stride_s: 1.7,
            to_s: 0.45,
            ..NORMAL
        };
        let mut omega = walk(NORMAL, 3.0, 40, 48.5).omega_rps;
        omega.extend(walk(slow, 1.5, 35, 1.5 + 36.0 * slow.stride_s + 2.0).omega_rps);
        let sig = signals(omega);
        let slow_valid = |params: &EventParams| {
            let strides = detect_strides(&sig, params).unwrap();
            valid(&strides)
                .iter()
                .filter(|s| (s.duration_s() - slow.stride_s).abs() < 0.05)
                .count()
        };
        // The whole walk's median (1.1 s) would reject every slow stride
        // (55 % longer); the last 30 s accept them once they outnumber the
        // fast ones there.
        let whole_walk = EventParams {
            statistics_window_s: 1e4,
            stride_time_history_s: 1e4,
            ..EventParams::default()
        };
        assert_eq!(slow_valid(&whole_walk), 0);
        // Any finite reach is accepted, however large, without overflow.
        let unbounded = EventParams {
            statistics_window_s: 1e300,
            stride_time_history_s: 1e300,
            ..EventParams::default()
        };
        assert_eq!(slow_valid(&unbounded), 0);
        // At the k-th slow stride the median turns once the slow strides
        // (1.7·k + 3 s of them) outnumber the fast ones (the other
        // 30 − 1.7·k s), near k = 10 (measured: 26 of 35 accepted).
        let accepted = slow_valid(&EventParams::default());
        assert!(
            (24..=28).contains(&accepted),
            "{accepted} slow strides valid"
        );
    }

    #[test]
    fn standing_with_fidgets_gives_no_strides() {
        // Postural sway (±0.1 rad/s) and weight shifts: a quick shank
        // rotation of 0.6 rad/s and back every 1.7 s, for 30 s.
        let omega = (0..3000)
            .map(|i| {
                let t = i as f64 / FS;
                let shift = t % 1.7;
                0.1 * (std::f64::consts::TAU * 0.5 * t).sin() + 0.6 * bump(shift, 0.5, 0.1)
                    - 0.6 * bump(shift, 0.8, 0.1)
            })
            .collect();
        let strides = detect_strides(&signals(omega), &EventParams::default()).unwrap();
        assert!(strides.is_empty(), "{strides:#?}");
    }

    #[test]
    fn unbridged_gap_rejects_only_the_stride_over_it() {
        let mut sig = walk(NORMAL, 3.0, 8, 15.0);
        let sv = 3.0 + 2.0 * NORMAL.stride_s;
        sig.gaps = vec![
            Gap {
                start_s: sv + 0.4,
                end_s: sv + 0.6,
                bridged: false,
            },
            Gap {
                start_s: sv + 3.0 * NORMAL.stride_s + 0.4,
                end_s: sv + 3.0 * NORMAL.stride_s + 0.45,
                bridged: true,
            },
        ];
        let strides = detect_strides(&sig, &EventParams::default()).unwrap();
        let over: Vec<&StrideEvents> = strides
            .iter()
            .filter(|s| !s.is_valid() && s.start_s > 3.5)
            .collect();
        assert_eq!(
            over.len(),
            2,
            "the gap stride and the termination: {strides:#?}"
        );
        assert_eq!(
            over[0].rejection,
            Some(RejectReason::OverGap {
                gap_start_s: sv + 0.4,
                gap_end_s: sv + 0.6
            })
        );
        assert!((over[0].start_s - sv).abs() <= 0.02);
        assert_eq!(valid(&strides).len(), 7);
    }

    #[test]
    fn degenerate_inputs_give_no_strides_or_clear_errors() {
        let p = EventParams::default();
        for n in [0, 1, 6, 7, 50] {
            assert!(
                detect_strides(&signals(vec![0.0; n]), &p)
                    .unwrap()
                    .is_empty(),
                "{n} zeros"
            );
            assert!(
                detect_strides(&signals(vec![3.0; n]), &p)
                    .unwrap()
                    .is_empty(),
                "{n} constant"
            );
        }
        let mut with_nan = walk(NORMAL, 3.0, 3, 8.0);
        with_nan.omega_rps[123] = f64::NAN;
        let message = detect_strides(&with_nan, &p).unwrap_err().to_string();
        assert!(message.contains("sample 123"), "{message}");
        let mut slow = walk(NORMAL, 3.0, 3, 8.0);
        slow.sample_rate_hz = 15.0;
        assert!(
            detect_strides(&slow, &p).is_err(),
            "10 Hz events need more than 20 Hz sampling"
        );
        for bad in [
            EventParams {
                min_stride_s: 5.0,
                ..p.clone()
            },
            EventParams {
                swing_peak_floor_rps: 0.0,
                ..p.clone()
            },
            EventParams {
                double_peak_dip_fraction: 1.5,
                ..p.clone()
            },
            EventParams {
                toe_off_offset_s: f64::NAN,
                ..p.clone()
            },
        ] {
            assert!(matches!(
                detect_strides(&walk(NORMAL, 3.0, 3, 8.0), &bad),
                Err(Error::Option(_))
            ));
        }
    }

    #[test]
    fn omega_that_never_turns_negative_gives_no_strides() {
        // A badly biased gyro: a walk-like oscillation that stays positive
        // for 20 minutes is one endless lobe, not strides (and linear time).
        let omega = (0..120_000)
            .map(|i| 3.0 + 2.0 * (std::f64::consts::TAU * i as f64 / 110.0).sin())
            .collect();
        let strides = detect_strides(&signals(omega), &EventParams::default()).unwrap();
        assert!(strides.is_empty());
    }

    #[test]
    fn parabolic_refinement_finds_the_vertex() {
        // Samples of (k − 10.3)² around its minimum at 10.3.
        let w: Vec<f64> = (0..20).map(|k| (k as f64 - 10.3).powi(2)).collect();
        assert!((refine_extremum(&w, 10) - 0.3).abs() < 1e-12);
        assert_eq!(refine_extremum(&w, 0), 0.0);
        assert_eq!(refine_extremum(&[1.0; 5], 2), 0.0);
    }

    #[test]
    fn reasons_read_as_words() {
        let reason = RejectReason::OverGap {
            gap_start_s: 1.0,
            gap_end_s: 2.5,
        };
        assert_eq!(
            reason.to_string(),
            "overlaps a data gap from 1.00 s to 2.50 s too long to bridge"
        );
        assert_eq!(RejectReason::GaitInitiation.to_string(), "gait initiation");
        let outlier = RejectReason::DurationOutlier {
            duration_s: 0.8,
            median_s: 1.0,
        };
        assert!(outlier.to_string().contains("20% shorter"), "{outlier}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn random_input_never_panics_and_strides_are_ordered(
            omega in prop::collection::vec(-8.0f64..8.0, 0..1500),
            fs in prop::sample::select(vec![25.0, 100.0, 200.0]),
        ) {
            let mut sig = signals(omega);
            sig.sample_rate_hz = fs;
            let strides = detect_strides(&sig, &EventParams::default()).unwrap();
            for s in &strides {
                prop_assert!(s.start < s.end && s.end < sig.len());
                prop_assert!(s.start_s - 1.0 / fs <= s.swing_peak_s && s.swing_peak_s <= s.end_s + 1.0 / fs);
            }
        }

        #[test]
        fn random_walk_speeds_are_segmented(stride_s in 0.9f64..2.2, swing_peak_rps in 2.0f64..6.0) {
            // Stance rates scale with the swing, as in real gait.
            let gait = Gait {
                stride_s,
                to_s: 0.28 * stride_s,
                stance_rps: -0.2 * swing_peak_rps,
                sv_rps: -0.04 * swing_peak_rps,
                swing_peak_rps,
                swing_half_width_s: 0.12 * stride_s,
                event_depth_rps: 0.3 * swing_peak_rps,
            };
            let sig = walk(gait, 3.0, 6, 3.0 + 8.0 * stride_s + 3.0);
            let strides = detect_strides(&sig, &EventParams::default()).unwrap();
            prop_assert_eq!(valid(&strides).len(), 6);
        }
    }
}
