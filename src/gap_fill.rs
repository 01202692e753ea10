//! Short data gaps inside a stride refilled with the gait's own shape.
//!
//! The resampler bridges a gap of up to [`crate::resample::DEFAULT_MAX_BRIDGE_S`]
//! with a line (thesis §3.2.5, Appendix B). Through a swing peak, a toe-off
//! trough or a heel-strike impact the line cuts off area, and the
//! per-stride integration turns lost area into a velocity (or angle) step
//! that the sensor-error model then spreads over the stride. Measured on
//! the real MovingReality treadmill trials with samples dropped as a
//! Bluetooth link loses them (`tests/gap_accuracy.rs`, `docs/accuracy.md`
//! "Strides with data gaps"), against the same strides without drops: a
//! single lost sample moved a stride's speed by 1.13 % RMS, a run of 2 by
//! 2.24 %, of 3 by 3.99 %, of 4–5 by 5.18 %. Real heel-strike impacts last
//! a sample or two, so a line across one loses most of its area.
//!
//! Here each bridged gap whose middle lies inside a stride (shank vertical
//! to shank vertical; not gait initiation or termination) is refilled from
//! the same leg's [`TEMPLATE_STRIDES`] previous strides of the bout:
//!
//! 1. **Phase**: the gap's samples are mapped to the same phase of each
//!    earlier stride, piecewise linearly between the strides' events
//!    (start, toe off, heel strike, end), so the swing and the impact of
//!    the earlier stride line up with this one's.
//! 2. **Registration**: the mapping is then shifted by the sub-sample
//!    offset (within ±[`REGISTRATION_REACH_S`]) that best matches the
//!    earlier stride's samples to the recorded samples of this stride on
//!    both sides of the gap ([`CONTEXT_S`] each), because the events that
//!    set the phase scatter by some tens of milliseconds from stride to
//!    stride — more than a heel-strike impact lasts.
//! 3. **Shape**: the median of the earlier strides at each mapped instant
//!    (robust to one odd stride), offset by a line so that the fill meets
//!    the recorded samples on both sides of the gap.
//!
//! A template stride must be contiguous with this one in the bout, last
//! within the detector's [`crate::events::EventParams::max_median_deviation`] of its
//! duration, have the same events found, and hold recorded (not
//! interpolated) samples where the gap maps to. Without any, the gap keeps
//! its line. The fill is done on the projected sagittal signals (ω, a_t,
//! a_n), before the integration low-pass; the projection is linear per
//! sample, so for them this is the same as filling the sensor axes. The
//! off-plane rates, which only turn the heading ([`crate::activity`]), and
//! event detection keep the resampler's line (the fill needs the events).
//!
//! It runs where every analysis measures its strides, the window's
//! measurer ([`crate::window`]), for batch, chunked and live alike. Only
//! earlier strides are used, and only the few before the stride: the final
//! pass's window reaches back the detector's 30 s stride-time history, and
//! the live estimator's early (provisional) pass reaches back
//! [`TEMPLATE_LOOKBACK_STRIDES`] of the longest strides whenever a stride
//! it reports holds a gap, so both fill as batch does. Gaps within the
//! integration low-pass' reach of a stride's start keep the line, so the
//! stride before never waits for this one; gaps beyond that reach of the
//! strides being measured are not refilled at all (they cannot move them).
//! A recording without gaps is returned as it is (borrowed), bit for bit.
//!
//! Measured effect on the same real trials, RMS change of a stride's speed
//! (line → stride shape): 1 sample 1.13 → 1.09 %, 2 samples 2.24 → 1.99 %,
//! 3 samples 3.99 → 2.61 %, 4–5 samples 5.18 → 4.04 %. What a lost impact
//! carried is not in the neighbouring samples or strides, so some loss
//! remains. On the simulator, whose signals are smooth, gaps cost little
//! either way (strides with more than 2 samples lost 1.07 → 1.05 % speed
//! %RMSE against truth; `docs/accuracy.md`).

use std::borrow::Cow;
use std::ops::RangeInclusive;

use crate::events::{RejectReason, StrideEvents};
use crate::pipeline::AnalysisOptions;
use crate::recording::SagittalSignals;
use crate::window::settling_samples;

/// How many earlier strides of the same leg a gap's shape comes from, at
/// most: the median of three is robust to one odd stride and reaches back
/// only about three strides, so a change of pace is followed within them.
pub const TEMPLATE_STRIDES: usize = 3;

/// How many strides back template strides are sought (some are skipped for
/// their own gaps): twice [`TEMPLATE_STRIDES`], 8–24 s at 1.3–4 s strides,
/// inside the 30 s the streaming window keeps before a stride
/// ([`crate::events::EventParams::stride_time_history_s`]).
pub const TEMPLATE_LOOKBACK_STRIDES: usize = 2 * TEMPLATE_STRIDES;

/// How far the event-based phase of a template stride is shifted to match
/// the recorded samples around the gap, at most, s: the stride-to-stride
/// scatter of the ω events that set the phase (±20 ms: IQR 24–43 ms
/// against pressure insoles, `docs/accuracy.md` §3), doubled.
pub const REGISTRATION_REACH_S: f64 = 0.04;

/// The recorded samples matched on each side of a gap, s: the resolution of
/// the 10 Hz integration low-pass, 1 / (2 · 10 Hz).
pub const CONTEXT_S: f64 = 0.05;

/// Registration steps per sample: a quarter-sample resolution keeps the
/// matched shift within 1.25 ms at 200 Hz and 5 ms at 50 Hz.
const REGISTRATION_STEPS_PER_SAMPLE: f64 = 4.0;

/// A grid instant within this fraction of a sample period of a recorded
/// sample is that sample (the resampler's own slack).
const ON_SAMPLE_TOLERANCE: f64 = 1e-6;

/// The grid samples `first..=last` that a bridged gap left without a
/// recorded sample (the resampler drew them on a line across it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct GapSamples {
    first: usize,
    last: usize,
}

/// The interpolated grid samples of every bridged gap of `signals` with a
/// grid sample on either side.
fn gap_samples(signals: &SagittalSignals) -> Vec<GapSamples> {
    let fs = signals.sample_rate_hz;
    let n = signals.len() as f64;
    signals
        .gaps
        .iter()
        .filter(|gap| gap.bridged)
        .filter_map(|gap| {
            let first = ((gap.start_s - signals.t0_s) * fs + ON_SAMPLE_TOLERANCE).floor() + 1.0;
            let last = ((gap.end_s - signals.t0_s) * fs - ON_SAMPLE_TOLERANCE).ceil() - 1.0;
            (first >= 1.0 && first <= last && last + 1.0 < n).then_some(GapSamples {
                first: first as usize,
                last: last as usize,
            })
        })
        .collect()
}

/// A stride's alignment knots as fractional sample indices: start, toe
/// off, heel strike (when both are found, in order) and end.
fn knots(stride: &StrideEvents, signals: &SagittalSignals) -> Vec<f64> {
    let index = |t: f64| (t - signals.t0_s) * signals.sample_rate_hz;
    let (start, end) = (stride.start as f64, stride.end as f64);
    let mut knots = vec![start];
    if let (Some(to), Some(hs)) = (stride.toe_off_s, stride.heel_strike_s) {
        let (to, hs) = (index(to), index(hs));
        if start < to && to < hs && hs < end {
            knots.extend([to, hs]);
        }
    }
    knots.push(end);
    knots
}

/// Index `x` of the stride with knots `from` mapped to the same phase of
/// the stride with knots `to` (same length): piecewise linear, the outer
/// pieces extended beyond the ends.
fn map_phase(x: f64, from: &[f64], to: &[f64]) -> f64 {
    let last_piece = from.len() - 2;
    let piece = (0..last_piece)
        .find(|&p| x < from[p + 1])
        .unwrap_or(last_piece);
    let fraction = (x - from[piece]) / (from[piece + 1] - from[piece]);
    to[piece] + fraction * (to[piece + 1] - to[piece])
}

/// `signal` at fractional index `x` (linear between samples); `x` must lie
/// in `0..=len − 1`.
fn value_at(signal: &[f64], x: f64) -> f64 {
    // The cast truncates, which is the floor for x ≥ 0, without a call
    // to libm's floor (no rounding instruction in baseline x86-64).
    let k = x as usize;
    let w = x - k as f64;
    if w == 0.0 {
        signal[k]
    } else {
        (1.0 - w) * signal[k] + w * signal[k + 1]
    }
}

/// Whether the segment is a stride (not gait initiation or termination).
fn is_stride(segment: &StrideEvents) -> bool {
    !matches!(
        segment.rejection,
        Some(RejectReason::GaitInitiation | RejectReason::GaitTermination)
    )
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let half = values.len() / 2;
    if values.len() % 2 == 1 {
        values[half]
    } else {
        0.5 * (values[half - 1] + values[half])
    }
}

/// Samples after a change to a signal before the integration low-pass has
/// let it decay below 1e-6 of its size, at `sample_rate_hz`: the widest of
/// the two integration filters (0 when neither filters; the filter's own
/// edge rule when it cannot be applied, so no gap is refilled).
pub(crate) fn filter_reach_samples(options: &AnalysisOptions, sample_rate_hz: f64) -> usize {
    let filters = &options.filters;
    [filters.integration_gyro_hz, filters.integration_acc_hz]
        .into_iter()
        .flatten()
        .map(|cutoff| {
            settling_samples(cutoff, sample_rate_hz, FILTER_REACH_TOLERANCE).unwrap_or(usize::MAX)
        })
        .max()
        .unwrap_or(0)
}

/// What "decayed" means for [`filter_reach_samples`]: the agreement the
/// live estimator promises for early (provisional) strides.
const FILTER_REACH_TOLERANCE: f64 = 1e-6;

/// The three channels of `signals`, in a fixed order.
fn channels(signals: &SagittalSignals) -> [&[f64]; 3] {
    [&signals.omega_rps, &signals.acc_t_mps2, &signals.acc_n_mps2]
}

/// `signals` with every bridged gap whose middle lies inside a stride of
/// `strides` (the detector's output for these signals, indices into them)
/// refilled with the shape of the leg's earlier strides (see the module
/// documentation); borrowed unchanged when no gap is refilled, so a
/// recording without gaps costs nothing and keeps its exact samples.
/// Only gaps within the integration low-pass' reach of the samples
/// `measured` (the strides whose numbers are taken from the result) are
/// refilled: a fill farther away moves nothing there beyond 1e-6 of the
/// signal. Nothing is refilled unless `options.gaps` asks for it
/// ([`crate::resample::GapPolicy::stride_shape`]); `options.events` say
/// what counts as a stride of the same kind, `options.filters` how far a
/// fill reaches through the integration low-pass.
pub fn fill_gaps_from_strides<'a>(
    signals: &'a SagittalSignals,
    strides: &[StrideEvents],
    measured: RangeInclusive<usize>,
    options: &AnalysisOptions,
) -> Cow<'a, SagittalSignals> {
    if !options.gaps.stride_shape || measured.is_empty() {
        return Cow::Borrowed(signals);
    }
    let lead = filter_reach_samples(options, signals.sample_rate_hz);
    let reaches_measured = |gap: &GapSamples| {
        gap.last.saturating_add(lead) >= *measured.start()
            && gap.first <= measured.end().saturating_add(lead)
    };
    let gaps = gap_samples(signals);
    if !gaps.iter().any(reaches_measured) {
        return Cow::Borrowed(signals);
    }
    let mut interpolated = vec![false; signals.len()];
    for gap in &gaps {
        interpolated[gap.first..=gap.last].fill(true);
    }
    let mut filled: Option<SagittalSignals> = None;
    for gap in gaps.iter().filter(|gap| reaches_measured(gap)) {
        let Some(maps) = template_maps(signals, strides, options, lead, &interpolated, gap) else {
            continue;
        };
        let out = filled.get_or_insert_with(|| signals.clone());
        let targets = [&mut out.omega_rps, &mut out.acc_t_mps2, &mut out.acc_n_mps2];
        for (source, target) in channels(signals).into_iter().zip(targets) {
            fill_one(source, target, gap, &maps);
        }
    }
    match filled {
        Some(signals) => Cow::Owned(signals),
        None => Cow::Borrowed(signals),
    }
}

/// Refills `target` over `gap` with the median of `source` at the mapped
/// instants `maps` (one list per template stride, for the gap's samples
/// with an anchor on either side), offset by the line that makes it meet
/// the anchors.
fn fill_one(source: &[f64], target: &mut [f64], gap: &GapSamples, maps: &[Vec<f64>]) {
    let (before, after) = (gap.first - 1, gap.last + 1);
    let span = after - before;
    let mut values = Vec::with_capacity(maps.len());
    let mut shape_at = |i: usize| {
        values.clear();
        values.extend(maps.iter().map(|map| value_at(source, map[i])));
        median(&mut values)
    };
    let offset_before = source[before] - shape_at(0);
    let offset_after = source[after] - shape_at(span);
    for (i, value) in (1..).zip(&mut target[gap.first..=gap.last]) {
        let w = i as f64 / span as f64;
        *value = shape_at(i) + (1.0 - w) * offset_before + w * offset_after;
    }
}

/// For each template stride of the gap's stride, the mapped (fractional)
/// indices of the gap's samples with one anchor on either side; `None`
/// when the gap lies in no stride or no earlier stride qualifies.
fn template_maps(
    signals: &SagittalSignals,
    strides: &[StrideEvents],
    options: &AnalysisOptions,
    lead: usize,
    interpolated: &[bool],
    gap: &GapSamples,
) -> Option<Vec<Vec<f64>>> {
    let params = &options.events;
    let n = signals.len();
    let (before, after) = (gap.first - 1, gap.last + 1);
    let middle = 0.5 * (gap.first + gap.last) as f64;
    let owner = strides
        .iter()
        .position(|s| is_stride(s) && s.start as f64 <= middle && middle <= s.end as f64)?;
    let stride = &strides[owner];
    // Near its start a fill would reach, through the low-pass, into the
    // stride before, whose numbers must not wait for this one to close.
    if gap.first < stride.start.saturating_add(lead) {
        return None;
    }
    let own_knots = knots(stride, signals);
    let own_samples = (stride.end - stride.start) as f64;
    let context = RegistrationContext::new(signals, interpolated, stride, gap);
    let mut maps = Vec::new();
    for j in (owner.saturating_sub(TEMPLATE_LOOKBACK_STRIDES)..owner).rev() {
        let (earlier, later) = (&strides[j], &strides[j + 1]);
        // The bout's strides share their shank-vertical events.
        if !is_stride(earlier) || earlier.end != later.start {
            break;
        }
        let samples = (earlier.end - earlier.start) as f64;
        if (samples - own_samples).abs() > params.max_median_deviation * own_samples {
            continue;
        }
        let their_knots = knots(earlier, signals);
        if their_knots.len() != own_knots.len() {
            continue;
        }
        let map = |k: f64| map_phase(k, &own_knots, &their_knots);
        let Some(shift) = context.best_shift(|k| map(k as f64)) else {
            continue;
        };
        let mapped: Vec<f64> = (before..=after).map(|k| map(k as f64) + shift).collect();
        let (from, to) = (mapped[0], mapped[after - before]);
        let recorded = from >= 0.0
            && (to.ceil() as usize) < n
            && !interpolated[from.floor() as usize..=to.ceil() as usize].contains(&true);
        if recorded {
            maps.push(mapped);
            if maps.len() == TEMPLATE_STRIDES {
                break;
            }
        }
    }
    (!maps.is_empty()).then_some(maps)
}

/// The recorded samples on both sides of a gap that a template stride is
/// registered on, with each channel's weight.
struct RegistrationContext<'a> {
    signals: &'a SagittalSignals,
    /// Recorded grid samples within [`CONTEXT_S`] before and after the gap.
    points: Vec<usize>,
    /// 1 / variance of each channel over the stride, so that ω (rad/s) and
    /// the accelerations (m/s²) count alike.
    weights: [f64; 3],
    /// The largest shift tried, in registration steps.
    steps: i64,
}

impl<'a> RegistrationContext<'a> {
    fn new(
        signals: &'a SagittalSignals,
        interpolated: &[bool],
        stride: &StrideEvents,
        gap: &GapSamples,
    ) -> Self {
        let fs = signals.sample_rate_hz;
        let context = ((CONTEXT_S * fs).round() as usize).max(1);
        let (before, after) = (gap.first - 1, gap.last + 1);
        let last = signals.len() - 1;
        let points = (before.saturating_sub(context - 1)..=before)
            .chain(after..=(after + context - 1).min(last))
            .filter(|&k| !interpolated[k])
            .collect();
        let weights = channels(signals).map(|channel| {
            let values = &channel[stride.start..=stride.end];
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let variance =
                values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
            if variance > 0.0 {
                1.0 / variance
            } else {
                0.0
            }
        });
        RegistrationContext {
            signals,
            points,
            weights,
            steps: (REGISTRATION_REACH_S * fs * REGISTRATION_STEPS_PER_SAMPLE).round() as i64,
        }
    }

    /// The shift (samples) of the template instants `map(k)` that best
    /// matches the template to the recorded context: least squares over
    /// the channels, each up to a constant offset (the fill is offset to
    /// meet the anchors anyway). The smallest such shift on a tie; `None`
    /// when no shift keeps the template inside the signals.
    fn best_shift(&self, map: impl Fn(usize) -> f64) -> Option<f64> {
        let n = self.signals.len();
        let mapped: Vec<f64> = self.points.iter().map(|&k| map(k)).collect();
        let mut best: Option<(f64, f64)> = None;
        let mut residuals = Vec::with_capacity(self.points.len());
        // Nearest shifts first, so a tie keeps the event-based phase.
        let order = std::iter::once(0).chain((1..=self.steps).flat_map(|s| [-s, s]));
        for step in order {
            let shift = step as f64 / REGISTRATION_STEPS_PER_SAMPLE;
            let inside = mapped
                .iter()
                .all(|&x| x + shift >= 0.0 && ((x + shift).ceil() as usize) < n);
            if !inside {
                continue;
            }
            let mut cost = 0.0;
            for (channel, weight) in channels(self.signals).into_iter().zip(self.weights) {
                residuals.clear();
                residuals.extend(
                    self.points
                        .iter()
                        .zip(&mapped)
                        .map(|(&k, &x)| channel[k] - value_at(channel, x + shift)),
                );
                let mean = residuals.iter().sum::<f64>() / residuals.len().max(1) as f64;
                cost += weight * residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>();
            }
            if best.is_none_or(|(lowest, _)| cost < lowest) {
                best = Some((cost, shift));
            }
        }
        best.map(|(_, shift)| shift)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::Gap;

    const PERIOD: usize = 100;
    /// Every sample of the test signals measured.
    const ALL: RangeInclusive<usize> = 0..=8 * PERIOD;

    /// A periodic gait-like signal at 100 Hz: strides of 100 samples with
    /// toe off at 40 and heel strike at 75, and a sharp "impact" at 76.
    fn periodic(k: usize) -> f64 {
        let phase = (k % PERIOD) as f64 / PERIOD as f64;
        let impact = if k % PERIOD == 76 { 5.0 } else { 0.0 };
        (2.0 * std::f64::consts::PI * phase).sin() + 0.3 * (6.0 * phase).cos() + impact
    }

    fn strides(count: usize) -> Vec<StrideEvents> {
        (0..count)
            .map(|i| StrideEvents {
                start: i * PERIOD,
                end: (i + 1) * PERIOD,
                start_s: (i * PERIOD) as f64 / 100.0,
                end_s: ((i + 1) * PERIOD) as f64 / 100.0,
                toe_off_s: Some((i * PERIOD + 40) as f64 / 100.0),
                heel_strike_s: Some((i * PERIOD + 75) as f64 / 100.0),
                swing_peak_s: (i * PERIOD + 55) as f64 / 100.0,
                rejection: None,
            })
            .collect()
    }

    /// The periodic signal with samples `first..=last` lost and bridged by
    /// a line, as the resampler leaves them.
    fn with_gap(first: usize, last: usize) -> SagittalSignals {
        let n = 8 * PERIOD + 1;
        let mut omega: Vec<f64> = (0..n).map(periodic).collect();
        let (a, b) = (first - 1, last + 1);
        for k in first..=last {
            let w = (k - a) as f64 / (b - a) as f64;
            omega[k] = (1.0 - w) * omega[a] + w * omega[b];
        }
        SagittalSignals {
            t0_s: 0.0,
            sample_rate_hz: 100.0,
            acc_t_mps2: omega.iter().map(|w| 2.0 * w).collect(),
            acc_n_mps2: omega.iter().map(|w| 9.81 - w).collect(),
            omega_rps: omega,
            off_plane_rps: Vec::new(),
            acc_z_mps2: Vec::new(),
            gaps: vec![Gap {
                start_s: a as f64 / 100.0,
                end_s: b as f64 / 100.0,
                bridged: true,
            }],
        }
    }

    #[test]
    fn a_gap_over_an_impact_gets_the_earlier_strides_shape_back() {
        // Stride 5, samples 74–78 lost: the line cuts the impact off.
        let lost = with_gap(574, 578);
        let line_error = (lost.omega_rps[576] - periodic(576)).abs();
        assert!(line_error > 4.0, "{line_error}");
        let options = AnalysisOptions::default();
        let filled = fill_gaps_from_strides(&lost, &strides(8), ALL, &options);
        assert!(matches!(filled, Cow::Owned(_)));
        for k in 570..=582 {
            assert!(
                (filled.omega_rps[k] - periodic(k)).abs() < 1e-9,
                "sample {k}"
            );
            assert!((filled.acc_t_mps2[k] - 2.0 * periodic(k)).abs() < 1e-9);
            assert!((filled.acc_n_mps2[k] - (9.81 - periodic(k))).abs() < 1e-9);
        }
    }

    #[test]
    fn what_the_fill_cannot_do_right_keeps_the_line() {
        let options = AnalysisOptions::default();
        // In the first stride: no earlier stride to take the shape from.
        let first = with_gap(74, 78);
        assert!(matches!(
            fill_gaps_from_strides(&first, &strides(8), ALL, &options),
            Cow::Borrowed(_)
        ));
        // Within the low-pass reach of a stride's start (38 samples at
        // 100 Hz): the stride before must not depend on it.
        let early = with_gap(510, 512);
        assert!(matches!(
            fill_gaps_from_strides(&early, &strides(8), ALL, &options),
            Cow::Borrowed(_)
        ));
        // Outside any stride (gait initiation): nothing to align with.
        let mut initiation = strides(8);
        initiation[5].rejection = Some(RejectReason::GaitInitiation);
        let in_initiation = with_gap(574, 578);
        assert!(matches!(
            fill_gaps_from_strides(&in_initiation, &initiation, ALL, &options),
            Cow::Borrowed(_)
        ));
        // Switched off.
        let mut off = options.clone();
        off.gaps.stride_shape = false;
        assert!(matches!(
            fill_gaps_from_strides(&with_gap(574, 578), &strides(8), ALL, &off),
            Cow::Borrowed(_)
        ));
    }

    #[test]
    fn only_gaps_within_the_filters_reach_of_the_measured_strides_are_refilled() {
        // The gap (stride 5, samples 574–578) against the 38-sample reach
        // of the 10 Hz integration low-pass at 100 Hz.
        let options = AnalysisOptions::default();
        let lost = with_gap(574, 578);
        let refilled = |measured: RangeInclusive<usize>| {
            matches!(
                fill_gaps_from_strides(&lost, &strides(8), measured, &options),
                Cow::Owned(_)
            )
        };
        assert!(refilled(500..=600), "its own stride");
        assert!(refilled(600..=700), "the next stride, 22 samples on");
        assert!(refilled(400..=536), "a stride ending 38 samples before it");
        assert!(!refilled(400..=535), "a stride ending 39 samples before it");
        assert!(
            !refilled(617..=700),
            "a stride starting 39 samples after it"
        );
        assert!(!refilled(RangeInclusive::new(1, 0)), "no stride measured");
    }

    #[test]
    fn without_gaps_the_signals_are_returned_as_they_are() {
        let mut clean = with_gap(574, 578);
        clean.gaps.clear();
        let out = fill_gaps_from_strides(&clean, &strides(8), ALL, &AnalysisOptions::default());
        assert!(matches!(out, Cow::Borrowed(_)));
        assert_eq!(*out, clean);
    }
}
