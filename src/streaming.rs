//! The streaming estimator: samples in, finished strides out, with the same
//! per-stride numbers as the batch analysis ([`crate::pipeline`]) of the
//! whole recording under the same mounting.
//!
//! It runs the batch steps themselves over a rolling window of raw samples
//! per leg ([`crate::window`], which explains why the window gives the
//! batch numbers and when a stride is final), re-analysed every
//! [`StreamingOptions::update_interval_s`] of new samples: a final pass
//! over the whole window every [`FINAL_PASS_INTERVAL_S`], which reports a
//! stride once nothing later can change its decision — fed sample by
//! sample, a median 12.4 s (worst 14.3 s) after its closing shank-vertical
//! (SV) event at 1.1 m/s, 14.0 s on the treadmill trials — and a
//! provisional pass over the window's tail at every update. Streamed
//! sample by sample, the ten MovingReality treadmill trials of people after
//! stroke gave all 2723 strides with batch's boundaries, events,
//! accept/reject decisions and (where valid) numbers
//! (`tests/streaming_equals_batch.rs`).
//!
//! # Latency: provisional strides
//!
//! So that a clinician sees each stride while the patient walks, every
//! stride is also reported early, as *provisional*
//! ([`FinishedStride::provisional`], [`StreamingOptions::provisional`]).
//! The closing SV event of a stride is the stance maximum of the 2.5 Hz ω
//! before the *next* swing, so no report can come before that swing has
//! begun. At every update the tail of the window (the last reported
//! stride's swing and the one before it, with their thresholds' reach;
//! when a stride to report holds a gap, also the earlier strides its gap
//! is refilled from, [`crate::gap_fill`]) is
//! analysed up to its newest sample, with its end left open
//! ([`crate::events::SignalAxis::continues`]), so that the next swing
//! closes the stance before it as soon as its 2.5 Hz ω has risen past the
//! swing floor and turned the shank by the minimum excursion — before its
//! peak. The 10 Hz signals the numbers come from have settled by then
//! (the SV event lies some 0.4 s inside the window), so the early numbers
//! are the batch numbers unless the unsettled 2.5 Hz end moves a stride
//! boundary, or the statistics of the short tail move a decision.
//! Measured: at 1.1 m/s provisional strides come 0.55 s after their
//! closing SV event (0.35 s of it is the gait's own SV to toe off; at
//! 1.6 m/s 0.46 s, at 0.6 m/s 0.69 s; `provisional_latency_grows_as_walking_slows`)
//! and all equalled batch; on the real
//! treadmill recordings 0.54 s median, 97.9 % (2573 of 2628) equal to
//! batch within 1e-6. The final report of a stride follows and supersedes
//! it.
//!
//! # Session flow
//!
//! The grid rate is the nominal rate of the first
//! [`StreamingOptions::rate_after_s`] of samples (or given), snapped to a
//! round rate as batch does, and the grid starts at the leg's first sample
//! as in batch. The mounting is the one in
//! [`AnalysisOptions::mounting`] (a calibration the caller supplies) or is
//! found from the first [`StreamingOptions::mounting_after_s`] (standing
//! still, then the first strides), retried each second until found, and then
//! kept. Strides before that are held and come out together once the
//! mounting is known. [`StreamingAnalyzer::batch_options`] gives the options
//! (with that mounting as a manual override) whose batch analysis the
//! stream equals. [`StreamingAnalyzer::finish`] flushes what the batch
//! analysis reports at the recording's end, including gait termination.
//!
//! Strides come out in time order.
//!
//! Memory stays bounded ([`crate::window`]): a simulated one-hour session
//! held at most 5413 samples (300 KB) per leg.
//!
//! ```
//! use shankgait::pipeline::AnalysisOptions;
//! use shankgait::simulator::{simulate, SimulationConfig};
//! use shankgait::streaming::{ImuSample, StreamingAnalyzer, StreamingOptions};
//! use shankgait::Leg;
//! let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
//! let mut live =
//!     StreamingAnalyzer::new(AnalysisOptions::default(), StreamingOptions::default()).unwrap();
//! let mut strides = Vec::new();
//! for chunk in ImuSample::from_recording(&sim.left).chunks(25) {
//!     strides.extend(live.push(Leg::Left, chunk).unwrap());
//! }
//! strides.extend(live.finish().unwrap());
//! // Each stride comes out early (provisional), then final.
//! let finals = strides.iter().filter(|s| !s.provisional);
//! assert_eq!(finals.filter(|s| s.result.valid).count(), 20);
//! ```

use serde::{Deserialize, Serialize};

use crate::alignment::{find_mounting, AlignmentOptions};
use crate::error::{Error, Result};
use crate::events::EventParams;
use crate::pipeline::{AnalysisOptions, LegPair};
use crate::recording::{ImuRecording, Leg};
use crate::resample::{nominal_rate_hz, to_uniform_on_grid, Grid};
use crate::window::{settled_mounting, GridPlan, LegWindow};

pub use crate::window::{settling_samples, FinishedStride};

/// One raw sample: time on the leg's time axis (s, increasing; see
/// [`crate::clock`] for putting two devices on one axis), specific force
/// in sensor axes (m/s²), angular rate in sensor axes (deg/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImuSample {
    pub time_s: f64,
    pub acc_mps2: [f64; 3],
    pub gyr_dps: [f64; 3],
}

impl ImuSample {
    /// The samples of a recording, in order (for replaying one).
    pub fn from_recording(recording: &ImuRecording) -> Vec<ImuSample> {
        recording
            .time_s
            .iter()
            .zip(&recording.acc_mps2)
            .zip(&recording.gyr_dps)
            .map(|((&time_s, &acc_mps2), &gyr_dps)| ImuSample {
                time_s,
                acc_mps2,
                gyr_dps,
            })
            .collect()
    }
}

/// How the stream is windowed. The analysis itself is set by
/// [`AnalysisOptions`], as for batch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StreamingOptions {
    /// The device's sampling rate, Hz; `None` takes the nominal rate of the
    /// first `rate_after_s` of samples ([`nominal_rate_hz`]). Batch takes
    /// the nominal rate of the whole recording, so they agree when the rate
    /// snaps to the same round value (it does within 0.5 %).
    pub sample_rate_hz: Option<f64>,
    /// Seconds of samples the rate is estimated from. Default 2.0 (within
    /// the 3 s of calibration standing).
    pub rate_after_s: f64,
    /// Seconds of samples (from the leg's first) the mounting is first
    /// sought in, when not given, s. Default 10: 3 s of calibration
    /// standing for gravity and about six strides for the sagittal axis.
    pub mounting_after_s: f64,
    /// Filter end transients must have decayed below this fraction of the
    /// signal before a sample is used, dimensionless. Default 1e-13
    /// (bit-level: identical event indices); 1e-6 gives values within 1e-6
    /// with a shorter settling margin (1.31 s instead of 2.76 s at 100 Hz)
    /// but event indices that may differ.
    pub settling_tolerance: f64,
    /// Time between two re-analyses of a leg's window (its tail, for
    /// provisional strides), s. Default 0.02 (adds at most that to the
    /// latency).
    pub update_interval_s: f64,
    /// Also report each stride early, as soon as the next swing has begun
    /// ([`FinishedStride::provisional`]), before the filters have settled
    /// for the batch-identical report that follows. Default true.
    pub provisional: bool,
}

impl Default for StreamingOptions {
    fn default() -> Self {
        StreamingOptions {
            sample_rate_hz: None,
            rate_after_s: 2.0,
            mounting_after_s: 10.0,
            settling_tolerance: 1e-13,
            update_interval_s: 0.02,
            provisional: true,
        }
    }
}

impl StreamingOptions {
    fn validate(&self) -> Result<()> {
        if let Some(rate) = self.sample_rate_hz {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(Error::Option(format!(
                    "the streaming sample rate must be a positive number of Hz, got {rate}"
                )));
            }
        }
        for (name, value) in [
            ("rate_after_s", self.rate_after_s),
            ("mounting_after_s", self.mounting_after_s),
            ("update_interval_s", self.update_interval_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::Option(format!(
                    "{name} must be a positive number of seconds, got {value}"
                )));
            }
        }
        let tol = self.settling_tolerance;
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(Error::Option(format!(
                "the settling tolerance must be between 0 and 1, got {tol}"
            )));
        }
        Ok(())
    }
}

/// Seconds between two final passes over the whole window. A final stride
/// waits for [`EventParams::decision_reach_s`] (11 s by default) anyway;
/// the provisional pass, over the window's tail only, runs at every update.
pub const FINAL_PASS_INTERVAL_S: f64 = 0.5;

/// Longest a leg's samples are buffered while its mounting is still
/// unknown, s (the oldest are dropped beyond it).
const MAX_UNALIGNED_S: f64 = 60.0;

/// Seconds between attempts to find the mounting.
const MOUNTING_RETRY_S: f64 = 1.0;

/// What names a live leg in messages.
const LIVE: &str = "live";

/// The live analysis of a two-leg (or one-leg) session.
#[derive(Debug, Clone)]
pub struct StreamingAnalyzer {
    options: AnalysisOptions,
    streaming: StreamingOptions,
    event_params: EventParams,
    legs: [LiveLeg; 2],
}

/// One leg's window with the live schedule of its passes.
#[derive(Debug, Clone)]
struct LiveLeg {
    window: LegWindow,
    /// Seconds from the first sample after which the mounting is sought next.
    next_mounting_attempt_s: f64,
    /// Newest sample time at the last final pass, s.
    final_pass_at_s: f64,
}

impl StreamingAnalyzer {
    /// A live analysis under `options` (as for batch; a mounting given there
    /// is used from the first sample) windowed by `streaming`. The ankle is
    /// not found from the data ([`AnalysisOptions::ankle_from_data`] is
    /// turned off): a stride is reported as soon as it ends, before there
    /// are strides to fit it to; [`Self::batch_options`] says so too.
    pub fn new(options: AnalysisOptions, streaming: StreamingOptions) -> Result<Self> {
        let options = AnalysisOptions {
            ankle_from_data: LegPair::both(false),
            ..options
        };
        streaming.validate()?;
        let event_params = options.events.clone();
        event_params.validate()?;
        options.validate()?;
        let legs = Leg::BOTH.map(|leg| -> Result<LiveLeg> {
            let mounting = match options.mounting.get(leg) {
                Some(spec) => Some((spec.clone(), crate::alignment::Mounting::parse(spec)?)),
                None => None,
            };
            Ok(LiveLeg {
                window: LegWindow::new(leg, mounting),
                next_mounting_attempt_s: streaming.mounting_after_s,
                final_pass_at_s: f64::NEG_INFINITY,
            })
        });
        let [left, right] = legs;
        Ok(StreamingAnalyzer {
            options,
            streaming,
            event_params,
            legs: [left?, right?],
        })
    }

    /// Adds samples of one leg (any chunk size, in time order) and returns
    /// the strides they finish, in time order.
    ///
    /// Errors, adding none of the chunk, on a non-finite value or a time
    /// stamp that does not come after the previous one; analysis errors
    /// (a mounting or rate the data cannot carry) are passed on.
    pub fn push(&mut self, leg: Leg, samples: &[ImuSample]) -> Result<Vec<FinishedStride>> {
        let Self {
            options,
            streaming,
            event_params,
            legs,
        } = self;
        let live = &mut legs[leg.index()];
        live.window.append(samples, LIVE)?;
        let Some(newest_s) = live.window.raw.time_s.last().copied() else {
            return Ok(Vec::new());
        };
        if live.window.plan.is_none() && !live.fix_grid(streaming, event_params, options)? {
            return Ok(Vec::new());
        }
        if live.window.mounting.is_none() && !live.seek_mounting(options, false)? {
            return Ok(Vec::new());
        }
        if newest_s - live.window.updated_at_s < streaming.update_interval_s {
            return Ok(Vec::new());
        }
        live.update(options, event_params, streaming.provisional, false)
    }

    /// Streams recorded samples as a live link delivers them — both legs in
    /// turn, `chunk` samples at a time — through [`Self::finish`], and
    /// returns every stride reported, provisional and final, in the order
    /// they came (benchmarks and replays of a capture).
    pub fn replay(
        mut self,
        legs: &[(Leg, Vec<ImuSample>)],
        chunk: usize,
    ) -> Result<Vec<FinishedStride>> {
        let chunk = chunk.max(1);
        let longest = legs
            .iter()
            .map(|(_, samples)| samples.len())
            .max()
            .unwrap_or(0);
        let mut strides = Vec::new();
        for from in (0..longest).step_by(chunk) {
            for (leg, samples) in legs {
                let to = (from + chunk).min(samples.len());
                if from < to {
                    strides.extend(self.push(*leg, &samples[from..to])?);
                }
            }
        }
        strides.extend(self.finish()?);
        Ok(strides)
    }

    /// Ends the session: analyses what is left up to each leg's last sample
    /// (the recording's end, so with the batch end transients) and returns
    /// the strides not yet out, gait termination included. A leg that got
    /// samples but no usable mounting or rate is an error naming the leg.
    pub fn finish(mut self) -> Result<Vec<FinishedStride>> {
        let mut strides = Vec::new();
        for live in &mut self.legs {
            if live.window.raw.is_empty() {
                continue;
            }
            if live.window.plan.is_none()
                && !live.fix_grid(&self.streaming, &self.event_params, &self.options)?
            {
                return Err(live
                    .window
                    .error(LIVE, "too few samples to find the sampling rate"));
            }
            if live.window.mounting.is_none() && !live.seek_mounting(&self.options, true)? {
                return Err(live.window.error(
                    LIVE,
                    "the sensor mounting could not be found: the session needs standing \
                     still and a few strides of walking",
                ));
            }
            strides.extend(live.update(&self.options, &self.event_params, false, true)?);
        }
        Ok(strides)
    }

    /// Strides finished so far for `leg` (valid or not).
    pub fn stride_count(&self, leg: Leg) -> usize {
        self.legs[leg.index()].window.stride_count
    }

    /// The mounting in use for `leg`, once known.
    pub fn mounting(&self, leg: Leg) -> Option<&crate::alignment::Mounting> {
        self.legs[leg.index()]
            .window
            .mounting
            .as_ref()
            .map(|(_, m)| m)
    }

    /// The grid rate of `leg`, Hz, once fixed.
    pub fn sample_rate_hz(&self, leg: Leg) -> Option<f64> {
        self.legs[leg.index()]
            .window
            .plan
            .map(|plan| plan.grid.rate_hz)
    }

    /// Raw samples held for `leg` now, and the most held at any time
    /// (memory: 56 bytes each; a one-hour session held at most 5413 once
    /// the mounting was fixed).
    pub fn buffered_samples(&self, leg: Leg) -> (usize, usize) {
        let window = &self.legs[leg.index()].window;
        (window.raw.len(), window.most_buffered)
    }

    /// The analysis options with the stream's mountings as manual
    /// overrides: the batch analysis of the recorded samples under these
    /// gives the same strides.
    pub fn batch_options(&self) -> AnalysisOptions {
        let spec = |leg: Leg| {
            self.legs[leg.index()]
                .window
                .mounting
                .as_ref()
                .map(|(spec, _)| spec.clone())
        };
        AnalysisOptions {
            mounting: LegPair {
                left: spec(Leg::Left),
                right: spec(Leg::Right),
            },
            ..self.options.clone()
        }
    }
}

impl LiveLeg {
    /// Fixes the grid once `rate_after_s` of samples are in (or the rate is
    /// given). Returns whether it is fixed.
    fn fix_grid(
        &mut self,
        streaming: &StreamingOptions,
        params: &EventParams,
        options: &AnalysisOptions,
    ) -> Result<bool> {
        let window = &mut self.window;
        let Some(origin_s) = window.origin_s else {
            return Ok(false);
        };
        let rate_hz = match streaming.sample_rate_hz {
            Some(rate) => rate,
            None => {
                if window.elapsed_s() < streaming.rate_after_s {
                    return Ok(false);
                }
                let until = window
                    .raw
                    .time_s
                    .partition_point(|&t| t - origin_s <= streaming.rate_after_s);
                match nominal_rate_hz(&window.raw.time_s[..until]) {
                    Some(rate) => rate,
                    None => return Err(window.error(LIVE, "the time stamps give no sampling rate")),
                }
            }
        };
        window.plan = Some(GridPlan::new(
            Grid { origin_s, rate_hz },
            options,
            params,
            streaming.settling_tolerance,
        )?);
        Ok(true)
    }

    /// Seeks the mounting in the samples up to each due attempt time (so
    /// that it does not depend on how the stream was chunked), or in all
    /// of them when the session `ended`. Returns whether it is known.
    fn seek_mounting(&mut self, options: &AnalysisOptions, ended: bool) -> Result<bool> {
        let window = &mut self.window;
        let (Some(plan), Some(origin_s)) = (window.plan, window.origin_s) else {
            return Ok(false);
        };
        loop {
            let until_s = if ended {
                f64::INFINITY
            } else if window.elapsed_s() >= self.next_mounting_attempt_s {
                origin_s + self.next_mounting_attempt_s
            } else {
                break;
            };
            let until = window.raw.time_s.partition_point(|&t| t <= until_s);
            let prefix = ImuRecording {
                time_s: window.raw.time_s[..until].to_vec(),
                acc_mps2: window.raw.acc_mps2[..until].to_vec(),
                gyr_dps: window.raw.gyr_dps[..until].to_vec(),
            };
            let found = to_uniform_on_grid(&prefix, &options.gaps, &plan.grid)
                .and_then(|(_, uniform)| find_mounting(&uniform, &AlignmentOptions::default()));
            match found {
                Ok(mounting) => {
                    // Both paths parse the same text, so both use the same bits.
                    window.mounting = Some(settled_mounting(&mounting)?);
                    return Ok(true);
                }
                Err(_) if ended => return Ok(false),
                Err(_) => self.next_mounting_attempt_s += MOUNTING_RETRY_S,
            }
        }
        let keep_s = window.raw.time_s.last().copied().unwrap_or_default() - MAX_UNALIGNED_S;
        window.trim_before(keep_s);
        Ok(false)
    }

    /// Re-analyses the window: the final pass (every [`FINAL_PASS_INTERVAL_S`]
    /// and at the end) returns the strides whose decision the window
    /// settles, then, if `provisional`, the early pass the strides an
    /// open-ended tail of it closes. `at_end` means the window ends at the
    /// recording's end.
    fn update(
        &mut self,
        options: &AnalysisOptions,
        params: &EventParams,
        provisional: bool,
        at_end: bool,
    ) -> Result<Vec<FinishedStride>> {
        let window = &mut self.window;
        let Some(newest_s) = window.raw.time_s.last().copied() else {
            return Ok(Vec::new());
        };
        if window.plan.is_none() || window.mounting.is_none() || window.raw.len() < 2 {
            return Ok(Vec::new());
        }
        window.updated_at_s = newest_s;
        let mut out = Vec::new();
        if at_end || newest_s - self.final_pass_at_s >= FINAL_PASS_INTERVAL_S {
            self.final_pass_at_s = newest_s;
            out.extend(window.final_pass(options, params, at_end, None)?.strides);
        }
        if provisional && !at_end {
            out.extend(window.provisional_pass(options, params)?);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulator::{simulate, SimulationConfig};

    fn sample(time_s: f64) -> ImuSample {
        ImuSample {
            time_s,
            acc_mps2: [0.0, 9.81, 0.0],
            gyr_dps: [0.0; 3],
        }
    }

    fn analyzer() -> StreamingAnalyzer {
        StreamingAnalyzer::new(AnalysisOptions::default(), StreamingOptions::default()).unwrap()
    }

    #[test]
    fn bad_chunks_are_refused_whole() {
        let mut live = analyzer();
        live.push(Leg::Left, &[sample(0.0), sample(0.01)]).unwrap();
        let mut nan = sample(0.03);
        nan.gyr_dps[1] = f64::NAN;
        assert!(live.push(Leg::Left, &[sample(0.02), nan]).is_err());
        assert!(live.push(Leg::Left, &[sample(0.02), sample(0.02)]).is_err());
        assert!(live.push(Leg::Left, &[sample(0.005)]).is_err());
        assert_eq!(live.buffered_samples(Leg::Left).0, 2);
        live.push(Leg::Left, &[sample(0.02)]).unwrap();
        assert_eq!(live.buffered_samples(Leg::Left).0, 3);
        assert_eq!(live.buffered_samples(Leg::Right).0, 0);
    }

    #[test]
    fn huge_statistics_reaches_do_not_overflow() {
        let mut options = AnalysisOptions::default();
        options.events.statistics_window_s = 1e300;
        options.events.stride_time_history_s = 1e300;
        let mut live = StreamingAnalyzer::new(options, StreamingOptions::default()).unwrap();
        let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
        let mut strides = Vec::new();
        for chunk in ImuSample::from_recording(&sim.left).chunks(25) {
            strides.extend(live.push(Leg::Left, chunk).unwrap());
        }
        strides.extend(live.finish().unwrap());
        // Nothing is final before the end (the reach never passes), then all is.
        assert!(
            strides
                .iter()
                .filter(|s| !s.provisional && s.result.valid)
                .count()
                >= 20
        );
    }

    #[test]
    fn invalid_options_are_refused() {
        let bad = [
            StreamingOptions {
                sample_rate_hz: Some(0.0),
                ..StreamingOptions::default()
            },
            StreamingOptions {
                settling_tolerance: 1.0,
                ..StreamingOptions::default()
            },
            StreamingOptions {
                update_interval_s: f64::NAN,
                ..StreamingOptions::default()
            },
        ];
        for streaming in bad {
            assert!(StreamingAnalyzer::new(AnalysisOptions::default(), streaming).is_err());
        }
        let bad_mounting = AnalysisOptions {
            mounting: LegPair {
                left: Some("sagittal=x".into()),
                right: None,
            },
            ..AnalysisOptions::default()
        };
        assert!(StreamingAnalyzer::new(bad_mounting, StreamingOptions::default()).is_err());
    }

    #[test]
    fn sessions_without_walking_end_cleanly() {
        assert!(analyzer().finish().unwrap().is_empty());
        let mut live = analyzer();
        let standing: Vec<ImuSample> = (0..2000).map(|k| sample(k as f64 * 0.01)).collect();
        for chunk in standing.chunks(100) {
            assert!(live.push(Leg::Right, chunk).unwrap().is_empty());
        }
        assert_eq!(live.sample_rate_hz(Leg::Right), Some(100.0));
        assert!(live.mounting(Leg::Right).is_none());
        let error = live.finish().unwrap_err().to_string();
        assert!(
            error.contains("right") && error.contains("mounting"),
            "{error}"
        );
    }

    #[test]
    fn a_given_mounting_is_used_from_the_first_stride() {
        let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
        // Find the mounting the way a calibration would, then give it.
        let mut calibrate = analyzer();
        for chunk in ImuSample::from_recording(&sim.left).chunks(50) {
            calibrate.push(Leg::Left, chunk).unwrap();
        }
        let given = calibrate.batch_options();
        let spec = given.mounting.left.clone().unwrap();
        let mut live = StreamingAnalyzer::new(given, StreamingOptions::default()).unwrap();
        let mut first_out_s = None;
        for chunk in ImuSample::from_recording(&sim.left).chunks(10) {
            let strides = live.push(Leg::Left, chunk).unwrap();
            if first_out_s.is_none() {
                first_out_s = strides.first().map(|s| s.available_at_s);
            }
        }
        // Standing ends at 3 s; the first stride closes about 1.5 s later
        // and is out (provisional) about 0.6 s after that, before the 10 s
        // a mounting search would wait for.
        let first_out_s = first_out_s.unwrap();
        assert!(first_out_s < 6.0, "first stride out at {first_out_s} s");
        assert_eq!(live.batch_options().mounting.left, Some(spec));
        let finished = live.stride_count(Leg::Left) + live.finish().unwrap().len();
        assert!(finished >= 20, "{finished} strides");
    }

    #[test]
    fn a_replay_reports_each_final_stride_once_whatever_the_chunk() {
        let sim = simulate(&SimulationConfig::example()).unwrap();
        let legs: Vec<(Leg, Vec<ImuSample>)> = Leg::BOTH
            .iter()
            .map(|&leg| (leg, ImuSample::from_recording(sim.recording(leg))))
            .collect();
        let finals = |chunk| -> Vec<(Leg, f64, Option<f64>)> {
            let mut strides: Vec<_> = analyzer()
                .replay(&legs, chunk)
                .unwrap()
                .into_iter()
                .filter(|stride| !stride.provisional)
                .map(|stride| (stride.leg, stride.result.start_s, stride.result.speed_mps))
                .collect();
            strides.sort_by(|a, b| (a.0.index(), a.1).partial_cmp(&(b.0.index(), b.1)).unwrap());
            strides
        };
        let by_ten = finals(10);
        // Both legs of the example's 20 steady strides, and the same strides
        // however the samples arrive.
        assert!(by_ten.iter().filter(|s| s.0 == Leg::Right).count() >= 20);
        let mut once = by_ten.clone();
        once.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
        assert_eq!(once.len(), by_ten.len(), "a final stride reported twice");
        assert_eq!(by_ten, finals(1));
    }
}
