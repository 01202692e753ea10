//! Per-stride measurements shared by the diagnosis examples
//! (`offset_diagnosis`, `stride3d_report`): one leg's recording is taken
//! through the library's public steps (uniform grid, automatic mounting,
//! sagittal projection, stride detection, 10 Hz integration filters, the
//! per-stride estimate) and each measured stride gets
//!
//! - its sagittal estimate under the default model and under `cabgcs` /
//!   `cabscs` (the models the 3-D integration below can be compared with);
//! - physically motivated features of the leg's signals (mounting, stance
//!   shape, ankle motion at mid-stance, out-of-plane motion, timing);
//! - a 3-D estimate: the stride integrated with the full orientation from
//!   the gyroscope instead of the sagittal angle alone.
//!
//! The pipeline's own stride results are not used, so that the features
//! and the estimates come from exactly the same samples; the examples
//! check that the trial means agree with the pipeline's.
#![allow(dead_code)]

use nalgebra::{Matrix3, Rotation3, Vector3};
use shankgait::alignment::{find_mounting, AlignmentOptions, Mounting};
use shankgait::error_models::ErrorModel;
use shankgait::events::{detect_strides, EventParams, StrideEvents};
use shankgait::filter::ZeroPhaseLowPass;
use shankgait::resample::{to_uniform, GapPolicy};
use shankgait::stride::{estimate_stride, velocity_profile, StrideOptions, StrideSignals};
use shankgait::{ImuRecording, GRAVITY_MPS2};

/// Integration low-pass cut-off, Hz (the pipeline's default,
/// `FilterSettings`).
pub const INTEGRATION_HZ: f64 = 10.0;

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
    /// 3-D estimates (|mean velocity|) under the 3-D analogues of cabgcs
    /// and cabscs, m/s; with the forward (first) component of the mean
    /// velocity in the shank frame at the starting shank-vertical instant.
    pub speed_3d_cabgcs_mps: Option<f64>,
    pub speed_3d_cabscs_mps: Option<f64>,
    /// 3-D estimate under the default model's hypothesis (`Stride3d::mean_sm`).
    pub speed_3d_sm_mps: Option<f64>,
    /// Angle of the 3-D mean horizontal velocity from the shank's forward
    /// axis at the stride's start, degrees (positive to the right).
    pub yaw_3d_deg: Option<f64>,
    /// Tilt of the shank axis from the vertical at the stride's end after
    /// the 3-D orientation integration, degrees (0 when the gyro is exact
    /// and the posture repeats).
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
    let n = Vector3::from(m.normal);
    let z = Vector3::from(m.sagittal);
    let up_axis = (0..3)
        .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap();
    let tilt = n[up_axis].abs().min(1.0).acos().to_degrees();
    let sag_axis = (0..3)
        .filter(|&a| a != up_axis)
        .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
        .unwrap();
    let mut named = Vector3::zeros();
    named[sag_axis] = z[sag_axis].signum();
    let in_plane = named - n * named.dot(&n);
    (tilt, in_plane.angle(&z).to_degrees())
}

fn low_pass(x: &[f64], fs: f64) -> Vec<f64> {
    ZeroPhaseLowPass::new(INTEGRATION_HZ, fs)
        .expect("filter")
        .apply(x)
        .expect("filtered")
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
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
    // The sensor's 3-D signals in the shank frame (t, n, z), filtered.
    let axes = [mounting.tangential, mounting.normal, mounting.sagittal].map(Vector3::from);
    let project = |v: &[f64; 3], scale: f64| {
        let v = Vector3::from(*v) * scale;
        [axes[0].dot(&v), axes[1].dot(&v), axes[2].dot(&v)]
    };
    let gyr: Vec<[f64; 3]> = uniform
        .gyr_dps
        .iter()
        .map(|g| project(g, 1f64.to_radians()))
        .collect();
    let acc: Vec<[f64; 3]> = uniform.acc_mps2.iter().map(|a| project(a, 1.0)).collect();
    let column =
        |x: &[[f64; 3]], i: usize| low_pass(&x.iter().map(|v| v[i]).collect::<Vec<_>>(), fs);
    let w = [column(&gyr, 0), column(&gyr, 1), column(&gyr, 2)];
    let f = [column(&acc, 0), column(&acc, 1), column(&acc, 2)];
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
        let bias = 0.5 * omega.windows(2).map(|p| p[0] + p[1]).sum::<f64>() / steps as f64;
        let mut theta = vec![0.0; omega.len()];
        for k in 1..omega.len() {
            theta[k] = theta[k - 1] + 0.5 * dt * (omega[k - 1] + omega[k] - 2.0 * bias);
        }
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
            let mut sum = [0.0, 0.0];
            for k in e.end - half..=e.end + half {
                let th = theta_at(&w[2], e.end, k, dt, bias);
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
        // 3-D.
        let body_w: Vec<Vector3<f64>> = r
            .clone()
            .map(|k| Vector3::new(w[0][k], w[1][k], w[2][k]))
            .collect();
        let body_f: Vec<Vector3<f64>> = r
            .clone()
            .map(|k| Vector3::new(f[0][k], f[1][k], f[2][k]))
            .collect();
        if let Some(s3) = stride_3d(&body_w, &body_f, dt, l_m) {
            stride.speed_3d_cabgcs_mps = Some(s3.mean_cabgcs.norm());
            stride.speed_3d_cabscs_mps = s3.mean_cabscs.map(|v| v.norm());
            stride.speed_3d_sm_mps = s3.mean_sm.map(|v| v.norm());
            stride.yaw_3d_deg = Some(s3.mean_cabgcs[2].atan2(s3.mean_cabgcs[0]).to_degrees());
            stride.end_tilt_3d_deg = Some(s3.end_tilt_deg);
        }
        strides.push(stride);
    }
    (!strides.is_empty()).then_some(LegStrides {
        mounting,
        strides,
        sample_rate_hz: fs,
    })
}

/// θ at sample `k` from θ = 0 at sample `zero` (trapezoid, bias removed).
fn theta_at(omega: &[f64], zero: usize, k: usize, dt: f64, bias: f64) -> f64 {
    let (a, b, sign) = if k >= zero {
        (zero, k, 1.0)
    } else {
        (k, zero, -1.0)
    };
    sign * (a..b)
        .map(|i| 0.5 * dt * (omega[i] + omega[i + 1] - 2.0 * bias))
        .sum::<f64>()
}

/// A stride integrated in 3-D.
pub struct Stride3d {
    /// Mean velocity, world frame = the shank frame at the opening SV
    /// (x forward, y up, z right), constant world-frame bias removed so
    /// that the velocity ends at the 3-D pendulum reference (cabgcs in 3-D).
    pub mean_cabgcs: Vector3<f64>,
    /// The same with a constant sensor-frame bias (cabscs in 3-D); `None`
    /// when the stride does not determine it.
    pub mean_cabscs: Option<Vector3<f64>>,
    /// The default model's hypothesis in 3-D (cabscs-sm-numeric with the
    /// bias along the shank axis): the sensor tilted by a small rotation
    /// φ about t and z (the 2-D misalignment θ₀ plus its frontal-plane
    /// twin) and a constant bias along the shank axis, three unknowns for
    /// the three components of the end velocity, solved exactly (Newton).
    /// `None` when the solution is not found or the tilt exceeds 20°.
    pub mean_sm: Option<Vector3<f64>>,
    /// Angle between the shank axis at the end and the vertical, degrees.
    pub end_tilt_deg: f64,
}

/// The orientation at the end of a stride (body → world, the world being
/// the body frame at the start) from body rates `w_b` − `bias`, trapezoidal
/// rates, one exact rotation per step.
fn end_orientation(w_b: &[Vector3<f64>], dt: f64, bias: &Vector3<f64>) -> Matrix3<f64> {
    let mut c = Matrix3::identity();
    for p in w_b.windows(2) {
        c *= Rotation3::new(0.5 * dt * (p[0] + p[1] - 2.0 * bias)).matrix();
    }
    c
}

/// The constant gyro bias about the shank's t and z axes that brings the
/// shank axis back to the vertical at the stride's end (the 3-D form of
/// the sagittal drift removal, which makes θ(T) = θ(0)): two equations
/// (the horizontal components of the end shank axis) in two unknowns,
/// solved by Newton's method with a numerical Jacobian. The rate about n
/// is left alone: the heading may change (turns), and its bias moves no
/// gravity. Mean body rates are not used: with the shank rotating about
/// two axes at once the body rates of a posture that repeats need not
/// average to zero (on the simulator's out-of-plane motion that shortcut
/// left the shank tilted 4° at the end of every error-free stride).
fn end_vertical_bias(w_b: &[Vector3<f64>], dt: f64) -> Option<Vector3<f64>> {
    let up = Vector3::new(0.0, 1.0, 0.0);
    let residual = |b: &Vector3<f64>| {
        let end_up = end_orientation(w_b, dt, b) * up;
        nalgebra::Vector2::new(end_up[0], end_up[2])
    };
    let mut bias = Vector3::zeros();
    let h = 1e-6;
    for _ in 0..8 {
        let r = residual(&bias);
        if r.norm() < 1e-10 {
            break;
        }
        let mut jacobian = nalgebra::Matrix2::zeros();
        for (column, axis) in [0usize, 2].into_iter().enumerate() {
            let mut shifted = bias;
            shifted[axis] += h;
            let d = (residual(&shifted) - r) / h;
            jacobian.set_column(column, &d);
        }
        let step = jacobian.try_inverse()? * r;
        bias[0] -= step[0];
        bias[2] -= step[1];
    }
    (bias.iter().all(|b| b.is_finite()) && bias.norm() < 1.0).then_some(bias)
}

/// Integrates one stride in 3-D: the orientation from the body rates
/// `w_b` (rad/s, shank frame t, n, z) starting from the shank frame at the
/// opening shank-vertical instant (gravity along n there), less the
/// constant bias about t and z that brings the shank back to the vertical
/// at the closing SV event ([`end_vertical_bias`]); the specific force `f_b` (m/s², shank frame) rotated to
/// the world and gravity removed, integrated from the 3-D pendulum
/// velocity ω × r (r = L along the shank) and made to end at the same
/// reference at the closing event by a constant bias.
pub fn stride_3d(
    w_b: &[Vector3<f64>],
    f_b: &[Vector3<f64>],
    dt: f64,
    l_m: f64,
) -> Option<Stride3d> {
    let n = w_b.len();
    if n < 3 || f_b.len() != n {
        return None;
    }
    let steps = (n - 1) as f64;
    let bias = end_vertical_bias(w_b, dt)?;
    let up = Vector3::new(0.0, 1.0, 0.0);
    let gravity = up * GRAVITY_MPS2;
    let pendulum = |c: &Matrix3<f64>, w: &Vector3<f64>| {
        // (C ω) × (C L n̂) = C (ω × L n̂)
        c * (w - bias).cross(&(up * l_m))
    };
    let mut c = Matrix3::identity();
    let v0 = pendulum(&c, &w_b[0]);
    let mut v = v0;
    let mut v_area = Vector3::zeros(); // ∫ v dt
    let mut d = Matrix3::zeros(); // ∫ C dt
    let mut d_area = Matrix3::zeros(); // ∫∫ C dt
    let mut a_prev = c * f_b[0] - gravity;
    // ∫C f, ∫C n̂ and their areas, for the misalignment model.
    let (mut sf, mut sf_area, mut sn, mut sn_area) = (
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    for k in 1..n {
        let rotation = Rotation3::new(0.5 * dt * (w_b[k - 1] + w_b[k] - 2.0 * bias));
        let c_next = c * rotation.matrix();
        let a = c_next * f_b[k] - gravity;
        let v_next = v + 0.5 * dt * (a_prev + a);
        let sf_next = sf + 0.5 * dt * (c * f_b[k - 1] + c_next * f_b[k]);
        let sn_next = sn + 0.5 * dt * (c * up + c_next * up);
        sf_area += 0.5 * dt * (sf + sf_next);
        sn_area += 0.5 * dt * (sn + sn_next);
        sf = sf_next;
        sn = sn_next;
        let d_next = d + 0.5 * dt * (c + c_next);
        v_area += 0.5 * dt * (v + v_next);
        d_area += 0.5 * dt * (d + d_next);
        v = v_next;
        d = d_next;
        c = c_next;
        a_prev = a;
    }
    let t = steps * dt;
    let v_ref = pendulum(&c, &w_b[n - 1]);
    let mismatch = v - v_ref;
    // cabgcs: v_c(t) = v(t) − b·t
    let b_w = mismatch / t;
    let mean_cabgcs = v_area / t - b_w * (t / 2.0);
    // cabscs: v_c(t) = v(t) − D(t)·b_s, D(t) = ∫C dt
    let mean_cabscs = d
        .try_inverse()
        .filter(|_| d.determinant().abs() > 1e-9 * t.powi(3))
        .map(|inv| {
            let b_s = inv * mismatch;
            v_area / t - (d_area / t) * b_s
        });
    // Misalignment φ (about t and z) + shank-axis bias b:
    // v(T) = v0 + R(φ)(∫C f − b ∫C n̂) − g T ŷ = v_ref(T).
    let rot = |x: &Vector3<f64>| *Rotation3::new(Vector3::new(x[0], 0.0, x[1])).matrix();
    let residual = |x: &Vector3<f64>| v0 + rot(x) * (sf - sn * x[2]) - gravity * t - v_ref;
    let mut x = Vector3::zeros();
    let mut solved = false;
    for _ in 0..20 {
        let r = residual(&x);
        if r.norm() < 1e-9 {
            solved = true;
            break;
        }
        let mut jacobian = Matrix3::zeros();
        for i in 0..3 {
            let mut shifted = x;
            shifted[i] += 1e-7;
            jacobian.set_column(i, &((residual(&shifted) - r) / 1e-7));
        }
        let Some(inverse) = jacobian.try_inverse() else {
            break;
        };
        x -= inverse * r;
    }
    let tilt = x[0].hypot(x[1]);
    let mean_sm = (solved && tilt <= 20f64.to_radians())
        .then(|| v0 + rot(&x) * (sf_area - sn_area * x[2]) / t - gravity * (t / 2.0));
    let end_up = c * up;
    Some(Stride3d {
        mean_cabgcs,
        mean_cabscs,
        mean_sm,
        end_tilt_deg: end_up.angle(&up).to_degrees(),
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

/// Median of the finite values.
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 0 {
        0.5 * (v[m - 1] + v[m])
    } else {
        v[m]
    }
}
