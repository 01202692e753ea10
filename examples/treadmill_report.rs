//! Prints the MovingReality treadmill tables of docs/accuracy.md: trial
//! speed against belt speed per leg (Bland–Altman), its sensitivity to the
//! sensor-to-ankle distance and to the processing choices, and SLR.
//!
//! `cargo run --release --example treadmill_report`

use shankgait::error_models::{BiasHypothesis, ErrorModel};
use shankgait::evaluation::{
    analyze_treadmill_trial, movingreality_trials, shared_data_dir, TreadmillResult,
};
use shankgait::pipeline::{AnalysisOptions, LegPair};
use shankgait::stats::{bland_altman, percent_rmse};
use shankgait::stride::PendulumReference;
use shankgait::Leg;

fn run(label: &str, options: &AnalysisOptions) -> Vec<TreadmillResult> {
    let dir = shared_data_dir()
        .expect("shared/data present")
        .join("movingreality");
    let trials = movingreality_trials(&dir).expect("manifest");
    let results: Vec<TreadmillResult> = trials
        .iter()
        .map(|t| analyze_treadmill_trial(&dir, t, options).expect("trial analyses"))
        .collect();
    let mut line = format!("| {label} |");
    for leg in Leg::BOTH {
        let (est, belt): (Vec<f64>, Vec<f64>) = results
            .iter()
            .filter_map(|r| {
                r.legs
                    .iter()
                    .find(|(l, ..)| *l == leg)
                    .map(|(_, s, ..)| (*s, r.trial.belt_speed_mps))
            })
            .unzip();
        let ba = bland_altman(&est, &belt).expect("pairs");
        let pct = percent_rmse(&est, &belt).expect("pairs");
        line += &format!(
            " {:+.3} [{:+.3}, {:+.3}] ({:.1} %) |",
            ba.bias, ba.lower_limit, ba.upper_limit, pct
        );
    }
    let slrs: Vec<f64> = results.iter().filter_map(|r| r.slr).collect();
    let mean_slr = slrs.iter().sum::<f64>() / slrs.len() as f64;
    let worst = slrs.iter().fold(0.0f64, |m, s| m.max((s - 1.0).abs()));
    line += &format!(" {mean_slr:.3} (largest |SLR − 1| {worst:.3}) |");
    println!("{line}");
    results
}

/// Each person's mean speed error per leg, % of belt speed.
fn per_person(label: &str, results: &[TreadmillResult]) {
    println!("\n| person | leg | mean error % ({label}) |\n|---|---|---|");
    let mut people: Vec<&str> = results.iter().map(|r| r.trial.subject.as_str()).collect();
    people.dedup();
    for person in people {
        for leg in Leg::BOTH {
            let errors: Vec<f64> = results
                .iter()
                .filter(|r| r.trial.subject == person)
                .filter_map(|r| {
                    let (_, s, ..) = r.legs.iter().find(|(l, ..)| *l == leg)?;
                    Some(100.0 * (s - r.trial.belt_speed_mps) / r.trial.belt_speed_mps)
                })
                .collect();
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            println!("| {person} | {leg} | {mean:+.1} |");
        }
    }
}

fn main() {
    let defaults = AnalysisOptions::default();
    println!("| | left: bias [95 % limits] m/s (%RMSE) | right: bias [95 % limits] m/s (%RMSE) | mean SLR |\n|---|---|---|---|");
    let results = run("default (L = 0.25 m)", &defaults);
    let from_data = AnalysisOptions {
        ankle_from_data: LegPair::both(true),
        ..defaults.clone()
    };
    let data_results = run(
        "ankle from the data (L, d fitted per leg and trial)",
        &from_data,
    );
    let stance = AnalysisOptions {
        pendulum_reference: PendulumReference::AfterBefore,
        ..defaults.clone()
    };
    let stance_results = run(
        "pendulum boundary conditions over foot flat, after the opening and before the closing instant (≤ 0.1 s)",
        &stance,
    );
    let instant = AnalysisOptions {
        pendulum_reference: PendulumReference::Instant,
        ..defaults.clone()
    };
    let instant_results = run(
        "pendulum boundary conditions at the shank-vertical instant (thesis)",
        &instant,
    );
    let corrected = AnalysisOptions {
        pendulum_reference: PendulumReference::BeforeCorrected,
        ..defaults.clone()
    };
    let corrected_results = run(
        "pendulum boundary conditions over the foot flat before both instants, carried with the stride's correction (`before-corrected`, §8)",
        &corrected,
    );
    for l in [0.20, 0.30, 0.35] {
        let options = AnalysisOptions {
            sensor_to_ankle_m: LegPair::both(l),
            ..defaults.clone()
        };
        run(&format!("L = {l:.2} m"), &options);
    }
    let mut thesis = defaults.clone();
    thesis.bias = BiasHypothesis::EqualAxes;
    thesis.remove_angle_drift = false;
    run(
        "thesis choices (equal-axes bias, no gyro drift removal)",
        &thesis,
    );
    let mut equal = defaults.clone();
    equal.bias = BiasHypothesis::EqualAxes;
    run("equal-axes bias", &equal);
    run(
        "3-D strides (stride3d)",
        &AnalysisOptions {
            three_d_strides: true,
            ..defaults.clone()
        },
    );
    let mut drift = defaults.clone();
    drift.remove_angle_drift = false;
    run("no gyro drift removal", &drift);
    for model in [
        ErrorModel::ZeroVelocity,
        ErrorModel::Cabgcs,
        ErrorModel::Cabscs,
        ErrorModel::CabscsSmAnalytic,
    ] {
        run(
            model.name(),
            &AnalysisOptions {
                model,
                ..defaults.clone()
            },
        );
    }
    for (label, results) in [
        ("default", &results),
        ("ankle from the data", &data_results),
        (
            "boundary conditions over foot flat, after/before",
            &stance_results,
        ),
        ("boundary conditions at the instant", &instant_results),
        (
            "boundary conditions before both instants, corrected",
            &corrected_results,
        ),
    ] {
        per_person(label, results);
    }
    println!("\n| trial | fitted ankle left: L, d m (source); lateral ± SE m | fitted ankle right: L, d m (source); lateral ± SE m |\n|---|---|---|");
    for r in &data_results {
        let ankle = |leg: Leg| {
            r.ankles
                .iter()
                .find(|(l, _)| *l == leg)
                .and_then(|(_, a)| a.as_ref())
                .map_or("–".to_string(), |a| {
                    let lateral = a.fit.as_ref().map_or(String::new(), |f| {
                        match (f.lateral_m, f.lateral_se_m) {
                            (Some(c), Some(se)) => format!("; lateral {c:+.3} ± {se:.3}"),
                            (None, Some(se)) => format!("; lateral refused (± {se:.3})"),
                            _ => "; lateral refused".to_string(),
                        }
                    });
                    format!(
                        "{:.3}, {:+.3} ({}{}){lateral}",
                        a.sensor_to_ankle_m,
                        a.sensor_forward_m,
                        a.source,
                        a.refused
                            .as_ref()
                            .map_or(String::new(), |r| format!(": {r}"))
                    )
                })
        };
        println!(
            "| {} {} | {} | {} |",
            r.trial.subject,
            r.trial.trial,
            ankle(Leg::Left),
            ankle(Leg::Right)
        );
    }
    println!("\n| trial | belt m/s | left m/s (valid/rejected) | right m/s (valid/rejected) | SLR | the valid strides' SLR on the belt |\n|---|---|---|---|---|---|");
    let ratio = |value: Option<f64>| value.map_or("–".to_string(), |s| format!("{s:.3}"));
    for r in &results {
        let leg = |leg: Leg| {
            r.legs
                .iter()
                .find(|(l, ..)| *l == leg)
                .map_or("–".to_string(), |(_, s, v, x)| {
                    format!("{s:.3} ({v}/{x})")
                })
        };
        println!(
            "| {} {} | {:.1} | {} | {} | {} | {} |",
            r.trial.subject,
            r.trial.trial,
            r.trial.belt_speed_mps,
            leg(Leg::Left),
            leg(Leg::Right),
            ratio(r.slr),
            ratio(r.belt_slr)
        );
    }
}
