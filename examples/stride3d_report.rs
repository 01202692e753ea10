//! What the sagittal projection loses: each stride integrated in 3-D
//! (orientation from the gyroscope between two shank-vertical instants,
//! gravity along the shank at both, the 3-D pendulum velocity ω × r at
//! both ends; `shankgait::stride3d`, through `examples/common/strides.rs`)
//! against the same
//! stride's sagittal estimate under the same kind of error model (a
//! constant bias in world axes, `cabgcs`, or in sensor axes, `cabscs`),
//! plus the default sagittal model. Issue #9 part 3; docs/accuracy.md
//! "3-D strides".
//!
//! On the simulator (36 trials of `benchmark_configs`, seed 2026) with
//! realistic errors, with the out-of-plane shank motion alone, and with
//! that motion exaggerated; on the MovingReality treadmill trials against
//! the belt; on the 10 m walks as the change of the strides' summed length.
//!
//! `cargo run --release --example stride3d_report`

#[path = "../tests/support/datasets.rs"]
mod datasets;
#[path = "common/strides.rs"]
mod strides;

use datasets::{
    movingreality_dir, tenmeter_mapping, tenmeter_recordings, treadmill_legs, TENMETER_GYRO_SCALE,
};
use shankgait::evaluation::{benchmark_configs, movingreality_trials};
use shankgait::pipeline::{analyze, read_inputs, AnalysisOptions};
use shankgait::simulator::{simulate, OutOfPlane, SensorErrors};
use shankgait::stats::{self, bland_altman};
use shankgait::stride::DEFAULT_SENSOR_TO_ANKLE_M;
use shankgait::Leg;
use strides::{analyse_leg, median, Stride};

/// The estimates compared: name and how a stride gives it.
type Variant = (&'static str, fn(&Stride) -> Option<f64>);

fn variants() -> [Variant; 6] {
    [
        ("sagittal, default model (cabscs-sm-numeric)", |s| {
            Some(s.speed_mps)
        }),
        ("3-D, default model's hypothesis", |s| s.speed_3d_sm_mps),
        ("sagittal, cabgcs", |s| s.speed_cabgcs_mps),
        ("3-D, cabgcs", |s| s.speed_3d_cabgcs_mps),
        ("sagittal, cabscs", |s| s.speed_cabscs_mps),
        ("3-D, cabscs", |s| s.speed_3d_cabscs_mps),
    ]
}

fn rms(x: &[f64]) -> f64 {
    stats::rms(x).unwrap_or(f64::NAN)
}

fn simulator_table(title: &str, errors: SensorErrors) {
    let configs = benchmark_configs(36, 2026, errors);
    let variants = variants();
    // Per variant: per-stride relative errors, per-trial-leg mean errors.
    let mut stride_errors = vec![Vec::new(); variants.len()];
    let mut trial_errors = vec![Vec::new(); variants.len()];
    let (mut tilts, mut yaws) = (Vec::new(), Vec::new());
    for config in &configs {
        let simulation = simulate(config).expect("simulates");
        for leg in Leg::BOTH {
            let l = config.sensor_to_ankle_m[leg.index()];
            let Some(analysed) = analyse_leg(simulation.recording(leg), l) else {
                continue;
            };
            let truth = match leg {
                Leg::Left => &simulation.truth.left,
                Leg::Right => &simulation.truth.right,
            };
            let pairs: Vec<(&Stride, f64)> = analysed
                .strides
                .iter()
                .filter_map(|s| {
                    truth
                        .steady_strides()
                        .find(|t| (t.start_s - s.start_s).abs() < 0.05)
                        .map(|t| (s, t.speed_mps))
                })
                .collect();
            if pairs.is_empty() {
                continue;
            }
            for (i, (_, f)) in variants.iter().enumerate() {
                let e: Vec<f64> = pairs
                    .iter()
                    .filter_map(|(s, truth)| f(s).map(|v| v / truth - 1.0))
                    .collect();
                if e.is_empty() {
                    continue;
                }
                trial_errors[i].push(e.iter().sum::<f64>() / e.len() as f64);
                stride_errors[i].extend(e);
            }
            tilts.extend(pairs.iter().filter_map(|(s, _)| s.end_tilt_3d_deg));
            yaws.extend(pairs.iter().filter_map(|(s, _)| s.yaw_3d_deg.map(f64::abs)));
        }
    }
    println!("\n### Simulator, {title}\n");
    println!("| estimate | trial speed %RMSE | trial bias % | stride speed %RMSE | strides |\n|---|---|---|---|---|");
    for (i, (name, _)) in variants.iter().enumerate() {
        let t = &trial_errors[i];
        println!(
            "| {name} | {:.2} | {:+.2} | {:.2} | {} |",
            100.0 * rms(t),
            100.0 * t.iter().sum::<f64>() / t.len() as f64,
            100.0 * rms(&stride_errors[i]),
            stride_errors[i].len()
        );
    }
    println!(
        "\nmedian |yaw| of the 3-D progression from the shank plane {:.2}°, median end tilt {:.2}°",
        median(yaws),
        median(tilts)
    );
}

fn treadmill_table() {
    let dir = movingreality_dir().expect("shared/data present");
    let variants = variants();
    // variant → leg → (estimate, belt) per trial
    let mut pairs = vec![[Vec::new(), Vec::new()]; variants.len()];
    let (mut tilts, mut yaws) = (Vec::new(), Vec::new());
    println!("\n### MovingReality treadmill, per trial-leg (L = 0.25 m)\n");
    print!("| trial-leg | belt m/s |");
    for (name, _) in &variants {
        print!(" {name} |");
    }
    println!(" median |yaw| ° |\n|---|---|---|---|---|---|---|---|---|");
    for trial in movingreality_trials(&dir).expect("manifest") {
        for (leg, _, imu) in treadmill_legs(&dir, &trial) {
            let Some(analysed) = analyse_leg(&imu, DEFAULT_SENSOR_TO_ANKLE_M) else {
                continue;
            };
            print!(
                "| {} {} {leg} | {:.1} |",
                trial.subject, trial.trial, trial.belt_speed_mps
            );
            for (i, (_, f)) in variants.iter().enumerate() {
                let v: Vec<f64> = analysed.strides.iter().filter_map(f).collect();
                let mean = v.iter().sum::<f64>() / v.len() as f64;
                print!(" {mean:.3} |");
                pairs[i][leg.index()].push((mean, trial.belt_speed_mps));
            }
            let yaw = median(
                analysed
                    .strides
                    .iter()
                    .filter_map(|s| s.yaw_3d_deg.map(f64::abs)),
            );
            println!(" {yaw:.1} |");
            tilts.extend(analysed.strides.iter().filter_map(|s| s.end_tilt_3d_deg));
            yaws.extend(
                analysed
                    .strides
                    .iter()
                    .filter_map(|s| s.yaw_3d_deg.map(f64::abs)),
            );
        }
    }
    println!("\n| estimate | left: bias [95 % limits] m/s | right: bias [95 % limits] m/s |\n|---|---|---|");
    for (i, (name, _)) in variants.iter().enumerate() {
        print!("| {name} |");
        for leg in Leg::BOTH {
            let (est, belt): (Vec<f64>, Vec<f64>) = pairs[i][leg.index()].iter().copied().unzip();
            let ba = bland_altman(&est, &belt).expect("pairs");
            print!(
                " {:+.3} [{:+.3}, {:+.3}] |",
                ba.bias, ba.lower_limit, ba.upper_limit
            );
        }
        println!();
    }
    println!(
        "\nmedian |yaw| {:.1}°, median end tilt {:.2}°",
        median(yaws),
        median(tilts)
    );
}

fn tenmeter_table() {
    let mapping = tenmeter_mapping(TENMETER_GYRO_SCALE);
    // Per recording: summed stride length 3-D / sagittal − 1, per model.
    let (mut gcs, mut scs, mut yaws) = (Vec::new(), Vec::new(), Vec::new());
    // Distance walked by the pipeline, sagittal (default) and 3-D strides.
    let mut distances = [Vec::new(), Vec::new()];
    let pipeline_options = |three_d_strides| AnalysisOptions {
        mapping: Some(mapping.clone()),
        three_d_strides,
        ..AnalysisOptions::default()
    };
    for recording in tenmeter_recordings().expect("shared/data/tenmeter") {
        let inputs = recording.inputs();
        let walked: Vec<Option<f64>> = [false, true]
            .iter()
            .map(|&three_d| {
                let analysis =
                    analyze(&inputs, &pipeline_options(three_d), &mut |_| {}).expect("analyses");
                let distance = analysis
                    .result
                    .legs
                    .iter()
                    .next()
                    .and_then(|(_, r)| r.walk.distance_m);
                distance
            })
            .collect();
        if let [Some(sagittal), Some(three_d)] = walked[..] {
            distances[0].push(sagittal - 10.0);
            distances[1].push(three_d - 10.0);
        }
        let legs = read_inputs(&inputs, Some(&mapping)).expect("legs");
        let Some(analysed) = analyse_leg(&legs[0].2, DEFAULT_SENSOR_TO_ANKLE_M) else {
            continue;
        };
        let ratio = |a: fn(&Stride) -> Option<f64>, b: fn(&Stride) -> Option<f64>| {
            let (mut sa, mut sb) = (0.0, 0.0);
            for s in &analysed.strides {
                if let (Some(x), Some(y)) = (a(s), b(s)) {
                    sa += x * s.duration_s;
                    sb += y * s.duration_s;
                }
            }
            100.0 * (sa / sb - 1.0)
        };
        gcs.push(ratio(|s| s.speed_3d_cabgcs_mps, |s| s.speed_cabgcs_mps));
        scs.push(ratio(|s| s.speed_3d_cabscs_mps, |s| s.speed_cabscs_mps));
        yaws.extend(
            analysed
                .strides
                .iter()
                .filter_map(|s| s.yaw_3d_deg.map(f64::abs)),
        );
    }
    let mean_sd = |x: &[f64]| {
        (
            stats::mean(x).unwrap_or(f64::NAN),
            stats::sample_sd(x).unwrap_or(f64::NAN),
        )
    };
    let summary = |x: &[f64]| {
        let (m, sd) = mean_sd(x);
        format!("{m:+.2} % (SD {sd:.2}, n = {})", x.len())
    };
    println!("\n### 10 m walks: summed stride length, 3-D against sagittal\n");
    println!("| model | 3-D / sagittal − 1 |\n|---|---|");
    println!("| cabgcs | {} |", summary(&gcs));
    println!("| cabscs | {} |", summary(&scs));
    println!("\nmedian |yaw| {:.1}°", median(yaws));
    println!("\n| pipeline | distance − 10 m |\n|---|---|");
    let metres = |x: &[f64]| {
        let (m, sd) = mean_sd(x);
        format!("{m:+.2} ± {sd:.2} m (n = {})", x.len())
    };
    println!("| default (sagittal strides) | {} |", metres(&distances[0]));
    println!("| 3-D strides | {} |", metres(&distances[1]));
}

fn main() {
    simulator_table("realistic sensor errors", SensorErrors::realistic());
    simulator_table(
        "out-of-plane shank motion only (realistic amount)",
        SensorErrors {
            out_of_plane: SensorErrors::realistic().out_of_plane,
            ..SensorErrors::none()
        },
    );
    simulator_table(
        "out-of-plane shank motion only, exaggerated (abduction 0.4 per rad, axial rotation 0.05 s)",
        SensorErrors {
            out_of_plane: OutOfPlane {
                abduction_per_rad: 0.4,
                axial_rotation_s: 0.05,
            },
            ..SensorErrors::none()
        },
    );
    treadmill_table();
    tenmeter_table();
}
