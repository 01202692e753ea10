//! Accuracy against ground truth: runs the analysis on simulated walks,
//! pairs estimated strides with the true ones and reports the errors the
//! thesis reports — trial-mean walking-speed %RMSE (Eq. 5.31, Table 5.1),
//! inclination error (Fig. 5.4), stance share, and gait-event timing
//! (chapter 4.2.5) — per stride as well as per trial. The test suite asserts
//! on it and `examples/accuracy_report.rs` writes `docs/accuracy.md` from it.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use crate::error::Result;
use crate::error_models::ErrorModel;
use crate::pipeline::{analyze_recordings, Analysis, AnalysisOptions, LegPair};
use crate::recording::Gap;
use crate::recording::Leg;
use crate::result::StrideResult;
use crate::simulator::{
    simulate, GaitPattern, MountingPreset, SensorErrors, Simulation, SimulationConfig, StrideTruth,
    Variability,
};
use crate::stats;

/// An estimated stride is the true one when both its ends are this close, s.
pub const STRIDE_MATCH_TOLERANCE_S: f64 = 0.05;

/// A set of simulated trials spanning the ranges the product must cover:
/// speeds 0.3–1.8 m/s, inclines −10…+10 % grade, symmetric and hemiparetic
/// gait, lateral and anterior mounts, 50–200 Hz, with or without standing,
/// sensor-to-ankle 0.20–0.35 m, all with `errors`, stride-to-stride
/// variability and a mid-stance offset between θ = 0 and the ω maximum.
pub fn benchmark_configs(count: usize, seed: u64, errors: SensorErrors) -> Vec<SimulationConfig> {
    let mut rng = StdRng::seed_from_u64(seed);
    let rates = [100.0, 100.0, 120.0, 50.0, 200.0];
    (0..count)
        .map(|k| {
            // Speeds and inclines swept evenly, so every range is covered
            // whatever `count` is; the rest drawn.
            let speed = 0.3 + 1.5 * ((k * 7) % count) as f64 / (count.max(2) - 1) as f64;
            let incline = -10.0 + 20.0 * ((k * 11) % count) as f64 / (count.max(2) - 1) as f64;
            let paretic = if rng.gen_bool(0.5) {
                Leg::Left
            } else {
                Leg::Right
            };
            let mounting = if rng.gen_bool(0.5) {
                MountingPreset::Lateral
            } else {
                MountingPreset::AnteriorTibia
            };
            SimulationConfig {
                seed: seed.wrapping_mul(1000).wrapping_add(k as u64),
                sample_rate_hz: rates[k % rates.len()],
                speed_mps: speed,
                incline_pct: incline,
                steady_strides: 20,
                standing_s: if k % 3 == 0 { 0.0 } else { 3.0 },
                gait: if k % 2 == 0 {
                    GaitPattern::Symmetric
                } else {
                    GaitPattern::hemiparetic(paretic)
                },
                variability: Variability {
                    speed_cv: 0.03,
                    stride_time_cv: 0.02,
                },
                midstance_offset_s: rng.gen_range(-0.01..=0.01),
                sensor_to_ankle_m: [rng.gen_range(0.20..=0.35), rng.gen_range(0.20..=0.35)],
                mounting: [mounting, mounting],
                errors,
                ..SimulationConfig::ideal(speed)
            }
        })
        .collect()
}

/// One estimated stride next to its truth.
#[derive(Debug, Clone, Serialize)]
pub struct PairedStride {
    pub leg: Leg,
    pub truth: StrideTruth,
    pub estimate: StrideResult,
    /// The longest run of missing samples (grid samples the input lacked)
    /// in a gap that overlaps the stride; 0 when none does.
    pub longest_gap_samples: usize,
}

/// The longest run of missing samples among `gaps` that overlap
/// `start_s..=end_s` (s), at `sample_rate_hz` (Hz): a gap between samples
/// Δt apart misses round(Δt · rate) − 1 of them.
pub fn longest_gap_samples(gaps: &[Gap], sample_rate_hz: f64, start_s: f64, end_s: f64) -> usize {
    gaps.iter()
        .filter(|gap| gap.end_s > start_s && gap.start_s < end_s)
        .map(|gap| ((gap.end_s - gap.start_s) * sample_rate_hz).round() as usize)
        .map(|intervals| intervals.saturating_sub(1))
        .max()
        .unwrap_or(0)
}

/// A simulated trial analysed with one set of options.
#[derive(Debug, Clone, Serialize)]
pub struct TrialEvaluation {
    pub config: SimulationConfig,
    pub model: ErrorModel,
    /// Valid estimated strides paired with steady true strides.
    pub strides: Vec<PairedStride>,
    /// Steady true strides with no valid estimate.
    pub missed_strides: usize,
    /// Valid estimated strides that match no steady true stride.
    pub spurious_strides: usize,
    /// Per leg present: (estimated trial-mean speed, true trial-mean speed).
    pub trial_speed_mps: Vec<(Leg, f64, f64)>,
    /// Per leg: (estimated trial-mean incline, true incline), % grade.
    pub trial_incline_pct: Vec<(Leg, f64, f64)>,
}

/// Analyses `simulation` (made from `config`) with `options`, using the
/// simulator's sensor-to-ankle distances. Every simulated leg must be
/// analysed: one the pipeline gave up on is an error, not a leg left out.
pub fn analyze_simulation(
    config: &SimulationConfig,
    simulation: &Simulation,
    options: &AnalysisOptions,
) -> Result<Analysis> {
    let options = AnalysisOptions {
        sensor_to_ankle_m: LegPair {
            left: config.sensor_to_ankle_m[0],
            right: config.sensor_to_ankle_m[1],
        },
        ..options.clone()
    };
    let analysis = analyze_recordings(&simulation.legs("simulated"), &options, &mut |_| {})?;
    if let Some(failure) = analysis.result.failed_legs.first() {
        return Err(failure.to_error());
    }
    Ok(analysis)
}

/// Analyses `simulation` (made from `config`) with `options`, using the
/// simulator's sensor-to-ankle distances, and pairs the strides.
pub fn evaluate(
    config: &SimulationConfig,
    simulation: &Simulation,
    options: &AnalysisOptions,
) -> Result<TrialEvaluation> {
    let analysis = analyze_simulation(config, simulation, options)?;
    let mut evaluation = TrialEvaluation {
        config: config.clone(),
        model: options.model,
        strides: Vec::new(),
        missed_strides: 0,
        spurious_strides: 0,
        trial_speed_mps: Vec::new(),
        trial_incline_pct: Vec::new(),
    };
    for (leg, result) in analysis.result.legs.iter() {
        let truth: Vec<&StrideTruth> = simulation.truth.leg(leg).steady_strides().collect();
        let mut matched = vec![false; truth.len()];
        for estimate in result.strides.iter().filter(|s| s.valid) {
            let found = truth.iter().position(|t| {
                (t.start_s - estimate.start_s).abs() <= STRIDE_MATCH_TOLERANCE_S
                    && (t.end_s - estimate.end_s).abs() <= STRIDE_MATCH_TOLERANCE_S
            });
            match found {
                Some(index) => {
                    matched[index] = true;
                    evaluation.strides.push(PairedStride {
                        leg,
                        truth: truth[index].clone(),
                        estimate: estimate.clone(),
                        longest_gap_samples: longest_gap_samples(
                            &result.gaps,
                            result.sample_rate_hz,
                            estimate.start_s,
                            estimate.end_s,
                        ),
                    });
                }
                None => evaluation.spurious_strides += 1,
            }
        }
        evaluation.missed_strides += matched.iter().filter(|m| !**m).count();
        let paired: Vec<&PairedStride> =
            evaluation.strides.iter().filter(|p| p.leg == leg).collect();
        if let (Some(speed), Some(incline)) = (result.summary.speed_mps, result.summary.incline_pct)
        {
            let true_speed = or_nan(stats::mean, paired.iter().map(|p| p.truth.speed_mps));
            let true_incline = or_nan(stats::mean, paired.iter().map(|p| p.truth.incline_pct));
            evaluation.trial_speed_mps.push((leg, speed, true_speed));
            evaluation
                .trial_incline_pct
                .push((leg, incline, true_incline));
        }
    }
    Ok(evaluation)
}

/// `statistic` (one of [`crate::stats`]) of `values`, or NaN when there
/// are none: an accuracy table shows the empty cell as NaN rather than
/// dropping the row.
fn or_nan(statistic: fn(&[f64]) -> Option<f64>, values: impl Iterator<Item = f64>) -> f64 {
    statistic(&values.collect::<Vec<f64>>()).unwrap_or(f64::NAN)
}

/// Accuracy over a set of trials analysed with one model.
#[derive(Debug, Clone, Serialize)]
pub struct AccuracySummary {
    pub model: ErrorModel,
    pub trials: usize,
    /// Trial-mean speed: RMS of the relative errors, % (Eq. 5.31 over mixed speeds).
    pub trial_speed_pct_rmse: f64,
    /// Mean relative error of the trial speed, % (negative = underestimate).
    pub trial_speed_bias_pct: f64,
    /// Per-stride speed: RMS of the relative errors, %.
    pub stride_speed_pct_rmse: f64,
    /// Trial-mean incline: RMS error, grade points.
    pub trial_incline_rmse_pct: f64,
    /// Largest trial-mean incline error, grade points.
    pub trial_incline_max_error_pct: f64,
    /// Median and largest |stance % error| per stride, points.
    pub stance_pct_median_abs_error: f64,
    pub stance_pct_max_abs_error: f64,
    /// Median |toe off error| and |heel strike error|, ms.
    pub toe_off_median_abs_error_ms: f64,
    pub heel_strike_median_abs_error_ms: f64,
    /// Steady true strides with no valid estimate, share.
    pub missed_stride_fraction: f64,
    pub spurious_strides: usize,
}

/// Summarises trials that were all analysed with the same model.
pub fn summarize(trials: &[TrialEvaluation]) -> AccuracySummary {
    let strides = || trials.iter().flat_map(|t| t.strides.iter());
    let trial_speeds = || trials.iter().flat_map(|t| t.trial_speed_mps.iter());
    let trial_inclines = || trials.iter().flat_map(|t| t.trial_incline_pct.iter());
    let relative = |(_, est, truth): &(Leg, f64, f64)| 100.0 * (est - truth) / truth;
    let incline_errors: Vec<f64> = trial_inclines().map(|(_, e, t)| e - t).collect();
    let option_error = |est: Option<f64>, truth: f64| est.map(|e| e - truth);
    let paired_total = strides().count();
    let missed: usize = trials.iter().map(|t| t.missed_strides).sum();
    AccuracySummary {
        model: trials.first().map_or(ErrorModel::default(), |t| t.model),
        trials: trials.len(),
        trial_speed_pct_rmse: or_nan(stats::rms, trial_speeds().map(relative)),
        trial_speed_bias_pct: or_nan(stats::mean, trial_speeds().map(relative)),
        stride_speed_pct_rmse: or_nan(
            stats::rms,
            strides().filter_map(|p| {
                p.estimate
                    .speed_mps
                    .map(|s| 100.0 * (s - p.truth.speed_mps) / p.truth.speed_mps)
            }),
        ),
        trial_incline_rmse_pct: or_nan(stats::rms, incline_errors.iter().copied()),
        trial_incline_max_error_pct: incline_errors.iter().fold(0.0, |m, e| f64::max(m, e.abs())),
        stance_pct_median_abs_error: or_nan(
            stats::median,
            strides()
                .filter_map(|p| option_error(p.estimate.stance_pct, p.truth.stance_pct))
                .map(f64::abs),
        ),
        stance_pct_max_abs_error: strides()
            .filter_map(|p| option_error(p.estimate.stance_pct, p.truth.stance_pct))
            .fold(0.0, |m, e| f64::max(m, e.abs())),
        toe_off_median_abs_error_ms: or_nan(
            stats::median,
            strides()
                .filter_map(|p| option_error(p.estimate.toe_off_s, p.truth.toe_off_s))
                .map(|e| 1000.0 * e.abs()),
        ),
        heel_strike_median_abs_error_ms: or_nan(
            stats::median,
            strides()
                .filter_map(|p| option_error(p.estimate.heel_strike_s, p.truth.heel_strike_s))
                .map(|e| 1000.0 * e.abs()),
        ),
        missed_stride_fraction: missed as f64 / (missed + paired_total).max(1) as f64,
        spurious_strides: trials.iter().map(|t| t.spurious_strides).sum(),
    }
}

/// Strides grouped by the longest run of missing samples they overlap,
/// inclusive bounds: no gap, 1, 2, 3, 4–5, 6–9 samples (at 100 Hz a 0.1 s
/// bridge holds up to 9).
pub const GAP_CLASSES: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (3, 3), (4, 5), (6, 9)];

/// Per-stride speed accuracy of strides whose longest gap is
/// `min_samples..=max_samples` missing samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GapClassAccuracy {
    pub min_samples: usize,
    pub max_samples: usize,
    /// Valid strides paired with truth in the class.
    pub strides: usize,
    /// Per-stride speed: RMS of the relative errors, %; NaN with no stride.
    pub stride_speed_pct_rmse: f64,
}

/// [`GapClassAccuracy`] of the paired strides of `trials` whose longest
/// gap is `min_samples..=max_samples` missing samples.
pub fn gap_class_accuracy(
    trials: &[TrialEvaluation],
    min_samples: usize,
    max_samples: usize,
) -> GapClassAccuracy {
    let errors: Vec<f64> = trials
        .iter()
        .flat_map(|t| t.strides.iter())
        .filter(|p| (min_samples..=max_samples).contains(&p.longest_gap_samples))
        .filter_map(|p| {
            p.estimate
                .speed_mps
                .map(|s| 100.0 * (s - p.truth.speed_mps) / p.truth.speed_mps)
        })
        .collect();
    GapClassAccuracy {
        min_samples,
        max_samples,
        strides: errors.len(),
        stride_speed_pct_rmse: stats::rms(&errors).unwrap_or(f64::NAN),
    }
}

/// Simulates every config once and evaluates it under every model.
pub fn evaluate_models(
    configs: &[SimulationConfig],
    models: &[ErrorModel],
    options: &AnalysisOptions,
) -> Result<Vec<AccuracySummary>> {
    let mut per_model: Vec<Vec<TrialEvaluation>> = vec![Vec::new(); models.len()];
    for config in configs {
        let simulation = simulate(config)?;
        for (slot, &model) in per_model.iter_mut().zip(models) {
            let options = AnalysisOptions {
                model,
                ..options.clone()
            };
            slot.push(evaluate(config, &simulation, &options)?);
        }
    }
    Ok(per_model.iter().map(|trials| summarize(trials)).collect())
}

/// Where the project's public validation recordings are (`shared/data`,
/// see its README): `$SHANKGAIT_DATA` if set, else `shared/data` beside the
/// repository, else two levels up (a worktree of it). `None` when absent.
pub fn shared_data_dir() -> Option<std::path::PathBuf> {
    if let Some(dir) = std::env::var_os("SHANKGAIT_DATA") {
        return Some(dir.into());
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    [root.join("../shared/data"), root.join("../../shared/data")]
        .into_iter()
        .find(|dir| dir.is_dir())
}

/// One fixed-belt-speed treadmill trial of the MovingReality recordings
/// (Ensink et al., Sensors 2024; `shared/data/movingreality`): people after
/// stroke, Xsens MTw on both shanks at 100 Hz.
#[derive(Debug, Clone, Serialize)]
pub struct TreadmillTrial {
    pub file: String,
    pub subject: String,
    pub trial: String,
    pub belt_speed_mps: f64,
}

/// The MovingReality trials with a fixed belt speed (the self-paced ones
/// have no speed truth), from the folder's `manifest.json`.
pub fn movingreality_trials(dir: &std::path::Path) -> Result<Vec<TreadmillTrial>> {
    #[derive(serde::Deserialize)]
    struct Entry {
        file: String,
        subject: String,
        trial: String,
        belt_speed_mps: Option<f64>,
    }
    let manifest = dir.join("manifest.json");
    let bytes = crate::io::read_file(&manifest)?;
    let entries: Vec<Entry> = serde_json::from_slice(&bytes).map_err(|e| crate::Error::Input {
        file: manifest.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(entries
        .into_iter()
        .filter_map(|e| {
            e.belt_speed_mps.map(|belt_speed_mps| TreadmillTrial {
                file: e.file,
                subject: e.subject,
                trial: e.trial,
                belt_speed_mps,
            })
        })
        .collect())
}

/// A treadmill trial analysed: per leg the trial-mean speed and stride
/// length of the valid strides, with counts, and the SLR.
#[derive(Debug, Clone, Serialize)]
pub struct TreadmillResult {
    pub trial: TreadmillTrial,
    /// (leg, trial-mean speed m/s, valid strides, rejected strides).
    pub legs: Vec<(Leg, f64, usize, usize)>,
    pub slr: Option<f64>,
    /// The SLR the valid strides have on the belt, the truth for `slr`:
    /// each stride's length relative to the belt is the belt speed times
    /// its duration, so this is the ratio of the legs' mean valid stride
    /// times (same legs as `slr`). 1 over all strides of both legs, but not
    /// over the valid ones when a leg's rejected strides are longer or
    /// shorter than its kept ones.
    pub belt_slr: Option<f64>,
    /// Each leg's sensor position relative to the ankle and its source.
    pub ankles: Vec<(Leg, Option<crate::result::AnkleReport>)>,
}

/// Analyses one treadmill trial from `dir` with `options`.
pub fn analyze_treadmill_trial(
    dir: &std::path::Path,
    trial: &TreadmillTrial,
    options: &AnalysisOptions,
) -> Result<TreadmillResult> {
    let path = dir.join(&trial.file);
    let bytes = crate::io::read_file(&path)?;
    let name = path.display().to_string();
    let inputs = crate::pipeline::Inputs {
        two_leg: Some(crate::pipeline::InputFile {
            name: &name,
            bytes: &bytes,
        }),
        ..Default::default()
    };
    let analysis = crate::pipeline::analyze(&inputs, options, &mut |_| {})?;
    let legs = analysis
        .result
        .legs
        .iter()
        .filter_map(|(leg, r)| {
            let rejected = r.strides.len() - r.summary.stride_count;
            r.summary
                .speed_mps
                .map(|speed| (leg, speed, r.summary.stride_count, rejected))
        })
        .collect();
    let ankles = analysis
        .result
        .legs
        .iter()
        .map(|(leg, r)| (leg, r.ankle.clone()))
        .collect();
    let result = &analysis.result;
    let belt_slr = crate::trial::leg_ratio(&result.legs, result.symmetry.paretic, |summary| {
        summary.stride_time_s
    });
    Ok(TreadmillResult {
        trial: trial.clone(),
        legs,
        slr: result.symmetry.slr,
        belt_slr,
        ankles,
    })
}

/// One stride of a recording analysed twice, as recorded and with samples
/// dropped: how much the drops moved its speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DroppedStride {
    pub leg: Leg,
    /// The longest run of samples dropped in the stride (see
    /// [`longest_gap_samples`]); 0 when the stride lost none.
    pub longest_gap_samples: usize,
    /// 100 · (speed with drops − speed as recorded) / speed as recorded, %.
    pub speed_change_pct: f64,
}

/// The valid strides that both analyses find (both ends within one sample
/// period) and how the drops moved their speed; `full` is the recording
/// as made, `dropped` the same with samples removed, analysed with
/// `options`. The gaps counted are those the drops added.
pub fn dropped_stride_changes(
    full: &[(Leg, String, crate::ImuRecording)],
    dropped: &[(Leg, String, crate::ImuRecording)],
    options: &AnalysisOptions,
) -> Result<Vec<DroppedStride>> {
    let whole = analyze_recordings(full, options, &mut |_| {})?;
    let thinned = analyze_recordings(dropped, options, &mut |_| {})?;
    let mut out = Vec::new();
    for (leg, with_drops) in thinned.result.legs.iter() {
        let Some(as_recorded) = whole.result.legs.get(leg) else {
            continue;
        };
        let period = 1.0 / with_drops.sample_rate_hz;
        let added: Vec<Gap> = with_drops
            .gaps
            .iter()
            .filter(|gap| !as_recorded.gaps.contains(gap))
            .copied()
            .collect();
        for stride in with_drops.strides.iter().filter(|s| s.valid) {
            let same = as_recorded.strides.iter().find(|s| {
                s.valid
                    && (s.start_s - stride.start_s).abs() <= period
                    && (s.end_s - stride.end_s).abs() <= period
            });
            if let (Some(same), Some(speed)) = (same, stride.speed_mps) {
                if let Some(reference) = same.speed_mps {
                    out.push(DroppedStride {
                        leg,
                        longest_gap_samples: longest_gap_samples(
                            &added,
                            with_drops.sample_rate_hz,
                            stride.start_s,
                            stride.end_s,
                        ),
                        speed_change_pct: 100.0 * (speed - reference) / reference,
                    });
                }
            }
        }
    }
    Ok(out)
}
