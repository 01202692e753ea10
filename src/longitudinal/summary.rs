//! What a patient's visit keeps of its analysis: per leg the mean,
//! between-stride SD and count of speed, stride length, stride time and
//! stance/swing ratio, the cadence and a free-living recording's SV95C; for
//! both legs the walking speed and the SLR with its standard error. A few
//! hundred bytes however long the recording ([`super`] compares them).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::Leg;
use crate::result::{AnalysisResult, LegResult, StrideResult};
use crate::stats::{mean, sample_sd};
use crate::trial::slr_legs;

/// Version of the [`VisitSummary`] layout, stored with every summary so a
/// later version can read the visits a clinic kept.
pub const SUMMARY_VERSION: u32 = 1;

/// Mean, sample SD and count of one metric over a visit's valid strides.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub n: usize,
}

impl Spread {
    fn of(values: &[f64]) -> Spread {
        Spread {
            mean: mean(values),
            sd: sample_sd(values),
            n: values.len(),
        }
    }

    /// Standard error of the mean; `None` below two values.
    pub(super) fn standard_error(&self) -> Option<f64> {
        (self.n >= 2)
            .then(|| self.sd.map(|sd| sd / (self.n as f64).sqrt()))
            .flatten()
    }
}

/// The real-world outcomes of a free-living visit, for one leg
/// (conventions §4.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RealWorldSummary {
    /// SV95C, m/s.
    pub stride_velocity_p95_mps: Option<f64>,
    pub stride_velocity_median_mps: Option<f64>,
    pub walking_time_s: f64,
    pub stride_count: usize,
}

/// One leg of a visit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegVisit {
    pub speed_mps: Spread,
    pub stride_length_m: Spread,
    pub stride_time_s: Spread,
    pub ssr: Spread,
    /// Steps per minute: 2 · 60 / mean stride time.
    pub cadence_steps_per_min: Option<f64>,
    /// Present when the recording had SV95C (enough strides for a centile).
    pub real_world: Option<RealWorldSummary>,
}

/// What a visit keeps of its analysis: enough to plot and compare it, a
/// few hundred bytes however long the recording was.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VisitSummary {
    pub summary_version: u32,
    pub left: Option<LegVisit>,
    pub right: Option<LegVisit>,
    /// Walking speed over the valid strides of both legs, m/s; its `n`
    /// counts strides of both legs.
    pub speed_mps: Spread,
    /// Paretic / non-paretic (else left / right) stride length.
    pub slr: Option<f64>,
    /// Standard error of `slr` from the two legs' stride-length spread
    /// (first-order propagation).
    pub slr_se: Option<f64>,
    pub paretic: Option<Leg>,
}

impl VisitSummary {
    /// The summary of an analysis result; an error when it has no valid
    /// stride at all, which is nothing to file as a visit.
    pub fn from_result(result: &AnalysisResult) -> Result<VisitSummary> {
        let left = result.legs.left.as_ref().map(leg_visit);
        let right = result.legs.right.as_ref().map(leg_visit);
        let speeds: Vec<f64> = [&result.legs.left, &result.legs.right]
            .into_iter()
            .flatten()
            .flat_map(|leg| valid_values(leg, |s| s.speed_mps))
            .collect();
        if speeds.is_empty() {
            return Err(Error::Option(
                "this analysis has no valid stride: there is no walking speed to keep as a visit"
                    .into(),
            ));
        }
        let mut summary = VisitSummary {
            summary_version: SUMMARY_VERSION,
            left,
            right,
            speed_mps: Spread::of(&speeds),
            slr: result.symmetry.slr,
            slr_se: None,
            paretic: result.symmetry.paretic,
        };
        let (numerator, denominator) = slr_legs(summary.paretic);
        summary.slr_se = match (
            summary.leg(numerator),
            summary.leg(denominator),
            summary.slr,
        ) {
            (Some(n), Some(d), Some(slr)) => relative_se(&n.stride_length_m)
                .zip(relative_se(&d.stride_length_m))
                .map(|(a, b)| slr * a.hypot(b)),
            _ => None,
        };
        Ok(summary)
    }

    pub(super) fn leg(&self, leg: Leg) -> Option<&LegVisit> {
        match leg {
            Leg::Left => self.left.as_ref(),
            Leg::Right => self.right.as_ref(),
        }
    }

    /// Standard error of the both-leg speed. A left and a right stride make
    /// one gait cycle and are not independent, so the count is halved.
    pub(super) fn speed_se(&self) -> Option<f64> {
        let cycles = (self.speed_mps.n as f64 / 2.0).max(1.0);
        self.speed_mps.sd.map(|sd| sd / cycles.sqrt())
    }
}

fn valid_values(leg: &LegResult, field: fn(&StrideResult) -> Option<f64>) -> Vec<f64> {
    leg.strides
        .iter()
        .filter(|s| s.valid)
        .filter_map(field)
        .collect()
}

fn relative_se(spread: &Spread) -> Option<f64> {
    spread
        .standard_error()
        .zip(spread.mean)
        .filter(|(_, m)| *m > 0.0)
        .map(|(se, m)| se / m)
}

fn leg_visit(leg: &LegResult) -> LegVisit {
    let outcomes = &leg.real_world.all;
    LegVisit {
        speed_mps: Spread::of(&valid_values(leg, |s| s.speed_mps)),
        stride_length_m: Spread::of(&valid_values(leg, |s| s.stride_length_m)),
        stride_time_s: Spread::of(&valid_values(leg, |s| Some(s.duration_s))),
        ssr: Spread::of(&valid_values(leg, |s| s.ssr)),
        cadence_steps_per_min: leg.summary.cadence_steps_per_min,
        real_world: outcomes
            .stride_velocity_p95_mps
            .map(|p95| RealWorldSummary {
                stride_velocity_p95_mps: Some(p95),
                stride_velocity_median_mps: outcomes.stride_velocity_median_mps,
                walking_time_s: outcomes.walking_time_s,
                stride_count: outcomes.stride_count,
            }),
    }
}
