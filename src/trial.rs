//! Trial results: per-leg summaries over the valid strides, cadence, the
//! stride-length ratio (SLR, paretic / non-paretic, thesis 4.2.5) and the
//! clinical reading of walking speed (thesis 4.4: household < 0.4 m/s,
//! limited community 0.4–0.8 m/s, community > 0.8 m/s after Schmid et al.
//! 2007). How a change between visits reads is [`crate::longitudinal`]'s.

use crate::recording::Leg;
use crate::result::{AmbulationCategory, LegSummary, Legs, StrideResult, Symmetry};
use crate::stats::{mean, sample_sd};

/// Walking-speed thresholds between ambulation categories, m/s (thesis 4.4).
pub const HOUSEHOLD_LIMIT_MPS: f64 = 0.4;
pub const LIMITED_COMMUNITY_LIMIT_MPS: f64 = 0.8;

/// The ambulation category of a walking speed (thesis 4.4).
impl AmbulationCategory {
    pub fn of_speed(speed_mps: f64) -> AmbulationCategory {
        if speed_mps < HOUSEHOLD_LIMIT_MPS {
            AmbulationCategory::Household
        } else if speed_mps <= LIMITED_COMMUNITY_LIMIT_MPS {
            AmbulationCategory::LimitedCommunity
        } else {
            AmbulationCategory::Community
        }
    }
}

/// Summary of one leg's valid strides.
pub fn summarize(strides: &[StrideResult]) -> LegSummary {
    let valid: Vec<&StrideResult> = strides.iter().filter(|s| s.valid).collect();
    let collect = |field: fn(&StrideResult) -> Option<f64>| -> Vec<f64> {
        valid.iter().filter_map(|s| field(s)).collect()
    };
    let speeds = collect(|s| s.speed_mps);
    let durations: Vec<f64> = valid.iter().map(|s| s.duration_s).collect();
    let speed = mean(&speeds);
    let stride_time = mean(&durations);
    LegSummary {
        stride_count: valid.len(),
        speed_mps: speed,
        speed_sd_mps: sample_sd(&speeds),
        stride_length_m: mean(&collect(|s| s.stride_length_m)),
        stride_time_s: stride_time,
        cadence_steps_per_min: stride_time.map(|t| 2.0 * 60.0 / t),
        incline_pct: mean(&collect(|s| s.incline_pct)),
        stance_pct: mean(&collect(|s| s.stance_pct)),
        swing_pct: mean(&collect(|s| s.swing_pct)),
        ssr: mean(&collect(|s| s.ssr)),
        ambulation: speed.map(AmbulationCategory::of_speed),
    }
}

/// The legs of the SLR, (numerator, denominator): paretic / non-paretic
/// when the paretic side is known, otherwise left / right (conventions §4).
pub fn slr_legs(paretic: Option<Leg>) -> (Leg, Leg) {
    match paretic {
        Some(p) => (p, p.other()),
        None => (Leg::Left, Leg::Right),
    }
}

/// The ratio of a summary value between the legs as the SLR takes it
/// (paretic / non-paretic, else left / right; [`slr_legs`]): `None` when
/// either leg lacks it or the denominator is not positive.
pub fn leg_ratio(
    legs: &Legs,
    paretic: Option<Leg>,
    value: impl Fn(&LegSummary) -> Option<f64>,
) -> Option<f64> {
    let of = |leg: Leg| legs.get(leg).and_then(|r| value(&r.summary));
    let (numerator, denominator) = slr_legs(paretic);
    match (of(numerator), of(denominator)) {
        (Some(n), Some(d)) if d > 0.0 => Some(n / d),
        _ => None,
    }
}

/// Left/right symmetry: SLR = paretic / non-paretic stride length when the
/// paretic side is known, otherwise left / right (conventions §4).
pub fn symmetry(legs: &Legs, paretic: Option<Leg>) -> Symmetry {
    let slr = leg_ratio(legs, paretic, |summary| summary.stride_length_m);
    let cadences: Vec<f64> = legs
        .iter()
        .filter_map(|(_, r)| r.summary.cadence_steps_per_min)
        .collect();
    Symmetry {
        slr,
        paretic,
        cadence_steps_per_min: mean(&cadences),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stride(speed: f64, duration: f64, stance_pct: f64, valid: bool) -> StrideResult {
        let stance = duration * stance_pct / 100.0;
        StrideResult {
            start_s: 0.0,
            end_s: duration,
            duration_s: duration,
            speed_mps: valid.then_some(speed),
            stride_length_m: valid.then_some(speed * duration),
            incline_pct: valid.then_some(0.0),
            toe_off_s: Some(0.1),
            heel_strike_s: Some(0.1 + duration - stance),
            stance_s: Some(stance),
            swing_s: Some(duration - stance),
            stance_pct: Some(stance_pct),
            swing_pct: Some(100.0 - stance_pct),
            ssr: Some(stance / (duration - stance)),
            valid,
            reject_reason: (!valid).then(|| "test".to_string()),
            turning: false,
            heading_change_deg: None,
            stairs: None,
        }
    }

    #[test]
    fn summary_uses_valid_strides_only() {
        let strides = [
            stride(1.0, 1.0, 60.0, true),
            stride(1.2, 1.0, 60.0, true),
            stride(9.0, 3.0, 90.0, false),
        ];
        let s = summarize(&strides);
        assert_eq!(s.stride_count, 2);
        assert!((s.speed_mps.unwrap() - 1.1).abs() < 1e-12);
        assert!((s.speed_sd_mps.unwrap() - 0.02f64.sqrt()).abs() < 1e-12);
        assert!((s.cadence_steps_per_min.unwrap() - 120.0).abs() < 1e-9);
        assert!((s.stance_pct.unwrap() - 60.0).abs() < 1e-12);
        assert_eq!(s.ambulation, Some(AmbulationCategory::Community));
        let empty = summarize(&strides[2..]);
        assert_eq!(empty.stride_count, 0);
        assert_eq!(empty.speed_mps, None);
    }

    #[test]
    fn ambulation_thresholds() {
        // Thesis 4.4: < 0.4 household, 0.4–0.8 limited community, > 0.8.
        for (speed_mps, category) in [
            (0.39, AmbulationCategory::Household),
            (0.4, AmbulationCategory::LimitedCommunity),
            (0.8, AmbulationCategory::LimitedCommunity),
            (0.81, AmbulationCategory::Community),
        ] {
            assert_eq!(
                AmbulationCategory::of_speed(speed_mps),
                category,
                "{speed_mps} m/s"
            );
        }
    }
}
