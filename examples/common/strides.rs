//! Per-stride measurements shared by the diagnosis examples
//! (`offset_diagnosis`, `stride3d_report`): one leg's recording is taken
//! through the library's public steps (uniform grid, automatic mounting,
//! projection, stride detection, the pipeline's integration signals
//! `measure::integration_signals`, the per-stride estimate of
//! `shankgait::stride` and its 3-D form `shankgait::stride3d`) and each
//! measured stride gets
//!
//! - its sagittal estimate under the default model and under `cabgcs` /
//!   `cabscs` (the models the 3-D integration can be compared with);
//! - physically motivated features of the leg's signals (mounting, stance
//!   shape, ankle motion at mid-stance, out-of-plane motion, timing);
//! - its 3-D estimate under each model `stride3d` has a form of, with the
//!   yaw of its progression and the shank's end tilt.
//!
//! The pipeline's own stride results are not used, so that the features
//! and the estimates come from exactly the same samples; the examples
//! check that the trial means agree with the pipeline's.
#![allow(dead_code)]

use shankgait::alignment::{find_mounting, AlignmentOptions, Mounting};
use shankgait::error_models::ErrorModel;
use shankgait::events::{detect_strides, EventParams, StrideEvents};
use shankgait::measure::integration_signals;
use shankgait::pipeline::AnalysisOptions;
use shankgait::resample::{to_uniform, GapPolicy};
use shankgait::stats;
use shankgait::stride::{
    angle_profile_rad, estimate_stride, gyro_bias_rps, velocity_profile, StrideOptions,
    StrideSignals,
};
use shankgait::stride3d::{integrate_stride_3d, Stride3dSignals};
use shankgait::{ImuRecording, GRAVITY_MPS2};

/// One measured stride.
#[derive(Debug, Clone, Default)]
pub struct Stride {
    pub start_s: f64,
    pub duration_s: f64,
    /// Sagittal estimate, default model (cabscs-sm-numeric), m/s.
    pub speed_mps: f64,
    pub incline_pct: f64,
    /// Sagittal estimates under cabgcs and cabscs, m/s.
    pub speed_cabgcs_mps: Option<f64>,
    pub speed_cabscs_mps: Option<f64>,
    /// 3-D estimates (`shankgait::stride3d`) under the 3-D forms of cabgcs
    /// and cabscs, m/s.
    pub speed_3d_cabgcs_mps: Option<f64>,
    pub speed_3d_cabscs_mps: Option<f64>,
    /// 3-D estimate under the default model's hypothesis
    /// (cabscs-sm-numeric with the shank-axis bias), m/s.
    pub speed_3d_sm_mps: Option<f64>,
    /// Yaw of the 3-D progression (cabgcs) from the shank's forward axis at
    /// the stride's start, degrees (positive to the right).
    pub yaw_3d_deg: Option<f64>,
    /// Tilt of the shank axis from the vertical at the stride's end after
    /// the 3-D orientation integration (cabgcs), degrees.
    pub end_tilt_3d_deg: Option<f64>,
    /// Stance share of the stride, %.
    pub stance_pct: f64,
    /// |ω| at the closing shank-vertical event, rad/s.
    pub omega_sv_rps: f64,
    /// Where the closing shank-vertical event falls in its stance, 0 at
    /// heel strike, 1 at toe off (needs the next stride's toe off).
    pub sv_phase: Option<f64>,
    /// Pendulum share: L·|ω(SV)| / speed.
    pub pendulum_share: f64,
    /// Velocity of the pendulum-predicted ankle, v_sensor − (−L·ω·u_t),
    /// averaged over foot flat before the closing SV event (heel strike +
    /// 0.1 s to SV − 0.02 s), sign flipped: how much faster the ankle
    /// moves at SV than in foot flat, x forward and y up, m/s.
    pub ankle_gain_mps: Option<[f64; 2]>,
    /// Same, averaged over the first 0.1 s after the stride's opening SV
    /// event (no sign flip): how fast the ankle moves away after SV.
    pub ankle_after_sv_mps: Option<[f64; 2]>,
    /// Residual (ankle) acceleration at the closing SV event, world x and
    /// y, m/s²: specific force − gravity − the rigid-body terms of a shank
    /// turning about a still ankle (−L·α·u_t − L·ω²·u_n), mean over SV ± 50 ms.
    pub ankle_acc_sv_mps2: Option<[f64; 2]>,
    /// RMS of the gyro's rates about the shank's t and n axes over the
    /// stride, relative to the RMS of ω, 0–1.
    pub off_plane_ratio: f64,
    /// Range of the shank's rotation about its own axis over the stride
    /// (∫ω_n), degrees.
    pub axial_range_deg: f64,
    /// Range of the shank's rotation about its fore-aft axis over the
    /// stride (∫ω_t: ab-/adduction, circumduction), degrees.
    pub frontal_range_deg: f64,
    /// RMS of the medio-lateral specific force (along z) over the stride,
    /// after removing its mean, m/s².
    pub lateral_acc_rms_mps2: f64,
}

/// One leg analysed.
pub struct LegStrides {
    pub mounting: Mounting,
    pub strides: Vec<Stride>,
    pub sample_rate_hz: f64,
}

/// The mounting as angles: (tilt of the shank axis from the nearest sensor
/// axis, turn of the sagittal axis about the shank from the nearest
/// remaining sensor axis), degrees — what `Mounting::describe` prints.
pub fn mounting_angles(m: &Mounting) -> (f64, f64) {
    let axes = m.axes();
    (axes.tilt_deg, axes.turn_deg)
}

fn mean(x: &[f64]) -> f64 {
    stats::mean(x).unwrap_or(f64::NAN)
}

/// Analyses one leg's recording with sensor-to-ankle distance `l_m`.
/// `None` when no mounting or no stride is found.
pub fn analyse_leg(imu: &ImuRecording, l_m: f64) -> Option<LegStrides> {
    let uniform = to_uniform(imu, &GapPolicy::default()).ok()?;
    let mounting = find_mounting(&uniform, &AlignmentOptions::default()).ok()?;
    let raw = mounting.project(&uniform);
    let events = detect_strides(&raw, &EventParams::default()).ok()?;
    let fs = uniform.sample_rate_hz;
    let dt = 1.0 / fs;
    // The signals the pipeline integrates, with the 3-D channels.
    let pipeline = AnalysisOptions {
        three_d_strides: true,
        ..AnalysisOptions::default()
    };
    let integration = integration_signals(&raw, &pipeline).ok()?;
    let (about_t, about_n): (Vec<f64>, Vec<f64>) = integration
        .off_plane_rps
        .iter()
        .map(|r| (r[0], r[1]))
        .unzip();
    // Shank frame (t, n, z): rates about each axis, specific forces along them.
    let w: [&[f64]; 3] = [&about_t, &about_n, &integration.omega_rps];
    let f: [&[f64]; 3] = [
        &integration.acc_t_mps2,
        &integration.acc_n_mps2,
        &integration.acc_z_mps2,
    ];
    let measured: Vec<&StrideEvents> = events
        .iter()
        .filter(|e| e.rejection.is_none() && e.toe_off_s.is_some() && e.heel_strike_s.is_some())
        .collect();
    let mut strides = Vec::new();
    for (index, e) in measured.iter().enumerate() {
        let range = e.start..=e.end;
        let signals = StrideSignals {
            dt_s: dt,
            omega_rps: &w[2][range.clone()],
            acc_t_mps2: &f[0][range.clone()],
            acc_n_mps2: &f[1][range.clone()],
        };
        let options = StrideOptions {
            sensor_to_ankle_m: l_m,
            ..StrideOptions::default()
        };
        let Ok(estimate) = estimate_stride(&signals, &options) else {
            continue;
        };
        let (to, hs) = (e.toe_off_s.unwrap(), e.heel_strike_s.unwrap());
        let duration = e.end_s - e.start_s;
        if !(to < hs && hs - to < duration) {
            continue;
        }
        let with_model = |model| {
            estimate_stride(&signals, &StrideOptions { model, ..options })
                .ok()
                .map(|s| s.speed_mps)
        };
        let mut stride = Stride {
            start_s: e.start_s,
            duration_s: duration,
            speed_mps: estimate.speed_mps,
            incline_pct: estimate.incline_pct,
            speed_cabgcs_mps: with_model(ErrorModel::Cabgcs),
            speed_cabscs_mps: with_model(ErrorModel::Cabscs),
            stance_pct: 100.0 * (duration - (hs - to)) / duration,
            omega_sv_rps: w[2][e.end].abs(),
            pendulum_share: l_m * w[2][e.end].abs() / estimate.speed_mps,
            ..Stride::default()
        };
        // Where SV sits in its stance: heel strike of this stride, toe off
        // of the next (when it starts where this one ends).
        if let Some(next) = measured.get(index + 1).filter(|n| n.start == e.end) {
            let next_to = next.toe_off_s.unwrap();
            stride.sv_phase = Some((e.end_s - hs) / (next_to - hs));
        }
        // θ as the estimate integrates it (drift removed), and the ankle's
        // velocity from the compensated profile.
        let omega = signals.omega_rps;
        let steps = omega.len() - 1;
        let bias = gyro_bias_rps(&signals, &options);
        let theta = angle_profile_rad(&signals, bias);
        if let Ok(profile) = velocity_profile(&signals, &options) {
            let ankle = |k: usize| {
                let (s, c) = theta[k].sin_cos();
                let wk = omega[k] - bias;
                // v_sensor − (−L·ω·u_t), u_t = (cos θ, sin θ)
                [profile[k][0] + l_m * wk * c, profile[k][1] + l_m * wk * s]
            };
            let mean_over = |from: usize, to: usize| {
                (to > from).then(|| {
                    let n = (to - from) as f64;
                    let sum = (from..to).fold([0.0, 0.0], |a, k| {
                        let v = ankle(k);
                        [a[0] + v[0], a[1] + v[1]]
                    });
                    [sum[0] / n, sum[1] / n]
                })
            };
            let hs_k = ((hs - e.start_s) * fs).round() as usize;
            let from = hs_k + (0.1 * fs).round() as usize;
            let to_k = steps.saturating_sub((0.02 * fs).round() as usize);
            stride.ankle_gain_mps = mean_over(from, to_k).map(|v| [-v[0], -v[1]]);
            stride.ankle_after_sv_mps = mean_over(1, (0.1 * fs).round() as usize + 1);
        }
        // Residual ankle acceleration at the closing SV (θ = 0 there).
        let half = (0.05 * fs).round() as usize;
        if e.end + half + 1 < w[2].len() && e.end > half {
            // θ around the closing SV with this stride's bias, 0 at SV.
            let around = e.end - half..=e.end + half;
            let angles = angle_profile_rad(
                &StrideSignals {
                    dt_s: dt,
                    omega_rps: &w[2][around.clone()],
                    acc_t_mps2: &f[0][around.clone()],
                    acc_n_mps2: &f[1][around.clone()],
                },
                bias,
            );
            let mut sum = [0.0, 0.0];
            for (k, angle) in around.zip(&angles) {
                let th = angle - angles[half];
                let alpha = (w[2][k + 1] - w[2][k - 1]) / (2.0 * dt);
                let wk = w[2][k] - bias;
                // shank-frame residual: f − g(sinθ, cosθ) − (−Lα, −Lω²)
                let rt = f[0][k] - GRAVITY_MPS2 * th.sin() + l_m * alpha;
                let rn = f[1][k] - GRAVITY_MPS2 * th.cos() + l_m * wk * wk;
                let (s, c) = th.sin_cos();
                sum[0] += c * rt - s * rn;
                sum[1] += s * rt + c * rn;
            }
            let n = (2 * half + 1) as f64;
            stride.ankle_acc_sv_mps2 = Some([sum[0] / n, sum[1] / n]);
        }
        // Out-of-plane motion.
        let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        let r = range.clone();
        let off = (rms(&w[0][r.clone()]).powi(2) + rms(&w[1][r.clone()]).powi(2)).sqrt();
        stride.off_plane_ratio = off / rms(&w[2][r.clone()]);
        let angle_range = |x: &[f64]| {
            let m = mean(x);
            let (mut a, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for p in x.windows(2) {
                a += 0.5 * dt * (p[0] + p[1] - 2.0 * m);
                lo = lo.min(a);
                hi = hi.max(a);
            }
            (hi - lo).to_degrees()
        };
        stride.axial_range_deg = angle_range(&w[1][r.clone()]);
        stride.frontal_range_deg = angle_range(&w[0][r.clone()]);
        let lat = &f[2][r.clone()];
        let m = mean(lat);
        stride.lateral_acc_rms_mps2 =
            (lat.iter().map(|v| (v - m).powi(2)).sum::<f64>() / lat.len() as f64).sqrt();
        // 3-D, under each model with a 3-D form.
        let three_d = Stride3dSignals {
            sagittal: signals,
            off_plane_rps: &integration.off_plane_rps[r.clone()],
            acc_z_mps2: &integration.acc_z_mps2[r],
        };
        let in_3d = |model| integrate_stride_3d(&three_d, &StrideOptions { model, ..options }).ok();
        let cabgcs = in_3d(ErrorModel::Cabgcs);
        stride.speed_3d_cabgcs_mps = cabgcs.map(|s| s.estimate.speed_mps);
        stride.speed_3d_cabscs_mps = in_3d(ErrorModel::Cabscs).map(|s| s.estimate.speed_mps);
        stride.speed_3d_sm_mps = in_3d(ErrorModel::CabscsSmNumeric).map(|s| s.estimate.speed_mps);
        stride.yaw_3d_deg = cabgcs.map(|s| s.yaw_rad.to_degrees());
        stride.end_tilt_3d_deg = cabgcs.map(|s| s.end_tilt_rad.to_degrees());
        strides.push(stride);
    }
    (!strides.is_empty()).then_some(LegStrides {
        mounting,
        strides,
        sample_rate_hz: fs,
    })
}

/// Pearson's r of paired values (finite pairs only), with n.
pub fn pearson(x: &[f64], y: &[f64]) -> (f64, usize) {
    let pairs: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    let n = pairs.len();
    if n < 3 {
        return (f64::NAN, n);
    }
    let mx = pairs.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = pairs.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in &pairs {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxy / (sxx * syy).sqrt(), n)
}

/// Median of the finite values (`shankgait::stats::median`), NaN for none.
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    stats::median(&values.into_iter().collect::<Vec<_>>()).unwrap_or(f64::NAN)
}
