//! People after stroke on a treadmill (MovingReality, Ensink et al.,
//! Sensors 2024; `shared/data/movingreality`): trial speed against the belt
//! speed per leg (Bland–Altman, thesis 4.2.7), its sensitivity to the
//! unpublished sensor-to-ankle distance, and SLR ≈ 1 (a treadmill forces
//! equal stride lengths, even in hemiparetic gait). The tables are in
//! docs/accuracy.md §2 (`cargo run --release --example treadmill_report`);
//! the bounds below sit just outside the measured values quoted beside them.

use shankgait::evaluation::{
    analyze_treadmill_trial, movingreality_trials, shared_data_dir, TreadmillResult,
};
use shankgait::pipeline::{AnalysisOptions, LegPair};
use shankgait::stats::bland_altman;
use shankgait::Leg;

fn results(options: &AnalysisOptions) -> Vec<TreadmillResult> {
    let dir = shared_data_dir()
        .expect("shared/data beside the repository (or SHANKGAIT_DATA)")
        .join("movingreality");
    let trials = movingreality_trials(&dir).expect("manifest.json");
    assert_eq!(trials.len(), 10, "fixed-belt trials");
    trials
        .iter()
        .map(|t| analyze_treadmill_trial(&dir, t, options).expect("trial analyses"))
        .collect()
}

fn leg_pairs(results: &[TreadmillResult], leg: Leg) -> (Vec<f64>, Vec<f64>) {
    results
        .iter()
        .filter_map(|r| {
            let (_, speed, ..) = r.legs.iter().find(|(l, ..)| *l == leg)?;
            Some((*speed, r.trial.belt_speed_mps))
        })
        .unzip()
}

#[test]
fn trial_speed_agrees_with_the_belt() {
    let results = results(&AnalysisOptions::default());
    for leg in Leg::BOTH {
        let (estimates, belt) = leg_pairs(&results, leg);
        assert_eq!(estimates.len(), 10, "{leg}: every trial gives a speed");
        let ba = bland_altman(&estimates, &belt).unwrap();
        println!("{leg}: {ba:?}");
        // Measured with the boundary conditions centred on the instants:
        // bias +0.031 (left) / +0.030 (right) m/s, limits of agreement
        // −0.042…+0.105 / −0.017…+0.077 m/s (at the instant alone it was
        // +0.071 / +0.063, −0.077…+0.219 / −0.070…+0.195).
        assert!((0.0..0.05).contains(&ba.bias), "{leg}: bias {}", ba.bias);
        assert!(ba.upper_limit - ba.lower_limit < 0.18, "{leg}: {ba:?}");
    }
    // Slow walking is within a few per cent (measured ≤ 4.0 % at 0.4 m/s,
    // MR001's paretic left leg; ≤ 2.5 % at the instant alone).
    for r in results.iter().filter(|r| r.trial.belt_speed_mps < 0.5) {
        for (leg, speed, valid, _) in &r.legs {
            let error = speed / r.trial.belt_speed_mps - 1.0;
            assert!(
                error.abs() < 0.05,
                "{} {}: {leg} {speed}",
                r.trial.subject,
                r.trial.trial
            );
            assert!(
                *valid >= 50,
                "{} {}: {leg} {valid} valid strides",
                r.trial.subject,
                r.trial.trial
            );
        }
    }
}

#[test]
fn stride_length_ratio_is_one_on_a_treadmill() {
    for r in results(&AnalysisOptions::default()) {
        // Measured: every trial within 0.036 of 1 (0.026 at the instant
        // alone).
        let slr = r.slr.expect("both legs have strides");
        assert!(
            (slr - 1.0).abs() < 0.04,
            "{} {}: SLR {slr}",
            r.trial.subject,
            r.trial.trial
        );
    }
}

#[test]
fn stride_length_ratio_against_the_valid_strides_on_the_belt() {
    // Measured: the valid strides' own SLR on the belt (the ratio of their
    // mean stride times) is 0.954 on MR001 FBIC04, whose paretic leg loses
    // its longest strides to the duration check, and within 0.003 of 1
    // elsewhere; the default's SLR is 0.080 from it there (two errors
    // that cancel against 1), within 0.039 on the other trials
    // (docs/accuracy.md §8 (d)).
    for r in results(&AnalysisOptions::default()) {
        let (slr, truth) = (r.slr.unwrap(), r.belt_slr.unwrap());
        let label = format!("{} {}", r.trial.subject, r.trial.trial);
        if label == "1019_MR001 FBIC04" {
            assert!((truth - 0.954).abs() < 0.002, "{label}: {truth}");
            assert!(
                (slr - truth - 0.080).abs() < 0.002,
                "{label}: {slr} against {truth}"
            );
        } else {
            assert!((truth - 1.0).abs() < 0.005, "{label}: {truth}");
            assert!((slr - truth).abs() < 0.04, "{label}: {slr} against {truth}");
        }
    }
}

#[test]
fn bias_falls_with_the_sensor_to_ankle_distance() {
    let biases: Vec<f64> = [0.20, 0.35]
        .into_iter()
        .map(|l| {
            let options = AnalysisOptions {
                sensor_to_ankle_m: LegPair::both(l),
                ..AnalysisOptions::default()
            };
            let (estimates, belt) = leg_pairs(&results(&options), Leg::Right);
            bland_altman(&estimates, &belt).unwrap().bias
        })
        .collect();
    // Measured: +0.041 m/s at 0.20 m, +0.008 m/s at 0.35 m (right leg); a
    // longer lever raises the pendulum reference, so the bias falls. With
    // the boundary conditions over foot flat the lever carries the speed
    // (docs/accuracy.md §7); at the instant alone it hardly did (+0.063 →
    // +0.062).
    assert!(biases[0] >= biases[1], "{biases:?}");
    assert!(biases[0] - biases[1] < 0.04, "{biases:?}");
}
