//! The analysis window of one leg: raw samples in, strides out with the
//! events, decisions and numbers the batch analysis of the whole recording
//! gives them, while holding only the samples a decision can still depend
//! on. The live estimator ([`crate::streaming`]) and the chunked batch
//! driver ([`crate::chunked`]) both run on it; they differ only in how
//! often they analyse the window and where the grid and the mounting come
//! from.
//!
//! A pass runs the batch steps themselves over the window — resampling on
//! the recording's grid ([`crate::resample::to_uniform_on_grid`]),
//! projection ([`Mounting::project`]), the zero-phase filters and event
//! detection ([`crate::events`], thesis 4.2.3–4.2.5), per-stride estimation
//! under the chosen error model ([`crate::stride`], [`crate::error_models`],
//! thesis chapter 5). Only the window is new, not the algorithm.
//!
//! # Why the window gives the batch numbers
//!
//! A zero-phase filter is not causal: its output near either end of a
//! signal depends on the end (MATLAB-style reflection padding, then the
//! forward and backward recursions). A window that ends before the
//! recording does, or starts after its first sample, has other end
//! transients than the whole recording. They decay geometrically with the
//! radius r of the filter's poles — a second-order Butterworth at
//! 10 Hz / 100 Hz has r = 0.643, at 2.5 Hz r = 0.895 — so after
//! M = ln(tol) / ln(r) samples they are below `tol` of the signal's size
//! ([`settling_samples`]). The detector and the estimation are handed only
//! the window's part at least M samples from both of its ends (from the
//! recording's own first sample and, at its end, its last one, no margin
//! is needed: the edges are the batch edges). With the default tolerance of
//! 1e-13 (bit-level agreement, so that event indices, which come from
//! comparisons of neighbouring samples, do not flip) the 2.5 Hz
//! segmentation filter needs M = 276 samples (2.76 s at 100 Hz) and the
//! 10 Hz filters 74 (0.74 s); values within 1e-6 alone would need 131 and
//! 38 samples.
//!
//! # When a stride is final
//!
//! The detector's decisions use statistics of the strides around a stride
//! — the swing-peak threshold from the swing peaks within 3 s, the median
//! stride time from the strides of the last 30 s and the next 3 s
//! ([`EventParams::statistics_window_s`],
//! [`EventParams::stride_time_history_s`]) — so the signal can change a
//! stride's events or decision only up to
//! [`EventParams::decision_reach_s`] past its end (11 s by default). The
//! final pass reports a stride once the window's settled part reaches that
//! far; the window reaches back as far as the statistics of the next
//! stride do. So final strides are the batch strides with the same
//! decisions, on irregular real gait too (`tests/streaming_equals_batch.rs`).
//!
//! Memory stays bounded: after a pass the window keeps raw samples from the
//! finished stride before the oldest one the median stride time of the next
//! stride can reach (30 s), less a swing threshold's reach (4 s), the
//! settling margin and half a second, and never more than everything a
//! decision can depend on (about 63 s at 100 Hz) when no stride finishes,
//! e.g. standing.

use std::collections::VecDeque;
use std::ops::RangeInclusive;

use crate::alignment::Mounting;
use crate::ankle::estimate_ankle;
use crate::error::{Error, Result};
use crate::events::{
    detect_in_filtered, DetectionSignals, EventParams, RejectReason, SignalAxis, StrideEvents,
    SWING_LOBE_REACH_S,
};
use crate::filter::EDGE_PADDING;
use crate::gap_fill::{fill_gaps_from_strides, filter_reach_samples, TEMPLATE_LOOKBACK_STRIDES};
use crate::measure::{integration_signals, measure_stride, stride_options};
use crate::pipeline::AnalysisOptions;
use crate::recording::{ImuRecording, Leg, SagittalSignals, UniformRecording};
use crate::resample::{to_uniform_on_grid, Grid};
use crate::result::AnkleReport;
use crate::result::StrideResult;
use crate::streaming::ImuSample;
use crate::stride::StrideOptions;

/// A stride a window has finished: the same result and events batch
/// reports for it — or, when `provisional`, an early report of it.
#[derive(Debug, Clone, PartialEq)]
pub struct FinishedStride {
    pub leg: Leg,
    pub result: StrideResult,
    /// Its events; indices count grid samples from the leg's first sample,
    /// as in the batch analysis of the whole recording.
    pub events: StrideEvents,
    /// Time of the newest sample of the leg when the stride came out, s:
    /// its latency is this minus `events.end_s`.
    pub available_at_s: f64,
    /// An early report, made from a window whose end the 2.5 Hz filter has
    /// not settled at, as soon as the next swing has begun (see
    /// [`crate::streaming`], "Latency"). The final report of the same stride
    /// follows later and replaces it: every provisional stride of a leg
    /// ending at or before a final stride's end is superseded by the final
    /// strides. Final strides are never provisional.
    pub provisional: bool,
}

/// Samples a zero-phase second-order Butterworth low-pass at `cutoff_hz`
/// (Hz, sampled at `sample_rate_hz`, Hz) needs from a signal's end before
/// the end's transient has decayed below `tolerance` of the signal: the
/// reflection padding ([`EDGE_PADDING`]) plus ln(tolerance) / ln(r), with r
/// the radius of the bilinear-transformed Butterworth poles.
///
/// ```
/// use shankgait::window::settling_samples;
/// assert_eq!(settling_samples(10.0, 100.0, 1e-6).unwrap(), 38);
/// assert_eq!(settling_samples(2.5, 100.0, 1e-6).unwrap(), 131);
/// ```
pub fn settling_samples(cutoff_hz: f64, sample_rate_hz: f64, tolerance: f64) -> Result<usize> {
    if !(sample_rate_hz.is_finite()
        && sample_rate_hz > 0.0
        && cutoff_hz > 0.0
        && cutoff_hz < 0.5 * sample_rate_hz)
    {
        return Err(Error::Option(format!(
            "a {cutoff_hz} Hz low-pass cannot be applied at {sample_rate_hz} Hz"
        )));
    }
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(Error::Option(format!(
            "the settling tolerance must be between 0 and 1, got {tolerance}"
        )));
    }
    // Analog Butterworth poles Ω·e^{±j3π/4} (prewarped Ω), mapped by
    // z = (1 + s) / (1 − s).
    let omega = (std::f64::consts::PI * cutoff_hz / sample_rate_hz).tan();
    let (re, im) = (
        -omega / std::f64::consts::SQRT_2,
        omega / std::f64::consts::SQRT_2,
    );
    let radius = (((1.0 + re).powi(2) + im * im) / ((1.0 - re).powi(2) + im * im)).sqrt();
    Ok(EDGE_PADDING + (tolerance.ln() / radius.ln()).ceil() as usize)
}

/// Raw samples kept before the window part the detector needs, s, so the
/// last finished stride's swing lies wholly inside the next window.
const PRE_ROLL_S: f64 = 0.5;

/// The grid and the sample counts derived from its rate.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridPlan {
    pub grid: Grid,
    /// Settling margin at each window end, samples.
    pub margin: usize,
    /// Raw samples kept before what the detector needs: the settling
    /// margin and a pre-roll, grid samples.
    pub pre_roll: usize,
    /// How far back the median stride time reaches, grid samples
    /// ([`EventParams::stride_time_history_s`]).
    pub stride_history: usize,
    /// How far before a swing its threshold's candidates (and their lobes)
    /// reach, grid samples.
    pub threshold_reach: usize,
    /// The longest stride, grid samples.
    pub max_stride: usize,
    /// Largest window kept, grid samples: everything a stride's decision
    /// can depend on, when no stride finishes for a while (standing).
    pub max_window: usize,
}

impl GridPlan {
    /// The plan of `grid` for the filters of `options` and the detector's
    /// `params`, with filter transients settled below `tolerance`.
    pub fn new(
        grid: Grid,
        options: &AnalysisOptions,
        params: &EventParams,
        tolerance: f64,
    ) -> Result<GridPlan> {
        let rate_hz = grid.rate_hz;
        let mut margin = 0;
        let cutoffs = [
            Some(params.segmentation_cutoff_hz),
            Some(params.event_cutoff_hz),
            options.filters.integration_gyro_hz,
            options.filters.integration_acc_hz,
        ];
        for cutoff in cutoffs.into_iter().flatten() {
            margin = margin.max(settling_samples(cutoff, rate_hz, tolerance)?);
        }
        let samples = |seconds: f64| (seconds * rate_hz).ceil() as usize;
        let threshold_reach_s = params.statistics_window_s + SWING_LOBE_REACH_S;
        // Back from the newest sample: the decision reach, the stride being
        // decided, the strides of the median stride time before it and the
        // one before them, and the reach of that one's swing threshold.
        let max_window_s = PRE_ROLL_S
            + params.decision_reach_s()
            + params.stride_time_history_s
            + 3.0 * params.max_stride_s
            + threshold_reach_s;
        Ok(GridPlan {
            grid,
            margin,
            pre_roll: margin + samples(PRE_ROLL_S),
            stride_history: samples(params.stride_time_history_s),
            threshold_reach: samples(threshold_reach_s),
            max_stride: samples(params.max_stride_s),
            max_window: samples(max_window_s).saturating_add(2 * margin),
        })
    }

    /// Time of grid sample `index`, s.
    pub fn time_at(&self, index: usize) -> f64 {
        self.grid.origin_s + index as f64 / self.grid.rate_hz
    }
}

/// A mounting as the text [`Mounting::parse`] reads; `{}` prints the
/// shortest decimal that reads back to the same `f64`.
pub(crate) fn mounting_spec(mounting: &Mounting) -> String {
    let [sx, sy, sz] = mounting.sagittal;
    let [ux, uy, uz] = mounting.normal;
    format!("sagittal={sx} {sy} {sz},up={ux} {uy} {uz}")
}

/// A mounting found from the data, kept with the text the batch analysis
/// is given as a manual override, both holding the same bits.
pub(crate) fn settled_mounting(found: &Mounting) -> Result<(String, Mounting)> {
    let spec = mounting_spec(found);
    let parsed = Mounting::parse(&spec)?;
    Ok((spec, parsed))
}

/// A window (or its tail) resampled, projected and filtered.
pub(crate) struct Window {
    /// Grid index of its first sample.
    pub first_index: usize,
    /// Its projected signals.
    pub signals: SagittalSignals,
    pub filtered: DetectionSignals,
    /// Index of the first settled sample: where the detector's view starts.
    pub from: usize,
}

impl Window {
    /// Grid index of the view's first sample.
    fn view_start(&self) -> usize {
        self.first_index + self.from
    }

    /// The view's time axis; `continues` leaves its end open.
    fn axis(&self, plan: &GridPlan, continues: bool) -> SignalAxis<'_> {
        SignalAxis {
            t0_s: plan.time_at(self.view_start()),
            sample_rate_hz: plan.grid.rate_hz,
            gaps: &self.signals.gaps,
            continues,
        }
    }

    /// Measures the strides `reported` of `view_events` (the detector's
    /// strides of the view, which also say where the window's gaps are
    /// refilled from), indices into it in time order.
    fn measurer<'a>(
        &'a self,
        leg: Leg,
        options: &'a AnalysisOptions,
        view_events: &'a [StrideEvents],
        reported: &[usize],
    ) -> WindowMeasurer<'a> {
        let measured = match (reported.first(), reported.last()) {
            (Some(&first), Some(&last)) => {
                self.from + view_events[first].start..=self.from + view_events[last].end
            }
            _ => RangeInclusive::new(1, 0),
        };
        WindowMeasurer {
            raw: &self.signals,
            leg,
            options,
            stride_options: stride_options(leg, options),
            ankle: None,
            integration: None,
            view_offset: self.from,
            view_events,
            measured,
        }
    }
}

/// Measures the strides the detector finds in a window's view, with the
/// window's integration signals computed on first use (most updates
/// finish no stride).
struct WindowMeasurer<'a> {
    /// The window's projected signals.
    raw: &'a SagittalSignals,
    leg: Leg,
    options: &'a AnalysisOptions,
    stride_options: StrideOptions,
    /// Where the sensor sits relative to the ankle, decided with the
    /// integration signals: from the window's strides when the options ask
    /// for it ([`crate::ankle`]).
    ankle: Option<AnkleReport>,
    integration: Option<SagittalSignals>,
    /// Window index of the view's first sample.
    view_offset: usize,
    /// The detector's strides of the view, indices from its start.
    view_events: &'a [StrideEvents],
    /// Window indices of the samples of the strides to be measured (empty
    /// when none is).
    measured: RangeInclusive<usize>,
}

impl WindowMeasurer<'_> {
    /// `events` of the view with window indices.
    fn in_window(&self, events: &StrideEvents) -> StrideEvents {
        StrideEvents {
            start: events.start + self.view_offset,
            end: events.end + self.view_offset,
            ..events.clone()
        }
    }

    /// The sensor's position relative to the ankle for the window's
    /// strides: always fitted to their foot-flat samples and reported
    /// ([`crate::ankle`]); used for the strides only when the options ask
    /// for it and the fit is determined, else the options' distance.
    fn find_ankle(&self, integration: &SagittalSignals, strides: &[StrideEvents]) -> AnkleReport {
        let given = *self.options.sensor_to_ankle_m.get(self.leg);
        let wanted = *self.options.ankle_from_data.get(self.leg);
        let (fit, refused) = match estimate_ankle(integration, strides, self.leg) {
            Ok(fit) => (Some(fit), None),
            Err(reason) => (None, Some(reason)),
        };
        match fit {
            Some(fit) if wanted => AnkleReport {
                source: "data".into(),
                sensor_to_ankle_m: fit.sensor_to_ankle_m,
                sensor_forward_m: fit.sensor_forward_m,
                fit: Some(fit),
                refused: None,
            },
            _ => AnkleReport {
                source: if wanted { "fallback" } else { "options" }.into(),
                sensor_to_ankle_m: given,
                sensor_forward_m: 0.0,
                fit,
                refused,
            },
        }
    }

    /// The result of a stride whose indices count from the view's start.
    fn measure(&mut self, view_events: &StrideEvents) -> Result<StrideResult> {
        let integration = match self.integration.take() {
            Some(signals) => signals,
            None => {
                // Bridged gaps inside strides take the leg's own stride
                // shape, from the strides the view holds ([`crate::gap_fill`]).
                let strides: Vec<StrideEvents> =
                    self.view_events.iter().map(|e| self.in_window(e)).collect();
                let filled =
                    fill_gaps_from_strides(self.raw, &strides, self.measured.clone(), self.options);
                let integration = integration_signals(&filled, self.options)?;
                // The fit takes the signals before the integration
                // low-pass: at 10 Hz it spreads the heel-strike impact into
                // the foot flat and rounds off ω̇ (error-free simulated walks
                // at 1.6 m/s: L 1.3 cm short filtered, 1 mm unfiltered).
                let ankle = self.find_ankle(&filled, &strides);
                self.stride_options.sensor_to_ankle_m = ankle.sensor_to_ankle_m;
                self.stride_options.sensor_forward_m = ankle.sensor_forward_m;
                self.ankle = Some(ankle);
                integration
            }
        };
        let window_events = self.in_window(view_events);
        let result = measure_stride(
            &window_events,
            &integration,
            &self.stride_options,
            &self.options.activity,
        );
        self.integration = Some(integration);
        Ok(result)
    }
}

/// What a final pass found, with the window it analysed for callers that
/// keep more than the strides (the chunked driver's gaps and plots).
pub(crate) struct FinalPass {
    pub strides: Vec<FinishedStride>,
    /// The analysed window; `None` while too short to analyse.
    pub window: Option<Window>,
    /// Its integration signals, when a stride needed them.
    pub integration: Option<SagittalSignals>,
    /// The ankle the strides were measured with, when there were any.
    pub ankle: Option<AnkleReport>,
}

/// The rolling window of one leg.
#[derive(Debug, Clone)]
pub(crate) struct LegWindow {
    pub leg: Leg,
    /// The window's raw samples.
    pub raw: ImuRecording,
    /// Time of the leg's first sample, s: grid sample 0.
    pub origin_s: Option<f64>,
    /// Rate fixed for the recording, with the margins it implies.
    pub plan: Option<GridPlan>,
    /// The mounting as text (what batch is given) and parsed.
    pub mounting: Option<(String, Mounting)>,
    /// Grid indices (start, end) of the finished strides a later stride's
    /// decision can still depend on, in time order (the last is the newest).
    finished: VecDeque<(usize, usize)>,
    /// Grid index of the end of the last provisional stride reported.
    provisional_end: Option<usize>,
    /// Strides finished so far.
    pub stride_count: usize,
    /// Newest sample time at the last window update, s.
    pub updated_at_s: f64,
    /// The most raw samples held at once.
    pub most_buffered: usize,
}

impl LegWindow {
    pub fn new(leg: Leg, mounting: Option<(String, Mounting)>) -> LegWindow {
        LegWindow {
            leg,
            raw: ImuRecording::default(),
            origin_s: None,
            plan: None,
            mounting,
            finished: VecDeque::new(),
            provisional_end: None,
            stride_count: 0,
            updated_at_s: f64::NEG_INFINITY,
            most_buffered: 0,
        }
    }

    /// An error about this leg, `context` saying where it was analysed
    /// ("live").
    pub fn error(&self, context: &str, message: &str) -> Error {
        Error::Analysis {
            leg: format!("{} leg ({context})", self.leg),
            message: message.to_string(),
        }
    }

    /// Appends samples after checking all of them: finite, and each after
    /// the previous one. Errors, adding none, otherwise.
    pub fn append(&mut self, samples: &[ImuSample], context: &str) -> Result<()> {
        let mut previous_s = self.raw.time_s.last().copied();
        for (i, sample) in samples.iter().enumerate() {
            let finite = sample.time_s.is_finite()
                && sample
                    .acc_mps2
                    .iter()
                    .chain(&sample.gyr_dps)
                    .all(|v| v.is_finite());
            if !finite {
                return Err(self.error(
                    context,
                    &format!(
                        "sample {i} of the chunk (t = {} s) holds a NaN or infinite value",
                        sample.time_s
                    ),
                ));
            }
            if previous_s.is_some_and(|p| sample.time_s <= p) {
                return Err(self.error(
                    context,
                    &format!(
                        "sample {i} of the chunk at {} s does not come after {} s; \
                         samples must arrive in time order",
                        sample.time_s,
                        previous_s.unwrap_or_default()
                    ),
                ));
            }
            previous_s = Some(sample.time_s);
        }
        for sample in samples {
            self.raw
                .push(sample.time_s, sample.acc_mps2, sample.gyr_dps);
        }
        self.note_appended();
        Ok(())
    }

    /// Appends samples already checked (finite, increasing and after the
    /// window's last one: the file readers guarantee it).
    pub fn append_checked(&mut self, samples: &ImuRecording) {
        self.raw.time_s.extend_from_slice(&samples.time_s);
        self.raw.acc_mps2.extend_from_slice(&samples.acc_mps2);
        self.raw.gyr_dps.extend_from_slice(&samples.gyr_dps);
        self.note_appended();
    }

    fn note_appended(&mut self) {
        if self.origin_s.is_none() {
            self.origin_s = self.raw.time_s.first().copied();
        }
        self.most_buffered = self.most_buffered.max(self.raw.len());
    }

    /// Seconds of samples since the leg's first.
    pub fn elapsed_s(&self) -> f64 {
        match (self.origin_s, self.raw.time_s.last()) {
            (Some(origin), Some(last)) => last - origin,
            _ => 0.0,
        }
    }

    /// The raw samples from `from_s` on (with the one just before it, so
    /// that the grid instants from `from_s` on keep both neighbours);
    /// borrowed when that is all of them.
    pub fn raw_from(&self, from_s: f64) -> std::borrow::Cow<'_, ImuRecording> {
        let keep = self
            .raw
            .time_s
            .partition_point(|&t| t < from_s)
            .saturating_sub(1);
        if keep == 0 {
            std::borrow::Cow::Borrowed(&self.raw)
        } else {
            std::borrow::Cow::Owned(ImuRecording {
                time_s: self.raw.time_s[keep..].to_vec(),
                acc_mps2: self.raw.acc_mps2[keep..].to_vec(),
                gyr_dps: self.raw.gyr_dps[keep..].to_vec(),
            })
        }
    }

    /// Resamples and projects the raw samples from `from_s` on and filters
    /// them for detection; `None` while too short to filter.
    /// `resampled` is the window's raw samples from `from_s` on already on
    /// the grid (grid index of the first, samples), when the caller has it.
    fn prepare(
        &self,
        plan: &GridPlan,
        options: &AnalysisOptions,
        params: &EventParams,
        from_s: f64,
        resampled: Option<(usize, UniformRecording)>,
    ) -> Result<Option<Window>> {
        let Some((_, mounting)) = self.mounting.as_ref() else {
            return Ok(None);
        };
        let (first_index, uniform) = match resampled {
            Some(resampled) => resampled,
            None => {
                let samples = self.raw_from(from_s);
                if samples.len() < 2 {
                    return Ok(None);
                }
                to_uniform_on_grid(&samples, &options.gaps, &plan.grid)?
            }
        };
        let signals = mounting.project_channels(&uniform, options.three_d_strides);
        drop(uniform);
        let n = signals.len();
        if n <= EDGE_PADDING {
            return Ok(None);
        }
        let filtered = DetectionSignals::new(&signals.omega_rps, signals.sample_rate_hz, params)?;
        // The settled start: the margin in unless it is the recording's own.
        let from = if first_index == 0 { 0 } else { plan.margin };
        Ok(Some(Window {
            first_index,
            signals,
            filtered,
            from,
        }))
    }

    /// The strides of the whole window whose events and decision can no
    /// longer change ([`EventParams::decision_reach_s`]) and are not out
    /// yet; `at_end` means the window ends at the recording's end.
    /// `resampled` is the whole window already on the grid, when the caller
    /// has it (it resampled the window to find the mounting).
    pub fn final_pass(
        &mut self,
        options: &AnalysisOptions,
        params: &EventParams,
        at_end: bool,
        resampled: Option<(usize, UniformRecording)>,
    ) -> Result<FinalPass> {
        let nothing = FinalPass {
            strides: Vec::new(),
            window: None,
            integration: None,
            ankle: None,
        };
        let Some(plan) = self.plan else {
            return Ok(nothing);
        };
        let window_start_s = self.raw.time_s.first().copied().unwrap_or_default();
        let Some(window) = self.prepare(&plan, options, params, window_start_s, resampled)? else {
            return Ok(nothing);
        };
        let n = window.signals.len();
        let to = if at_end {
            n
        } else {
            n.saturating_sub(plan.margin)
        };
        if to < window.from + 3 {
            return Ok(FinalPass {
                window: Some(window),
                ..nothing
            });
        }
        let axis = window.axis(&plan, false);
        let view_end_s = axis.t0_s + (to - window.from - 1) as f64 / plan.grid.rate_hz;
        let events = detect_in_filtered(
            &axis,
            &window.filtered.coarse_rps[window.from..to],
            &window.filtered.fine_rps[window.from..to],
            params,
        )?;
        let reach_s = params.decision_reach_s();
        // The latest signal time a reported stride's decision can depend on.
        let decided_by_s = |i: usize| -> f64 {
            let stride = &events[i];
            match stride.rejection {
                Some(RejectReason::GaitTermination) => {
                    stride.start_s + params.max_stride_s + reach_s
                }
                // Its length is the median stride time at the bout's
                // first complete stride, which follows it.
                Some(RejectReason::GaitInitiation) => events
                    .get(i + 1)
                    .map_or(f64::INFINITY, |next| next.end_s + reach_s),
                _ => stride.end_s + reach_s,
            }
        };
        // The strides to report: new ones, as far as they are decided.
        let view_start = window.view_start();
        let mut finished_end = self.finished.back().map(|&(_, end)| end);
        let mut reported = Vec::new();
        for (i, view_events) in events.iter().enumerate() {
            let (start, end) = (view_start + view_events.start, view_start + view_events.end);
            let termination = view_events.rejection == Some(RejectReason::GaitTermination);
            let is_new = match finished_end {
                None => true,
                Some(finished_end) if termination => start >= finished_end,
                Some(finished_end) => end > finished_end,
            };
            if !is_new {
                continue;
            }
            if !at_end && view_end_s < decided_by_s(i) {
                break;
            }
            reported.push(i);
            finished_end = Some(end);
        }
        let mut measurer = window.measurer(self.leg, options, &events, &reported);
        let newest_s = self.updated_at_s;
        let mut out = Vec::new();
        for &i in &reported {
            let view_events = &events[i];
            let (start, end) = (view_start + view_events.start, view_start + view_events.end);
            out.push(FinishedStride {
                leg: self.leg,
                result: measurer.measure(view_events)?,
                events: StrideEvents {
                    start,
                    end,
                    ..view_events.clone()
                },
                available_at_s: newest_s,
                provisional: false,
            });
            self.finished.push_back((start, end));
            self.stride_count += 1;
        }
        let integration = measurer.integration;
        let ankle = measurer.ankle;
        self.trim(&plan, window.first_index + n - 1);
        Ok(FinalPass {
            strides: out,
            integration,
            ankle,
            window: Some(window),
        })
    }

    /// The strides not reported yet that the open-ended tail of the window
    /// closes, as provisional reports.
    pub fn provisional_pass(
        &mut self,
        options: &AnalysisOptions,
        params: &EventParams,
    ) -> Result<Vec<FinishedStride>> {
        let (Some(plan), Some(newest_s)) = (self.plan, self.raw.time_s.last().copied()) else {
            return Ok(Vec::new());
        };
        let reported_until = self.reported_until();
        let rate = plan.grid.rate_hz;
        // A stride closing now needs its own swing and the one before it
        // (for its first SV event), with their thresholds' reach.
        let reach = plan.pre_roll.saturating_add(plan.threshold_reach);
        let window_start_s = |reach: usize| {
            let from_reported = reported_until.map_or(f64::NEG_INFINITY, |end| {
                plan.time_at(end.saturating_sub(plan.max_stride.saturating_add(reach)))
            });
            let from_newest = newest_s - (3.0 * plan.max_stride as f64 + reach as f64) / rate;
            from_reported.max(from_newest)
        };
        let tail = |from_s: f64| -> Result<Option<(Window, Vec<StrideEvents>)>> {
            let Some(window) = self.prepare(&plan, options, params, from_s, None)? else {
                return Ok(None);
            };
            if window.signals.len() < window.from + 3 {
                return Ok(None);
            }
            let early = detect_in_filtered(
                &window.axis(&plan, true),
                &window.filtered.coarse_rps[window.from..],
                &window.filtered.fine_rps[window.from..],
                params,
            )?;
            Ok(Some((window, early)))
        };
        let Some((mut window, mut early)) = tail(window_start_s(reach))? else {
            return Ok(Vec::new());
        };
        // A bridged gap in a stride to report, or in the stride before it
        // within the integration low-pass' reach, is refilled from the
        // leg's earlier strides (gap_fill): then the window reaches back to
        // them too. Otherwise it stays as short as the detector needs.
        let fill_reach_s = filter_reach_samples(options, rate) as f64 / rate;
        let to_report = |stride: &StrideEvents, view_start: usize| {
            let segment = matches!(
                stride.rejection,
                Some(RejectReason::GaitInitiation | RejectReason::GaitTermination)
            );
            !segment && reported_until.is_none_or(|until| view_start + stride.end > until)
        };
        let gap_to_fill = early
            .iter()
            .filter(|stride| to_report(stride, window.view_start()))
            .any(|stride| {
                let (from_s, to_s) = (stride.start_s - fill_reach_s, stride.end_s + fill_reach_s);
                let gaps = &window.signals.gaps;
                gaps.iter()
                    .any(|gap| gap.bridged && gap.end_s > from_s && gap.start_s < to_s)
            });
        if options.gaps.stride_shape && gap_to_fill {
            let templates = TEMPLATE_LOOKBACK_STRIDES.saturating_mul(plan.max_stride);
            if let Some(wider) = tail(window_start_s(reach.saturating_add(templates)))? {
                (window, early) = wider;
            }
        }
        let view_start = window.view_start();
        let reported: Vec<usize> = (0..early.len())
            .filter(|&i| to_report(&early[i], view_start))
            .collect();
        let mut measurer = window.measurer(self.leg, options, &early, &reported);
        let mut out = Vec::new();
        for &i in &reported {
            let view_events = &early[i];
            let (start, end) = (view_start + view_events.start, view_start + view_events.end);
            out.push(FinishedStride {
                leg: self.leg,
                result: measurer.measure(view_events)?,
                events: StrideEvents {
                    start,
                    end,
                    ..view_events.clone()
                },
                available_at_s: newest_s,
                provisional: true,
            });
            self.provisional_end = Some(end);
        }
        Ok(out)
    }

    /// Grid index of the end of the newest stride reported, final or
    /// provisional.
    fn reported_until(&self) -> Option<usize> {
        self.finished
            .back()
            .map(|&(_, end)| end)
            .max(self.provisional_end)
    }

    /// Drops what no later decision needs: raw samples from before the
    /// finished stride preceding the oldest one within the median stride
    /// time's reach of the newest (less its swing threshold's reach and
    /// the pre-roll), and never more than [`GridPlan::max_window`] before
    /// `newest_index`.
    fn trim(&mut self, plan: &GridPlan, newest_index: usize) {
        let last_end = self.finished.back().map(|&(_, end)| end);
        let reach_start = last_end.map(|last_end| {
            let needed = self
                .finished
                .iter()
                .position(|&(_, end)| end.saturating_add(plan.stride_history) >= last_end)
                .unwrap_or(0);
            let kept = needed.saturating_sub(1);
            self.finished.drain(..kept);
            self.finished[0].0
        });
        let keep_from = reach_start
            .map_or(0, |start| {
                start.saturating_sub(plan.threshold_reach.saturating_add(plan.pre_roll))
            })
            .max(newest_index.saturating_sub(plan.max_window));
        self.trim_before(plan.time_at(keep_from));
    }

    /// Drops raw samples before `time_s`, keeping the one just before it so
    /// that the grid instants from `time_s` on keep both neighbours.
    pub fn trim_before(&mut self, time_s: f64) {
        let keep = self
            .raw
            .time_s
            .partition_point(|&t| t < time_s)
            .saturating_sub(1);
        if keep > 0 {
            self.raw.time_s.drain(..keep);
            self.raw.acc_mps2.drain(..keep);
            self.raw.gyr_dps.drain(..keep);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::ZeroPhaseLowPass;
    use rand::{Rng, SeedableRng};

    fn noise(n: usize) -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
    }

    #[test]
    fn settling_margins_bound_the_filters_end_transients() {
        // A window of a signal, filtered on its own, against the whole
        // signal filtered: beyond the margin from either window end they
        // agree to the tolerance (relative to the signal's size, 1).
        let x = noise(3000);
        for cutoff_hz in [2.5, 10.0] {
            let filter = ZeroPhaseLowPass::new(cutoff_hz, 100.0).unwrap();
            let whole = filter.apply(&x).unwrap();
            let window = filter.apply(&x[1000..2000]).unwrap();
            for tolerance in [1e-6, 1e-13] {
                let margin = settling_samples(cutoff_hz, 100.0, tolerance).unwrap();
                let worst = (margin..1000 - margin)
                    .map(|k| (window[k] - whole[1000 + k]).abs())
                    .fold(0.0, f64::max);
                assert!(worst < tolerance, "{cutoff_hz} Hz, {tolerance}: {worst}");
                // And the margin is not far larger than needed.
                let inside = margin / 2;
                let near_edge = (window[inside] - whole[1000 + inside]).abs();
                assert!(near_edge > tolerance * 1e-3, "{cutoff_hz} Hz: {near_edge}");
            }
        }
        assert_eq!(settling_samples(2.5, 100.0, 1e-13).unwrap(), 276);
        assert_eq!(settling_samples(10.0, 100.0, 1e-13).unwrap(), 74);
        assert!(settling_samples(60.0, 100.0, 1e-6).is_err());
        assert!(settling_samples(10.0, 100.0, 0.0).is_err());
    }
}
