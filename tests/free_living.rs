//! Free-living recordings against the simulator's truth
//! (`src/simulator/free_living.rs`): days of mostly sitting, standing and
//! lying with walking bouts of every length (turns, ramps, stairs),
//! shuffling, cycling, seated leg swinging and running, with realistic
//! sensor errors and Bluetooth-like sample loss, analysed in blocks as a
//! file of that length is ([`shankgait::chunked`]).
//!
//! What the product must show (issue "free-living recordings"): SV95C and
//! the median stride velocity within 2 % of the truth per leg, walking time
//! within 5 %, at least 95 % of the bouts (3+ strides) found, and no walking
//! stride counted in movement that is not walking. The seeds here were not
//! used while developing the activity rules (which used seed 5).

use shankgait::pipeline::AnalysisOptions;
use shankgait::result::{LegResult, Outcomes};
use shankgait::simulator::{
    Activity, FreeLivingConfig, FreeLivingLegTruth, FreeLivingTruth, GaitPattern, Night,
};
use shankgait::Leg;

#[path = "support/free_living.rs"]
mod support;

use support::{legs, run, stride_errors_by_kind, Run};

fn relative_error(estimate: Option<f64>, truth: Option<f64>, what: &str) -> f64 {
    let (estimate, truth) = (
        estimate.unwrap_or_else(|| panic!("{what}: no estimate")),
        truth.unwrap_or_else(|| panic!("{what}: no truth")),
    );
    (estimate - truth) / truth
}

/// What a leg's outcomes are off by, and how its bouts and strides were
/// found.
struct LegAccuracy {
    sv95c: f64,
    median_velocity: f64,
    walking_time: f64,
    bouts_found: usize,
    truth_bouts: usize,
    /// Counted strides (valid, in a counted bout) whose middle lies in an
    /// episode that is not walking.
    counted_outside_walking: Vec<(f64, Activity)>,
}

fn accuracy(
    leg: &LegResult,
    truth: &FreeLivingLegTruth,
    episodes: &FreeLivingTruth,
    offset_s: f64,
) -> LegAccuracy {
    let all: &Outcomes = &leg.real_world.all;
    let truth_all = &truth.real_world.all;
    let overlap = |a: (f64, f64), b: (f64, f64)| (a.1.min(b.1) - a.0.max(b.0)).max(0.0);
    let bouts: Vec<(f64, f64)> = leg
        .bouts
        .iter()
        .map(|b| (b.start_s - offset_s, b.end_s - offset_s))
        .collect();
    let bouts_found = truth
        .bouts
        .iter()
        .filter(|t| {
            let span = (t.start_s, t.end_s);
            bouts
                .iter()
                .any(|&b| overlap(b, span) > 0.5 * (span.1 - span.0))
        })
        .count();
    let activity_at = |time_s: f64| {
        episodes
            .episodes
            .iter()
            .find(|e| e.start_s <= time_s && time_s < e.end_s)
            .map(|e| e.activity)
    };
    let counted_outside_walking = leg
        .strides
        .iter()
        .filter(|s| s.valid)
        .filter(|s| {
            bouts.iter().any(|&(start, end)| {
                s.start_s - offset_s >= start - 1e-6 && s.end_s - offset_s <= end + 1e-6
            })
        })
        .filter_map(|s| {
            let middle = 0.5 * (s.start_s + s.end_s) - offset_s;
            match activity_at(middle) {
                Some(Activity::Walking) | None => None,
                Some(other) => Some((middle, other)),
            }
        })
        .collect();
    LegAccuracy {
        sv95c: relative_error(
            all.stride_velocity_p95_mps,
            truth_all.stride_velocity_p95_mps,
            "SV95C",
        ),
        median_velocity: relative_error(
            all.stride_velocity_median_mps,
            truth_all.stride_velocity_median_mps,
            "median stride velocity",
        ),
        walking_time: (all.walking_time_s - truth_all.walking_time_s) / truth_all.walking_time_s,
        bouts_found,
        truth_bouts: truth.bouts.len(),
        counted_outside_walking,
    }
}

fn check(run: &Run, offset_s: f64, what: &str) {
    for (leg, result, truth) in legs(run) {
        let a = accuracy(result, truth, &run.truth, offset_s);
        eprintln!(
            "{what} {leg}: SV95C {:+.2} %, median {:+.2} %, walking time {:+.2} %, bouts {}/{}, \
             counted outside walking {}",
            100.0 * a.sv95c,
            100.0 * a.median_velocity,
            100.0 * a.walking_time,
            a.bouts_found,
            a.truth_bouts,
            a.counted_outside_walking.len()
        );
        assert!(
            a.sv95c.abs() <= 0.02,
            "{what} {leg}: SV95C off by {:.2} %",
            100.0 * a.sv95c
        );
        assert!(
            a.median_velocity.abs() <= 0.02,
            "{what} {leg}: median stride velocity off by {:.2} %",
            100.0 * a.median_velocity
        );
        assert!(
            a.walking_time.abs() <= 0.05,
            "{what} {leg}: walking time off by {:.2} %",
            100.0 * a.walking_time
        );
        assert!(
            a.bouts_found as f64 >= 0.95 * a.truth_bouts as f64,
            "{what} {leg}: {} of {} bouts found",
            a.bouts_found,
            a.truth_bouts
        );
        assert!(
            a.counted_outside_walking.is_empty(),
            "{what} {leg}: walking strides counted in {:?}",
            a.counted_outside_walking
        );
        // The days the analysis had finished halfway are the final ones.
        let halfway = match leg {
            Leg::Left => &run.halfway_days.left,
            Leg::Right => &run.halfway_days.right,
        };
        assert_eq!(
            halfway.as_slice(),
            &result.real_world.per_day[..halfway.len()],
            "{what} {leg}"
        );
    }
}

/// A waking day of a symmetric walker, lying in bed with the sensors on at
/// night: the outcomes, the bouts, and no walking counted in shuffling,
/// cycling or seated leg swinging. Analysed in blocks (a day is 16 blocks).
#[test]
fn a_simulated_day_gives_the_real_world_outcomes() {
    let config = FreeLivingConfig {
        seed: 11,
        ..FreeLivingConfig::hours(24.0)
    };
    let run = run(&config, 0.0, &AnalysisOptions::default());
    check(&run, 0.0, "day, seed 11");
    for (leg, result, truth) in legs(&run) {
        assert!(result.bridged_gaps.is_some(), "{leg}: analysed in blocks");
        assert_eq!(result.real_world.per_day.len(), 1, "{leg}");
        assert_eq!(result.real_world.per_day[0].day, "day 1");
        assert!(truth.real_world.all.stride_count > 1000, "{leg}");
    }
}

/// Two days of a hemiparetic walker whose sensors come off at night, on a
/// recording clock that starts at 2026-03-02 08:00: calendar days, the
/// nights found as non-wear, and the outcomes of each day.
#[test]
fn two_days_with_the_sensors_off_at_night_on_the_calendar() {
    let start_unix_s = shankgait::simulator::parse_clock_time("2026-03-02T08:00").unwrap();
    let mut config = FreeLivingConfig {
        seed: 12,
        start_unix_s: Some(start_unix_s),
        gait: GaitPattern::hemiparetic(Leg::Left),
        ..FreeLivingConfig::days(2.0)
    };
    config.activities.night = Night::SensorRemoved;
    let run = run(&config, start_unix_s, &AnalysisOptions::default());
    check(&run, start_unix_s, "two days, seed 12");
    let non_wear_truth: f64 = run.truth.non_wear.iter().map(|s| s.end_s - s.start_s).sum();
    for (leg, result, truth) in legs(&run) {
        let days: Vec<&str> = result
            .real_world
            .per_day
            .iter()
            .map(|d| d.day.as_str())
            .collect();
        let truth_days: Vec<&str> = truth
            .real_world
            .per_day
            .iter()
            .map(|d| d.day.as_str())
            .collect();
        assert_eq!(days, truth_days, "{leg}");
        assert_eq!(days[0], "2026-03-02");
        // The first sample is at 08:00 within the clock's jitter (≤ 0.45 ms).
        let start = result.start_time.as_deref().unwrap_or_default();
        assert!(
            [
                "2026-03-02T07:59:59.999",
                "2026-03-02T08:00:00.000",
                "2026-03-02T08:00:00.001"
            ]
            .contains(&start),
            "{leg}: starts at {start}"
        );
        // Non-wear is found in 15-minute steps within the hour-long windows
        // of the method (van Hees): most of each night, none of the day.
        let found: f64 = result.non_wear.iter().map(|s| s.end_s - s.start_s).sum();
        assert!(
            found > 0.8 * non_wear_truth && found <= non_wear_truth + 1.0,
            "{leg}: {found} s of non-wear found, {non_wear_truth} s true"
        );
        for span in &result.non_wear {
            let inside = run.truth.non_wear.iter().any(|t| {
                span.start_s - start_unix_s >= t.start_s - 1.0
                    && span.end_s - start_unix_s <= t.end_s + 1.0
            });
            assert!(inside, "{leg}: non-wear {span:?} outside the nights");
        }
        for (day, truth_day) in result
            .real_world
            .per_day
            .iter()
            .zip(&truth.real_world.per_day)
        {
            let walking = (day.outcomes.walking_time_s - truth_day.outcomes.walking_time_s)
                / truth_day.outcomes.walking_time_s;
            assert!(
                walking.abs() <= 0.05,
                "{leg} {}: walking time {walking}",
                day.day
            );
        }
    }
}

/// The table of `docs/accuracy.md` §5: days the tests above do not use,
/// with per-stride speed errors by kind of stride. Run by hand:
/// `cargo test --release --test free_living -- --ignored --nocapture`.
#[test]
#[ignore = "the accuracy table: minutes of simulated days"]
fn accuracy_table() {
    let configs: Vec<(&str, FreeLivingConfig)> = vec![
        (
            "symmetric, seed 21",
            FreeLivingConfig {
                seed: 21,
                ..FreeLivingConfig::hours(24.0)
            },
        ),
        (
            "symmetric, seed 22",
            FreeLivingConfig {
                seed: 22,
                ..FreeLivingConfig::hours(24.0)
            },
        ),
        (
            "hemiparetic (right), seed 23",
            FreeLivingConfig {
                seed: 23,
                gait: GaitPattern::hemiparetic(Leg::Right),
                ..FreeLivingConfig::hours(24.0)
            },
        ),
        (
            "50 Hz, seed 24",
            FreeLivingConfig {
                seed: 24,
                sample_rate_hz: 50.0,
                ..FreeLivingConfig::hours(24.0)
            },
        ),
    ];
    println!("| day | leg | SV95C | median velocity | walking time | bouts found | counted outside walking | straight strides | turning strides | stair strides |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, config) in configs {
        let run = run(&config, 0.0, &AnalysisOptions::default());
        for (leg, result, truth) in legs(&run) {
            let a = accuracy(result, truth, &run.truth, 0.0);
            let kinds = per_stride_errors(result, truth);
            println!(
                "| {name} | {leg} | {:+.2} % | {:+.2} % | {:+.2} % | {}/{} | {} | {} | {} | {} |",
                100.0 * a.sv95c,
                100.0 * a.median_velocity,
                100.0 * a.walking_time,
                a.bouts_found,
                a.truth_bouts,
                a.counted_outside_walking.len(),
                kinds[0],
                kinds[1],
                kinds[2]
            );
        }
    }
}

/// Per-stride speed %RMSE (and count) of the counted truth strides matched
/// by a valid estimated stride (both ends within 60 ms): straight, turning,
/// on stairs.
fn per_stride_errors(result: &LegResult, truth: &FreeLivingLegTruth) -> [String; 3] {
    stride_errors_by_kind(result, truth).map(|e| {
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt();
        format!("{:.2} % (n = {})", 100.0 * rms, e.len())
    })
}
