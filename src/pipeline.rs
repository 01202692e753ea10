//! The whole analysis of a recording: read (in chunks, [`crate::io`]) →
//! uniform grid (gap policy) → alignment → events and strides → per-stride
//! estimation under the chosen error model → summaries and symmetry. This
//! is the thesis' algorithm flowchart (Appendix C, Fig. C.1/C.2) with
//! automatic alignment in place of the manual one of Appendix A; the
//! passes over each leg's samples are [`crate::chunked`]'s, so a recording
//! of any length is analysed in bounded memory, and one that fits a block
//! exactly as a whole.
//!
//! This module holds what the analysis is asked (options, input files),
//! the steps every pass shares (the per-stride measurement) and what it
//! gives back ([`Analysis`]). The command line, the WASM binding and the
//! page all call [`analyze`] (or feed [`FileIntake`]s themselves), so one
//! file gives the same numbers everywhere (conventions §3).

use serde::{Deserialize, Serialize};

use crate::activity::{self, ActivityParams};
use crate::alignment::{AlignmentOptions, GravitySource, Mounting};
use crate::bouts::BoutParams;
use crate::chunked::{ChunkedAnalysis, BLOCK_SAMPLES};
use crate::error::{Error, Result};
use crate::error_models::{BiasHypothesis, ErrorModel};
use crate::events::{EventParams, StrideEvents};
use crate::inputs::{no_input, Slot, READ_CHUNK_BYTES};
use crate::io::{ColumnMapping, Piece};
use crate::measure::{stride_options, stride_stance};
use crate::recording::{ImuRecording, Leg, SagittalSignals, UniformRecording};
use crate::resample::{check_recording, GapPolicy};
use crate::result::{AnalysisResult, LegFailure, MountingReport};
use crate::stride::{velocity_profile_over_stance, PendulumReference, StrideOptions};
use crate::trial;
use crate::wear::WearParams;

/// The inputs of an analysis live in [`crate::inputs`]; re-exported so
/// callers of the pipeline find them here too.
pub use crate::inputs::{inspect, read_inputs, FileIntake, InputFile, InputSource, Inputs};

/// The default sensor-to-ankle distance lives beside the stride estimate
/// that uses it; re-exported so callers of the pipeline need not know that.
pub use crate::stride::DEFAULT_SENSOR_TO_ANKLE_M;

/// A value per leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegPair<T> {
    pub left: T,
    pub right: T,
}

impl<T> LegPair<T> {
    pub fn both(value: T) -> Self
    where
        T: Clone,
    {
        LegPair {
            left: value.clone(),
            right: value,
        }
    }

    pub fn get(&self, leg: Leg) -> &T {
        match leg {
            Leg::Left => &self.left,
            Leg::Right => &self.right,
        }
    }

    pub fn get_mut(&mut self, leg: Leg) -> &mut T {
        match leg {
            Leg::Left => &mut self.left,
            Leg::Right => &mut self.right,
        }
    }
}

impl<T: Default> Default for LegPair<T> {
    fn default() -> Self {
        LegPair {
            left: T::default(),
            right: T::default(),
        }
    }
}

/// Low-pass cut-offs of the signals integrated per stride, Hz (thesis
/// 4.2.3, 5.2.3, Appendix B). The segmentation (2.5 Hz) and event (10 Hz)
/// cut-offs belong to [`EventParams`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FilterSettings {
    /// ω integrated for the shank angle; `None` integrates it unfiltered.
    pub integration_gyro_hz: Option<f64>,
    /// a_t and a_n integrated for the velocity, filtered in the rotating
    /// sensor frame before projection as the thesis did (about 3 Hz in
    /// 5.2.3); `None` integrates them unfiltered. 10 Hz by default: 3 Hz
    /// rounds off the swing accelerations and costs speed and incline
    /// accuracy on the simulator (`docs/accuracy.md`).
    pub integration_acc_hz: Option<f64>,
}

impl Default for FilterSettings {
    fn default() -> Self {
        FilterSettings {
            integration_gyro_hz: Some(10.0),
            integration_acc_hz: Some(10.0),
        }
    }
}

/// Everything a caller can choose. The defaults are the command line's
/// (conventions §3), so every front end gives the same numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AnalysisOptions {
    /// Sensor-to-ankle distance L per leg, m: the distance used when the
    /// ankle is not found from the data (`ankle_from_data` off for the leg,
    /// or the recording does not determine it).
    pub sensor_to_ankle_m: LegPair<f64>,
    /// Use the sensor's position relative to the ankle (L and the forward
    /// offset d) fitted to each leg's recording ([`crate::ankle`]) in the
    /// pendulum velocity instead of `sensor_to_ankle_m`. The fit is made
    /// and reported either way ([`crate::result::AnkleReport`]). Off by
    /// default: on the simulator it recovers the sensor's position to about
    /// a centimetre, but on real treadmill and 10 m walks it made speeds
    /// worse (`docs/accuracy.md`, "The ankle from the data"). A distance
    /// the user gives keeps it off for that leg. The live estimator
    /// ([`crate::streaming`]) never uses it: it has no recording to fit
    /// before its first stride.
    pub ankle_from_data: LegPair<bool>,
    pub model: ErrorModel,
    /// Bias direction assumed by the `cabscs-sm-*` models.
    pub bias: BiasHypothesis,
    /// Remove each stride's gyro drift (see [`StrideOptions::remove_angle_drift`]).
    pub remove_angle_drift: bool,
    /// Where the pendulum boundary conditions are taken: by default
    /// averaged over the foot flat centred on each shank-vertical instant
    /// (at most 0.1 s), or at the instant alone as in the thesis
    /// ([`StrideOptions::pendulum_reference`],
    /// [`crate::stride::estimate_stride_over_stance`], docs/accuracy.md §7).
    pub pendulum_reference: PendulumReference,
    /// Integrate each stride in 3-D ([`crate::stride3d`],
    /// [`StrideOptions::three_d`]); off by default. Needs `cabgcs`, `cabscs`
    /// or `cabscs-sm-numeric` with the shank-axis bias.
    pub three_d_strides: bool,
    /// Makes SLR paretic / non-paretic.
    pub paretic: Option<Leg>,
    pub filters: FilterSettings,
    /// Stride segmentation and gait events, with their cut-offs.
    pub events: EventParams,
    pub gaps: GapPolicy,
    /// Manual mounting per leg, in the syntax of [`Mounting::parse`];
    /// `None` finds it automatically.
    pub mounting: LegPair<Option<String>>,
    /// Explicit column mapping for layouts detection cannot settle.
    pub mapping: Option<ColumnMapping>,
    /// How the automatic alignment finds gravity and the sagittal axis.
    pub alignment: AlignmentOptions,
    /// How turning, stairs and running strides are told apart.
    pub activity: ActivityParams,
    /// What makes a walking bout (conventions §4.1).
    pub bouts: BoutParams,
    /// How non-wear is detected.
    pub wear: WearParams,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            sensor_to_ankle_m: LegPair::both(DEFAULT_SENSOR_TO_ANKLE_M),
            ankle_from_data: LegPair::both(false),
            model: ErrorModel::default(),
            bias: BiasHypothesis::default(),
            remove_angle_drift: StrideOptions::default().remove_angle_drift,
            pendulum_reference: StrideOptions::default().pendulum_reference,
            three_d_strides: StrideOptions::default().three_d,
            paretic: None,
            filters: FilterSettings::default(),
            events: EventParams::default(),
            gaps: GapPolicy::default(),
            mounting: LegPair::default(),
            mapping: None,
            alignment: AlignmentOptions::default(),
            activity: ActivityParams::default(),
            bouts: BoutParams::default(),
            wear: WearParams::default(),
        }
    }
}

impl AnalysisOptions {
    /// Sets the sensor-to-ankle choices as the command line and the Python
    /// package take them: a leg's own distance, else `both`, is used for
    /// that leg and keeps it off the fit; a leg given none uses the fit to
    /// its recording when `from_data` (falling back to
    /// [`DEFAULT_SENSOR_TO_ANKLE_M`] where the recording does not determine
    /// it), else that default.
    pub fn choose_sensor_to_ankle(
        &mut self,
        both: Option<f64>,
        per_leg: LegPair<Option<f64>>,
        from_data: bool,
    ) {
        for leg in Leg::BOTH {
            let given = per_leg.get(leg).or(both);
            *self.sensor_to_ankle_m.get_mut(leg) = given.unwrap_or(DEFAULT_SENSOR_TO_ANKLE_M);
            *self.ankle_from_data.get_mut(leg) = from_data && given.is_none();
        }
    }

    /// Checks the options a caller can get wrong (the sensor-to-ankle
    /// distances, the activity thresholds).
    pub(crate) fn validate(&self) -> Result<()> {
        self.activity.validate()?;
        self.bouts.validate()?;
        self.wear.validate()?;
        if self.three_d_strides {
            crate::stride3d::check_supported(self.model, self.bias)?;
        }
        for leg in Leg::BOTH {
            let l = *self.sensor_to_ankle_m.get(leg);
            if !(l.is_finite() && l > 0.0 && l < 1.0) {
                return Err(Error::Option(format!(
                    "{leg} sensor-to-ankle distance must be between 0 and 1 m, got {l}"
                )));
            }
        }
        Ok(())
    }
}

/// Where a long analysis is, for progress bars.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Progress {
    /// 0 … 1.
    pub fraction: f64,
    pub stage: &'static str,
}

/// ω over time for plotting: the event-detection signal, deg/s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trace {
    pub t0_s: f64,
    pub sample_rate_hz: f64,
    pub omega_dps: Vec<f32>,
}

/// The compensated velocity of one stride under one error model (thesis
/// Fig. 5.2 / 5.5), time from the stride's start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelProfile {
    pub model: ErrorModel,
    pub t_s: Vec<f64>,
    pub vx_mps: Vec<f64>,
    pub vy_mps: Vec<f64>,
}

/// What one leg's analysis keeps besides its result, for plots on demand
/// (for recordings analysed whole, [`crate::chunked`]).
#[derive(Debug, Clone)]
pub(crate) struct LegSignals {
    pub integration: SagittalSignals,
    pub event_omega_rps: Vec<f64>,
    pub events: Vec<StrideEvents>,
}

/// A finished analysis: the result object plus the signals behind it.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub result: AnalysisResult,
    options: AnalysisOptions,
    signals: [Option<LegSignals>; 2],
}

impl Analysis {
    /// The 10 Hz ω of a leg, deg/s, for the event plot.
    pub fn omega_trace(&self, leg: Leg) -> Option<Trace> {
        let signals = self.signals[leg.index()].as_ref()?;
        Some(Trace {
            t0_s: signals.integration.t0_s,
            sample_rate_hz: signals.integration.sample_rate_hz,
            omega_dps: signals
                .event_omega_rps
                .iter()
                .map(|w| w.to_degrees() as f32)
                .collect(),
        })
    }

    /// The velocity profile of stride `stride_index` of `leg` under every
    /// error model, its boundary conditions taken as the analysis took them
    /// (`options.pendulum_reference`, the fitted ankle when used): the
    /// sagittal curves, also when the strides were integrated in 3-D.
    pub fn velocity_profiles(&self, leg: Leg, stride_index: usize) -> Result<Vec<ModelProfile>> {
        let signals = self.signals[leg.index()]
            .as_ref()
            .ok_or_else(|| Error::Analysis {
                leg: leg.to_string(),
                message: if self.result.legs.get(leg).is_some() {
                    format!(
                        "velocity profiles are kept for recordings analysed whole (up to \
                         {BLOCK_SAMPLES} samples per leg); this one was analysed in blocks"
                    )
                } else {
                    "this leg was not analysed".into()
                },
            })?;
        let events = signals
            .events
            .get(stride_index)
            .ok_or_else(|| Error::Analysis {
                leg: leg.to_string(),
                message: format!(
                    "there is no stride {stride_index} (the leg has {})",
                    signals.events.len()
                ),
            })?;
        let (stance, spans) = stride_stance(
            &signals.integration,
            events,
            self.options.pendulum_reference,
        );
        let dt = signals.integration.dt_s();
        ErrorModel::ALL
            .iter()
            .map(|&model| {
                let mut options = StrideOptions {
                    model,
                    ..stride_options(leg, &self.options)
                };
                if let Some(ankle) = self.result.legs.get(leg).and_then(|r| r.ankle.as_ref()) {
                    options.sensor_to_ankle_m = ankle.sensor_to_ankle_m;
                    options.sensor_forward_m = ankle.sensor_forward_m;
                }
                let profile = velocity_profile_over_stance(&stance, &options, spans)?;
                Ok(ModelProfile {
                    model,
                    t_s: (0..profile.len()).map(|k| k as f64 * dt).collect(),
                    vx_mps: profile.iter().map(|v| v[0]).collect(),
                    vy_mps: profile.iter().map(|v| v[1]).collect(),
                })
            })
            .collect()
    }
}

/// Analyses a recording from its files, read in chunks
/// ([`crate::chunked`]): any length in bounded memory.
pub fn analyze(
    inputs: &Inputs,
    options: &AnalysisOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis> {
    let sources = inputs
        .files()
        .into_iter()
        .map(|(slot, file)| InputSource {
            name: file.name.to_string(),
            leg: match slot {
                Slot::TwoLeg => None,
                Slot::OneLeg(leg) => Some(leg),
            },
            bytes: Box::new(file.bytes),
            size: Some(file.bytes.len() as u64),
        })
        .collect();
    analyze_sources(sources, options, progress)
}

/// [`analyze`] on files read from anywhere (the command line reads them
/// from disk as it goes), given in the order two-leg, left, right.
pub fn analyze_sources(
    sources: Vec<InputSource>,
    options: &AnalysisOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis> {
    if sources.is_empty() {
        options.validate()?;
        return Err(no_input());
    }
    progress(Progress {
        fraction: 0.0,
        stage: "reading",
    });
    let mut analysis = FileAnalysis::new(options)?;
    let total: u64 = sources.iter().map(|source| source.size.unwrap_or(0)).sum();
    let mut done = 0u64;
    let mut chunk = vec![0u8; READ_CHUNK_BYTES];
    for mut source in sources {
        let file = analysis.open_file(&source.name, source.leg);
        loop {
            let read = match source.bytes.read(&mut chunk) {
                Ok(0) => break,
                Ok(read) => read,
                Err(error) if error.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(error) => {
                    return Err(Error::Input {
                        file: source.name.clone(),
                        message: error.to_string(),
                    })
                }
            };
            analysis.push(file, &chunk[..read])?;
            done += read as u64;
            if total > 0 {
                progress(Progress {
                    fraction: 0.95 * (done as f64 / total as f64).min(1.0),
                    stage: "reading and analysing",
                });
            }
        }
        analysis.end_file(file)?;
    }
    analysis.finish(progress)
}

/// An analysis fed its files' bytes as they arrive, in any order and
/// interleaving between files (the page reads `File.stream()` chunks):
/// [`analyze_sources`] over bytes pushed instead of pulled.
pub struct FileAnalysis {
    run: ChunkedAnalysis,
    options: AnalysisOptions,
    files: Vec<FileIntake>,
}

impl FileAnalysis {
    /// An analysis under `options` (checked here).
    pub fn new(options: &AnalysisOptions) -> Result<FileAnalysis> {
        Ok(FileAnalysis {
            run: ChunkedAnalysis::new(options)?,
            options: options.clone(),
            files: Vec::new(),
        })
    }

    /// Adds a file, given as a two-leg file (`leg` = `None`) or as one
    /// leg; returns its number for [`FileAnalysis::push`].
    pub fn open_file(&mut self, name: &str, leg: Option<Leg>) -> usize {
        self.files.push(FileIntake::new(name, leg, &self.options));
        self.files.len() - 1
    }

    /// The next bytes of file `file`.
    pub fn push(&mut self, file: usize, bytes: &[u8]) -> Result<()> {
        let intake = self.files.get_mut(file).ok_or_else(|| no_such_file(file))?;
        intake.push(bytes, &mut self.run)
    }

    /// The end of file `file`.
    pub fn end_file(&mut self, file: usize) -> Result<()> {
        let intake = self.files.get_mut(file).ok_or_else(|| no_such_file(file))?;
        intake.finish(&mut self.run)
    }

    /// The days complete so far ([`ChunkedAnalysis::completed_days`]).
    pub fn completed_days(&self) -> LegPair<Vec<crate::result::DayOutcomes>> {
        self.run.completed_days()
    }

    /// Samples read so far for `leg`, and the time of its newest, s.
    pub fn read_so_far(&self, leg: Leg) -> (usize, Option<f64>) {
        (self.run.samples_read(leg), self.run.newest_time_s(leg))
    }

    /// The legs' last passes and the result.
    pub fn finish(self, progress: &mut dyn FnMut(Progress)) -> Result<Analysis> {
        if self.files.is_empty() {
            return Err(no_input());
        }
        finish_analysis(self.run, &self.options, progress)
    }
}

fn no_such_file(file: usize) -> Error {
    Error::Option(format!("there is no input file {file}"))
}

/// Analyses recordings already in memory (simulator, streaming, tests).
pub fn analyze_recordings(
    legs: &[(Leg, String, ImuRecording)],
    options: &AnalysisOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis> {
    if legs.is_empty() {
        options.validate()?;
        return Err(Error::Option("no recording given".into()));
    }
    let mut analysis = SampleAnalysis::new(options)?;
    for (leg, source, recording) in legs {
        analysis.open_leg(*leg, source)?;
        // A recording that is not one (times that do not increase, a NaN)
        // costs its own leg, not the other.
        if let Err(error) = check_recording(recording) {
            analysis.run.reject_leg(*leg, error);
            continue;
        }
        for start in (0..recording.len()).step_by(BLOCK_SAMPLES) {
            let end = (start + BLOCK_SAMPLES).min(recording.len());
            analysis.push_checked(*leg, slice_of(recording, start..end))?;
        }
    }
    analysis.finish(progress)
}

/// Samples `range` of `recording`.
fn slice_of(recording: &ImuRecording, range: std::ops::Range<usize>) -> ImuRecording {
    ImuRecording {
        time_s: recording.time_s[range.clone()].to_vec(),
        acc_mps2: recording.acc_mps2[range.clone()].to_vec(),
        gyr_dps: recording.gyr_dps[range].to_vec(),
    }
}

/// An analysis fed samples already in memory, in pieces of any size (a
/// simulated week, arrays from another program): the chunked analysis of
/// [`FileAnalysis`] without the reading.
pub struct SampleAnalysis {
    run: ChunkedAnalysis,
    options: AnalysisOptions,
    /// Time of each leg's newest sample, s.
    newest_s: [Option<f64>; 2],
}

impl SampleAnalysis {
    /// An analysis under `options` (checked here).
    pub fn new(options: &AnalysisOptions) -> Result<SampleAnalysis> {
        Ok(SampleAnalysis {
            run: ChunkedAnalysis::new(options)?,
            options: options.clone(),
            newest_s: [None, None],
        })
    }

    /// Starts `leg`, named `source` in messages and the result.
    pub fn open_leg(&mut self, leg: Leg, source: &str) -> Result<()> {
        self.run.open_leg(leg, source)
    }

    /// The next samples of `leg`: finite, in strictly increasing time, after
    /// those pushed before. Errors, taking none, otherwise.
    pub fn push(&mut self, leg: Leg, samples: ImuRecording) -> Result<()> {
        if samples.is_empty() {
            return Ok(());
        }
        let label = |error: Error| match error {
            Error::Analysis { message, .. } => Error::Analysis {
                leg: format!("{leg} leg"),
                message,
            },
            other => other,
        };
        if samples.len() >= 2 {
            check_recording(&samples).map_err(label)?;
        } else if !(samples.time_s[0].is_finite()
            && samples.acc_mps2[0]
                .iter()
                .chain(&samples.gyr_dps[0])
                .all(|v| v.is_finite()))
        {
            return Err(label(Error::Analysis {
                leg: String::new(),
                message: "the sample holds a NaN or infinite value".into(),
            }));
        }
        if let Some(previous) = self.newest_s[leg.index()].filter(|&p| samples.time_s[0] <= p) {
            return Err(label(Error::Analysis {
                leg: String::new(),
                message: format!(
                    "samples at {} s do not come after those up to {previous} s",
                    samples.time_s[0]
                ),
            }));
        }
        self.push_checked(leg, samples)
    }

    fn push_checked(&mut self, leg: Leg, samples: ImuRecording) -> Result<()> {
        self.newest_s[leg.index()] = samples.time_s.last().copied();
        self.run.push(leg, Piece::Samples(samples))
    }

    /// The days complete so far ([`ChunkedAnalysis::completed_days`]).
    pub fn completed_days(&self) -> LegPair<Vec<crate::result::DayOutcomes>> {
        self.run.completed_days()
    }

    /// The legs' last passes and the result.
    pub fn finish(self, progress: &mut dyn FnMut(Progress)) -> Result<Analysis> {
        finish_analysis(self.run, &self.options, progress)
    }
}

/// The legs' last passes and the result: failed legs listed beside the
/// others, symmetry over those analysed.
fn finish_analysis(
    run: ChunkedAnalysis,
    options: &AnalysisOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis> {
    progress(Progress {
        fraction: 0.95,
        stage: "estimating the last strides",
    });
    let mut analysis = Analysis {
        result: AnalysisResult {
            version: env!("CARGO_PKG_VERSION").to_string(),
            ..AnalysisResult::default()
        },
        options: options.clone(),
        signals: [None, None],
    };
    let mut outcomes = run.finish();
    // A flight phase shows only beside the other leg's swings.
    if let [Some((_, Ok(left))), Some((_, Ok(right)))] = &mut outcomes {
        activity::reject_flight_phases(
            &mut left.result.strides,
            &mut right.result.strides,
            &options.activity,
        );
    }
    for (leg, outcome) in Leg::BOTH.into_iter().zip(outcomes) {
        match outcome {
            None => {}
            Some((_, Ok(mut outcome))) => {
                outcome.add_real_world(options);
                *analysis.result.legs.get_mut(leg) = Some(outcome.result);
                analysis.signals[leg.index()] = outcome.signals;
            }
            // A leg whose data cannot be analysed (dead sensor, no walking)
            // must not cost the clinician the other leg's result: it is
            // reported beside it. Option errors still fail the whole call.
            Some((source, Err(Error::Analysis { message, .. }))) => {
                analysis.result.failed_legs.push(LegFailure {
                    leg,
                    source,
                    message,
                })
            }
            Some((_, Err(other))) => return Err(other),
        }
    }
    if analysis.result.legs.iter().next().is_none() {
        return Err(no_leg_analysed(&analysis.result.failed_legs));
    }
    analysis.result.symmetry = trial::symmetry(&analysis.result.legs, options.paretic);
    progress(Progress {
        fraction: 1.0,
        stage: "done",
    });
    Ok(analysis)
}

/// Fastest sampling believed, Hz. Body-worn IMUs stream at up to a few
/// kHz; a faster grid means the time column is in the wrong unit (µs or ms
/// read as s), and would only make the analysis slow.
const MAX_SAMPLE_RATE_HZ: f64 = 10_000.0;

/// Refuses a sampling rate the filters cannot work at (it must exceed twice
/// the highest cut-off, Nyquist) or no IMU records at, with the likely cause
/// — a time column in another unit than its name says — instead of a filter
/// error about cut-offs the user never set.
pub(crate) fn check_sample_rate(
    uniform: &UniformRecording,
    options: &AnalysisOptions,
) -> Result<()> {
    let fs = uniform.sample_rate_hz;
    let filters = &options.filters;
    let highest_cutoff_hz = [
        Some(options.events.segmentation_cutoff_hz),
        Some(options.events.event_cutoff_hz),
        filters.integration_gyro_hz,
        filters.integration_acc_hz,
    ]
    .into_iter()
    .flatten()
    .fold(0.0, f64::max);
    let duration_s = uniform.len().saturating_sub(1) as f64 / fs;
    let unit_hint = "if the time column is not in seconds, name it time_ms or time_us \
                     (or give a column mapping with its unit)";
    let message = if fs <= 2.0 * highest_cutoff_hz {
        let hint = if fs < 1.0 {
            format!("; {unit_hint}")
        } else {
            String::new()
        };
        format!(
            "the time stamps give {fs:.3} Hz sampling; the analysis needs more than \
             {} Hz (twice its {highest_cutoff_hz} Hz filter cut-off){hint}",
            2.0 * highest_cutoff_hz
        )
    } else if fs > MAX_SAMPLE_RATE_HZ {
        format!(
            "the time stamps give {fs:.0} Hz sampling ({duration_s:.3} s in all), faster than any \
             shank IMU ({MAX_SAMPLE_RATE_HZ} Hz); {unit_hint}"
        )
    } else {
        return Ok(());
    };
    Err(Error::Analysis {
        leg: "recording".into(),
        message,
    })
}

/// The error when every leg failed: one line naming each leg and why.
fn no_leg_analysed(failures: &[LegFailure]) -> Error {
    match failures {
        [only] => only.to_error(),
        [first, second] if first.message == second.message && first.source == second.source => {
            Error::Analysis {
                leg: format!("both legs ({})", first.source),
                message: first.message.clone(),
            }
        }
        _ => Error::Analysis {
            leg: "no leg could be analysed".into(),
            message: failures
                .iter()
                .map(|f| f.to_error().to_string())
                .collect::<Vec<_>>()
                .join("; "),
        },
    }
}

/// What a leg's result says of its mounting.
pub(crate) fn mounting_report(mounting: &Mounting) -> MountingReport {
    MountingReport {
        tangential: mounting.tangential,
        normal: mounting.normal,
        sagittal: mounting.sagittal,
        gravity_source: describe_gravity_source(&mounting.gravity_source),
        description: mounting.describe(),
    }
}

fn describe_gravity_source(source: &GravitySource) -> String {
    match source {
        GravitySource::QuietStanding { start_s, end_s } => {
            format!("quiet standing {start_s:.1}–{end_s:.1} s")
        }
        GravitySource::MidStance { instants } => format!("{instants} mid-stance instants"),
        GravitySource::Manual => "manual".to_string(),
    }
}
