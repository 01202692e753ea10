//! Published thresholds of change in walking speed, with their sources, and
//! the judgement of a change between two visits against them (the rules
//! are in [`super`]'s module comment and `docs/change-over-time.md`).

use serde::{Deserialize, Serialize};

use super::Z95;
use crate::error::{Error, Result};
use crate::result::AmbulationCategory;

/// The population whose published thresholds judge a change in speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Population {
    Stroke,
}

impl Population {
    pub fn parse(name: &str) -> Result<Population> {
        match name {
            "stroke" => Ok(Population::Stroke),
            other => Err(Error::Option(format!(
                "no published thresholds of change are kept for the population '{other}'; known: stroke"
            ))),
        }
    }

    /// The thresholds of this population, with their sources.
    pub fn thresholds(self) -> SpeedThresholds {
        match self {
            Population::Stroke => SpeedThresholds {
                mcid_mps: 0.16,
                mcid_source: "tilson2010",
                mdc_bands: vec![
                    MdcBand {
                        below_mps: Some(0.4),
                        mdc_mps: 0.10,
                    },
                    MdcBand {
                        below_mps: Some(0.8),
                        mdc_mps: 0.15,
                    },
                    MdcBand {
                        below_mps: None,
                        mdc_mps: 0.18,
                    },
                ],
                mdc_source: "lewek2019",
                category_source: "schmid2007",
            },
        }
    }
}

/// The MDC for baseline speeds below `below_mps` (`None`: all above).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MdcBand {
    pub below_mps: Option<f64>,
    pub mdc_mps: f64,
}

/// Published thresholds of change in walking speed for one population.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedThresholds {
    pub mcid_mps: f64,
    pub mcid_source: &'static str,
    /// In increasing baseline speed.
    pub mdc_bands: Vec<MdcBand>,
    pub mdc_source: &'static str,
    pub category_source: &'static str,
}

impl SpeedThresholds {
    /// The MDC for a baseline speed.
    pub fn mdc_at(&self, baseline_mps: f64) -> f64 {
        self.mdc_bands
            .iter()
            .find(|band| band.below_mps.is_none_or(|limit| baseline_mps < limit))
            .map_or(f64::INFINITY, |band| band.mdc_mps)
    }
}

/// A cited source of a threshold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Source {
    pub key: &'static str,
    pub citation: &'static str,
}

/// The sources [`SpeedThresholds`] refer to by key.
pub const SOURCES: [Source; 4] = [
    Source {
        key: "tilson2010",
        citation: "Tilson JK, Sullivan KJ, Cen SY, et al. Meaningful gait speed improvement during the first 60 days poststroke: minimal clinically important difference. Phys Ther 2010;90(2):196–208.",
    },
    Source {
        key: "fulk2011",
        citation: "Fulk GD, Ludwig M, Dunning K, et al. Estimating clinically important change in gait speed in people with stroke undergoing outpatient rehabilitation. J Neurol Phys Ther 2011;35(2):82–89.",
    },
    Source {
        key: "lewek2019",
        citation: "Lewek MD, Sykes R. Minimal detectable change for gait speed depends on baseline speed in individuals with chronic stroke. J Neurol Phys Ther 2019;43(2):122–127.",
    },
    Source {
        key: "schmid2007",
        citation: "Schmid A, Duncan PW, Studenski S, et al. Improvements in speed-based gait classifications are meaningful. Stroke 2007;38(7):2096–2100.",
    },
];

/// How a change in walking speed reads against the thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpeedVerdict {
    ImprovedBeyondMcid,
    ImprovedCategory,
    ImprovedBeyondMdc,
    NoDetectableChange,
    DeclinedBeyondMdc,
    DeclinedCategory,
    DeclinedBeyondMcid,
}

impl SpeedVerdict {
    pub fn clinically_meaningful(self) -> bool {
        use SpeedVerdict::*;
        matches!(
            self,
            ImprovedBeyondMcid | ImprovedCategory | DeclinedCategory | DeclinedBeyondMcid
        )
    }
}

/// The change in walking speed between two visits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedChange {
    pub from_mps: f64,
    pub to_mps: f64,
    pub delta_mps: f64,
    /// The MDC at the earlier visit's speed.
    pub mdc_mps: f64,
    pub mcid_mps: f64,
    pub from_category: AmbulationCategory,
    pub to_category: AmbulationCategory,
    pub verdict: SpeedVerdict,
    pub clinically_meaningful: bool,
    /// The verdict as a clinician says it.
    pub words: String,
    /// Keys into [`SOURCES`] of the thresholds the verdict rests on.
    pub sources: Vec<&'static str>,
}

/// Judge a change in walking speed (module comment for the rules).
pub fn judge_speed(
    from_mps: f64,
    from_se: Option<f64>,
    to_mps: f64,
    to_se: Option<f64>,
    thresholds: &SpeedThresholds,
) -> SpeedChange {
    let delta = to_mps - from_mps;
    let mdc = thresholds.mdc_at(from_mps);
    let mcid = thresholds.mcid_mps;
    let from_category = AmbulationCategory::of_speed(from_mps);
    let to_category = AmbulationCategory::of_speed(to_mps);
    // A category is only taken as known when the visit's 95 % interval
    // lies inside it: 0.79 → 0.81 m/s is not a move to community walking.
    let settled = |speed: f64, se: Option<f64>| {
        let half = Z95 * se.unwrap_or(0.0);
        AmbulationCategory::of_speed(speed - half) == AmbulationCategory::of_speed(speed + half)
    };
    let category_moved =
        from_category != to_category && settled(from_mps, from_se) && settled(to_mps, to_se);
    let improved = delta > 0.0;
    use SpeedVerdict::*;
    let (verdict, sources) = if delta.abs() >= mcid {
        (
            if improved {
                ImprovedBeyondMcid
            } else {
                DeclinedBeyondMcid
            },
            vec![thresholds.mcid_source],
        )
    } else if category_moved {
        (
            if improved {
                ImprovedCategory
            } else {
                DeclinedCategory
            },
            vec![thresholds.category_source],
        )
    } else if delta.abs() >= mdc {
        (
            if improved {
                ImprovedBeyondMdc
            } else {
                DeclinedBeyondMdc
            },
            vec![thresholds.mdc_source, thresholds.mcid_source],
        )
    } else {
        (NoDetectableChange, vec![thresholds.mdc_source])
    };
    let signed = format!("{delta:+.2} m/s");
    let words = match verdict {
        ImprovedBeyondMcid | DeclinedBeyondMcid => format!(
            "{} beyond the MCID: {signed} (MCID {mcid:.2} m/s), a clinically meaningful change",
            if improved { "Improved" } else { "Declined" }
        ),
        ImprovedCategory | DeclinedCategory => format!(
            "{} from {} to {}: {signed}, a clinically meaningful change of walking category",
            if improved { "Improved" } else { "Declined" },
            from_category.label(),
            to_category.label()
        ),
        ImprovedBeyondMdc | DeclinedBeyondMdc => format!(
            "{} beyond the MDC but below the MCID: {signed} (MDC {mdc:.2}, MCID {mcid:.2} m/s), a real change, not yet a clinically important one",
            if improved { "Improved" } else { "Declined" }
        ),
        NoDetectableChange => {
            format!("No change beyond the MDC: {signed} (MDC {mdc:.2} m/s at this speed), within day-to-day variation")
        }
    };
    SpeedChange {
        from_mps,
        to_mps,
        delta_mps: delta,
        mdc_mps: mdc,
        mcid_mps: mcid,
        from_category,
        to_category,
        verdict,
        clinically_meaningful: verdict.clinically_meaningful(),
        words,
        sources,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdict(from: f64, to: f64) -> SpeedVerdict {
        judge_speed(
            from,
            Some(0.006),
            to,
            Some(0.006),
            &Population::Stroke.thresholds(),
        )
        .verdict
    }

    #[test]
    fn speed_verdicts_follow_the_published_thresholds() {
        use SpeedVerdict::*;
        assert_eq!(verdict(0.30, 0.35), NoDetectableChange); // MDC 0.10 below 0.4 m/s
        assert_eq!(verdict(0.20, 0.31), ImprovedBeyondMdc);
        assert_eq!(verdict(0.50, 0.62), NoDetectableChange); // MDC 0.15 at 0.4–0.8 m/s
        assert_eq!(verdict(0.90, 1.06), ImprovedBeyondMcid);
        assert_eq!(verdict(1.00, 0.83), DeclinedBeyondMcid);
        assert_eq!(verdict(0.45, 0.35), DeclinedCategory);
        assert_eq!(verdict(0.30, 0.45), ImprovedCategory);
        assert_eq!(Population::Stroke.thresholds().mdc_at(0.9), 0.18);
    }

    #[test]
    fn a_boundary_crossed_within_the_visits_own_uncertainty_is_no_move() {
        let thresholds = Population::Stroke.thresholds();
        let near = judge_speed(0.79, Some(0.01), 0.81, Some(0.01), &thresholds);
        assert_eq!(near.verdict, SpeedVerdict::NoDetectableChange);
        assert!(!near.clinically_meaningful);
    }
}
