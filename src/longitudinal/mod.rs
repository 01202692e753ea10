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
//!
//! `summary.rs` is what a visit keeps; `thresholds.rs` the published values
//! and the judgement of a change in speed.

mod summary;
mod thresholds;

pub use summary::{LegVisit, RealWorldSummary, Spread, VisitSummary, SUMMARY_VERSION};
pub use thresholds::{
    judge_speed, MdcBand, Population, Source, SpeedChange, SpeedThresholds, SpeedVerdict, SOURCES,
};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::Leg;

/// Two-sided 95 % normal quantile.
pub(crate) const Z95: f64 = 1.959_964;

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
    /// Given by free-living visits only ([`FREE_LIVING_TEST`]).
    free_living_only: bool,
}

/// The test of a visit whose real-world outcomes mean something: SV95C is
/// a centile of days of walking, not of a 10-metre walk's dozen strides.
pub const FREE_LIVING_TEST: &str = "free-living";

impl Metric {
    /// The metric's reading of `visit`, if the visit's test gives it.
    fn of(&self, visit: &Visit) -> Option<Reading> {
        if self.free_living_only && visit.test != FREE_LIVING_TEST {
            return None;
        }
        (self.read)(&visit.summary)
    }
}

macro_rules! leg_metric {
    ($key:literal, $label:literal, $unit:literal, $decimals:literal, $leg:expr, $read:expr) => {
        leg_metric!($key, $label, $unit, $decimals, $leg, $read, false)
    };
    ($key:literal, $label:literal, $unit:literal, $decimals:literal, $leg:expr, $read:expr, $free_living_only:expr) => {
        Metric {
            key: $key,
            label: $label,
            unit: $unit,
            decimals: $decimals,
            read: |visit| visit.leg($leg).and_then($read),
            free_living_only: $free_living_only,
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
        free_living_only: false,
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
        free_living_only: false,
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
        sv95c,
        true
    ),
    leg_metric!(
        "sv95c_right",
        "SV95C, free living (right)",
        "m/s",
        2,
        Leg::Right,
        sv95c,
        true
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
    let speed = &METRICS[0];
    let speed_change = speed
        .of(from)
        .zip(speed.of(to))
        .map(|(a, b)| judge_speed(a.value, a.se, b.value, b.se, thresholds));
    let metrics = METRICS[1..]
        .iter()
        .filter_map(|metric| {
            let (a, b) = (metric.of(from)?, metric.of(to)?);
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
                    metric.of(visit).map(|reading| SeriesPoint {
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
        let earlier: Vec<&Visit> = ordered[..ordered.len() - 1]
            .iter()
            .copied()
            .filter(|v| v.test == latest.test)
            .collect();
        if let (Some(first), Some(previous)) = (earlier.first(), earlier.last()) {
            since_previous = Some(compare(previous, latest, &thresholds));
            since_first = Some(compare(first, latest, &thresholds));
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
    fn sv95c_is_a_free_living_outcome_only() {
        let with_sv95c = |id: &str, date: &str, test: &str| {
            let mut visit = visit(id, date, test, 0.8);
            let outcomes = RealWorldSummary {
                stride_velocity_p95_mps: Some(0.9),
                stride_velocity_median_mps: Some(0.8),
                walking_time_s: 30.0,
                stride_count: 24,
            };
            visit.summary.left.as_mut().unwrap().real_world = Some(outcomes);
            visit
        };
        let trials = [
            with_sv95c("a", "2026-03-02", "10mwt"),
            with_sv95c("b", "2026-03-09", "10mwt"),
        ];
        let trend = compare_visits(&trials, Population::Stroke).unwrap();
        assert!(trend.series.iter().all(|s| !s.metric.starts_with("sv95c")));
        assert!(trend
            .since_previous
            .unwrap()
            .metrics
            .iter()
            .all(|m| !m.metric.starts_with("sv95c")));
        let days = [
            with_sv95c("a", "2026-03-02", FREE_LIVING_TEST),
            with_sv95c("b", "2026-03-09", FREE_LIVING_TEST),
        ];
        let trend = compare_visits(&days, Population::Stroke).unwrap();
        assert!(trend.series.iter().any(|s| s.metric == "sv95c_left"));
        let change = trend
            .since_previous
            .unwrap()
            .metrics
            .into_iter()
            .find(|m| m.metric == "sv95c_left")
            .unwrap();
        assert_eq!(change.detectable, None, "{}", change.words);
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
