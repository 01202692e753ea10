//! Prints the simulator accuracy tables of docs/accuracy.md: every model on
//! the benchmark trials, and the default model under each alternative
//! processing choice the design had to settle.
//!
//! `cargo run --release --example accuracy_report [TRIALS]`

use shankgait::error_models::{BiasHypothesis, ErrorModel};
use shankgait::evaluation::{benchmark_configs, evaluate_models, AccuracySummary};
use shankgait::pipeline::{AnalysisOptions, LegPair};
use shankgait::resample::Interpolation;
use shankgait::simulator::SensorErrors;
use shankgait::stride::PendulumReference;

const HEADER: &str = "| | trial speed %RMSE | trial speed bias % | stride speed %RMSE | incline RMSE (grade pts) | incline max err | stance % median err | stance % max err | TO median ms | HS median ms | strides missed | spurious |\n|---|---|---|---|---|---|---|---|---|---|---|---|";

fn row(label: &str, s: &AccuracySummary) -> String {
    format!(
        "| {label} | {:.2} | {:+.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} % | {} |",
        s.trial_speed_pct_rmse,
        s.trial_speed_bias_pct,
        s.stride_speed_pct_rmse,
        s.trial_incline_rmse_pct,
        s.trial_incline_max_error_pct,
        s.stance_pct_median_abs_error,
        s.stance_pct_max_abs_error,
        s.toe_off_median_abs_error_ms,
        s.heel_strike_median_abs_error_ms,
        100.0 * s.missed_stride_fraction,
        s.spurious_strides
    )
}

fn main() {
    let trials: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(36);
    let defaults = AnalysisOptions::default();
    for (title, errors) in [
        ("realistic sensor errors", SensorErrors::realistic()),
        ("no sensor errors", SensorErrors::none()),
    ] {
        let configs = benchmark_configs(trials, 2026, errors);
        let summaries = evaluate_models(&configs, &ErrorModel::ALL, &defaults)
            .expect("the benchmark trials analyse");
        println!("\n### Every model, {trials} simulated trials, {title}\n\n{HEADER}");
        for s in &summaries {
            println!("{}", row(s.model.name(), s));
        }
    }

    let realistic = SensorErrors::realistic();
    let none = SensorErrors::none();
    let budget: Vec<(&str, SensorErrors)> = vec![
        (
            "misalignment 4°",
            SensorErrors {
                misalignment_deg: realistic.misalignment_deg,
                ..none
            },
        ),
        (
            "acc bias 0.08 m/s² + walk",
            SensorErrors {
                acc_bias_mps2: realistic.acc_bias_mps2,
                acc_bias_walk_mps2_per_sqrt_s: realistic.acc_bias_walk_mps2_per_sqrt_s,
                ..none
            },
        ),
        (
            "gyro bias 0.8 deg/s + walk",
            SensorErrors {
                gyr_bias_dps: realistic.gyr_bias_dps,
                gyr_bias_walk_dps_per_sqrt_s: realistic.gyr_bias_walk_dps_per_sqrt_s,
                ..none
            },
        ),
        (
            "scale error 1.5 %",
            SensorErrors {
                scale_error: realistic.scale_error,
                ..none
            },
        ),
        (
            "noise",
            SensorErrors {
                acc_noise_mps2_per_sqrt_hz: realistic.acc_noise_mps2_per_sqrt_hz,
                gyr_noise_dps_per_sqrt_hz: realistic.gyr_noise_dps_per_sqrt_hz,
                ..none
            },
        ),
        (
            "out-of-plane motion",
            SensorErrors {
                out_of_plane: realistic.out_of_plane,
                ..none
            },
        ),
        (
            "2 % dropped samples + 1 ms jitter",
            SensorErrors {
                drop_fraction: realistic.drop_fraction,
                drop_mean_burst_samples: realistic.drop_mean_burst_samples,
                jitter_s: realistic.jitter_s,
                ..none
            },
        ),
        (
            "5 % dropped samples",
            SensorErrors {
                drop_fraction: 0.05,
                drop_mean_burst_samples: realistic.drop_mean_burst_samples,
                ..none
            },
        ),
    ];
    println!(
        "\n### {} with one sensor error at a time, {trials} trials\n\n{HEADER}",
        defaults.model
    );
    for (label, errors) in budget {
        let configs = benchmark_configs(trials, 2026, errors);
        let summary = evaluate_models(&configs, &[defaults.model], &defaults)
            .expect("the benchmark trials analyse");
        println!("{}", row(label, &summary[0]));
    }

    let configs = benchmark_configs(trials, 2026, realistic);
    let mut variants: Vec<(&str, AnalysisOptions)> = vec![("default", defaults.clone())];
    let mut with = |label: &'static str, change: &dyn Fn(&mut AnalysisOptions)| {
        let mut options = defaults.clone();
        change(&mut options);
        variants.push((label, options));
    };
    with("equal-axes bias (thesis)", &|o| {
        o.bias = BiasHypothesis::EqualAxes
    });
    with("no gyro drift removal (thesis)", &|o| {
        o.remove_angle_drift = false
    });
    with(
        "shank-vertical event on the 2.5 Hz ω only (thesis)",
        &|o| o.events.shank_vertical_refine_s = 0.0,
    );
    with("accelerations unfiltered", &|o| {
        o.filters.integration_acc_hz = None
    });
    with("accelerations at 3 Hz (thesis 5.2.3)", &|o| {
        o.filters.integration_acc_hz = Some(3.0)
    });
    with("gyro unfiltered", &|o| o.filters.integration_gyro_hz = None);
    with("gravity from mid-stance even when standing", &|o| {
        o.alignment.prefer_mid_stance = true
    });
    with("gaps only up to 0.05 s bridged", &|o| {
        o.gaps.max_bridge_s = 0.05
    });
    with("cubic gap interpolation", &|o| {
        o.gaps.interpolation = Interpolation::Cubic
    });
    with(
        "gaps bridged by the line alone (thesis; no stride shape)",
        &|o| o.gaps.stride_shape = false,
    );
    with(
        "ankle from the data (L, d fitted per leg, not the true L)",
        &|o| o.ankle_from_data = LegPair::both(true),
    );
    with(
        "pendulum boundary conditions over foot flat, after the opening and before the closing instant (≤ 0.1 s)",
        &|o| o.pendulum_reference = PendulumReference::AfterBefore,
    );
    with(
        "pendulum boundary conditions at the shank-vertical instant (thesis)",
        &|o| o.pendulum_reference = PendulumReference::Instant,
    );
    with(
        "pendulum boundary conditions over the foot flat before both instants, carried with the stride's correction (`before-corrected`, §8)",
        &|o| o.pendulum_reference = PendulumReference::BeforeCorrected,
    );
    with("3-D strides (stride3d)", &|o| o.three_d_strides = true);
    with("all thesis choices together", &|o| {
        o.gaps.stride_shape = false;
        o.bias = BiasHypothesis::EqualAxes;
        o.remove_angle_drift = false;
        o.events.shank_vertical_refine_s = 0.0;
        o.filters.integration_acc_hz = Some(3.0);
    });
    println!(
        "\n### {} under alternative choices, {trials} trials, realistic errors\n\n{HEADER}",
        defaults.model
    );
    for (label, options) in &variants {
        let summary = evaluate_models(&configs, &[options.model], options)
            .expect("the benchmark trials analyse");
        println!("{}", row(label, &summary[0]));
    }
    let error_free = benchmark_configs(trials, 2026, SensorErrors::none());
    println!(
        "\n### {} with the pendulum boundary conditions taken in turn, {trials} trials, no \
         sensor errors\n\n{HEADER}",
        defaults.model
    );
    for reference in PendulumReference::ALL {
        let options = AnalysisOptions {
            pendulum_reference: reference,
            ..defaults.clone()
        };
        let summary = evaluate_models(&error_free, &[options.model], &options)
            .expect("the benchmark trials analyse");
        println!("{}", row(reference.name(), &summary[0]));
    }
}
