//! Which property of a person's (a leg's) signals predicts the leg's speed
//! or distance error? Issue #9 part 4; the tables of docs/accuracy.md
//! "Between-person offsets".
//!
//! For every measured stride of the MovingReality treadmill trials (belt
//! speed truth) and of the 10 m walks (nominal distance) it computes
//! physically motivated features (`examples/common/strides.rs`): the
//! mounting, the stance shape, the pendulum-predicted ankle's motion
//! around mid-stance, out-of-plane motion and timing. Each leg's median
//! feature is correlated (Pearson r) with the leg's error; on the
//! treadmill, where every stride has the belt as truth, also stride by
//! stride within each trial (both sides centred on the trial-leg mean), so
//! that person and speed — confounded between the four people — drop out.
//!
//! `cargo run --release --example offset_diagnosis`

#[path = "../tests/support/datasets.rs"]
mod datasets;
#[path = "../tests/support/insoles.rs"]
mod insoles;
#[path = "common/strides.rs"]
mod strides;
#[path = "../tests/support/table.rs"]
mod table;

use datasets::{
    data_files, movingreality_dir, read, tenmeter_mapping, tenmeter_recordings, treadmill_legs,
    TENMETER_GYRO_SCALE,
};
use insoles::pressure_events;
use shankgait::evaluation::{analyze_treadmill_trial, movingreality_trials};
use shankgait::io::ColumnMapping;
use shankgait::pipeline::{analyze, read_inputs, AnalysisOptions, LegPair};
use shankgait::stats;
use shankgait::stride::DEFAULT_SENSOR_TO_ANKLE_M;
use shankgait::Leg;
use strides::{analyse_leg, median, mounting_angles, pearson, LegStrides, Stride};

/// How a stride gives a feature.
type StrideFeature = fn(&Stride) -> Option<f64>;
/// A feature: its name and how a stride gives it.
type Feature = (&'static str, StrideFeature);
/// How a leg gives a value.
type LegValue = Box<dyn Fn(&LegRow) -> f64>;

fn features() -> Vec<Feature> {
    vec![
        ("stride time (s)", |s| Some(s.duration_s)),
        ("stance (%)", |s| Some(s.stance_pct)),
        ("|ω| at SV (rad/s)", |s| Some(s.omega_sv_rps)),
        ("pendulum share L·|ω_SV|/v", |s| Some(s.pendulum_share)),
        ("SV phase in stance (0 = HS, 1 = TO)", |s| s.sv_phase),
        ("ankle gain foot-flat → SV, forward (m/s)", |s| {
            s.ankle_gain_mps.map(|v| v[0])
        }),
        ("ankle gain forward / stride speed (%)", |s| {
            s.ankle_gain_mps.map(|v| 100.0 * v[0] / s.speed_mps)
        }),
        ("ankle gain foot-flat → SV, up (m/s)", |s| {
            s.ankle_gain_mps.map(|v| v[1])
        }),
        ("ankle velocity 0–0.1 s after SV, forward (m/s)", |s| {
            s.ankle_after_sv_mps.map(|v| v[0])
        }),
        ("ankle velocity 0–0.1 s after SV, up (m/s)", |s| {
            s.ankle_after_sv_mps.map(|v| v[1])
        }),
        ("ankle residual acc at SV, forward (m/s²)", |s| {
            s.ankle_acc_sv_mps2.map(|v| v[0])
        }),
        ("ankle residual acc at SV, up (m/s²)", |s| {
            s.ankle_acc_sv_mps2.map(|v| v[1])
        }),
        ("incline (% grade)", |s| Some(s.incline_pct)),
        ("off-plane gyro RMS / ω RMS", |s| Some(s.off_plane_ratio)),
        ("axial rotation range (deg)", |s| Some(s.axial_range_deg)),
        ("frontal rotation range (deg)", |s| {
            Some(s.frontal_range_deg)
        }),
        ("lateral acc RMS (m/s²)", |s| Some(s.lateral_acc_rms_mps2)),
        ("3-D yaw of progression from shank plane (deg)", |s| {
            s.yaw_3d_deg.map(f64::abs)
        }),
    ]
}

/// One leg of one trial with its error.
struct LegRow {
    group: String,
    person_leg: String,
    leg: Leg,
    /// Relative error of the leg's estimate, %.
    error_pct: f64,
    /// Reference speed for per-stride errors (treadmill), m/s.
    truth_mps: Option<f64>,
    analysed: LegStrides,
}

fn leg_feature(row: &LegRow, f: fn(&Stride) -> Option<f64>) -> f64 {
    median(row.analysed.strides.iter().filter_map(f))
}

fn mounting_features(row: &LegRow) -> [f64; 3] {
    let (tilt, turn) = mounting_angles(&row.analysed.mounting);
    [
        tilt,
        turn,
        row.analysed
            .mounting
            .sagittal_energy_fraction
            .unwrap_or(f64::NAN),
    ]
}

/// The sensor-to-ankle distance the features and estimates use, m:
/// `SHANKGAIT_DIAG_L` or the default 0.25 m (to show that a finding does
/// not hang on the unpublished distance).
fn sensor_to_ankle_m() -> f64 {
    std::env::var("SHANKGAIT_DIAG_L")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_SENSOR_TO_ANKLE_M)
}

fn treadmill_rows() -> Vec<LegRow> {
    let dir = movingreality_dir().expect("shared/data present");
    let mut rows = Vec::new();
    for trial in movingreality_trials(&dir).expect("manifest") {
        let options = AnalysisOptions {
            sensor_to_ankle_m: LegPair::both(sensor_to_ankle_m()),
            ..AnalysisOptions::default()
        };
        let pipeline = analyze_treadmill_trial(&dir, &trial, &options).expect("analyses");
        for (leg, _, imu) in treadmill_legs(&dir, &trial) {
            let Some(analysed) = analyse_leg(&imu, sensor_to_ankle_m()) else {
                continue;
            };
            let mean = analysed.strides.iter().map(|s| s.speed_mps).sum::<f64>()
                / analysed.strides.len() as f64;
            let pipeline_mean = pipeline
                .legs
                .iter()
                .find(|(l, ..)| *l == leg)
                .map_or(f64::NAN, |(_, s, ..)| *s);
            eprintln!(
                "{} {} {leg}: here {mean:.3} m/s ({} strides), pipeline {pipeline_mean:.3}",
                trial.subject,
                trial.trial,
                analysed.strides.len()
            );
            rows.push(LegRow {
                group: format!("{} {}", trial.subject, trial.trial),
                person_leg: format!("{} {leg}", trial.subject),
                leg,
                error_pct: 100.0 * (mean / trial.belt_speed_mps - 1.0),
                truth_mps: Some(trial.belt_speed_mps),
                analysed,
            });
        }
    }
    rows
}

fn tenmeter_rows() -> Vec<LegRow> {
    let mapping = tenmeter_mapping(TENMETER_GYRO_SCALE);
    let mut rows = Vec::new();
    for recording in tenmeter_recordings().expect("shared/data/tenmeter") {
        let (leg, inputs) = (recording.leg, recording.inputs());
        let options = AnalysisOptions {
            mapping: Some(mapping.clone()),
            sensor_to_ankle_m: LegPair::both(sensor_to_ankle_m()),
            ..AnalysisOptions::default()
        };
        let analysis = analyze(&inputs, &options, &mut |_| {}).expect("analyses");
        let Some(distance) = analysis
            .result
            .legs
            .get(leg)
            .and_then(|r| r.walk.distance_m)
        else {
            continue;
        };
        let legs = read_inputs(&inputs, Some(&mapping)).expect("legs");
        let (_, _, imu) = &legs[0];
        let Some(analysed) = analyse_leg(imu, sensor_to_ankle_m()) else {
            continue;
        };
        rows.push(LegRow {
            group: recording.name.clone(),
            person_leg: format!("{} {leg}", recording.person()),
            leg,
            error_pct: 100.0 * (distance / 10.0 - 1.0),
            truth_mps: None,
            analysed,
        });
    }
    rows
}

/// Mean of `value` over the rows of each person-leg: (labels, values).
fn per_person_leg(rows: &[LegRow], value: impl Fn(&LegRow) -> f64) -> Vec<f64> {
    let mut labels: Vec<&str> = rows.iter().map(|r| r.person_leg.as_str()).collect();
    labels.sort();
    labels.dedup();
    labels
        .iter()
        .map(|l| {
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| r.person_leg == *l)
                .map(&value)
                .filter(|x| x.is_finite())
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        })
        .collect()
}

/// Residuals of `y` after a least-squares line on `x`.
fn residuals(y: &[f64], x: &[f64]) -> Vec<f64> {
    let n = y.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    y.iter()
        .zip(x)
        .map(|(b, a)| b - my - slope * (a - mx))
        .collect()
}

fn fmt_r((r, n): (f64, usize)) -> String {
    if r.is_finite() {
        format!("{r:+.2} ({n})")
    } else {
        format!("– ({n})")
    }
}

fn report(title: &str, rows: &[LegRow]) {
    println!("\n### {title}\n");
    let names = features();
    // Per-leg table.
    print!("| trial-leg | error % | tilt ° | turn ° | sagittal energy |");
    for (name, _) in &names {
        print!(" {name} |");
    }
    println!();
    println!("|{}", "---|".repeat(5 + names.len()));
    for r in rows {
        let m = mounting_features(r);
        print!(
            "| {} {} | {:+.1} | {:.0} | {:.0} | {:.3} |",
            r.group, r.leg, r.error_pct, m[0], m[1], m[2]
        );
        for (_, f) in &names {
            print!(" {:.3} |", leg_feature(r, *f));
        }
        println!();
    }
    // Correlations.
    let errors: Vec<f64> = rows.iter().map(|r| r.error_pct).collect();
    let person_errors = per_person_leg(rows, |r| r.error_pct);
    let truth: Vec<f64> = rows
        .iter()
        .map(|r| r.truth_mps.unwrap_or(f64::NAN))
        .collect();
    let with_truth = truth.iter().all(|t| t.is_finite());
    println!(
        "\n| feature | r with the error, per trial-leg (n) | per person-leg (n) | {}within trial-legs, per stride (n) |",
        if with_truth {
            "partial r given belt speed (n) | "
        } else {
            ""
        }
    );
    println!("|---|---|---|{}", if with_truth { "---|---|" } else { "" });
    let mut columns: Vec<(String, LegValue)> = vec![
        (
            "mounting: shank-axis tilt (deg)".into(),
            Box::new(|r| mounting_features(r)[0]),
        ),
        (
            "mounting: turn about the shank (deg)".into(),
            Box::new(|r| mounting_features(r)[1]),
        ),
        (
            "mounting: sagittal share of gyro energy".into(),
            Box::new(|r| mounting_features(r)[2]),
        ),
    ];
    for (name, f) in names.iter().copied() {
        columns.push((name.to_string(), Box::new(move |r| leg_feature(r, f))));
    }
    let stride_level: Vec<Option<StrideFeature>> = (0..3)
        .map(|_| None)
        .chain(names.iter().map(|(_, f)| Some(*f)))
        .collect();
    for ((name, value), stride_f) in columns.iter().zip(stride_level) {
        let x: Vec<f64> = rows.iter().map(value).collect();
        let per_leg = pearson(&x, &errors);
        let per_person = pearson(&per_person_leg(rows, |r| value(r)), &person_errors);
        print!("| {name} | {} | {} |", fmt_r(per_leg), fmt_r(per_person));
        if with_truth {
            let ok: Vec<usize> = (0..x.len()).filter(|&i| x[i].is_finite()).collect();
            let xs: Vec<f64> = ok.iter().map(|&i| x[i]).collect();
            let es: Vec<f64> = ok.iter().map(|&i| errors[i]).collect();
            let ts: Vec<f64> = ok.iter().map(|&i| truth[i]).collect();
            let partial = pearson(&residuals(&xs, &ts), &residuals(&es, &ts));
            print!(" {} |", fmt_r(partial));
            // Stride by stride, centred per trial-leg.
            let (mut sx, mut se) = (Vec::new(), Vec::new());
            if let Some(f) = stride_f {
                for r in rows {
                    let belt = r.truth_mps.unwrap();
                    let pairs: Vec<(f64, f64)> = r
                        .analysed
                        .strides
                        .iter()
                        .filter_map(|s| f(s).map(|v| (v, 100.0 * (s.speed_mps / belt - 1.0))))
                        .filter(|(v, _)| v.is_finite())
                        .collect();
                    if pairs.len() < 3 {
                        continue;
                    }
                    let mx = pairs.iter().map(|p| p.0).sum::<f64>() / pairs.len() as f64;
                    let me = pairs.iter().map(|p| p.1).sum::<f64>() / pairs.len() as f64;
                    for (v, e) in pairs {
                        sx.push(v - mx);
                        se.push(e - me);
                    }
                }
                print!(" {} |", fmt_r(pearson(&sx, &se)));
            } else {
                print!(" (one value per leg) |");
            }
        }
        println!();
    }
}

/// The error the ankle's gain predicts (a still ankle in foot flat read
/// as the pendulum's pivot at SV would make the estimate short by the
/// gain) against the measured error, per trial-leg, with the least-squares
/// line through them.
fn prediction(title: &str, rows: &[LegRow]) {
    println!("\n### {title}\n");
    println!("| trial-leg | measured error % | −100·gain/speed % |\n|---|---|---|");
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for r in rows {
        let predicted = -median(
            r.analysed
                .strides
                .iter()
                .filter_map(|s| s.ankle_gain_mps.map(|v| 100.0 * v[0] / s.speed_mps)),
        );
        println!(
            "| {} {} | {:+.1} | {:+.1} |",
            r.group, r.leg, r.error_pct, predicted
        );
        x.push(predicted);
        y.push(r.error_pct);
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let after: Vec<f64> = x.iter().zip(&y).map(|(p, e)| e - p).collect();
    let sd = |v: &[f64]| stats::sample_sd(v).unwrap_or(f64::NAN);
    println!(
        "\nerror ≈ {:+.2} + {slope:.2}·predicted (r = {:+.2}, n = {}); measured error mean {my:+.1} % SD {:.1}; \
         measured − predicted mean {:+.1} % SD {:.1}",
        my - slope * mx,
        pearson(&x, &y).0,
        x.len(),
        sd(&y),
        after.iter().sum::<f64>() / n,
        sd(&after)
    );
}

// ---------------------------------------------------------------- Marpino

/// Where the mid-stance shank-vertical event sits against heel off (the
/// heel pressure falling) on the Marpino walks: the pendulum model takes
/// the ankle as still at SV, which a lifting heel is not.
fn marpino_heel_off() {
    let mapping = ColumnMapping::marpino_shanks();
    // Per cohort: (SV − heel off, s; ankle gain forward, m/s; stride speed).
    let mut cohorts: std::collections::BTreeMap<String, Vec<(f64, f64, f64)>> = Default::default();
    for path in data_files("marpino").expect("shared/data/marpino") {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let cohort = name.split("__").next().unwrap().to_string();
        let (bytes, recordings) = read(&path, Some(&mapping));
        for (side, imu) in [("r", &recordings.right), ("l", &recordings.left)] {
            let Some(imu) = imu else { continue };
            let Some(analysed) = analyse_leg(imu, sensor_to_ankle_m()) else {
                continue;
            };
            let heel = format!("{side}foot_ext2");
            let pressure = table::named_columns(&name, &bytes, &[&heel]);
            if pressure[0].len() != imu.time_s.len() {
                continue;
            }
            let (Some(contacts), Some(lifts)) = (
                pressure_events(&imu.time_s, &pressure[0], true),
                pressure_events(&imu.time_s, &pressure[0], false),
            ) else {
                continue;
            };
            for s in &analysed.strides {
                let sv = s.start_s + s.duration_s;
                // The heel contact of this stance, and the heel off after it.
                let Some(&contact) = contacts
                    .iter()
                    .filter(|&&c| c < sv && sv - c < 1.0)
                    .max_by(|a, b| a.total_cmp(b))
                else {
                    continue;
                };
                let Some(&lift) = lifts
                    .iter()
                    .filter(|&&l| l > contact && l - contact < 1.5)
                    .min_by(|a, b| a.total_cmp(b))
                else {
                    continue;
                };
                let gain = s.ankle_gain_mps.map_or(f64::NAN, |v| v[0]);
                cohorts
                    .entry(cohort.clone())
                    .or_default()
                    .push((sv - lift, gain, s.speed_mps));
            }
        }
    }
    println!("\n### Marpino: the shank-vertical event against heel off (heel pressure)\n");
    println!("| cohort | SVs | SV after heel off | median SV − heel off (ms) | median stride speed (m/s) | r(SV − heel off, ankle gain) | r(SV − heel off, stride speed) |\n|---|---|---|---|---|---|---|");
    let mut all = Vec::new();
    for (cohort, rows) in &cohorts {
        report_heel_off(cohort, rows);
        all.extend(rows.iter().copied());
    }
    report_heel_off("all", &all);
}

fn report_heel_off(cohort: &str, rows: &[(f64, f64, f64)]) {
    let after = rows.iter().filter(|r| r.0 > 0.0).count();
    let x: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let g: Vec<f64> = rows.iter().map(|r| r.1).collect();
    println!(
        "| {cohort} | {} | {:.0} % | {:+.0} | {:.2} | {} | {} |",
        rows.len(),
        100.0 * after as f64 / rows.len().max(1) as f64,
        1000.0 * median(x.iter().copied()),
        median(rows.iter().map(|r| r.2)),
        fmt_r(pearson(&x, &g)),
        fmt_r(pearson(&x, &rows.iter().map(|r| r.2).collect::<Vec<_>>()))
    );
}

/// How much of the legs' error is between person-legs and how much
/// between the trials of one person-leg: the SD of the person-leg means
/// and the pooled SD within them, percentage points.
fn variance_components(title: &str, rows: &[LegRow]) {
    let mut groups: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
    for r in rows {
        groups.entry(&r.person_leg).or_default().push(r.error_pct);
    }
    let means: Vec<f64> = groups
        .values()
        .map(|v| v.iter().sum::<f64>() / v.len() as f64)
        .collect();
    let grand = means.iter().sum::<f64>() / means.len() as f64;
    let between =
        (means.iter().map(|m| (m - grand).powi(2)).sum::<f64>() / (means.len() - 1) as f64).sqrt();
    let (mut ss, mut dof) = (0.0, 0usize);
    for v in groups.values() {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        ss += v.iter().map(|x| (x - m).powi(2)).sum::<f64>();
        dof += v.len() - 1;
    }
    println!(
        "\n{title}: {} person-legs, {} trial-legs; SD of person-leg mean errors {between:.1} points, \
         pooled SD within a person-leg {:.1} points",
        groups.len(),
        rows.len(),
        (ss / dof as f64).sqrt()
    );
}

/// The ankle gain where the truth is known: simulated error-free walks
/// with the ankle rolling forward through foot flat (`stance_roll_m`), and
/// with a still ankle analysed at a wrong sensor-to-ankle distance.
fn simulator_check() {
    use shankgait::simulator::{simulate, SimulationConfig};
    println!("\n### Simulator: the ankle gain against known causes (error-free, symmetric)\n");
    println!("| speed m/s | ankle roll per stance | L true / analysed (m) | speed error % | ankle gain forward m/s | −100·gain/speed % | \\|ω\\| at SV rad/s | L·\\|ω_SV\\|/v |\n|---|---|---|---|---|---|---|---|");
    for speed in [0.4, 1.2, 1.6] {
        for (roll, l) in [
            (0.0, 0.25),
            (0.01, 0.25),
            (0.02, 0.25),
            (0.0, 0.20),
            (0.0, 0.30),
        ] {
            let config = SimulationConfig {
                stance_roll_m: roll,
                ..SimulationConfig::ideal(speed)
            };
            let simulation = simulate(&config).expect("simulates");
            let Some(analysed) = analyse_leg(simulation.recording(Leg::Left), l) else {
                continue;
            };
            let truth: Vec<(f64, f64)> = simulation
                .truth
                .left
                .steady_strides()
                .map(|t| (t.start_s, t.speed_mps))
                .collect();
            let (mut errors, mut gains, mut predicted) = (Vec::new(), Vec::new(), Vec::new());
            for s in &analysed.strides {
                let Some(&(_, v)) = truth.iter().find(|(t, _)| (t - s.start_s).abs() < 0.05) else {
                    continue;
                };
                errors.push(100.0 * (s.speed_mps / v - 1.0));
                if let Some(g) = s.ankle_gain_mps {
                    gains.push(g[0]);
                    predicted.push(-100.0 * g[0] / s.speed_mps);
                }
            }
            println!(
                "| {speed:.1} | {:.0} cm | 0.25 / {l:.2} | {:+.1} | {:+.3} | {:+.1} | {:.2} | {:.2} |",
                100.0 * roll,
                median(errors),
                median(gains),
                median(predicted),
                median(analysed.strides.iter().map(|s| s.omega_sv_rps)),
                median(analysed.strides.iter().map(|s| s.pendulum_share))
            );
        }
    }
}

fn main() {
    let treadmill = treadmill_rows();
    report(
        "MovingReality treadmill: speed error against the belt, default pipeline, L = 0.25 m",
        &treadmill,
    );
    prediction("Treadmill: error predicted by the ankle's gain", &treadmill);
    let ten = tenmeter_rows();
    prediction("10 m walks: error predicted by the ankle's gain", &ten);
    report(
        "10 m walks: distance error against 10 m, default pipeline, L = 0.25 m",
        &ten,
    );
    variance_components("treadmill", &treadmill);
    variance_components("10 m walks", &ten);
    marpino_heel_off();
    simulator_check();
}
