//! The sensor's position relative to the ankle, fitted to each leg's
//! recording (`src/ankle.rs`), against the simulator's truth
//! (`sensor_to_ankle_m`, `sensor_forward_m`): speeds 0.4–1.6 m/s, lateral
//! and anterior-tibia mounts, symmetric and hemiparetic gait, with and
//! without quiet standing, realistic sensor errors. Also: the fit used in
//! the pendulum velocity when asked, refused with a notice when the
//! recording is too short, and a distance in the options kept when the fit
//! is not asked for. The lateral component (`sensor_lateral_m`) against the
//! same legs with the sensor 4–6 cm out from a lateral mount's axis: given
//! with its standard error when the out-of-plane motion fixes it to a
//! centimetre, refused otherwise.
//!
//! `cargo test --release --test ankle_from_data -- --nocapture` prints the
//! errors (docs/accuracy.md, "The ankle from the data").

use shankgait::pipeline::{analyze_recordings, Analysis, AnalysisOptions, LegPair};
use shankgait::simulator::{simulate, GaitPattern, MountingPreset, SensorErrors, SimulationConfig};
use shankgait::Leg;

fn analyse(config: &SimulationConfig, options: &AnalysisOptions) -> Analysis {
    let sim = simulate(config).unwrap();
    analyze_recordings(&sim.legs("simulated"), options, &mut |_| {}).unwrap()
}

/// A walk at `speed` with seed `seed`: mounts, geometry, gait and standing
/// vary with `variant`.
fn config(seed: u64, speed: f64, variant: usize, errors: SensorErrors) -> SimulationConfig {
    let anterior = variant % 2 == 1;
    let mount = if anterior {
        MountingPreset::AnteriorTibia
    } else {
        MountingPreset::Lateral
    };
    let k = variant as f64;
    SimulationConfig {
        seed,
        speed_mps: speed,
        sensor_to_ankle_m: [0.20 + 0.03 * k, 0.34 - 0.03 * k],
        sensor_forward_m: if anterior {
            [0.05 + 0.01 * k, 0.03]
        } else {
            [0.0, 0.01]
        },
        mounting: [mount, mount],
        standing_s: if variant < 2 { 3.0 } else { 0.0 },
        midstance_offset_s: if variant % 3 == 0 { 0.01 } else { -0.01 },
        gait: if variant >= 2 {
            GaitPattern::hemiparetic(Leg::Left)
        } else {
            GaitPattern::Symmetric
        },
        errors,
        ..SimulationConfig::ideal(speed)
    }
}

#[test]
fn the_fit_recovers_the_sensor_position_across_speeds_and_mounts() {
    let options = AnalysisOptions::default();
    let mut worst = [0.0f64; 2];
    let mut sum_abs = [0.0f64; 2];
    let mut count = 0;
    let mut worst_free = [0.0f64; 2];
    // From 1.0 m/s up (more rotation in foot flat to fit to).
    let mut worst_brisk = [0.0f64; 2];
    println!("| speed m/s | mount | leg | L true | L error cm | d true | d error cm |");
    println!("|---|---|---|---|---|---|---|");
    for (i, &speed) in [0.4, 0.7, 1.0, 1.3, 1.6].iter().enumerate() {
        for variant in 0..4 {
            for realistic in [true, false] {
                let errors = if realistic {
                    SensorErrors::realistic()
                } else {
                    SensorErrors::none()
                };
                let config = config(
                    7000 + 10 * i as u64 + variant as u64,
                    speed,
                    variant,
                    errors,
                );
                let analysis = analyse(&config, &options);
                for (k, leg) in Leg::BOTH.into_iter().enumerate() {
                    let leg_result = analysis.result.legs.get(leg).unwrap();
                    let ankle = leg_result.ankle.as_ref().unwrap();
                    // Not asked for: reported, not used.
                    assert_eq!(ankle.source, "options");
                    assert_eq!(leg_result.sensor_to_ankle_m, 0.25);
                    let fit = ankle.fit.as_ref().unwrap_or_else(|| {
                        panic!("{speed} m/s variant {variant} {leg}: {:?}", ankle.refused)
                    });
                    let errors = [
                        fit.sensor_to_ankle_m - config.sensor_to_ankle_m[k],
                        fit.sensor_forward_m - config.sensor_forward_m[k],
                    ];
                    for j in 0..2 {
                        if realistic {
                            worst[j] = worst[j].max(errors[j].abs());
                            if speed >= 1.0 {
                                worst_brisk[j] = worst_brisk[j].max(errors[j].abs());
                            }
                            sum_abs[j] += errors[j].abs();
                        } else {
                            worst_free[j] = worst_free[j].max(errors[j].abs());
                        }
                    }
                    if realistic {
                        count += 1;
                        println!(
                            "| {speed} | {} | {leg} | {:.2} | {:+.2} | {:.2} | {:+.2} |",
                            if variant % 2 == 1 {
                                "anterior"
                            } else {
                                "lateral"
                            },
                            config.sensor_to_ankle_m[k],
                            100.0 * errors[0],
                            config.sensor_forward_m[k],
                            100.0 * errors[1]
                        );
                    }
                }
            }
        }
    }
    let mean = sum_abs.map(|s| s / count as f64);
    println!(
        "realistic errors, {count} legs: L worst {:.2} cm, mean |error| {:.2} cm; \
         d worst {:.2} cm, mean |error| {:.2} cm",
        100.0 * worst[0],
        100.0 * mean[0],
        100.0 * worst[1],
        100.0 * mean[1]
    );
    println!(
        "realistic errors from 1.0 m/s: L worst {:.2} cm, d worst {:.2} cm",
        100.0 * worst_brisk[0],
        100.0 * worst_brisk[1]
    );
    println!(
        "error-free: L worst {:.2} cm, d worst {:.2} cm",
        100.0 * worst_free[0],
        100.0 * worst_free[1]
    );
    // Measured (docs/accuracy.md §6): realistic worst L 1.06 cm (0.4 m/s,
    // the gyro's and accelerometer's scale errors, which leave g·s·θ
    // nearly collinear with ω̇) and d 0.82 cm, mean 0.21 / 0.30 cm, from
    // 1.0 m/s 0.34 / 0.47 cm; error-free 0.10 / 0.42 cm.
    assert!(worst[0] < 0.011 && worst[1] < 0.009, "worst {worst:?}");
    assert!(
        worst_brisk[0] < 0.004 && worst_brisk[1] < 0.005,
        "from 1 m/s {worst_brisk:?}"
    );
    assert!(mean[0] < 0.0025 && mean[1] < 0.0031, "mean {mean:?}");
    assert!(
        worst_free[0] < 0.0011 && worst_free[1] < 0.0043,
        "error-free {worst_free:?}"
    );
}

#[test]
fn the_lateral_offset_is_given_only_when_the_out_of_plane_motion_fixes_it() {
    let options = AnalysisOptions::default();
    for errors in [SensorErrors::realistic(), SensorErrors::none()] {
        let (mut determined, mut legs) = (0, 0);
        let (mut worst, mut sum_abs) = (0.0f64, 0.0);
        for (i, &speed) in [0.4, 0.7, 1.0, 1.3, 1.6].iter().enumerate() {
            for variant in 0..4 {
                let base = config(
                    7000 + 10 * i as u64 + variant as u64,
                    speed,
                    variant,
                    errors,
                );
                let k = variant as f64;
                let config = SimulationConfig {
                    sensor_lateral_m: if variant % 2 == 1 {
                        [0.0, 0.01]
                    } else {
                        [0.04 + 0.005 * k, 0.06]
                    },
                    ..base
                };
                let analysis = analyse(&config, &options);
                for (j, leg) in Leg::BOTH.into_iter().enumerate() {
                    let ankle = analysis
                        .result
                        .legs
                        .get(leg)
                        .unwrap()
                        .ankle
                        .as_ref()
                        .unwrap();
                    let fit = ankle.fit.as_ref().unwrap();
                    legs += 1;
                    match fit.lateral_m {
                        Some(lateral) => {
                            assert!(fit.lateral_se_m.unwrap() <= 0.01);
                            assert!(fit.lateral_refused.is_none());
                            let error = lateral - config.sensor_lateral_m[j];
                            worst = worst.max(error.abs());
                            sum_abs += error.abs();
                            determined += 1;
                            println!(
                                "{speed} m/s variant {variant} {leg}: lateral {:.3} m, \
                                 error {:+.2} ± {:.2} cm",
                                config.sensor_lateral_m[j],
                                100.0 * error,
                                100.0 * fit.lateral_se_m.unwrap()
                            );
                        }
                        None => assert!(fit.lateral_refused.is_some()),
                    }
                }
            }
        }
        let mean = sum_abs / determined.max(1) as f64;
        println!(
            "{}: lateral given for {determined} of {legs} legs, worst {:.2} cm, mean |error| {:.2} cm",
            if errors == SensorErrors::none() { "error-free, in-plane" } else { "realistic" },
            100.0 * worst,
            100.0 * mean
        );
        if errors == SensorErrors::none() {
            // No motion out of the sagittal plane: nothing fixes it.
            assert_eq!(determined, 0);
        } else {
            // Measured (docs/accuracy.md §6): 18 of 40 legs, all from
            // 1.0 m/s up, worst 1.63 cm, mean 0.59 cm.
            assert!(determined >= 18, "{determined} legs");
            assert!(worst < 0.0165 && mean < 0.006, "worst {worst}, mean {mean}");
        }
    }
}

#[test]
fn the_fit_in_the_pendulum_removes_the_anterior_offsets_incline_error() {
    // A sensor 6 cm in front of the shank axis: the sagittal pendulum
    // misses the vertical velocity ω·d at both ends of every stride, a
    // positive incline error (docs/accuracy.md §2, `tests/sensor_offset.rs`).
    let config = SimulationConfig {
        sensor_forward_m: [0.06, 0.06],
        mounting: [MountingPreset::AnteriorTibia, MountingPreset::AnteriorTibia],
        standing_s: 0.0,
        ..SimulationConfig::ideal(1.2)
    };
    let given = analyse(&config, &AnalysisOptions::default());
    let fitted = analyse(
        &config,
        &AnalysisOptions {
            ankle_from_data: LegPair::both(true),
            ..AnalysisOptions::default()
        },
    );
    for leg in Leg::BOTH {
        let g = given.result.legs.get(leg).unwrap();
        let f = fitted.result.legs.get(leg).unwrap();
        let ankle = f.ankle.as_ref().unwrap();
        assert_eq!(ankle.source, "data");
        assert_eq!(f.sensor_to_ankle_m, ankle.sensor_to_ankle_m);
        let incline = |r: &shankgait::result::LegResult| r.summary.incline_pct.unwrap();
        let speed = |r: &shankgait::result::LegResult| r.summary.speed_mps.unwrap();
        println!(
            "{leg}: incline {:+.2} → {:+.2} % grade, speed {:.4} → {:.4} m/s",
            incline(g),
            incline(f),
            speed(g),
            speed(f)
        );
        assert!(
            incline(g) > 2.0,
            "the offset's incline error: {}",
            incline(g)
        );
        assert!(
            incline(f).abs() < 0.5,
            "with the fitted offset: {}",
            incline(f)
        );
        assert!((speed(f) - speed(g)).abs() < 0.01 * speed(g));
    }
}

#[test]
fn a_recording_too_short_to_fit_falls_back_with_a_notice() {
    let config = SimulationConfig {
        steady_strides: 2,
        errors: SensorErrors::realistic(),
        ..SimulationConfig::ideal(1.0)
    };
    let options = AnalysisOptions {
        ankle_from_data: LegPair::both(true),
        sensor_to_ankle_m: LegPair::both(0.27),
        ..AnalysisOptions::default()
    };
    let analysis = analyse(&config, &options);
    for (_, leg) in analysis.result.legs.iter() {
        let ankle = leg.ankle.as_ref().unwrap();
        assert_eq!(ankle.source, "fallback");
        assert!(ankle.fit.is_none());
        assert!(ankle.refused.as_ref().unwrap().contains("strides"));
        assert_eq!(leg.sensor_to_ankle_m, 0.27);
        assert!(leg
            .notices
            .iter()
            .any(|n| n.message.contains("the ankle was not found from the data")));
        assert!(leg
            .strides
            .iter()
            .filter_map(|s| s.speed_mps)
            .all(f64::is_finite));
    }
}
