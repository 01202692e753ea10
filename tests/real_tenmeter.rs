//! Distance walked on the `tenmeter` recordings (GitHub
//! `18021007583/Gait-rehabilitation-monitoring`): 10 healthy adults, 2–4
//! trials each of a 10 m straight walk from standing to standing, MPU9250
//! on the lateral shank of each leg (separate recordings per leg), 100 Hz.
//! The only truth is the nominal 10 m.
//!
//! The files are read with an explicit column mapping whose gyro scale is
//! twice the vendor's (the evidence is in `docs/tenmeter.md`); the vendor's
//! scale is run as well, for comparison. Run with
//! `cargo test --test real_tenmeter -- --nocapture` to see the tables.
//! The data are read from `shared/data` beside the repository; the test is
//! skipped with a message when it is missing.

use nalgebra::{DMatrix, DVector};
use shankgait::alignment::{find_mounting, AlignmentOptions};
use shankgait::events::{detect_strides, EventParams, RejectReason};
use shankgait::filter::ZeroPhaseLowPass;
use shankgait::pipeline::read_inputs;
use shankgait::pipeline::{analyze, AnalysisOptions, LegPair, DEFAULT_SENSOR_TO_ANKLE_M};
use shankgait::resample::{to_uniform, GapPolicy};
use shankgait::stats;
use shankgait::stride::PendulumReference;
use shankgait::{Leg, GRAVITY_MPS2};

#[path = "support/datasets.rs"]
mod datasets;

use datasets::{
    tenmeter_mapping as mapping, tenmeter_recordings as recordings, TenmeterRecording as Recording,
};

/// The nominal walking distance of every trial, m.
const WALKWAY_M: f64 = 10.0;

/// One leg's recording of one trial, analysed.
struct TrialLeg {
    name: String,
    leg: Leg,
    distance_m: Option<f64>,
    reason: Option<String>,
    /// Mean stride speed (valid strides), m/s.
    speed_mps: Option<f64>,
    /// Standing → standing, s.
    walk_time_s: Option<f64>,
    strides: usize,
    bridged: usize,
}

/// Every recording analysed with the gyro count scale `gyro_scale` and the
/// sensor-to-ankle distance `sensor_to_ankle_m` (m) on both legs.
fn analyse_all(gyro_scale: f64, sensor_to_ankle_m: f64) -> Option<Vec<TrialLeg>> {
    analyse_all_with(gyro_scale, sensor_to_ankle_m, PendulumReference::default())
}

/// [`analyse_all`] with the pendulum boundary conditions taken as `reference`.
fn analyse_all_with(
    gyro_scale: f64,
    sensor_to_ankle_m: f64,
    reference: PendulumReference,
) -> Option<Vec<TrialLeg>> {
    let options = AnalysisOptions {
        mapping: Some(mapping(gyro_scale)),
        sensor_to_ankle_m: LegPair::both(sensor_to_ankle_m),
        pendulum_reference: reference,
        ..AnalysisOptions::default()
    };
    let results = recordings()?
        .into_iter()
        .map(|recording| {
            let Recording { name, leg, .. } = &recording;
            let (name, leg) = (name.clone(), *leg);
            let inputs = recording.inputs();
            let analysis =
                analyze(&inputs, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
            let result = analysis.result.legs.get(leg).expect("the leg was analysed");
            TrialLeg {
                name,
                leg,
                distance_m: result.walk.distance_m,
                reason: result.walk.unavailable_reason.clone(),
                speed_mps: result.summary.speed_mps,
                walk_time_s: result
                    .walk
                    .start_s
                    .zip(result.walk.end_s)
                    .map(|(a, b)| b - a),
                strides: result.summary.stride_count,
                bridged: result.walk.bridged_strides,
            }
        })
        .collect();
    Some(results)
}

/// Agreement with 10 m over the trials of `leg` (both legs with `None`)
/// that have a distance.
struct Agreement {
    n: usize,
    /// Mean of estimate − 10 m, m.
    mean_error_m: f64,
    /// Sample SD of the errors, m.
    sd_m: f64,
    /// RMSE / 10 m, %.
    rmse_pct: f64,
    /// Mean of the trials' mean stride speeds, m/s.
    mean_speed_mps: f64,
}

fn agreement(trials: &[TrialLeg], leg: Option<Leg>) -> Agreement {
    let selected: Vec<&TrialLeg> = trials
        .iter()
        .filter(|t| leg.is_none_or(|l| t.leg == l))
        .collect();
    let estimates: Vec<f64> = selected.iter().filter_map(|t| t.distance_m).collect();
    let speeds: Vec<f64> = selected.iter().filter_map(|t| t.speed_mps).collect();
    let truth = vec![WALKWAY_M; estimates.len()];
    let ba = stats::bland_altman(&estimates, &truth).expect("at least two distances");
    Agreement {
        n: ba.n,
        // Bland–Altman differences are reference − estimate.
        mean_error_m: -ba.bias,
        sd_m: ba.sd,
        rmse_pct: stats::percent_rmse(&estimates, &truth).expect("finite distances"),
        mean_speed_mps: stats::mean(&speeds).expect("at least one speed"),
    }
}

fn print_table(title: &str, trials: &[TrialLeg]) {
    println!("\n### {title}\n");
    println!(
        "| recording | leg | distance (m) | stride speed (m/s) | walk time (s) | \
         distance / time (m/s) | strides | bridged |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for t in trials {
        let distance = t.distance_m.map_or_else(
            || format!("— ({})", t.reason.as_deref().unwrap_or("?")),
            |d| format!("{d:.2}"),
        );
        let number = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.2}"));
        let overall = t.distance_m.zip(t.walk_time_s).map(|(d, time)| d / time);
        println!(
            "| {} | {} | {distance} | {} | {} | {} | {} | {} |",
            t.name,
            t.leg,
            number(t.speed_mps),
            number(t.walk_time_s),
            number(overall),
            t.strides,
            t.bridged
        );
    }
    println!("\n| legs | n | mean error (m) | SD (m) | %RMSE | mean stride speed (m/s) |");
    println!("|---|---|---|---|---|---|");
    for (label, leg) in [
        ("left", Some(Leg::Left)),
        ("right", Some(Leg::Right)),
        ("both", None),
    ] {
        let a = agreement(trials, leg);
        println!(
            "| {label} | {} | {:+.2} | {:.2} | {:.1} | {:.2} |",
            a.n, a.mean_error_m, a.sd_m, a.rmse_pct, a.mean_speed_mps
        );
    }
}

#[test]
fn distance_walked_against_ten_metres() {
    let Some(trials) = analyse_all(datasets::TENMETER_GYRO_SCALE, DEFAULT_SENSOR_TO_ANKLE_M) else {
        return;
    };
    print_table("Gyro scale ×2 (±2000 deg/s, established)", &trials);
    // Measured with the product defaults (shank-axis bias, per-stride gyro
    // drift removal, gaps ≤ 0.1 s bridged): 65 of 66 recordings give a
    // distance (the one without ends 2 s after the walk with a drifting
    // gyro), mean error −0.35 m, SD 0.48 m, %RMSE 6.0; left −0.46 m, right
    // −0.25 m, with the pendulum boundary conditions centred on the
    // shank-vertical instants (at the instant alone −0.39 ± 0.48 m, 6.1 %;
    // docs/accuracy.md §7). With the thesis' choices (equal-axes bias, no drift removal)
    // it was −0.11 ± 0.50 m: the 0.27 m difference is within what the
    // unpublished sensor height moves (6.4 cm of distance per cm), so these
    // recordings cannot choose between the two; the simulator can
    // (docs/accuracy.md).
    let available = trials.iter().filter(|t| t.distance_m.is_some()).count();
    assert!(available >= 65, "{available} of {} distances", trials.len());
    let both = agreement(&trials, None);
    assert!(
        both.mean_error_m.abs() < 0.40,
        "mean error {} m",
        both.mean_error_m
    );
    assert!(both.sd_m < 0.55, "SD {} m", both.sd_m);
    assert!(both.rmse_pct < 6.5, "%RMSE {}", both.rmse_pct);
    for leg in Leg::BOTH {
        let a = agreement(&trials, Some(leg));
        assert!(
            a.mean_error_m.abs() < 0.55,
            "{leg}: mean error {} m",
            a.mean_error_m
        );
    }
    // Healthy adults at a self-chosen pace walk at 1.0–1.4 m/s; these
    // trials are slower (measured trial means 0.71–1.27 m/s, 0.97 m/s on
    // average) but within the range of normal walking.
    assert!(
        (0.9..1.1).contains(&both.mean_speed_mps),
        "{}",
        both.mean_speed_mps
    );
}

#[test]
fn every_pendulum_boundary_condition_on_the_ten_metre_walks() {
    // Measured (docs/accuracy.md §7–8), mean error and SD of the distance
    // walked over both legs, m: none reaches issue #9's ±0.1 m and 0.3 m.
    let measured = |reference| match reference {
        PendulumReference::Instant => (-0.39, 0.48),
        PendulumReference::AfterBefore => (-0.34, 0.48),
        PendulumReference::Centred => (-0.35, 0.48),
        PendulumReference::BeforeCorrected => (-0.30, 0.47),
    };
    println!("\n| pendulum reference | n | mean error (m) | SD (m) | %RMSE |");
    println!("|---|---|---|---|---|");
    for reference in PendulumReference::ALL {
        let Some(trials) = analyse_all_with(
            datasets::TENMETER_GYRO_SCALE,
            DEFAULT_SENSOR_TO_ANKLE_M,
            reference,
        ) else {
            return;
        };
        let both = agreement(&trials, None);
        println!(
            "| {} | {} | {:+.2} | {:.2} | {:.1} |",
            reference.name(),
            both.n,
            both.mean_error_m,
            both.sd_m,
            both.rmse_pct
        );
        let (mean_error_m, sd_m) = measured(reference);
        // Within the printed figures' rounding.
        assert!(
            (both.mean_error_m - mean_error_m).abs() <= 0.006,
            "{}: mean error {} m",
            reference.name(),
            both.mean_error_m
        );
        assert!(
            (both.sd_m - sd_m).abs() <= 0.006,
            "{}: SD {} m",
            reference.name(),
            both.sd_m
        );
    }
}

#[test]
fn vendor_gyro_scale_for_comparison() {
    let Some(trials) = analyse_all(1.0, DEFAULT_SENSOR_TO_ANKLE_M) else {
        return;
    };
    print_table("Vendor gyro scale (±1000 deg/s)", &trials);
    // With half the angular rate the shank turns half as far, the inverted
    // pendulum speed halves and so does the distance: measured mean error
    // −4.82 m (distance ≈ 5.2 m), and 1 of 66 recordings loses a stride the
    // model rejects as not a forward stride.
    let both = agreement(&trials, None);
    assert!(
        both.mean_error_m < -4.0,
        "mean error {} m",
        both.mean_error_m
    );
}

#[test]
fn sensitivity_to_the_sensor_to_ankle_distance() {
    // The placement was not published; the default is 0.25 m and the
    // stance fit of docs/tenmeter.md puts the sensors at a median 0.23 m.
    println!("\n| sensor-to-ankle (m) | n | mean error (m) | SD (m) | %RMSE |");
    println!("|---|---|---|---|---|");
    let mut mean_errors = Vec::new();
    for sensor_to_ankle_m in [0.20, 0.25, 0.30] {
        let Some(trials) = analyse_all(datasets::TENMETER_GYRO_SCALE, sensor_to_ankle_m) else {
            return;
        };
        let a = agreement(&trials, None);
        println!(
            "| {sensor_to_ankle_m:.2} | {} | {:+.2} | {:.2} | {:.1} |",
            a.n, a.mean_error_m, a.sd_m, a.rmse_pct
        );
        mean_errors.push(a.mean_error_m);
    }
    // The inverted-pendulum references scale with L, so a longer L walks
    // further.
    assert!(
        mean_errors.windows(2).all(|w| w[1] > w[0]),
        "{mean_errors:?}"
    );
}

/// Low-pass cut-off for the stance fit, Hz: keeps the shank's rotation and
/// removes the foot-contact transients from a_t.
const STANCE_FIT_CUTOFF_HZ: f64 = 6.0;
/// The stance window around each shank-vertical event, samples at 100 Hz:
/// 0.1 s before to 0.2 s after, about 10–35 % of a 1.2 s stride, when the
/// foot is flat and the ankle still.
const STANCE_WINDOW: (usize, usize) = (10, 20);

/// The gyro scale the accelerometer asks for, and the sensor-to-ankle
/// distance, from the recording read at the vendor's scale: (s, L in m).
///
/// With the foot flat the shank pivots about the still ankle, so the
/// sensor L above it reads a_t = g·sin θ − L·α (the centripetal L·ω² lies
/// along the shank, in a_n). With the vendor's ω_v the true θ = s·θ_v + c
/// and α = s·α_v; over a stance sin θ ≈ θ, so
/// a_t/g ≈ s·θ_v + c_k − (L·s/g)·α_v: linear in s, L·s and one offset c_k
/// per stance (θ_v is integrated across the whole recording).
fn stance_gyro_scale(recording: &Recording) -> (f64, f64) {
    let name = &recording.name;
    let legs = read_inputs(&recording.inputs(), Some(&mapping(1.0))).expect("readable");
    let (_, _, imu) = legs.first().expect("one leg");
    let uniform = to_uniform(imu, &GapPolicy::default()).expect("uniform grid");
    let mounting = find_mounting(&uniform, &AlignmentOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let signals = mounting.project(&uniform);
    let events = detect_strides(&signals, &EventParams::default()).expect("events");
    let mut verticals: Vec<usize> = events
        .iter()
        .filter(|e| {
            !matches!(
                e.rejection,
                Some(RejectReason::GaitInitiation | RejectReason::GaitTermination)
            )
        })
        .flat_map(|e| [e.start, e.end])
        .collect();
    verticals.sort_unstable();
    verticals.dedup();
    let fs = signals.sample_rate_hz;
    let low_pass = ZeroPhaseLowPass::new(STANCE_FIT_CUTOFF_HZ, fs).expect("filter");
    let omega = low_pass.apply(&signals.omega_rps).expect("filtered ω");
    let acc_t = low_pass.apply(&signals.acc_t_mps2).expect("filtered a_t");
    let dt = signals.dt_s();
    let mut theta = vec![0.0; omega.len()];
    for k in 1..omega.len() {
        theta[k] = theta[k - 1] + 0.5 * dt * (omega[k - 1] + omega[k]);
    }
    let (before, after) = STANCE_WINDOW;
    let windows: Vec<std::ops::RangeInclusive<usize>> = verticals
        .iter()
        .filter(|&&sv| sv >= before && sv + after + 1 < omega.len())
        .map(|&sv| sv - before..=sv + after)
        .collect();
    let rows: usize = windows.iter().map(|w| w.clone().count()).sum();
    let mut design = DMatrix::zeros(rows, 2 + windows.len());
    let mut observed = DVector::zeros(rows);
    let mut row = 0;
    for (j, window) in windows.iter().enumerate() {
        for k in window.clone() {
            let alpha = (omega[k + 1] - omega[k - 1]) / (2.0 * dt);
            design[(row, 0)] = theta[k];
            design[(row, 1)] = -alpha / GRAVITY_MPS2;
            design[(row, 2 + j)] = 1.0;
            observed[row] = acc_t[k] / GRAVITY_MPS2;
            row += 1;
        }
    }
    let solution = design
        .svd(true, true)
        .solve(&observed, 1e-12)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (solution[0], solution[1] / solution[0])
}

#[test]
fn stance_accelerometer_tilt_asks_for_twice_the_vendor_gyro_scale() {
    let Some(recordings) = recordings() else {
        return;
    };
    let fits: Vec<(String, f64, f64)> = recordings
        .iter()
        .map(|r| {
            let (scale, sensor_to_ankle_m) = stance_gyro_scale(r);
            (r.name.clone(), scale, sensor_to_ankle_m)
        })
        .collect();
    println!("\n| recording | gyro scale s | L (m) |\n|---|---|---|");
    for (name, scale, length) in &fits {
        println!("| {name} | {scale:.2} | {length:.3} |");
    }
    let scales: Vec<f64> = fits.iter().map(|f| f.1).collect();
    let lengths: Vec<f64> = fits.iter().map(|f| f.2).collect();
    let quartile = |q: f64| stats::quantile(&scales, q).expect("finite scales");
    let median_scale = quartile(0.5);
    let quartiles = (quartile(0.25), quartile(0.75));
    let median_length = stats::median(&lengths).expect("finite distances");
    println!(
        "\nmedian s = {median_scale:.2} (quartiles {:.2}–{:.2}), median L = {median_length:.3} m, \
         {} recordings",
        quartiles.0,
        quartiles.1,
        fits.len()
    );
    // The vendor's scale (s = 1) is far outside the spread; 2 (the
    // ±2000 deg/s range) is inside it, and the L it implies is a plausible
    // mid-shank placement.
    assert!(
        (1.8..2.3).contains(&median_scale),
        "median s {median_scale}"
    );
    assert!(
        quartiles.0 > 1.3 && quartiles.0 < 2.0 && quartiles.1 > 2.0,
        "{quartiles:?}"
    );
    assert!(
        (0.15..0.35).contains(&median_length),
        "median L {median_length}"
    );
}
