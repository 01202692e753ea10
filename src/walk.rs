//! Distance walked from standing to standing, per leg: the quantity of a
//! 10-metre walk test.
//!
//! Strides run from one mid-stance shank-vertical (SV) event to the next
//! (thesis 4.2.4, conventions §4), so their lengths miss the movement before
//! a bout's first SV event and after its last one. Both have known boundary
//! velocities, as the strides do (thesis 5.2.2: the error models need a
//! reference velocity at both ends of the integration):
//!
//! * **initiation**, from the standing instant (the sensor still, velocity 0)
//!   to the first SV event (inverted pendulum, (−L·ω, 0));
//! * **termination**, from the last SV event to standing again.
//!
//! Each is estimated by [`crate::stride::estimate_segment`], the strides'
//! own integration and error model with these references. The shank need
//! not be upright while standing, so the initiation is integrated in the
//! frame the still accelerometer gives (θ at the standing instant from the
//! gravity it reads); the termination starts at an SV event, θ = 0, as the
//! strides do.
//!
//! **Distance walked** = initiation + every stride + termination,
//! horizontal (v̄_x·T of each piece), m. Rules, so that a number shown to a
//! clinician is always made of measured pieces:
//!
//! * A rejected stride between two valid strides is *bridged* by the mean
//!   horizontal length of those two neighbours and counted in
//!   [`WalkDistance::bridged_strides`]. Healthy and hemiparetic stride
//!   lengths of one leg vary by a few per cent from stride to stride, so a
//!   bridged stride adds about that share of one stride to the error.
//! * Anything else makes the distance unavailable (`None`, with the reason
//!   in words): two rejected strides in a row, a rejected stride next to the
//!   initiation or termination, an initiation or termination that cannot be
//!   estimated, and a walk that starts or ends outside the recording
//!   (treadmill or mid-walk recordings have no distance from standing).
//! * A recording with several walking bouts (the person stopped and
//!   walked on) sums the bouts, each with its own initiation and
//!   termination.
//!
//! Measured: on simulated walks from standing the distance is within
//! 0.3–0.8 % of the truth; on the `tenmeter` 10 m walks −0.11 ± 0.50 m
//! (`docs/tenmeter.md`, `tests/real_tenmeter.rs`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::error_models::{cos_sin, rejected, rotate, ReferenceVelocities};
use crate::events::{RejectReason, StrideEvents};
use crate::recording::SagittalSignals;
use crate::result::{StrideResult, WalkDistance};
use crate::stats::mean;
use crate::stride::{estimate_segment, StrideOptions, StrideSignals};
use crate::GRAVITY_MPS2;

/// When the shank counts as standing still.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StillnessParams {
    /// Largest |ω| of a still shank, rad/s. Quiet standing sways the shank
    /// by well under 0.05 rad/s; 0.15 rad/s moves a sensor 0.25 m above the
    /// ankle at under 4 cm/s, so treating it as still errs by less than
    /// 2 cm on the segment.
    pub max_omega_rps: f64,
    /// Largest deviation of the specific-force magnitude from g while still,
    /// m/s². Generous (1 m/s²) so that a consumer-grade accelerometer's
    /// offset (up to ~0.5 m/s²) still reads as standing; a heel strike or a
    /// push-off exceeds it many times over.
    pub max_force_deviation_mps2: f64,
    /// Shortest stillness that counts as standing, s.
    pub min_still_s: f64,
    /// How far from the first (last) SV event the standing instant is
    /// looked for, s: the trailing leg of a gait initiation stands while
    /// the other takes its first step, about one stride.
    pub max_search_s: f64,
}

impl Default for StillnessParams {
    fn default() -> Self {
        StillnessParams {
            max_omega_rps: 0.15,
            max_force_deviation_mps2: 1.0,
            min_still_s: 0.2,
            max_search_s: 5.0,
        }
    }
}

impl StillnessParams {
    fn validate(&self) -> Result<()> {
        let fields = [
            ("largest still angular rate (rad/s)", self.max_omega_rps),
            (
                "largest still specific-force deviation (m/s²)",
                self.max_force_deviation_mps2,
            ),
            ("shortest stillness (s)", self.min_still_s),
            ("standing search range (s)", self.max_search_s),
        ];
        for (name, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::Option(format!(
                    "{name} must be a positive number, got {value}"
                )));
            }
        }
        Ok(())
    }
}

/// One estimated initiation or termination segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Standing instant (sample index of `signals`).
    pub standing: usize,
    /// Horizontal displacement v̄_x·T, m.
    pub distance_m: f64,
}

/// The distance walked by one leg.
///
/// `signals` are the leg's integration signals (those the strides were
/// estimated from), `events` its strides as found by
/// [`crate::events::detect_strides`] and `strides` their results, one per
/// event in the same order; `options` are the strides' sensor-to-ankle
/// distance and error model. A bout opens at an initiation event, or, when
/// the detector reported none (its rule looks at the ω lobes, which a
/// slightly biased gyro can stretch to the recording's edge), at the
/// standing this module finds itself before the first SV event; likewise it
/// closes. Errors only for inconsistent inputs (lists of different lengths,
/// invalid `stillness`); a distance that cannot be trusted is
/// `distance_m: None` with the reason.
pub fn walk_distance(
    signals: &SagittalSignals,
    events: &[StrideEvents],
    strides: &[StrideResult],
    options: &StrideOptions,
    stillness: &StillnessParams,
) -> Result<WalkDistance> {
    stillness.validate()?;
    if events.len() != strides.len() {
        return Err(Error::Option(format!(
            "walk distance needs one stride result per stride ({} events, {} results)",
            events.len(),
            strides.len()
        )));
    }
    let mut tally = Tally {
        signals,
        options,
        stillness,
        walk: WalkDistance::default(),
        initiation_m: 0.0,
        termination_m: 0.0,
        open_bout_sv: None,
    };
    let outcome = events
        .iter()
        .zip(strides)
        .enumerate()
        .try_for_each(|(index, (event, stride))| {
            let previous = index.checked_sub(1).and_then(|i| events.get(i));
            let earliest = previous.map_or(0, |p| p.start);
            match event.rejection {
                Some(RejectReason::GaitInitiation) => {
                    tally.close_at(event.end)?;
                    tally.open(earliest, event.end)
                }
                Some(RejectReason::GaitTermination) => {
                    let latest = events.get(index + 1).map_or(usize::MAX, |next| next.end);
                    tally.close(event.start, latest)
                }
                _ => {
                    if tally.open_bout_sv.is_none() {
                        tally.open(earliest, event.start)?;
                    }
                    tally.open_bout_sv = Some(event.end);
                    tally.add_stride(strides, index, event, stride)
                }
            }
        })
        .and_then(|()| tally.close_at(usize::MAX))
        .and_then(|()| match tally.walk.bouts {
            0 => Err("no walk from standing to standing was found".to_string()),
            _ => Ok(()),
        });
    let mut walk = tally.walk;
    if walk.bouts > 0 {
        walk.initiation_m = Some(tally.initiation_m);
        walk.termination_m = walk.end_s.map(|_| tally.termination_m);
    }
    match outcome {
        Err(reason) => walk.unavailable_reason = Some(reason),
        Ok(()) => {
            walk.distance_m = walk
                .initiation_m
                .zip(walk.termination_m)
                .map(|(start, end)| start + walk.strides_m + end)
        }
    }
    Ok(walk)
}

/// The running sums of [`walk_distance`]; each step says in words why the
/// distance is unavailable when it cannot go on.
struct Tally<'a> {
    signals: &'a SagittalSignals,
    options: &'a StrideOptions,
    stillness: &'a StillnessParams,
    walk: WalkDistance,
    initiation_m: f64,
    termination_m: f64,
    /// The last SV event of the bout under way, `None` between bouts.
    open_bout_sv: Option<usize>,
}

impl Tally<'_> {
    /// Opens a bout from the standing found at or after sample `earliest`
    /// before the SV event at `shank_vertical`.
    fn open(&mut self, earliest: usize, shank_vertical: usize) -> std::result::Result<(), String> {
        let segment = initiation_segment(
            self.signals,
            earliest,
            shank_vertical,
            self.options,
            self.stillness,
        )
        .map_err(|e| {
            format!(
                "the walk reaching {:.2} s does not start from standing inside the recording                  ({})",
                self.signals.time_at(shank_vertical),
                describe(e)
            )
        })?;
        self.initiation_m += segment.distance_m;
        self.walk
            .start_s
            .get_or_insert(self.signals.time_at(segment.standing));
        self.walk.bouts += 1;
        self.open_bout_sv = Some(shank_vertical);
        Ok(())
    }

    /// Closes the bout at the standing found after the SV event at
    /// `shank_vertical`, at or before sample `latest`.
    fn close(&mut self, shank_vertical: usize, latest: usize) -> std::result::Result<(), String> {
        let segment = termination_segment(
            self.signals,
            shank_vertical,
            latest,
            self.options,
            self.stillness,
        )
        .map_err(|e| {
            format!(
                "the walk after {:.2} s does not end standing inside the recording ({})",
                self.signals.time_at(shank_vertical),
                describe(e)
            )
        })?;
        self.termination_m += segment.distance_m;
        self.walk.end_s = Some(self.signals.time_at(segment.standing));
        self.open_bout_sv = None;
        Ok(())
    }

    /// Closes a bout still open (the detector reported no termination)
    /// from its last SV event, searching no further than `latest`.
    fn close_at(&mut self, latest: usize) -> std::result::Result<(), String> {
        match self.open_bout_sv {
            Some(shank_vertical) => self.close(shank_vertical, latest),
            None => Ok(()),
        }
    }

    /// Adds a complete stride, bridging a rejected one between two valid.
    fn add_stride(
        &mut self,
        strides: &[StrideResult],
        index: usize,
        event: &StrideEvents,
        stride: &StrideResult,
    ) -> std::result::Result<(), String> {
        if let Some(length) = horizontal_length_m(stride) {
            self.walk.strides_m += length;
            return Ok(());
        }
        let length = bridge(strides, index).ok_or_else(|| {
            format!(
                "the stride {:.2}–{:.2} s is rejected ({}) and is not between two valid \
                 strides that could stand in for it",
                event.start_s,
                event.end_s,
                stride.reject_reason.as_deref().unwrap_or("no estimate")
            )
        })?;
        self.walk.strides_m += length;
        self.walk.bridged_strides += 1;
        Ok(())
    }
}

/// The horizontal length of an estimated stride, m: stride length × cos of
/// the incline angle (stride length is |v̄|·T, the incline 100·v̄_y/v̄_x).
pub fn horizontal_length_m(stride: &StrideResult) -> Option<f64> {
    let length = stride.stride_length_m?;
    let grade = stride.incline_pct? / 100.0;
    Some(length / grade.hypot(1.0))
}

/// The mean horizontal length of the valid strides on both sides of
/// `strides[index]`, when both are valid complete strides.
fn bridge(strides: &[StrideResult], index: usize) -> Option<f64> {
    let before = strides.get(index.checked_sub(1)?)?;
    let after = strides.get(index + 1)?;
    Some(0.5 * (horizontal_length_m(before)? + horizontal_length_m(after)?))
}

/// Estimates the gait initiation from the standing instant at or after
/// `earliest` to the first SV event at sample `shank_vertical`.
pub fn initiation_segment(
    signals: &SagittalSignals,
    earliest: usize,
    shank_vertical: usize,
    options: &StrideOptions,
    stillness: &StillnessParams,
) -> Result<Segment> {
    let window = still_samples(signals, stillness);
    let search = search_samples(signals, stillness);
    let earliest = earliest.max(shank_vertical.saturating_sub(search));
    let still = |k: &usize| is_still(signals, *k, stillness);
    let standing = latest_run_end(
        (earliest..shank_vertical).rev().map(|k| (k, still(&k))),
        window,
    )
    .ok_or_else(|| not_found(stillness, "before"))?;
    // θ at the standing instant from the gravity the still sensor reads,
    // averaged over the stillness window.
    let run = standing.saturating_sub(window - 1)..=standing;
    let window_mean = |values: &[f64]| {
        mean(values).ok_or_else(|| rejected("the stillness window has no samples".into()))
    };
    let tilt = window_mean(channel(&signals.acc_t_mps2, run.clone())?)?
        .atan2(window_mean(channel(&signals.acc_n_mps2, run)?)?);
    let upright = cos_sin(tilt);
    let range = standing..=shank_vertical;
    let (acc_t, acc_n): (Vec<f64>, Vec<f64>) = channel(&signals.acc_t_mps2, range.clone())?
        .iter()
        .zip(channel(&signals.acc_n_mps2, range.clone())?)
        .map(|(&a_t, &a_n)| {
            let [t, n] = rotate(upright, [a_t, a_n]);
            (t, n)
        })
        .unzip();
    let omega = channel(&signals.omega_rps, range)?;
    let references = ReferenceVelocities {
        start_mps: [0.0, 0.0],
        end_mps: options.pendulum_velocity_mps(last(omega)?),
    };
    let segment = StrideSignals {
        dt_s: signals.dt_s(),
        omega_rps: omega,
        acc_t_mps2: &acc_t,
        acc_n_mps2: &acc_n,
    };
    segment_distance(&segment, options, &references, standing)
}

/// Estimates the gait termination from the last SV event at sample
/// `shank_vertical` to the standing instant at or before `latest`.
pub fn termination_segment(
    signals: &SagittalSignals,
    shank_vertical: usize,
    latest: usize,
    options: &StrideOptions,
    stillness: &StillnessParams,
) -> Result<Segment> {
    let window = still_samples(signals, stillness);
    let end = latest
        .min(shank_vertical.saturating_add(search_samples(signals, stillness)))
        .min(signals.omega_rps.len());
    let still = |k: usize| is_still(signals, k, stillness);
    let standing = latest_run_end(
        (shank_vertical.saturating_add(1)..end).map(|k| (k, still(k))),
        window,
    )
    .ok_or_else(|| not_found(stillness, "after"))?;
    let range = shank_vertical..=standing;
    let omega = channel(&signals.omega_rps, range.clone())?;
    let references = ReferenceVelocities {
        start_mps: options.pendulum_velocity_mps(first(omega)?),
        end_mps: [0.0, 0.0],
    };
    let segment = StrideSignals {
        dt_s: signals.dt_s(),
        omega_rps: omega,
        acc_t_mps2: channel(&signals.acc_t_mps2, range.clone())?,
        acc_n_mps2: channel(&signals.acc_n_mps2, range)?,
    };
    segment_distance(&segment, options, &references, standing)
}

fn segment_distance(
    segment: &StrideSignals,
    options: &StrideOptions,
    references: &ReferenceVelocities,
    standing: usize,
) -> Result<Segment> {
    let estimate = estimate_segment(segment, options, references)?;
    Ok(Segment {
        standing,
        distance_m: estimate.mean_velocity_mps[0] * estimate.duration_s,
    })
}

fn not_found(stillness: &StillnessParams, side: &str) -> Error {
    rejected(format!(
        "no standing still (|ω| ≤ {} rad/s for {} s) within {} s {side} it",
        stillness.max_omega_rps, stillness.min_still_s, stillness.max_search_s
    ))
}

/// Samples in the shortest stillness (at least one).
fn still_samples(signals: &SagittalSignals, stillness: &StillnessParams) -> usize {
    ((stillness.min_still_s * signals.sample_rate_hz).round() as usize).max(1)
}

fn search_samples(signals: &SagittalSignals, stillness: &StillnessParams) -> usize {
    (stillness.max_search_s * signals.sample_rate_hz).round() as usize
}

fn is_still(signals: &SagittalSignals, k: usize, stillness: &StillnessParams) -> bool {
    let (Some(w), Some(a_t), Some(a_n)) = (
        signals.omega_rps.get(k),
        signals.acc_t_mps2.get(k),
        signals.acc_n_mps2.get(k),
    ) else {
        return false;
    };
    w.abs() <= stillness.max_omega_rps
        && (a_t.hypot(*a_n) - GRAVITY_MPS2).abs() <= stillness.max_force_deviation_mps2
}

/// In `samples` (index, still?) visited away from the walk, the first index
/// that opens a run of at least `window` still samples: the instant the
/// walk starts from (or comes to) standing.
fn latest_run_end(samples: impl Iterator<Item = (usize, bool)>, window: usize) -> Option<usize> {
    let mut run: Option<(usize, usize)> = None;
    for (k, still) in samples {
        run = match (still, run) {
            (false, _) => None,
            (true, None) => Some((k, 1)),
            (true, Some((opening, length))) => Some((opening, length + 1)),
        };
        if let Some((opening, length)) = run {
            if length >= window {
                return Some(opening);
            }
        }
    }
    None
}

/// The samples `range` of one channel, or an error naming the range.
fn channel(values: &[f64], range: std::ops::RangeInclusive<usize>) -> Result<&[f64]> {
    let (start, end) = (*range.start(), *range.end());
    values.get(range).ok_or_else(|| {
        rejected(format!(
            "samples {start}–{end} are outside the recording of {} samples",
            values.len()
        ))
    })
}

fn first(values: &[f64]) -> Result<f64> {
    values
        .first()
        .copied()
        .ok_or_else(|| rejected("the segment has no samples".into()))
}

fn last(values: &[f64]) -> Result<f64> {
    values
        .last()
        .copied()
        .ok_or_else(|| rejected("the segment has no samples".into()))
}

/// The words of an error for a reason string, without the "stride:" prefix
/// the stride estimator gives its rejections.
fn describe(error: Error) -> String {
    match error {
        Error::Analysis { message, .. } => message,
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{analyze_recordings, AnalysisOptions};
    use crate::recording::Leg;
    use crate::simulator::{simulate, SimulationConfig};

    /// The simulated walk's distance per leg (Σ of every stride of the
    /// truth, initiation and termination included: the ankle travels that
    /// far and the shank is upright at both ends) and the estimate.
    fn simulated(config: &SimulationConfig) -> Vec<(Leg, f64, WalkDistance)> {
        let sim = simulate(config).unwrap();
        let analysis = analyze_recordings(
            &sim.legs("simulated"),
            &AnalysisOptions::default(),
            &mut |_| {},
        )
        .unwrap();
        Leg::BOTH
            .into_iter()
            .map(|leg| {
                let truth: f64 = sim
                    .truth
                    .leg(leg)
                    .strides
                    .iter()
                    .map(|s| s.stride_length_m)
                    .sum();
                let walk = analysis.result.legs.get(leg).unwrap().walk.clone();
                (leg, truth, walk)
            })
            .collect()
    }

    #[test]
    fn simulated_walks_from_standing_give_the_true_distance() {
        // Error-free walks of 5 steady strides plus initiation and
        // termination: measured errors 0.3–0.8 % (−0.03 … −0.045 m), from
        // the stride estimates themselves (the segments add no bias).
        for speed in [0.6, 1.1, 1.5] {
            let config = SimulationConfig {
                steady_strides: 5,
                ..SimulationConfig::ideal(speed)
            };
            for (leg, truth, walk) in simulated(&config) {
                let distance = walk
                    .distance_m
                    .unwrap_or_else(|| panic!("{speed} m/s {leg}: {:?}", walk.unavailable_reason));
                let error = distance / truth - 1.0;
                assert!(
                    error.abs() < 0.01,
                    "{speed} m/s {leg}: {distance} m vs {truth} m"
                );
                assert_eq!((walk.bouts, walk.bridged_strides), (1, 0));
                // The segments are real pieces of the walk: the leading leg
                // starts (and the trailing one ends) with a half stride.
                let [start, end] =
                    [walk.initiation_m, walk.termination_m].map(|d| d.unwrap_or(0.0));
                assert!(
                    start > 0.2 && end > 0.2,
                    "{speed} m/s {leg}: {start} m, {end} m"
                );
            }
        }
    }

    #[test]
    fn realistic_sensor_errors_stay_within_two_percent() {
        // The bundled demo's sensor errors: measured −0.6 % (left) and
        // −0.2 % (right).
        let config = SimulationConfig {
            steady_strides: 5,
            ..SimulationConfig::example()
        };
        for (leg, truth, walk) in simulated(&config) {
            let distance = walk.distance_m.unwrap_or(f64::NAN);
            assert!(
                (distance / truth - 1.0).abs() < 0.02,
                "{leg}: {walk:?} vs {truth} m"
            );
        }
    }

    #[test]
    fn a_recording_that_starts_mid_walk_has_no_distance() {
        let config = SimulationConfig {
            standing_s: 0.0,
            steady_strides: 5,
            ..SimulationConfig::ideal(1.1)
        };
        for (leg, _, walk) in simulated(&config) {
            assert_eq!(walk.distance_m, None, "{leg}");
            let reason = walk.unavailable_reason.unwrap_or_default();
            assert!(
                reason.contains("does not start from standing"),
                "{leg}: {reason}"
            );
        }
    }

    fn stride(length_m: Option<f64>) -> StrideResult {
        StrideResult {
            start_s: 0.0,
            end_s: 1.0,
            duration_s: 1.0,
            speed_mps: length_m,
            stride_length_m: length_m,
            incline_pct: length_m.map(|_| 0.0),
            toe_off_s: None,
            heel_strike_s: None,
            stance_s: None,
            swing_s: None,
            stance_pct: None,
            swing_pct: None,
            ssr: None,
            valid: length_m.is_some(),
            reject_reason: length_m.is_none().then(|| "test".to_string()),
            turning: false,
            heading_change_deg: None,
            stairs: None,
        }
    }

    #[test]
    fn only_a_stride_between_two_valid_ones_is_bridged() {
        let strides = [
            stride(Some(1.0)),
            stride(None),
            stride(Some(1.5)),
            stride(None),
            stride(None),
            stride(Some(1.0)),
        ];
        assert_eq!(bridge(&strides, 1), Some(1.25));
        assert_eq!(bridge(&strides, 3), None);
        assert_eq!(bridge(&strides, 4), None);
        assert_eq!(bridge(&strides, 0), None, "no neighbour before the first");
    }

    #[test]
    fn horizontal_length_removes_the_incline() {
        let mut uphill = stride(Some(1.0));
        uphill.incline_pct = Some(100.0);
        let length = horizontal_length_m(&uphill).unwrap_or(f64::NAN);
        assert!((length - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn standing_is_the_still_sample_next_to_the_walk() {
        // Visited away from the walk: two moving samples, a still run of 3.
        let visit = [(9, false), (8, false), (7, true), (6, true), (5, true)];
        assert_eq!(latest_run_end(visit.into_iter(), 3), Some(7));
        assert_eq!(latest_run_end(visit.into_iter(), 4), None);
        let broken = [(1, true), (2, false), (3, true), (4, true)];
        assert_eq!(latest_run_end(broken.into_iter(), 2), Some(3));
    }

    #[test]
    fn invalid_stillness_is_an_error() {
        let params = StillnessParams {
            min_still_s: f64::NAN,
            ..StillnessParams::default()
        };
        assert!(params.validate().is_err());
    }
}
