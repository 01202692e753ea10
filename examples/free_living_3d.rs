//! Turning strides with and without 3-D strides: simulated free-living
//! days (`src/simulator/free_living.rs`, the recordings of docs/accuracy.md
//! §5 but 8 hours long) analysed live sample by sample as
//! `tests/free_living.rs` does (the same `tests/support/free_living.rs`),
//! once with the default sagittal strides and once with
//! `AnalysisOptions::three_d_strides`; per-stride speed %RMSE of the
//! counted truth strides by kind (straight, turning, stairs).
//!
//! `cargo run --release --example free_living_3d`

#[path = "../tests/support/free_living.rs"]
mod free_living;

use free_living::{legs, run, stride_errors_by_kind};
use shankgait::pipeline::AnalysisOptions;
use shankgait::simulator::{FreeLivingConfig, GaitPattern};
use shankgait::Leg;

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
            let options = AnalysisOptions {
                three_d_strides: three_d,
                ..AnalysisOptions::default()
            };
            let run = run(&config, 0.0, &options);
            for (leg, result, truth) in legs(&run) {
                let kinds = stride_errors_by_kind(result, truth).map(|e| {
                    let n = e.len().max(1) as f64;
                    let rms = (e.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
                    let bias = e.iter().sum::<f64>() / n;
                    format!(
                        "{:.2} % / {:+.2} % (n = {})",
                        100.0 * rms,
                        100.0 * bias,
                        e.len()
                    )
                });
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
