//! One stride's measurement, as every analysis reports it: the stride's
//! integration signals (the projected signals low-passed at the
//! integration cut-offs, thesis 5.2.3), its estimate under the chosen
//! error model ([`crate::stride`], thesis chapter 5), its displacement
//! along the walker's headings, its phases (swing from toe off to heel
//! strike, stance the rest, thesis 4.2.5, conventions §4) and what kind of
//! stride it was ([`crate::activity`]). The batch, chunked and live
//! analyses all measure through [`measure_stride`], so a stride gets the
//! same numbers whichever way it was found.

use crate::activity::{self, ActivityParams};
use crate::error::Result;
use crate::events::StrideEvents;
use crate::filter::ZeroPhaseLowPass;
use crate::pipeline::AnalysisOptions;
use crate::recording::{Leg, SagittalSignals};
use crate::result::StrideResult;
use crate::stride::{
    estimate_stride_over_stance, PendulumReference, StanceSignals, StillSpans, StrideEstimate,
    StrideOptions, StrideSignals,
};

/// The foot-flat samples around a stride's shank-vertical ends that
/// `reference` asks for, as [`crate::ankle`] takes the foot flat (halfway
/// back to heel strike before an instant, a quarter of the way on to toe
/// off after it), at most [`STANCE_REFERENCE_MAX_S`] each: none without
/// both events; a centred span reaches half the cap each side, no further
/// than either foot-flat span; before-corrected takes the foot flat before
/// both instants (the one after the closing instant and the
/// one before the opening instant are taken as long as this stride's: the
/// neighbouring strides' events are not among its own). An end whose
/// samples `integration` does not hold (a stride at the start or end of a
/// recording or window), or holds only as non-finite values, falls back to
/// its instant.
fn still_spans(
    events: &StrideEvents,
    integration: &SagittalSignals,
    reference: PendulumReference,
) -> StillSpans {
    let dt_s = integration.dt_s();
    let most = (STANCE_REFERENCE_MAX_S / dt_s).round() as usize;
    let (before, after) = match (events.toe_off_s, events.heel_strike_s) {
        (Some(to), Some(hs)) if to > events.start_s && hs > to && hs < events.end_s => (
            ((crate::ankle::FOOT_FLAT_BEFORE_VERTICAL * (events.end_s - hs) / dt_s).floor()
                as usize)
                .min(most),
            ((crate::ankle::FOOT_FLAT_AFTER_VERTICAL * (to - events.start_s) / dt_s).floor()
                as usize)
                .min(most),
        ),
        _ => return StillSpans::default(),
    };
    let mut spans = match reference {
        PendulumReference::Instant => StillSpans::default(),
        PendulumReference::AfterBefore => StillSpans {
            start_after: after,
            end_before: before,
            ..StillSpans::default()
        },
        PendulumReference::Centred => {
            let half = before.min(after).min(most / 2);
            StillSpans {
                start_before: half,
                start_after: half,
                end_before: half,
                end_after: half,
                corrected: false,
            }
        }
        PendulumReference::BeforeCorrected => StillSpans {
            start_before: before,
            end_before: before,
            corrected: true,
            ..StillSpans::default()
        },
    };
    let held = |range: std::ops::RangeInclusive<usize>| {
        [
            &integration.omega_rps,
            &integration.acc_t_mps2,
            &integration.acc_n_mps2,
        ]
        .iter()
        .all(|channel| {
            channel
                .get(range.clone())
                .is_some_and(|values| values.iter().all(|v| v.is_finite()))
        })
    };
    let opening_held = events
        .start
        .checked_sub(spans.start_before)
        .is_some_and(|from| held(from..=events.start));
    if !opening_held {
        (spans.start_before, spans.start_after) = (0, 0);
    }
    if !held(events.end..=events.end + spans.end_after) {
        (spans.end_before, spans.end_after) = (0, 0);
    }
    spans
}

/// The longest foot-flat span each pendulum boundary condition is averaged
/// over, s ([`StrideOptions::pendulum_reference`]). The span's velocity comes
/// from integrating the acceleration with θ taken as 0 at the detected
/// shank-vertical instant, so a tilt error θ₀ there adds g·θ₀ per second to
/// it: a tenth of a second keeps that at the size of the instant's own
/// errors. Not fitted: 0.03, 0.06 and 0.1 s were measured (docs/accuracy.md
/// §7) and the round figure kept.
pub const STANCE_REFERENCE_MAX_S: f64 = 0.1;
use crate::stride3d::{estimate_stride_3d, Stride3dSignals};

pub(crate) fn stride_signals<'a>(
    signals: &'a SagittalSignals,
    events: &StrideEvents,
) -> StrideSignals<'a> {
    let range = events.start..=events.end;
    StrideSignals {
        dt_s: signals.dt_s(),
        omega_rps: &signals.omega_rps[range.clone()],
        acc_t_mps2: &signals.acc_t_mps2[range.clone()],
        acc_n_mps2: &signals.acc_n_mps2[range],
    }
}

/// The stride's samples with those its boundary conditions under
/// `reference` are taken over, and those spans: what both the estimate and
/// the velocity profile of the stride read.
pub(crate) fn stride_stance<'a>(
    integration: &'a SagittalSignals,
    events: &StrideEvents,
    reference: PendulumReference,
) -> (StanceSignals<'a>, StillSpans) {
    let spans = still_spans(events, integration, reference);
    (stance_signals(integration, events, spans), spans)
}

/// The stride's samples with those its `spans` reach before and after it
/// ([`still_spans`] makes sure `integration` holds them).
fn stance_signals<'a>(
    integration: &'a SagittalSignals,
    events: &StrideEvents,
    spans: StillSpans,
) -> StanceSignals<'a> {
    let range = events.start - spans.start_before..=events.end + spans.end_after;
    StanceSignals {
        signals: StrideSignals {
            dt_s: integration.dt_s(),
            omega_rps: &integration.omega_rps[range.clone()],
            acc_t_mps2: &integration.acc_t_mps2[range.clone()],
            acc_n_mps2: &integration.acc_n_mps2[range],
        },
        lead: spans.start_before,
        lag: spans.end_after,
    }
}

fn low_pass(signal: &[f64], cutoff_hz: Option<f64>, sample_rate_hz: f64) -> Result<Vec<f64>> {
    match cutoff_hz {
        Some(fc) => ZeroPhaseLowPass::new(fc, sample_rate_hz)?.apply(signal),
        None => Ok(signal.to_vec()),
    }
}

/// The per-stride estimation settings of `leg` under `options`.
pub(crate) fn stride_options(leg: Leg, options: &AnalysisOptions) -> StrideOptions {
    StrideOptions {
        sensor_to_ankle_m: *options.sensor_to_ankle_m.get(leg),
        sensor_forward_m: 0.0,
        model: options.model,
        bias: options.bias,
        remove_angle_drift: options.remove_angle_drift,
        pendulum_reference: options.pendulum_reference,
        three_d: options.three_d_strides,
    }
}

/// The signals the per-stride integration works on: `raw` low-passed at
/// the integration cut-offs of `options.filters` (thesis 5.2.3), or as is
/// without one; the 3-D channels too when `options.three_d_strides`. What
/// every analysis hands [`crate::stride`] and [`crate::stride3d`], public
/// so that a diagnosis can measure its own features on the same samples.
pub fn integration_signals(
    raw: &SagittalSignals,
    options: &AnalysisOptions,
) -> Result<SagittalSignals> {
    let (filters, fs) = (&options.filters, raw.sample_rate_hz);
    // The 3-D channels take the same cut-offs when a 3-D stride uses them;
    // without 3-D strides only the heading change reads the out-of-plane
    // rates (as they are) and nothing reads the medio-lateral force, so it
    // is not carried: each channel is 8–16 bytes a sample, 3–6 MB a leg in
    // an hour at 100 Hz.
    let known = raw.off_plane_rps.len() == raw.len() && raw.acc_z_mps2.len() == raw.len();
    let (off_plane_rps, acc_z_mps2) = if options.three_d_strides && known && !raw.is_empty() {
        let about = |i: usize| -> Vec<f64> { raw.off_plane_rps.iter().map(|r| r[i]).collect() };
        let (t, n) = (
            low_pass(&about(0), filters.integration_gyro_hz, fs)?,
            low_pass(&about(1), filters.integration_gyro_hz, fs)?,
        );
        (
            t.into_iter().zip(n).map(|(t, n)| [t, n]).collect(),
            low_pass(&raw.acc_z_mps2, filters.integration_acc_hz, fs)?,
        )
    } else {
        (raw.off_plane_rps.clone(), Vec::new())
    };
    // Field by field rather than `..raw.clone()`, which would copy every
    // channel only to drop the ones replaced.
    Ok(SagittalSignals {
        t0_s: raw.t0_s,
        sample_rate_hz: raw.sample_rate_hz,
        omega_rps: low_pass(&raw.omega_rps, filters.integration_gyro_hz, fs)?,
        acc_t_mps2: low_pass(&raw.acc_t_mps2, filters.integration_acc_hz, fs)?,
        acc_n_mps2: low_pass(&raw.acc_n_mps2, filters.integration_acc_hz, fs)?,
        off_plane_rps,
        acc_z_mps2,
        gaps: raw.gaps.clone(),
    })
}

/// One stride's reported result: its events, and its numbers when the
/// events allow estimating it, with what kind of stride it is
/// ([`crate::activity`]). `integration` must hold the stride's samples
/// `events.start..=events.end`; the boundary conditions over foot flat
/// also read the samples before and after them that it holds.
pub(crate) fn measure_stride(
    events: &StrideEvents,
    integration: &SagittalSignals,
    options: &StrideOptions,
    activity: &ActivityParams,
) -> StrideResult {
    let signals = stride_signals(integration, events);
    let (stance, spans) = stride_stance(integration, events, options.pendulum_reference);
    let heading_change_rad = integration
        .off_plane_rps
        .get(events.start..=events.end)
        .and_then(|off_plane| {
            activity::heading_change_rad(signals.omega_rps, off_plane, signals.dt_s)
        });
    let range = events.start..=events.end;
    let three_d = match (
        integration.off_plane_rps.get(range.clone()),
        integration.acc_z_mps2.get(range),
    ) {
        (Some(off_plane_rps), Some(acc_z_mps2)) if options.three_d => Some(Stride3dSignals {
            sagittal: signals,
            off_plane_rps,
            acc_z_mps2,
        }),
        _ => None,
    };
    let estimate = match (&events.rejection, three_d) {
        (Some(reason), _) => Err(reason.to_string()),
        // A 3-D stride's displacement is already its chord; its pendulum
        // references are taken at the instants.
        (None, Some(three_d)) => {
            estimate_stride_3d(&three_d, options).map_err(|e| format!("estimation failed: {e}"))
        }
        (None, None) => estimate_stride_over_stance(&stance, options, spans)
            .map(|estimate| match heading_change_rad {
                Some(change) => along_heading(estimate, change),
                None => estimate,
            })
            .map_err(|e| format!("estimation failed: {e}")),
    };
    stride_result(events, estimate, heading_change_rad, activity)
}

/// A stride's estimate with its displacement taken along the walker's
/// change of heading over it ([`activity::chord_factors`]): a turning
/// stride's straight line, not its path; a straight stride's unchanged.
fn along_heading(estimate: StrideEstimate, heading_change_rad: f64) -> StrideEstimate {
    let (speed_factor, horizontal_factor) =
        activity::chord_factors(heading_change_rad, estimate.incline_pct);
    let speed_mps = estimate.speed_mps * speed_factor;
    StrideEstimate {
        speed_mps,
        stride_length_m: speed_mps * estimate.duration_s,
        incline_pct: estimate.incline_pct / horizontal_factor,
        ..estimate
    }
}

/// The stride as reported: events always, numbers only when estimated.
/// Swing runs from toe off to heel strike inside the stride, stance is the
/// rest (thesis 4.2.5, conventions §4).
fn stride_result(
    events: &StrideEvents,
    estimate: std::result::Result<StrideEstimate, String>,
    heading_change_rad: Option<f64>,
    activity: &ActivityParams,
) -> StrideResult {
    let duration = events.end_s - events.start_s;
    let phases = match (events.toe_off_s, events.heel_strike_s) {
        (Some(to), Some(hs)) if to < hs && hs - to < duration => Some((to, hs)),
        _ => None,
    };
    let estimate = match (estimate, phases) {
        (Ok(_), None) => Err("toe off and heel strike not found inside the stride".to_string()),
        (Ok(estimate), _) => match activity::too_short(estimate.stride_length_m, activity) {
            Some(reason) => Err(reason),
            None => Ok(estimate),
        },
        (estimate, _) => estimate,
    };
    let swing = phases.map(|(to, hs)| hs - to);
    let stance = swing.map(|swing| duration - swing);
    let (estimate, reject_reason) = match estimate {
        Ok(e) => (Some(e), None),
        Err(reason) => (None, Some(reason)),
    };
    StrideResult {
        start_s: events.start_s,
        end_s: events.end_s,
        duration_s: duration,
        speed_mps: estimate.as_ref().map(|e| e.speed_mps),
        stride_length_m: estimate.as_ref().map(|e| e.stride_length_m),
        incline_pct: estimate.as_ref().map(|e| e.incline_pct),
        toe_off_s: phases.map(|(to, _)| to),
        heel_strike_s: phases.map(|(_, hs)| hs),
        stance_s: stance,
        swing_s: swing,
        stance_pct: stance.map(|st| 100.0 * st / duration),
        swing_pct: swing.map(|sw| 100.0 * sw / duration),
        ssr: stance.zip(swing).map(|(st, sw)| st / sw),
        valid: estimate.is_some(),
        turning: heading_change_rad.is_some_and(|h| activity::is_turning(h, activity)),
        heading_change_deg: heading_change_rad.map(f64::to_degrees),
        stairs: estimate
            .as_ref()
            .and_then(|e| activity::stair_direction(e.incline_pct, activity)),
        reject_reason,
    }
}
