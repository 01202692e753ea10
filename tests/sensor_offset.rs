//! Does an anterior-tibia mount explain the treadmill underestimate at speed
//! (docs/accuracy.md §2)? A sensor `d` in front of the shank axis moves at
//! ω × r with r = (d, L) from the ankle, so at mid-stance (θ = 0) its
//! velocity is ω·(−L, d): the pendulum reference of Yang (2011) §5.2 /
//! Eq. 5.4 (conventions §1) misses the vertical part ω·d. The simulator
//! places the sensor at (d, L) on the rigid shank (`sensor_forward_m`) and
//! the default pipeline (`cabscs-sm-numeric`) analyses the walk.
//!
//! Finding: the missing ω·d is the same at both ends of a stride, so it
//! shifts the stride's vertical velocity by −ω·d (a positive incline error
//! 100·d·|ω_sv| / v) and leaves the speed within a few tenths of a percent —
//! it does not reproduce the −5…−11 % of the treadmill trials.
//!
//! A second hypothesis, the ankle rolling forward through stance
//! (`stance_roll_m`) so that it is not still at mid-stance, does give an
//! underestimate (the reference misses the ankle's own velocity) — but for a
//! fixed roll distance it shrinks with speed, the opposite of the treadmill
//! trend; only a roll growing with speed (≈ 0 at 0.4 m/s, ≈ 1 cm at 1.2 and
//! ≈ 2.3 cm at 1.6 m/s) would match it.

use shankgait::evaluation::{evaluate, TrialEvaluation};
use shankgait::pipeline::AnalysisOptions;
use shankgait::recording::Leg;
use shankgait::simulator::{simulate, GaitPattern, MountingPreset, SensorErrors, SimulationConfig};

/// A treadmill-like walk (no standing) with anterior mounts `forward_m` in
/// front of the shank axis, analysed with the default options.
fn treadmill_walk(
    speed_mps: f64,
    forward_m: f64,
    gait: GaitPattern,
    errors: SensorErrors,
) -> TrialEvaluation {
    analyze(SimulationConfig {
        standing_s: 0.0,
        gait,
        sensor_forward_m: [forward_m, forward_m],
        mounting: [MountingPreset::AnteriorTibia; 2],
        errors,
        ..SimulationConfig::ideal(speed_mps)
    })
}

/// Simulates `config` and analyses it with the default options.
fn analyze(config: SimulationConfig) -> TrialEvaluation {
    let simulation = simulate(&config).expect("a valid config simulates");
    evaluate(&config, &simulation, &AnalysisOptions::default()).expect("the walk analyses")
}

/// Per leg: (trial speed error %, trial incline error in grade points).
fn errors(evaluation: &TrialEvaluation) -> Vec<(Leg, f64, f64)> {
    assert_eq!(evaluation.trial_speed_mps.len(), 2, "both legs analysed");
    evaluation
        .trial_speed_mps
        .iter()
        .zip(&evaluation.trial_incline_pct)
        .map(|(&(leg, speed, true_speed), &(_, incline, true_incline))| {
            (
                leg,
                100.0 * (speed / true_speed - 1.0),
                incline - true_incline,
            )
        })
        .collect()
}

#[test]
fn an_offset_sensor_leaves_the_speed_but_tilts_the_incline() {
    // Error-free, symmetric. Measured speed errors at 0.4 / 1.2 / 1.6 m/s:
    // +0.2 / +0.1 / +0.0 % at d = 0.05 m and +0.5 / +0.2 / +0.2 % at
    // 0.08 m; incline errors +6.1 / +4.0 / +3.8 points at 0.05 m.
    for (speed, incline_at_5cm) in [(0.4, 6.13), (1.2, 4.02), (1.6, 3.78)] {
        for forward_m in [0.03, 0.05, 0.08] {
            let evaluation = treadmill_walk(
                speed,
                forward_m,
                GaitPattern::Symmetric,
                SensorErrors::none(),
            );
            for (leg, speed_error, incline_error) in errors(&evaluation) {
                assert!(
                    (-0.3..=0.8).contains(&speed_error),
                    "{speed} m/s, d = {forward_m} m, {leg}: speed error {speed_error} %"
                );
                // The incline error grows in proportion to d (ω·d / v).
                let expected = incline_at_5cm * forward_m / 0.05;
                assert!(
                    (incline_error - expected).abs() < 0.1 * expected,
                    "{speed} m/s, d = {forward_m} m, {leg}: incline error {incline_error}, \
                     expected about {expected}"
                );
            }
        }
    }
}

#[test]
fn with_realistic_errors_an_offset_does_not_give_the_treadmill_underestimate() {
    // Hemiparetic, realistic sensor errors, 1.6 m/s: the treadmill trials
    // read −7…−11 %; measured here −0.6 / −0.3 % at d = 0 and −0.5 / −0.2 %
    // at d = 0.05 m (left paretic / right).
    for forward_m in [0.0, 0.05] {
        let evaluation = treadmill_walk(
            1.6,
            forward_m,
            GaitPattern::hemiparetic(Leg::Left),
            SensorErrors::realistic(),
        );
        for (leg, speed_error, _) in errors(&evaluation) {
            assert!(
                speed_error.abs() < 1.5,
                "d = {forward_m} m, {leg}: speed error {speed_error} %"
            );
        }
    }
}

#[test]
fn an_ankle_rolling_through_stance_gives_an_underestimate_that_shrinks_with_speed() {
    // Error-free, symmetric, 2 cm of forward ankle travel per stance.
    // Measured −17.1 / −8.2 / −7.1 % at 0.4 / 1.2 / 1.6 m/s on both legs
    // with the boundary conditions centred on the instants (at the instant
    // alone −17.6 / −8.8 / −7.8 %; 1 cm: −8.8 / −4.4 / −3.9 %), incline
    // unchanged (within 0.03 points).
    for (speed, measured) in [(0.4, -17.1), (1.2, -8.2), (1.6, -7.1)] {
        let evaluation = analyze(SimulationConfig {
            standing_s: 0.0,
            stance_roll_m: 0.02,
            mounting: [MountingPreset::AnteriorTibia; 2],
            ..SimulationConfig::ideal(speed)
        });
        for (leg, speed_error, incline_error) in errors(&evaluation) {
            assert!(
                (speed_error - measured).abs() < 0.5,
                "{speed} m/s, {leg}: speed error {speed_error} %, measured {measured} %"
            );
            assert!(
                incline_error.abs() < 0.1,
                "{speed} m/s, {leg}: {incline_error}"
            );
        }
    }
}
