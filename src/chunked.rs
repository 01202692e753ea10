//! The batch analysis of a recording of any length in bounded memory: the
//! samples of each leg go into its analysis window ([`crate::window`], the
//! one the live estimator runs on), which is analysed every
//! [`BLOCK_SAMPLES`] new samples and at the end. Each pass reports the
//! strides whose decision nothing later can change and keeps only what the
//! next decisions depend on, so memory is one block per leg whatever the
//! recording's length, and every stride gets the events, decision and
//! numbers the whole-recording analysis would give it under the same grid
//! and mounting.
//!
//! **A recording of up to one block per leg** (2¹⁹ samples, 87 min at
//! 100 Hz) is analysed in one pass at its end: exactly the analysis of the
//! whole recording — rate, grid and mounting from all of it, the walk
//! distance of [`crate::walk`], the ω plot and the per-stride velocity
//! profiles kept ([`crate::pipeline::Analysis`]).
//!
//! **A longer recording** is a free-living one: the rate and the mounting
//! come from its first block (with walking in it), and the mounting's
//! gravity from the mid-stance instants of the strides, not from standing
//! still ([`crate::alignment::AlignmentOptions::prefer_mid_stance`]): no
//! protocol put quiet standing into a day, and sitting with the shank
//! tilted passes for standing. The strides, bouts and real-world outcomes
//! are kept; the ω trace and the velocity profiles, which grow with the
//! recording, are not, nor the walk distance from standing to standing (a
//! 10-metre-walk quantity; a day's distance is in
//! [`crate::result::Outcomes::distance_m`]). Gaps bridged by interpolation
//! are counted ([`crate::result::GapTally`]) rather than listed.
//!
//! **Stretches.** A minute or more without samples ([`SEGMENT_GAP_S`]), or
//! a clock that goes back ([`crate::io::CLOCK_RESET_S`]), ends a stretch of
//! recording: it is analysed to its end as a recording of its own, and the
//! next starts afresh (a grid from its own first sample; the mounting
//! kept, the sensor being the same). Nothing a stride's decision depends on
//! reaches that far ([`crate::events::EventParams::decision_reach_s`] is
//! 11 s), and no grid of filler samples is built over the hole.
//!
//! **Faults** in a block of a long recording (a stretch the analysis cannot
//! carry) become notices, and the analysis goes on with the next block: a
//! fault never costs the days after it.

use crate::alignment::{find_mounting, AlignmentOptions};
use crate::error::{Error, Result};
use crate::events::{EventParams, StrideEvents};
use crate::io::Piece;
use crate::io::UNIX_TIME_FROM_S;
use crate::measure::stride_options;
use crate::pipeline::{check_sample_rate, mounting_report, AnalysisOptions, LegSignals};
use crate::real_world::{civil_from_days, real_world, Coverage, DayClock};
use crate::recording::{Gap, ImuRecording, Leg};
use crate::resample::{recording_grid, to_uniform_on_grid};
use crate::result::{
    AnkleReport, GapTally, LegResult, RecordingNotice, StrideResult, TimeSpan, WalkDistance,
};
use crate::trial;
use crate::walk::{walk_distance, StillnessParams};
use crate::wear::WearDetector;
use crate::window::{mounting_spec, GridPlan, LegWindow};

/// New samples per leg between two passes, and the most a recording may
/// have to be analysed whole: 2¹⁹ (87 min at 100 Hz, 17 min at 500 Hz).
/// A pass holds about 230 bytes per sample of its window (raw samples, the
/// grid, the sagittal, filtered and integration signals), so a block costs
/// some 120 MB at its peak: two legs' raw windows and one pass stay below
/// the 300 MB the page may use, at any rate.
pub const BLOCK_SAMPLES: usize = 1 << 19;

/// Seconds without a sample that end a stretch of recording.
pub const SEGMENT_GAP_S: f64 = 60.0;

/// Filter transients must have decayed below this fraction of the signal
/// at a window's inner edges: bit-level agreement with the whole-recording
/// filters, so that event indices do not flip ([`crate::window`]).
const SETTLING_TOLERANCE: f64 = 1e-13;

/// The analysis of the legs of one recording, fed piece by piece.
pub struct ChunkedAnalysis {
    options: AnalysisOptions,
    params: EventParams,
    legs: [Option<BlockLeg>; 2],
}

/// What a leg's analysis produced: its result, and the signals behind it
/// when the recording was analysed whole.
pub(crate) struct LegOutcome {
    pub result: LegResult,
    pub signals: Option<LegSignals>,
    /// The leg's first sample to its last, s.
    pub span: TimeSpan,
    /// Whether its time axis is absolute (Unix-like seconds).
    pub absolute_clock: bool,
}

impl LegOutcome {
    /// Adds the walking bouts and the real-world outcomes, per day, over
    /// the strides as they stand (after any decision that needs both legs),
    /// and the summary of those strides. Strides whose clock went back are
    /// placed by their own times.
    pub fn add_real_world(&mut self, options: &AnalysisOptions) {
        let result = &mut self.result;
        result.summary = trial::summarize(&result.strides);
        let clock = match DayClock::new(self.absolute_clock, self.span.start_s) {
            Ok(clock) => clock,
            Err(error) => {
                result.notices.push(RecordingNotice {
                    time_s: Some(self.span.start_s),
                    message: format!("days are counted from the first sample: {error}"),
                });
                DayClock::Relative {
                    first_sample_s: self.span.start_s,
                }
            }
        };
        let gaps: Vec<TimeSpan> = result
            .gaps
            .iter()
            .filter(|gap| !gap.bridged)
            .map(|gap| TimeSpan {
                start_s: gap.start_s,
                end_s: gap.end_s,
            })
            .collect();
        let coverage = Coverage {
            span: self.span,
            gaps: &gaps,
            non_wear: &result.non_wear,
        };
        let in_order = result
            .strides
            .windows(2)
            .all(|pair| pair[0].start_s <= pair[1].start_s);
        let outcome = if in_order {
            real_world(&result.strides, &options.bouts, clock, &coverage)
        } else {
            let mut sorted = result.strides.clone();
            sorted.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
            real_world(&sorted, &options.bouts, clock, &coverage)
        };
        match outcome {
            Ok((bouts, outcomes)) => {
                result.bouts = bouts;
                result.real_world = outcomes;
            }
            Err(error) => result.notices.push(RecordingNotice {
                time_s: None,
                message: format!("no real-world outcomes: {error}"),
            }),
        }
        if self.absolute_clock {
            result.start_time = Some(calendar_time(self.span.start_s));
        }
    }
}

/// Largest angle between the shank's axis and gravity, in a still stretch,
/// at which the shank is upright, degrees. Sitting tilts the shank by up
/// to 30–40° (feet forward), as the alignment's standing check allows 45°
/// ([`crate::alignment::AlignmentOptions::standing_max_tilt_deg`]).
const UPRIGHT_MAX_TILT_DEG: f64 = 45.0;

/// Whether a still stretch with `gravity` (mean specific force, sensor
/// axes) had the shank upright: worn, on a person sitting or standing
/// still, not lying on a table. A shank sensor is strapped with its face on
/// the shank, so put down it rests on a face with the shank's axis
/// horizontal; reading the shank's axis upright, it is on an upright shank.
/// The non-wear method (van Hees, [`crate::wear`]) was made for wrist
/// sensors, which a seated person keeps moving; a shank can keep still for
/// hours in a chair.
fn upright_shank(gravity: &[f64; 3], up: &[f64; 3]) -> bool {
    let norm = gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
    let along: f64 = gravity.iter().zip(up).map(|(g, u)| g * u).sum();
    norm > 0.0 && along / norm >= UPRIGHT_MAX_TILT_DEG.to_radians().cos()
}

/// A time on an absolute clock (seconds since 1970-01-01T00:00) as ISO
/// 8601 date and time to the millisecond, in the clock's own zone.
pub(crate) fn calendar_time(time_s: f64) -> String {
    let milliseconds = (time_s * 1000.0).round() as i64;
    let (days, day_ms) = (
        milliseconds.div_euclid(86_400_000),
        milliseconds.rem_euclid(86_400_000),
    );
    let (year, month, day) = civil_from_days(days);
    let seconds = day_ms / 1000;
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{:03}",
        seconds / 3600,
        seconds / 60 % 60,
        seconds % 60,
        day_ms % 1000
    )
}

impl ChunkedAnalysis {
    /// An analysis under `options` (checked here).
    pub fn new(options: &AnalysisOptions) -> Result<ChunkedAnalysis> {
        options.validate()?;
        options.events.validate()?;
        Ok(ChunkedAnalysis {
            params: options.events.clone(),
            options: options.clone(),
            legs: [None, None],
        })
    }

    /// Starts the analysis of `leg`, read from `source` (named in messages
    /// and the result). Errors when the leg was opened already or its
    /// manual mounting cannot be read.
    pub fn open_leg(&mut self, leg: Leg, source: &str) -> Result<()> {
        if self.legs[leg.index()].is_some() {
            return Err(Error::Option(format!("the {leg} leg was given twice")));
        }
        let mounting = match self.options.mounting.get(leg) {
            Some(spec) => Some((spec.clone(), crate::alignment::Mounting::parse(spec)?)),
            None => None,
        };
        let wear = WearDetector::new(self.options.wear)?;
        self.legs[leg.index()] = Some(BlockLeg::new(leg, source, mounting, wear));
        Ok(())
    }

    /// Whether `leg` has been opened.
    pub fn has_leg(&self, leg: Leg) -> bool {
        self.legs[leg.index()].is_some()
    }

    /// Samples received so far for `leg`.
    pub fn samples_read(&self, leg: Leg) -> usize {
        self.legs[leg.index()]
            .as_ref()
            .map_or(0, |state| state.samples_read)
    }

    /// Time of the newest sample of `leg`, s.
    pub fn newest_time_s(&self, leg: Leg) -> Option<f64> {
        self.legs[leg.index()]
            .as_ref()
            .and_then(|state| state.last_time_s)
    }

    /// One piece of `leg`'s input, as a reader gives it (samples strictly
    /// increasing in time, a new stretch, or a notice).
    pub fn push(&mut self, leg: Leg, piece: Piece) -> Result<()> {
        let Self {
            options,
            params,
            legs,
        } = self;
        let state = legs[leg.index()].as_mut().ok_or_else(|| {
            Error::Option(format!("samples for the {leg} leg, which was not opened"))
        })?;
        match piece {
            Piece::Samples(samples) => state.push_samples(&samples, options, params),
            Piece::Break(notice) => {
                state.notices.push(notice);
                state.end_stretch(options, params)
            }
            Piece::Notice(notice) => {
                state.notices.push(notice);
                Ok(())
            }
        }
    }

    /// The days complete so far, per leg: the real-world outcomes of every
    /// day that ends before anything the analysis has still to decide (the
    /// window's oldest sample, the non-wear detector's hour, the other
    /// leg's progress, for flight phases). They equal the final result's
    /// days, but for a walk going on across the horizon that began on a
    /// completed day (its bout may still grow).
    pub fn completed_days(&self) -> crate::pipeline::LegPair<Vec<crate::result::DayOutcomes>> {
        let horizon = self
            .legs
            .iter()
            .flatten()
            .map(BlockLeg::decided_until_s)
            .fold(f64::INFINITY, f64::min);
        let mut outcomes: Vec<Option<LegOutcome>> = self
            .legs
            .iter()
            .map(|state| state.as_ref().and_then(|state| state.preview(horizon)))
            .collect();
        if let [Some(left), Some(right)] = &mut outcomes[..] {
            crate::activity::reject_flight_phases(
                &mut left.result.strides,
                &mut right.result.strides,
                &self.options.activity,
            );
        }
        let mut days = outcomes.into_iter().map(|outcome| {
            outcome.map_or(Vec::new(), |mut outcome| {
                outcome.add_real_world(&self.options);
                let mut days = outcome.result.real_world.per_day;
                days.retain(|day| day.end_s < horizon);
                days
            })
        });
        crate::pipeline::LegPair {
            left: days.next().unwrap_or_default(),
            right: days.next().unwrap_or_default(),
        }
    }

    /// Marks `leg` (opened) as not analysable, for the reason `error`.
    pub fn reject_leg(&mut self, leg: Leg, error: Error) {
        if let Some(state) = self.legs[leg.index()].as_mut() {
            let error = state.in_leg(error);
            state.rejected = Some(error);
        }
    }

    /// Ends the analysis: each leg's last pass, then its result with the
    /// file it was read from; legs that cannot be analysed come back as
    /// errors beside the others.
    pub(crate) fn finish(self) -> [Option<(String, Result<LegOutcome>)>; 2] {
        let Self {
            options,
            params,
            legs,
        } = self;
        legs.map(|state| {
            state.map(|state| {
                let source = state.source.clone();
                (source, state.finish(&options, &params))
            })
        })
    }
}

/// One leg's analysis.
struct BlockLeg {
    leg: Leg,
    source: String,
    window: LegWindow,
    /// Raw samples appended since the last pass.
    since_pass: usize,
    /// Passes made, over all stretches.
    passes: usize,
    /// Stretches begun.
    stretches: usize,
    samples_read: usize,
    last_time_s: Option<f64>,
    strides: Vec<StrideResult>,
    /// The strides' events, kept while the leg may still turn out to be
    /// analysed whole (for its plots and walk distance; `signals` holds
    /// them once it was).
    events: Vec<StrideEvents>,
    gaps: Vec<Gap>,
    bridged: GapTally,
    /// Start of the newest gap seen, s: windows overlap, so a gap is seen
    /// again by the next pass.
    newest_gap_start_s: Option<f64>,
    sample_rate_hz: Option<f64>,
    mounting_found: Option<crate::alignment::Mounting>,
    /// Why the last search for the mounting failed.
    mounting_error: Option<Error>,
    notices: Vec<RecordingNotice>,
    signals: Option<LegSignals>,
    /// The ankle the latest pass measured its strides with.
    ankle: Option<AnkleReport>,
    /// Why the leg cannot be analysed, when known before its end.
    rejected: Option<Error>,
    /// Non-wear of the current stretch, and of the stretches before it
    /// with the direction gravity had in the sensor (see
    /// [`upright_shank`]).
    wear: WearDetector,
    non_wear: Vec<(TimeSpan, [f64; 3])>,
    /// The leg's first sample and its latest, s (over all stretches).
    span: Option<TimeSpan>,
}

impl BlockLeg {
    fn new(
        leg: Leg,
        source: &str,
        mounting: Option<(String, crate::alignment::Mounting)>,
        wear: WearDetector,
    ) -> BlockLeg {
        BlockLeg {
            leg,
            source: source.to_string(),
            window: LegWindow::new(leg, mounting),
            since_pass: 0,
            passes: 0,
            stretches: 1,
            samples_read: 0,
            last_time_s: None,
            strides: Vec::new(),
            events: Vec::new(),
            gaps: Vec::new(),
            bridged: GapTally::default(),
            newest_gap_start_s: None,
            sample_rate_hz: None,
            mounting_found: None,
            mounting_error: None,
            notices: Vec::new(),
            signals: None,
            ankle: None,
            rejected: None,
            wear,
            non_wear: Vec::new(),
            span: None,
        }
    }

    /// The leg's errors name it and its file.
    fn in_leg(&self, error: Error) -> Error {
        match error {
            Error::Analysis { message, .. } => Error::Analysis {
                leg: format!("{} leg ({})", self.leg, self.source),
                message,
            },
            other => other,
        }
    }

    /// Time before which nothing of this leg can change, s: its strides
    /// come from the window, its non-wear from the detector's last hour.
    fn decided_until_s(&self) -> f64 {
        let window = self
            .window
            .raw
            .time_s
            .first()
            .or(self.last_time_s.as_ref())
            .copied()
            .unwrap_or(f64::NEG_INFINITY);
        window.min(self.wear.decided_until_s().unwrap_or(window))
    }

    /// The leg's strides and coverage up to `horizon_s`, as an outcome to
    /// compute days from.
    fn preview(&self, horizon_s: f64) -> Option<LegOutcome> {
        let span = self.span?;
        let result = LegResult {
            strides: self
                .strides
                .iter()
                .filter(|stride| stride.end_s <= horizon_s)
                .cloned()
                .collect(),
            gaps: self.gaps.clone(),
            non_wear: self.worn_off(
                self.non_wear
                    .iter()
                    .chain(&self.wear.non_wear_with_gravity()),
            ),
            ..LegResult::default()
        };
        Some(LegOutcome {
            result,
            signals: None,
            span: TimeSpan {
                start_s: span.start_s,
                end_s: span.end_s.min(horizon_s),
            },
            absolute_clock: span.start_s >= UNIX_TIME_FROM_S,
        })
    }

    /// The still stretches in which the sensor was off the shank: those
    /// without the shank upright ([`upright_shank`], once the mounting is
    /// known).
    fn worn_off<'a>(&self, still: impl Iterator<Item = &'a (TimeSpan, [f64; 3])>) -> Vec<TimeSpan> {
        let up = self
            .window
            .mounting
            .as_ref()
            .map(|(_, m)| m)
            .or(self.mounting_found.as_ref())
            .map(|m| m.normal);
        still
            .filter(|(_, gravity)| !up.is_some_and(|up| upright_shank(gravity, &up)))
            .map(|(span, _)| *span)
            .collect()
    }

    /// Whether the leg is analysed in blocks: it has passed before its end.
    fn in_blocks(&self) -> bool {
        self.passes > 0 || self.stretches > 1
    }

    fn push_samples(
        &mut self,
        samples: &ImuRecording,
        options: &AnalysisOptions,
        params: &EventParams,
    ) -> Result<()> {
        // Samples come checked by the readers; in-memory recordings are
        // checked by the caller. A minute without samples ends a stretch.
        let mut from = 0;
        while from < samples.len() {
            let previous = self.window.raw.time_s.last().copied();
            if previous.is_some_and(|p| samples.time_s[from] - p >= SEGMENT_GAP_S) {
                let (before, after) = (previous.unwrap_or_default(), samples.time_s[from]);
                self.notices.push(RecordingNotice {
                    time_s: Some(before),
                    message: format!(
                        "no samples for {} ({before:.2} s to {after:.2} s): the recording is \
                         analysed as separate stretches either side",
                        crate::io::describe_duration(after - before)
                    ),
                });
                self.end_stretch(options, params)?;
                // The hole is a gap of the recording, on no stretch's grid.
                self.gaps.push(Gap {
                    start_s: before,
                    end_s: after,
                    bridged: false,
                });
                self.newest_gap_start_s = Some(before);
            }
            let gap_at = samples.time_s[from..]
                .windows(2)
                .position(|w| w[1] - w[0] >= SEGMENT_GAP_S)
                .map_or(samples.len(), |i| from + i + 1);
            let room = BLOCK_SAMPLES.saturating_sub(self.since_pass).max(1);
            let to = gap_at.min(from + room);
            let sliced;
            let part = if from == 0 && to == samples.len() {
                samples
            } else {
                sliced = ImuRecording {
                    time_s: samples.time_s[from..to].to_vec(),
                    acc_mps2: samples.acc_mps2[from..to].to_vec(),
                    gyr_dps: samples.gyr_dps[from..to].to_vec(),
                };
                &sliced
            };
            for (&time_s, &acc) in part.time_s.iter().zip(&part.acc_mps2) {
                self.wear.push(time_s, acc)?;
            }
            if let (Some(&first), Some(&last)) = (part.time_s.first(), part.time_s.last()) {
                let span = self.span.get_or_insert(TimeSpan {
                    start_s: first,
                    end_s: last,
                });
                span.start_s = span.start_s.min(first);
                span.end_s = span.end_s.max(last);
            }
            self.window.append_checked(part);
            self.since_pass += part.len();
            self.samples_read += part.len();
            self.last_time_s = part.time_s.last().copied();
            if self.since_pass >= BLOCK_SAMPLES {
                self.pass(options, params, false, false)?;
            }
            from = to;
        }
        Ok(())
    }

    /// Analyses the current stretch to its end and starts a new one.
    fn end_stretch(&mut self, options: &AnalysisOptions, params: &EventParams) -> Result<()> {
        if !self.window.raw.is_empty() {
            self.pass(options, params, true, false)?;
        }
        let mounting = self.window.mounting.take();
        self.window = LegWindow::new(self.leg, mounting);
        self.since_pass = 0;
        self.stretches += 1;
        // The next stretch's clock may start anywhere: a new detector.
        let wear = std::mem::replace(&mut self.wear, WearDetector::new(options.wear)?);
        self.non_wear.extend(wear.finish_with_gravity());
        Ok(())
    }

    /// A pass over the window; in blocks, a fault becomes a notice and the
    /// window moves on.
    /// `at_end`: the window ends where the stretch does; `last`: and it is
    /// the leg's last pass, so a leg never analysed before is analysed whole.
    fn pass(
        &mut self,
        options: &AnalysisOptions,
        params: &EventParams,
        at_end: bool,
        last: bool,
    ) -> Result<()> {
        let whole = last && !self.in_blocks();
        match self.try_pass(options, params, at_end, whole) {
            Ok(()) => {}
            Err(error @ Error::Option(_)) => return Err(error),
            Err(error) if whole => return Err(error),
            Err(error) => {
                let from = self.window.raw.time_s.first().copied();
                let to = self.window.raw.time_s.last().copied().unwrap_or_default();
                self.notices.push(RecordingNotice {
                    time_s: from,
                    message: format!(
                        "the samples from {:.2} s to {to:.2} s could not be analysed: {error}",
                        from.unwrap_or_default()
                    ),
                });
                let keep_from = self.window.plan.map_or(f64::INFINITY, |plan| {
                    to - plan.max_window as f64 / plan.grid.rate_hz
                });
                self.window.trim_before(keep_from);
            }
        }
        self.passes += 1;
        self.since_pass = 0;
        Ok(())
    }

    fn try_pass(
        &mut self,
        options: &AnalysisOptions,
        params: &EventParams,
        at_end: bool,
        whole: bool,
    ) -> Result<()> {
        let mut resampled = None;
        if self.window.plan.is_none() {
            let grid = recording_grid(&self.window.raw)?;
            let uniform = to_uniform_on_grid(&self.window.raw, &options.gaps, &grid)?;
            check_sample_rate(&uniform.1, options)?;
            self.window.plan = Some(GridPlan::new(grid, options, params, SETTLING_TOLERANCE)?);
            self.sample_rate_hz.get_or_insert(grid.rate_hz);
            resampled = Some(uniform);
        }
        if self.window.mounting.is_none() {
            let uniform = match resampled.take() {
                Some(uniform) => uniform,
                None => {
                    let grid = self.window.plan.map(|plan| plan.grid);
                    let grid = grid.ok_or_else(|| Error::Option("internal: no grid".into()))?;
                    to_uniform_on_grid(&self.window.raw, &options.gaps, &grid)?
                }
            };
            // A free-living day holds no protocol's quiet standing: gravity
            // comes from the strides' mid-stance instants.
            let alignment = AlignmentOptions {
                prefer_mid_stance: !whole || options.alignment.prefer_mid_stance,
                ..options.alignment.clone()
            };
            match find_mounting(&uniform.1, &alignment) {
                Ok(mounting) => {
                    self.window.mounting = Some((mounting_spec(&mounting), mounting.clone()));
                    self.mounting_found.get_or_insert(mounting);
                    resampled = Some(uniform);
                }
                Err(error) if whole => return Err(error),
                Err(error) => {
                    // No walking in this block to find the mounting with:
                    // keep what the next block's decisions may need.
                    self.mounting_error = Some(error);
                    if let (Some(plan), Some(&newest)) =
                        (self.window.plan, self.window.raw.time_s.last())
                    {
                        self.window
                            .trim_before(newest - plan.max_window as f64 / plan.grid.rate_hz);
                    }
                    return Ok(());
                }
            }
        }
        let pass = self.window.final_pass(options, params, at_end, resampled)?;
        if let Some(ankle) = pass.ankle {
            self.ankle = Some(ankle);
        }
        for stride in pass.strides {
            if !self.in_blocks() {
                self.events.push(stride.events.clone());
            }
            self.strides.push(stride.result);
        }
        if let Some(window) = &pass.window {
            for gap in &window.signals.gaps {
                if self.newest_gap_start_s.is_some_and(|s| gap.start_s <= s) {
                    continue;
                }
                self.newest_gap_start_s = Some(gap.start_s);
                self.gaps.push(*gap);
            }
        }
        if whole {
            if let Some(window) = pass.window {
                let integration = match pass.integration {
                    Some(signals) => signals,
                    None => crate::measure::integration_signals(&window.signals, options)?,
                };
                self.signals = Some(LegSignals {
                    integration,
                    event_omega_rps: window.filtered.fine_rps,
                    events: std::mem::take(&mut self.events),
                });
            }
        } else {
            // In blocks: bridged gaps are counted, unbridged ones listed.
            self.events.clear();
            let bridged = &mut self.bridged;
            self.gaps.retain(|gap| {
                if gap.bridged {
                    bridged.add(gap);
                }
                !gap.bridged
            });
        }
        Ok(())
    }

    fn finish(mut self, options: &AnalysisOptions, params: &EventParams) -> Result<LegOutcome> {
        if let Some(error) = self.rejected.take() {
            return Err(error);
        }
        // A leg never analysed is analysed whole, even when empty: its
        // error then says what is missing.
        if !self.window.raw.is_empty() || !self.in_blocks() {
            if let Err(error) = self.pass(options, params, true, true) {
                return Err(self.in_leg(error));
            }
        }
        if self.strides.is_empty() {
            let error = self.mounting_error.take().unwrap_or(Error::Analysis {
                leg: self.leg.to_string(),
                message: "no complete stride found: the recording needs at least two \
                          shank-vertical events of walking"
                    .into(),
            });
            return Err(self.in_leg(error));
        }
        let mounting = self
            .window
            .mounting
            .as_ref()
            .map(|(_, m)| m.clone())
            .or(self.mounting_found.clone())
            .ok_or_else(|| Error::Option("internal: strides without a mounting".into()))?;
        let mut stride_options = stride_options(self.leg, options);
        if let Some(ankle) = &self.ankle {
            stride_options.sensor_to_ankle_m = ankle.sensor_to_ankle_m;
            stride_options.sensor_forward_m = ankle.sensor_forward_m;
            if let (Some(reason), "fallback") = (&ankle.refused, ankle.source.as_str()) {
                self.notices.push(RecordingNotice {
                    time_s: None,
                    message: format!(
                        "the ankle was not found from the data ({reason}); the strides use \
                         the default sensor-to-ankle distance {:.2} m",
                        ankle.sensor_to_ankle_m
                    ),
                });
            }
        }
        let walk = match &self.signals {
            Some(signals) => walk_distance(
                &signals.integration,
                &signals.events,
                &self.strides,
                &stride_options,
                &StillnessParams::default(),
            )
            .map_err(|e| self.in_leg(e))?,
            None => WalkDistance {
                unavailable_reason: Some(
                    "the recording is analysed in blocks (it is longer than one block, or \
                     has several stretches): the distance from standing to standing is a \
                     walk-test quantity; see the bouts and the real-world outcomes"
                        .into(),
                ),
                ..WalkDistance::default()
            },
        };
        let summary = trial::summarize(&self.strides);
        let wear = std::mem::replace(&mut self.wear, WearDetector::new(options.wear)?);
        self.non_wear.extend(wear.finish_with_gravity());
        let non_wear = self.worn_off(self.non_wear.iter());
        let span = self.span.unwrap_or(TimeSpan {
            start_s: 0.0,
            end_s: 0.0,
        });
        let result = LegResult {
            sample_rate_hz: self.sample_rate_hz.unwrap_or_default(),
            sensor_to_ankle_m: stride_options.sensor_to_ankle_m,
            ankle: self.ankle.take(),
            model: options.model.to_string(),
            three_d_strides: options.three_d_strides,
            summary,
            mounting: mounting_report(self.mounting_found.as_ref().unwrap_or(&mounting)),
            gaps: std::mem::take(&mut self.gaps),
            bridged_gaps: self.signals.is_none().then_some(self.bridged),
            source: self.source.clone(),
            walk,
            bouts: Vec::new(),
            real_world: Default::default(),
            non_wear,
            notices: std::mem::take(&mut self.notices),
            start_time: None,
            strides: std::mem::take(&mut self.strides),
        };
        Ok(LegOutcome {
            result,
            signals: self.signals,
            span,
            absolute_clock: span.start_s >= UNIX_TIME_FROM_S,
        })
    }
}
