//! Turning strides with and without 3-D strides: simulated free-living
//! days (`src/simulator/free_living.rs`, the recordings of docs/accuracy.md
//! §5 but 8 hours long) analysed live sample by sample as
//! `tests/free_living.rs` does, once with the default sagittal strides and
//! once with `AnalysisOptions::three_d_strides`; per-stride speed %RMSE of
//! the counted truth strides by kind (straight, turning, stairs).
//!
//! `cargo run --release --example free_living_3d`

use shankgait::pipeline::{AnalysisOptions, SampleAnalysis};
use shankgait::result::LegResult;
use shankgait::simulator::{plan_free_living, FreeLivingConfig, FreeLivingLegTruth, GaitPattern};
use shankgait::Leg;

fn per_stride_errors(result: &LegResult, truth: &FreeLivingLegTruth) -> [String; 3] {
    let mut errors: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let valid: Vec<_> = result.strides.iter().filter(|s| s.valid).collect();
    for stride in truth.strides.iter().filter(|s| s.counted) {
        let t = &stride.stride;
        let first = valid.partition_point(|s| s.start_s < t.start_s - 0.06);
        let matched = valid[first..]
            .iter()
            .take(3)
            .find(|s| (s.start_s - t.start_s).abs() < 0.06 && (s.end_s - t.end_s).abs() < 0.06);
        if let Some(speed) = matched.and_then(|s| s.speed_mps) {
            let kind = if stride.stairs.is_some() {
                2
            } else if stride.turning {
                1
            } else {
                0
            };
            errors[kind].push((speed - t.speed_mps) / t.speed_mps);
        }
    }
    errors.map(|e| {
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt();
        let bias = e.iter().sum::<f64>() / e.len().max(1) as f64;
        format!(
            "{:.2} % / {:+.2} % (n = {})",
            100.0 * rms,
            100.0 * bias,
            e.len()
        )
    })
}

fn main() {
    let days = [
        (
            "symmetric, seed 21",
            FreeLivingConfig {
                seed: 21,
                ..FreeLivingConfig::hours(8.0)
            },
        ),
        (
            "hemiparetic (right), seed 23",
            FreeLivingConfig {
                seed: 23,
                gait: GaitPattern::hemiparetic(Leg::Right),
                ..FreeLivingConfig::hours(8.0)
            },
        ),
    ];
    println!("| recording | leg | strides | straight: %RMSE / bias | turning | stairs |\n|---|---|---|---|---|---|");
    for (name, config) in days {
        for three_d in [false, true] {
            let sim = plan_free_living(&config).expect("plans");
            let options = AnalysisOptions {
                three_d_strides: three_d,
                ..AnalysisOptions::default()
            };
            let mut analysis = SampleAnalysis::new(&options).expect("options");
            for leg in Leg::BOTH {
                analysis.open_leg(leg, "simulated").expect("leg");
            }
            let mut chunks = sim.chunks(600.0).expect("chunks");
            for chunk in chunks.by_ref() {
                let chunk = chunk.expect("chunk");
                analysis.push(Leg::Left, chunk.left).expect("push");
                analysis.push(Leg::Right, chunk.right).expect("push");
            }
            let truth = sim.truth_after(&chunks);
            let analysis = analysis.finish(&mut |_| {}).expect("finishes");
            for leg in Leg::BOTH {
                let result = analysis.result.legs.get(leg).expect("leg analysed");
                let leg_truth = match leg {
                    Leg::Left => &truth.left,
                    Leg::Right => &truth.right,
                };
                let kinds = per_stride_errors(result, leg_truth);
                println!(
                    "| {name} | {leg} | {} | {} | {} | {} |",
                    if three_d { "3-D" } else { "sagittal" },
                    kinds[0],
                    kinds[1],
                    kinds[2]
                );
            }
        }
    }
}
