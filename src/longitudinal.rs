//! Change over time: a patient's visits side by side, and whether the
//! change between two visits is real and clinically meaningful.
//!
//! A visit is kept as a [`VisitSummary`] of its analysis (per leg: speed,
//! stride length, stride time, stance/swing ratio with their between-stride
//! spread; SLR; the real-world outcomes of a free-living recording).
//! [`compare_visits`] lines the visits up into one series per metric and
//! compares the latest visit with the previous and the first visit of the
//! same test (a 10-metre walk is not compared with a day of free living).
//!
//! Walking speed is judged against published thresholds for the person's
//! population ([`Population`]). After stroke:
//! - minimal clinically important difference (MCID) 0.16 m/s, anchored to
//!   the modified Rankin scale (Tilson et al. 2010); 0.175 m/s in outpatient
//!   rehabilitation (Fulk et al. 2011) — the smaller is used;
//! - minimal detectable change (MDC95) rising with the baseline speed:
//!   0.10, 0.15 and 0.18 m/s below 0.4, 0.4–0.8 and above 0.8 m/s (Lewek &
//!   Sykes 2019, chronic stroke): a smaller change may be day-to-day
//!   variation of the person, not a change;
//! - moving to another speed-based ambulation category (household < 0.4,
//!   limited community 0.4–0.8, community > 0.8 m/s, thesis 4.4) is itself
//!   a meaningful change (Schmid et al. 2007), counted only when each
//!   visit's speed lies clear of the boundary by its own 95 % interval.
//!
//! The other metrics have no published thresholds for shank-worn sensors;
//! their change is called *detectable* when it exceeds the 95 % interval of
//! the difference of the two visits' means from their between-stride
//! spread (a Welch-type interval). That tells measurement apart from
//! stride-to-stride variation only, not from day-to-day variation.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::Leg;
use crate::result::{AmbulationCategory, AnalysisResult, LegResult};
use crate::stats::{mean, sample_sd};

/// Two-sided 95 % normal quantile.
const Z95: f64 = 1.959_964;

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
    fn standard_error(&self) -> Option<f64> {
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
        let paretic = result.symmetry.paretic;
        let (numerator, denominator) = match paretic {
            Some(p) => (p, p.other()),
            None => (Leg::Left, Leg::Right),
        };
        let leg_of = |leg: Leg| match leg {
            Leg::Left => left.as_ref(),
            Leg::Right => right.as_ref(),
        };
        let slr_se = match (leg_of(numerator), leg_of(denominator), result.symmetry.slr) {
            (Some(n), Some(d), Some(slr)) => relative_se(&n.stride_length_m)
                .zip(relative_se(&d.stride_length_m))
                .map(|(a, b)| slr * a.hypot(b)),
            _ => None,
        };
        Ok(VisitSummary {
            summary_version: SUMMARY_VERSION,
            left,
            right,
            speed_mps: Spread::of(&speeds),
            slr: result.symmetry.slr,
            slr_se,
            paretic,
        })
    }

    fn leg(&self, leg: Leg) -> Option<&LegVisit> {
        match leg {
            Leg::Left => self.left.as_ref(),
            Leg::Right => self.right.as_ref(),
        }
    }

    /// Standard error of the both-leg speed. A left and a right stride make
    /// one gait cycle and are not independent, so the count is halved.
    fn speed_se(&self) -> Option<f64> {
        let cycles = (self.speed_mps.n as f64 / 2.0).max(1.0);
        self.speed_mps.sd.map(|sd| sd / cycles.sqrt())
    }
}

fn valid_values(
    leg: &LegResult,
    field: fn(&crate::result::StrideResult) -> Option<f64>,
) -> Vec<f64> {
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
    let durations: Vec<f64> = leg
        .strides
        .iter()
        .filter(|s| s.valid)
        .map(|s| s.duration_s)
        .collect();
    let outcomes = &leg.real_world.all;
    LegVisit {
        speed_mps: Spread::of(&valid_values(leg, |s| s.speed_mps)),
        stride_length_m: Spread::of(&valid_values(leg, |s| s.stride_length_m)),
        stride_time_s: Spread::of(&durations),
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

/// A visit as the caller keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Visit {
    pub id: String,
    /// `YYYY-MM-DD`.
    pub date: String,
    /// The test done at the visit (`10mwt`, `free-walk`, `treadmill`,
    /// `free-living`, …): visits are compared within one test.
    pub test: String,
    pub summary: VisitSummary,
}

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

/// One metric of a visit: its value, between-stride SD (when it is a mean
/// over strides) and standard error (when one can be given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
struct Reading {
    value: f64,
    sd: Option<f64>,
    se: Option<f64>,
}

impl Reading {
    fn of_spread(spread: &Spread) -> Option<Reading> {
        spread.mean.map(|value| Reading {
            value,
            sd: spread.sd,
            se: spread.standard_error(),
        })
    }
}

/// The metrics plotted and compared, in display order.
struct Metric {
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    decimals: usize,
    read: fn(&VisitSummary) -> Option<Reading>,
}

macro_rules! leg_metric {
    ($key:literal, $label:literal, $unit:literal, $decimals:literal, $leg:expr, $read:expr) => {
        Metric {
            key: $key,
            label: $label,
            unit: $unit,
            decimals: $decimals,
            read: |visit| visit.leg($leg).and_then($read),
        }
    };
}

/// Cadence from the stride times: 120 / T, its spread by first-order
/// propagation (SD 120·s_T/T²).
fn cadence(leg: &LegVisit) -> Option<Reading> {
    let time = Reading::of_spread(&leg.stride_time_s)?;
    let scale = 120.0 / (time.value * time.value);
    Some(Reading {
        value: 120.0 / time.value,
        sd: time.sd.map(|sd| sd * scale),
        se: time.se.map(|se| se * scale),
    })
}

fn sv95c(leg: &LegVisit) -> Option<Reading> {
    let value = leg.real_world?.stride_velocity_p95_mps?;
    Some(Reading {
        value,
        sd: None,
        se: None,
    })
}

const METRICS: [Metric; 12] = [
    Metric {
        key: "speed_both",
        label: "Walking speed (both legs)",
        unit: "m/s",
        decimals: 2,
        read: |visit| {
            visit.speed_mps.mean.map(|value| Reading {
                value,
                sd: visit.speed_mps.sd,
                se: visit.speed_se(),
            })
        },
    },
    leg_metric!(
        "speed_left",
        "Walking speed (left)",
        "m/s",
        2,
        Leg::Left,
        |l| Reading::of_spread(&l.speed_mps)
    ),
    leg_metric!(
        "speed_right",
        "Walking speed (right)",
        "m/s",
        2,
        Leg::Right,
        |l| Reading::of_spread(&l.speed_mps)
    ),
    leg_metric!(
        "stride_length_left",
        "Stride length (left)",
        "m",
        2,
        Leg::Left,
        |l| Reading::of_spread(&l.stride_length_m)
    ),
    leg_metric!(
        "stride_length_right",
        "Stride length (right)",
        "m",
        2,
        Leg::Right,
        |l| Reading::of_spread(&l.stride_length_m)
    ),
    leg_metric!(
        "cadence_left",
        "Cadence (left)",
        "steps/min",
        0,
        Leg::Left,
        cadence
    ),
    leg_metric!(
        "cadence_right",
        "Cadence (right)",
        "steps/min",
        0,
        Leg::Right,
        cadence
    ),
    Metric {
        key: "slr",
        label: "Stride-length ratio (SLR)",
        unit: "",
        decimals: 2,
        read: |visit| {
            visit.slr.map(|value| Reading {
                value,
                sd: None,
                se: visit.slr_se,
            })
        },
    },
    leg_metric!(
        "ssr_left",
        "Stance/swing ratio (left)",
        "",
        2,
        Leg::Left,
        |l| Reading::of_spread(&l.ssr)
    ),
    leg_metric!(
        "ssr_right",
        "Stance/swing ratio (right)",
        "",
        2,
        Leg::Right,
        |l| Reading::of_spread(&l.ssr)
    ),
    leg_metric!(
        "sv95c_left",
        "SV95C, free living (left)",
        "m/s",
        2,
        Leg::Left,
        sv95c
    ),
    leg_metric!(
        "sv95c_right",
        "SV95C, free living (right)",
        "m/s",
        2,
        Leg::Right,
        sv95c
    ),
];

/// One visit's point of a series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesPoint {
    pub visit_id: String,
    pub date: String,
    pub test: String,
    pub value: f64,
    /// Between-stride SD, when the value is a mean over strides.
    pub sd: Option<f64>,
    /// Standard error of the value, when one can be given.
    pub se: Option<f64>,
}

/// One metric over the visits that have it, in date order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Series {
    pub metric: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    pub points: Vec<SeriesPoint>,
}

/// The change of one metric other than walking speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricChange {
    pub metric: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    pub from: f64,
    pub to: f64,
    pub delta: f64,
    /// Beyond the 95 % interval of the difference from the between-stride
    /// spread; `None` when the visits give no spread (SV95C).
    pub detectable: Option<bool>,
    pub words: String,
}

/// The later visit against an earlier one of the same test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub from_visit: String,
    pub to_visit: String,
    pub from_date: String,
    pub to_date: String,
    pub test: String,
    /// `None` when either visit lacks a walking speed.
    pub speed: Option<SpeedChange>,
    pub metrics: Vec<MetricChange>,
}

/// A patient's visits over time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trend {
    pub population: Population,
    pub thresholds: SpeedThresholds,
    pub sources: &'static [Source],
    pub series: Vec<Series>,
    /// The latest visit against the one before it of the same test.
    pub since_previous: Option<Comparison>,
    /// The latest visit against the first of the same test.
    pub since_first: Option<Comparison>,
}

fn compare(from: &Visit, to: &Visit, thresholds: &SpeedThresholds) -> Comparison {
    let speed = METRICS[0].read;
    let speed_change = speed(&from.summary)
        .zip(speed(&to.summary))
        .map(|(a, b)| judge_speed(a.value, a.se, b.value, b.se, thresholds));
    let metrics = METRICS[1..]
        .iter()
        .filter_map(|metric| {
            let (a, b) = ((metric.read)(&from.summary)?, (metric.read)(&to.summary)?);
            let delta = b.value - a.value;
            let detectable =
                a.se.zip(b.se)
                    .map(|(sa, sb)| delta.abs() > Z95 * sa.hypot(sb));
            let unit = if metric.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", metric.unit)
            };
            let amount = format!("{delta:+.*}{unit}", metric.decimals);
            let words = match detectable {
                Some(true) => format!(
                    "{}: {amount}, beyond the stride-to-stride variation",
                    metric.label
                ),
                Some(false) => format!(
                    "{}: {amount}, within the stride-to-stride variation",
                    metric.label
                ),
                None => format!(
                    "{}: {amount} (no published threshold of change)",
                    metric.label
                ),
            };
            Some(MetricChange {
                metric: metric.key,
                label: metric.label,
                unit: metric.unit,
                from: a.value,
                to: b.value,
                delta,
                detectable,
                words,
            })
        })
        .collect();
    Comparison {
        from_visit: from.id.clone(),
        to_visit: to.id.clone(),
        from_date: from.date.clone(),
        to_date: to.date.clone(),
        test: to.test.clone(),
        speed: speed_change,
        metrics,
    }
}

/// Line up a patient's visits and compare the latest with the previous and
/// the first visit of its test.
pub fn compare_visits(visits: &[Visit], population: Population) -> Result<Trend> {
    for visit in visits {
        if !is_iso_date(&visit.date) {
            return Err(Error::Option(format!(
                "visit '{}': the date '{}' is not a date (YYYY-MM-DD)",
                visit.id, visit.date
            )));
        }
        if visit.summary.summary_version > SUMMARY_VERSION {
            return Err(Error::Option(format!(
                "visit '{}' was summarised by a newer version of shankgait (summary version {}); update this app to compare it",
                visit.id, visit.summary.summary_version
            )));
        }
    }
    let mut ordered: Vec<&Visit> = visits.iter().collect();
    ordered.sort_by(|a, b| (&a.date, &a.id).cmp(&(&b.date, &b.id)));
    let series = METRICS
        .iter()
        .filter_map(|metric| {
            let points: Vec<SeriesPoint> = ordered
                .iter()
                .filter_map(|visit| {
                    (metric.read)(&visit.summary).map(|reading| SeriesPoint {
                        visit_id: visit.id.clone(),
                        date: visit.date.clone(),
                        test: visit.test.clone(),
                        value: reading.value,
                        sd: reading.sd,
                        se: reading.se,
                    })
                })
                .collect();
            (!points.is_empty()).then_some(Series {
                metric: metric.key,
                label: metric.label,
                unit: metric.unit,
                points,
            })
        })
        .collect();
    let thresholds = population.thresholds();
    let (mut since_previous, mut since_first) = (None, None);
    if let Some(latest) = ordered.last() {
        let same_test: Vec<&&Visit> = ordered.iter().filter(|v| v.test == latest.test).collect();
        if let [first, .., previous, _] = same_test.as_slice() {
            since_previous = Some(compare(previous, latest, &thresholds));
            since_first = Some(compare(first, latest, &thresholds));
        } else if let [only_earlier, _] = same_test.as_slice() {
            since_previous = Some(compare(only_earlier, latest, &thresholds));
            since_first = since_previous.clone();
        }
    }
    Ok(Trend {
        population,
        thresholds,
        sources: &SOURCES,
        series,
        since_previous,
        since_first,
    })
}

fn is_iso_date(date: &str) -> bool {
    let bytes = date.as_bytes();
    bytes.len() == 10
        && bytes.iter().enumerate().all(|(i, b)| {
            if i == 4 || i == 7 {
                *b == b'-'
            } else {
                b.is_ascii_digit()
            }
        })
        && (1..=12).contains(&date[5..7].parse::<u32>().unwrap_or(0))
        && (1..=31).contains(&date[8..10].parse::<u32>().unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A visit of a steady walk: both legs at `speed`, 12 strides each of SD 0.02 m/s.
    fn visit(id: &str, date: &str, test: &str, speed: f64) -> Visit {
        let leg = LegVisit {
            speed_mps: Spread {
                mean: Some(speed),
                sd: Some(0.02),
                n: 12,
            },
            stride_length_m: Spread {
                mean: Some(speed * 1.1),
                sd: Some(0.02),
                n: 12,
            },
            stride_time_s: Spread {
                mean: Some(1.1),
                sd: Some(0.02),
                n: 12,
            },
            ssr: Spread {
                mean: Some(1.6),
                sd: Some(0.05),
                n: 12,
            },
            cadence_steps_per_min: Some(120.0 / 1.1),
            real_world: None,
        };
        Visit {
            id: id.into(),
            date: date.into(),
            test: test.into(),
            summary: VisitSummary {
                summary_version: SUMMARY_VERSION,
                left: Some(leg.clone()),
                right: Some(leg),
                speed_mps: Spread {
                    mean: Some(speed),
                    sd: Some(0.02),
                    n: 24,
                },
                slr: Some(1.0),
                slr_se: Some(0.01),
                paretic: None,
            },
        }
    }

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
    fn the_issue_example_three_visits_end_in_a_meaningful_change() {
        let visits = [
            visit("c", "2026-03-16", "10mwt", 0.85),
            visit("a", "2026-03-02", "10mwt", 0.6),
            visit("b", "2026-03-09", "10mwt", 0.7),
        ];
        let trend = compare_visits(&visits, Population::Stroke).unwrap();
        let previous = trend.since_previous.unwrap();
        assert_eq!(
            (previous.from_visit.as_str(), previous.to_visit.as_str()),
            ("b", "c")
        );
        let speed = previous.speed.unwrap();
        // +0.15 m/s is below the MCID (0.16) but moves the person from
        // limited community to community ambulation.
        assert_eq!(speed.verdict, SpeedVerdict::ImprovedCategory);
        assert!(speed.clinically_meaningful);
        assert!(
            speed.words.starts_with("Improved from limited community"),
            "{}",
            speed.words
        );
        let first = trend.since_first.unwrap();
        assert_eq!(first.from_visit, "a");
        assert_eq!(
            first.speed.unwrap().verdict,
            SpeedVerdict::ImprovedBeyondMcid
        );
        let speed_series = &trend.series[0];
        assert_eq!(speed_series.metric, "speed_both");
        let dates: Vec<&str> = speed_series
            .points
            .iter()
            .map(|p| p.date.as_str())
            .collect();
        assert_eq!(dates, ["2026-03-02", "2026-03-09", "2026-03-16"]);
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

    #[test]
    fn visits_are_compared_within_their_test() {
        let visits = [
            visit("a", "2026-03-02", "10mwt", 0.6),
            visit("fl", "2026-03-05", "free-living", 0.9),
            visit("b", "2026-03-09", "10mwt", 0.62),
        ];
        let trend = compare_visits(&visits, Population::Stroke).unwrap();
        let previous = trend.since_previous.unwrap();
        assert_eq!(
            (previous.from_visit.as_str(), previous.test.as_str()),
            ("a", "10mwt")
        );
        assert_eq!(trend.since_first.unwrap().from_visit, "a");
        // One visit of its test: nothing to compare.
        let alone = compare_visits(&visits[..2], Population::Stroke).unwrap();
        assert!(alone.since_previous.is_none() && alone.since_first.is_none());
    }

    #[test]
    fn other_metrics_are_judged_against_the_stride_to_stride_spread() {
        let mut later = visit("b", "2026-03-09", "10mwt", 0.6);
        let left = later.summary.left.as_mut().unwrap();
        left.stride_length_m.mean = Some(0.6 * 1.1 + 0.05);
        let trend = compare_visits(
            &[visit("a", "2026-03-02", "10mwt", 0.6), later],
            Population::Stroke,
        )
        .unwrap();
        let metrics = trend.since_previous.unwrap().metrics;
        let by_key = |key: &str| metrics.iter().find(|m| m.metric == key).unwrap().clone();
        // 0.05 m against SE 0.02/√12 on each visit: beyond; no change on the right.
        assert_eq!(by_key("stride_length_left").detectable, Some(true));
        assert_eq!(by_key("stride_length_right").detectable, Some(false));
        assert!((by_key("stride_length_left").delta - 0.05).abs() < 1e-12);
    }

    #[test]
    fn bad_dates_and_unknown_populations_are_refused_in_words() {
        let error = compare_visits(
            &[visit("a", "02/03/2026", "10mwt", 0.6)],
            Population::Stroke,
        )
        .unwrap_err();
        assert!(error.to_string().contains("YYYY-MM-DD"), "{error}");
        assert!(Population::parse("martians")
            .unwrap_err()
            .to_string()
            .contains("known: stroke"));
        assert!(compare_visits(&[], Population::Stroke)
            .unwrap()
            .series
            .is_empty());
    }
}
