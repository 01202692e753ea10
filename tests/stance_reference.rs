//! The pendulum boundary conditions averaged over foot flat
//! (`AnalysisOptions::pendulum_reference`, `src/stride.rs`) against the
//! simulator's truth: trial speed and incline of error-free and realistic
//! walks at 0.5, 1.0 and 1.5 m/s, lateral and anterior mounts, at the
//! instant (the thesis), after the opening / before the closing instant,
//! and centred on each instant (the default). docs/accuracy.md §7 has the
//! full benchmark and the real recordings.

use shankgait::pipeline::{analyze_recordings, AnalysisOptions};
use shankgait::simulator::{simulate, GaitPattern, MountingPreset, SensorErrors, SimulationConfig};
use shankgait::stride::PendulumReference;
use shankgait::Leg;

#[test]
fn boundary_conditions_over_foot_flat_recover_speed_and_incline() {
    // [every reference, in PendulumReference::ALL's order] × [speed %, incline points]
    let mut worst = [[0.0f64; 2]; PendulumReference::ALL.len()];
    for (i, &speed) in [0.5, 1.0, 1.5].iter().enumerate() {
        for realistic in [false, true] {
            let mount = if i % 2 == 0 {
                MountingPreset::Lateral
            } else {
                MountingPreset::AnteriorTibia
            };
            let config = SimulationConfig {
                seed: 900 + i as u64,
                incline_pct: [-5.0, 0.0, 5.0][i],
                standing_s: if i == 1 { 0.0 } else { 3.0 },
                midstance_offset_s: 0.01,
                gait: if i == 2 {
                    GaitPattern::hemiparetic(Leg::Right)
                } else {
                    GaitPattern::Symmetric
                },
                mounting: [mount, mount],
                errors: if realistic {
                    SensorErrors::realistic()
                } else {
                    SensorErrors::none()
                },
                ..SimulationConfig::ideal(speed)
            };
            let sim = simulate(&config).unwrap();
            for (k, pendulum_reference) in PendulumReference::ALL.into_iter().enumerate() {
                let options = AnalysisOptions {
                    pendulum_reference,
                    ..AnalysisOptions::default()
                };
                let analysis =
                    analyze_recordings(&sim.legs("simulated"), &options, &mut |_| {}).unwrap();
                for (leg, result) in analysis.result.legs.iter() {
                    let truth = sim.truth.leg(leg);
                    let steady: Vec<_> = truth.strides.iter().filter(|s| s.steady).collect();
                    let true_speed =
                        steady.iter().map(|s| s.speed_mps).sum::<f64>() / steady.len() as f64;
                    let speed_error =
                        100.0 * (result.summary.speed_mps.unwrap() - true_speed) / true_speed;
                    let incline_error = result.summary.incline_pct.unwrap() - config.incline_pct;
                    println!(
                        "{speed} m/s realistic={realistic} {leg} {}: \
                         speed {speed_error:+.2} %, incline {incline_error:+.2} points",
                        pendulum_reference.name()
                    );
                    worst[k][0] = worst[k][0].max(speed_error.abs());
                    worst[k][1] = worst[k][1].max(incline_error.abs());
                }
            }
        }
    }
    for (reference, w) in PendulumReference::ALL.iter().zip(&worst) {
        println!(
            "worst [speed %, incline points]: {} {w:?}",
            reference.name()
        );
    }
    // Measured: worst speed 1.63 % (instant), 1.59 % (after-before) and
    // 1.61 % (centred), worst incline 0.56, 0.69 and 0.56 grade points.
    // After-before is no better on the simulator: its ankle is exactly
    // still, and with the 10 ms offset between θ = 0 and the detected
    // instant, integrating over the span adds g·θ₀ per second (error-free
    // inclines −0.16…−0.23 → −0.19…−0.34). Centred on the instant the
    // offset's effect cancels to first order: the inclines read as at the
    // instant (−0.16…−0.22 error-free). Before both instants with the
    // stride's correction carried over the spans (before-corrected):
    // worst 1.47 % and 0.46 points.
    for w in worst {
        assert!(w[0] < 2.0 && w[1] < 1.0, "{w:?}");
    }
    assert!(worst[1][0] < worst[0][0] + 0.2, "speed {worst:?}");
    assert!(
        worst[2][0] < worst[0][0] + 0.05 && worst[2][1] < worst[0][1] + 0.05,
        "centred {worst:?}"
    );
}
