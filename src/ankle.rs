//! The ankle joint found from the recording: where the sensor sits
//! relative to the ankle, per leg, from the kinematic constraint that the
//! ankle is (nearly) still while the foot is flat.
//!
//! For any point of a rigid body, the sensor's acceleration is the
//! ankle's plus ω̇ × r + ω × (ω × r), r the sensor's position relative to
//! the ankle. With the ankle still, in the shank's sagittal frame (t
//! forward, n along the shank, ω about z; conventions §1) and with gravity
//! g·(sin θ, cos θ) in that frame at shank angle θ, the measured specific
//! force is
//!
//! ```text
//! f_t − g·sin θ = −ω̇·L − ω²·d + b_t
//! f_n − g·cos θ =  ω̇·d − ω²·L + b_n
//! ```
//!
//! for the sensor at r = (d, L): d in front of the shank axis, L above the
//! ankle along it. Over all foot-flat samples of a recording this is a
//! linear problem in (L, d) and a constant (b_t, b_n) per stance (solved
//! by instrumental variables, below): the joint-position
//! formulation of IMU-based joint-centre estimation (Seel, Raisch &
//! Schauer, Sensors 2014; Crabolu et al., J Biomech 2017; Olsson et al.,
//! Sensors 2020), here with the fixed point the ground under the foot
//! rather than a second segment. The constant b absorbs what a constant
//! does not let the lever arm explain: the accelerometer's bias, its scale
//! error on the gravity-dominated shank axis, and the small tilt of the
//! frame when the shank-vertical instant is not exactly θ = 0. L is fixed
//! mostly by the tangential row (ω̇ changes sign at the shank-vertical
//! instant, where ω has its stance maximum), d by the normal row and the
//! variation of ω² over the interval.
//!
//! θ is integrated from θ = 0 at the stride's shank-vertical start with
//! the stride's constant gyro bias removed (the stride's own assumption,
//! [`crate::stride`]); ω̇ is the central difference of ω. The differenced
//! gyro noise is noise in the regressor ω̇, which would shrink a least-
//! squares L towards zero by its variance over ω̇'s (errors in variables;
//! a few per cent at slow walking, where foot flat has little ω̇), so the
//! fit is by instrumental variables (e.g. Wooldridge, *Econometric
//! Analysis of Cross Section and Panel Data*, 2010, ch. 5): ω̇'s instrument
//! is the difference of the samples two either side, whose noise is
//! independent of the regressor's. What no instrument removes is a scale
//! error of the gyro (it scales θ) or of the accelerometer's t axis: both
//! leave ≈ g·s·θ in the tangential row, nearly collinear with ω̇ over foot
//! flat, and move L by up to a centimetre at 0.4 m/s for s = 1.5 %
//! (docs/accuracy.md §6). The signals are
//! taken before the integration low-pass (the caller's choice,
//! [`crate::window`]): the least squares averages the noise, while the
//! filter would smear the heel-strike impact into the foot flat.
//!
//! **Foot flat** is taken, per stride, as the samples from halfway between
//! the previous heel strike and the shank-vertical instant to a quarter of
//! the way from it to toe off. In Perry's phases (*Gait Analysis*, 1992)
//! the foot is flat from the end of loading response (≈ 12 % of the cycle)
//! until heel rise (≈ 31 %), and the shank passes the vertical in between;
//! the interval is kept well inside that, on the heel-off side most,
//! because heel rise moves the ankle.
//!
//! **In 3-D** the sensor is at r = (d, L, c), c along z (lateral for the
//! right leg, medial for the left; reported lateral positive), and the
//! rows take the full body rate Ω = (Ω_t, Ω_n, ω) from the 3-axis gyro
//! ([`lever_regressors`]): c enters them only through the rotation out of
//! the sagittal plane (Ω̇_n and Ω_t·ω in the tangential row, −Ω̇_t and
//! Ω_n·ω in the normal one), since a rotation about z alone does not move
//! a point along z. (L, d) are fitted with c left out, c jointly with
//! them: when the ab/adduction follows the sagittal angle the rotation
//! axis is nearly fixed in the shank and c is nearly collinear with d, so
//! the joint fit would cost d its accuracy, while the sagittal pendulum
//! needs only the combination the sagittal fit finds. c is given with its
//! standard error and refused above a centimetre or outside ±0.15 m; the
//! vertical velocity −Ω_t·c it gives the sensor at the shank-vertical
//! instants is mostly absorbed by the sagittal d (measured in
//! docs/accuracy.md §6). The z row is not used: c
//! enters it only through −(Ω_t² + Ω_n²)·c, and its gravity term needs the
//! ab/adduction angle, which the sagittal θ does not give.
//!
//! An estimate is refused (and the caller falls back to the given or
//! default distance, with a notice) when there are too few foot-flat
//! samples, when the fit does not determine L and d to a centimetre, or
//! when the sensor would sit where no shank sensor can
//! ([`AnkleEstimate`], [`estimate_ankle`]).

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::events::StrideEvents;
use crate::recording::{Leg, SagittalSignals};
use crate::GRAVITY_MPS2;

/// Share of the heel strike → shank-vertical time, counted back from the
/// shank-vertical instant, taken as foot flat.
pub const FOOT_FLAT_BEFORE_VERTICAL: f64 = 0.5;
/// Share of the shank-vertical → toe off time, counted from the
/// shank-vertical instant, taken as foot flat (heel rise comes first).
pub const FOOT_FLAT_AFTER_VERTICAL: f64 = 0.25;

/// Fewest strides an estimate is made from.
pub const MIN_STRIDES: usize = 5;
/// Largest standard error of L or d accepted, m: the accuracy the
/// estimate is meant to have (a centimetre).
pub const MAX_STANDARD_ERROR_M: f64 = 0.01;
/// Where a shank sensor can sit, m: L above the ankle within the shank
/// (an adult shank is some 0.35–0.5 m long), d on the skin within 15 cm
/// of the shank axis.
pub const L_RANGE_M: (f64, f64) = (0.03, 0.55);
pub const D_RANGE_M: (f64, f64) = (-0.15, 0.15);

/// The sensor's position relative to the ankle joint, found from the data,
/// in the shank frame (conventions §1: t forward, n along the shank).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnkleEstimate {
    /// L: the sensor's height above the ankle along the shank, m.
    pub sensor_to_ankle_m: f64,
    /// d: the sensor's distance in front of the shank axis, m (negative
    /// behind it).
    pub sensor_forward_m: f64,
    /// Standard errors of L and d from the fit's residual, m (samples
    /// treated as independent, so a lower bound).
    pub standard_error_m: [f64; 2],
    /// RMS residual of the fit, m/s².
    pub residual_rms_mps2: f64,
    /// Foot-flat samples and strides the estimate used.
    pub samples: usize,
    pub strides: usize,
    /// c: the sensor's distance out from the shank axis, lateral positive
    /// (away from the other leg), m, from the fit in 3-D; `None` when the
    /// recording does not determine it (`lateral_refused` says why).
    #[serde(default)]
    pub lateral_m: Option<f64>,
    /// Standard error of c, m, when the 3-D fit was made (also when it
    /// refused c for being above a centimetre).
    #[serde(default)]
    pub lateral_se_m: Option<f64>,
    /// Why c is not determined, in words.
    #[serde(default)]
    pub lateral_refused: Option<String>,
}

/// Estimates the sensor's position relative to the ankle from the
/// foot-flat samples of the valid strides `events` of `signals` (the
/// integration signals, indices into them). Errors, in words, when the
/// recording does not determine it (see the module doc).
pub fn estimate_ankle(
    signals: &SagittalSignals,
    events: &[StrideEvents],
    leg: Leg,
) -> Result<AnkleEstimate, String> {
    let dt = signals.dt_s();
    let fs = signals.sample_rate_hz;
    let (omega, acc_t, acc_n) = (&signals.omega_rps, &signals.acc_t_mps2, &signals.acc_n_mps2);
    let n = omega.len().min(acc_t.len()).min(acc_n.len());
    // The rates about t and n (zero without a 3-axis gyro: the lateral
    // component is then not determined).
    let three_axis = signals.off_plane_rps.len() == omega.len();
    let off_plane = |k: usize| {
        if three_axis {
            signals.off_plane_rps[k]
        } else {
            [0.0; 2]
        }
    };
    // Rows (key, regressors of (L, d, c), their instruments, y) of each
    // stance, keyed by its shank-vertical sample: a stance's foot flat
    // spans the end of one stride and the start of the next.
    let mut rows: Vec<Row> = Vec::new();
    let mut strides = 0usize;
    for e in events {
        if !e.is_valid() || e.end >= n || e.end < e.start + 3 {
            continue;
        }
        let (Some(to_s), Some(hs_s)) = (e.toe_off_s, e.heel_strike_s) else {
            continue;
        };
        if !(to_s > e.start_s && hs_s > to_s && hs_s < e.end_s) {
            continue;
        }
        let to = e.start as f64 + (to_s - e.start_s) * fs;
        let hs = e.start as f64 + (hs_s - e.start_s) * fs;
        let range = e.start..=e.end;
        let stride_omega = &omega[range.clone()];
        let steps = stride_omega.len() - 1;
        let bias = 0.5 * stride_omega.windows(2).map(|p| p[0] + p[1]).sum::<f64>() / steps as f64;
        // θ from 0 at the start (trapezoid, bias removed): it returns to 0
        // at the end, so the samples before the next vertical instant use
        // the same integral.
        let mut theta = vec![0.0; stride_omega.len()];
        for k in 1..theta.len() {
            theta[k] =
                theta[k - 1] + 0.5 * dt * (stride_omega[k - 1] + stride_omega[k] - 2.0 * bias);
        }
        let after_end = e.start as f64 + FOOT_FLAT_AFTER_VERTICAL * (to - e.start as f64);
        let before_start = e.end as f64 - FOOT_FLAT_BEFORE_VERTICAL * (e.end as f64 - hs);
        let after = (e.start..=after_end.floor() as usize).map(|k| (e.start, k));
        let before = ((before_start.ceil() as usize).max(e.start)..=e.end).map(|k| (e.end, k));
        let before_rows = rows.len();
        for (stance, k) in after.chain(before) {
            if k < 2 || k + 2 >= n {
                continue;
            }
            // Ω = (Ω_t, Ω_n, ω) and Ω̇ by the central difference; Ω̇ again
            // from the samples two either side, whose noise is independent
            // of the first's, is its instrument.
            let rate = |k: usize| {
                let [t, n] = off_plane(k);
                Vector3::new(t, n, omega[k])
            };
            let w = rate(k) - Vector3::new(0.0, 0.0, bias);
            let w_dot = (rate(k + 1) - rate(k - 1)) / (2.0 * dt);
            let w_dot_instrument = (rate(k + 2) - rate(k - 2)) / (4.0 * dt);
            let (sin, cos) = theta[k - e.start].sin_cos();
            let [x_t, x_n] = lever_regressors(&w, &w_dot);
            let [w_t, w_n] = lever_regressors(&w, &w_dot_instrument);
            // Tangential and normal rows, each with the stance's own
            // constant: the key tells them apart.
            rows.push(Row {
                key: 2 * stance,
                x: x_t,
                instrument: w_t,
                y: acc_t[k] - GRAVITY_MPS2 * sin,
            });
            rows.push(Row {
                key: 2 * stance + 1,
                x: x_n,
                instrument: w_n,
                y: acc_n[k] - GRAVITY_MPS2 * cos,
            });
        }
        if rows.len() > before_rows {
            strides += 1;
        }
    }
    if strides < MIN_STRIDES {
        return Err(format!(
            "{strides} strides with foot flat found (at least {MIN_STRIDES} needed)"
        ));
    }
    rows.sort_by_key(|r| r.key);
    let sagittal = solve(&rows, 2)?;
    let se = |fit: &Solution, i: usize| fit.covariance[(i, i)].sqrt();
    let (lateral_m, lateral_se_m, lateral_refused) = if !three_axis {
        (
            None,
            None,
            Some("no rates about the shank's t and n axes (not a 3-axis gyro)".into()),
        )
    } else {
        match solve(&rows, 3) {
            // The sagittal fit was determined, so it is c that is not.
            Err(_) => (
                None,
                None,
                Some("no rotation out of the sagittal plane in foot flat (singular fit)".into()),
            ),
            Ok(fit) => {
                // c is along z, to the subject's right: lateral for the
                // right leg, medial for the left.
                let lateral = match leg {
                    Leg::Right => fit.beta[2],
                    Leg::Left => -fit.beta[2],
                };
                let error = se(&fit, 2);
                match check_lateral(lateral, error) {
                    Ok(()) => (Some(lateral), Some(error), None),
                    Err(reason) => (None, error.is_finite().then_some(error), Some(reason)),
                }
            }
        }
    };
    let estimate = AnkleEstimate {
        sensor_to_ankle_m: sagittal.beta[0],
        sensor_forward_m: sagittal.beta[1],
        standard_error_m: [se(&sagittal, 0), se(&sagittal, 1)],
        residual_rms_mps2: (sagittal.residual_ss / rows.len() as f64).sqrt(),
        samples: rows.len() / 2,
        strides,
        lateral_m,
        lateral_se_m,
        lateral_refused,
    };
    check(&estimate)?;
    Ok(estimate)
}

/// The regressors of r = (d, L, c) — ordered (L, d, c) — in the
/// tangential and normal rows of f − g = Ω̇ × r + Ω × (Ω × r), Ω the body
/// rate in the shank frame (t, n, z) and Ω̇ its derivative:
///
/// ```text
/// t:  L·(−ω̇ + Ω_t·Ω_n) − d·(ω² + Ω_n²) + c·( Ω̇_n + Ω_t·ω)
/// n: −L·(ω² + Ω_t²)    + d·(ω̇ + Ω_t·Ω_n) + c·(−Ω̇_t + Ω_n·ω)
/// ```
fn lever_regressors(w: &Vector3<f64>, w_dot: &Vector3<f64>) -> [[f64; 3]; 2] {
    let (wt, wn, wz) = (w.x, w.y, w.z);
    [
        [-w_dot.z + wt * wn, -(wz * wz + wn * wn), w_dot.y + wt * wz],
        [-(wz * wz + wt * wt), w_dot.z + wt * wn, -w_dot.x + wn * wz],
    ]
}

/// An instrumental-variables fit of the first `columns` of (L, d, c).
struct Solution {
    beta: DVector<f64>,
    covariance: DMatrix<f64>,
    residual_ss: f64,
}

/// Fits the first `columns` regressors of `rows` (sorted by key), each
/// stance's constants (b_t, b_n) eliminated by centring its rows
/// (Frisch–Waugh): they absorb what varies from stance to stance but not
/// within one — the accelerometer's drifting bias, the shank's small tilt
/// at the detected vertical instant. Instrumental variables (just
/// identified): β = (WᵀX)⁻¹ Wᵀy, covariance σ²·(WᵀX)⁻¹ WᵀW (XᵀW)⁻¹. Least
/// squares on the differenced gyro would shrink L towards zero by ω̇'s
/// noise variance over its variance in foot flat (errors in variables),
/// which at slow walking is a few per cent.
fn solve(rows: &[Row], columns: usize) -> Result<Solution, String> {
    let mut wx = DMatrix::<f64>::zeros(columns, columns);
    let mut ww = DMatrix::<f64>::zeros(columns, columns);
    let mut xx = DMatrix::<f64>::zeros(columns, columns);
    let mut wy = DVector::<f64>::zeros(columns);
    let mut xy = DVector::<f64>::zeros(columns);
    let mut yy = 0.0;
    let mut groups = 0usize;
    let vector = |v: &[f64; 3]| DVector::from_column_slice(&v[..columns]);
    for group in rows.chunk_by(|a, b| a.key == b.key) {
        let count = group.len() as f64;
        let mean = |f: &dyn Fn(&Row) -> DVector<f64>| {
            group.iter().fold(DVector::zeros(columns), |s, r| s + f(r)) / count
        };
        let mean_x = mean(&|r| vector(&r.x));
        let mean_w = mean(&|r| vector(&r.instrument));
        let mean_y = group.iter().map(|r| r.y).sum::<f64>() / count;
        for r in group {
            let x = vector(&r.x) - &mean_x;
            let w = vector(&r.instrument) - &mean_w;
            let y = r.y - mean_y;
            wx += &w * x.transpose();
            ww += &w * w.transpose();
            xx += &x * x.transpose();
            wy += &w * y;
            xy += &x * y;
            yy += y * y;
        }
        groups += 1;
    }
    let Some(inverse) = wx.try_inverse() else {
        return Err("the foot-flat samples do not determine the ankle (singular fit)".into());
    };
    let beta = &inverse * &wy;
    let residual_ss = (yy - 2.0 * beta.dot(&xy) + (beta.transpose() * &xx * &beta)[0]).max(0.0);
    let dof = rows.len().saturating_sub(columns + groups).max(1);
    let variance = residual_ss / dof as f64;
    let covariance = &inverse * ww * inverse.transpose() * variance;
    Ok(Solution {
        beta,
        covariance,
        residual_ss,
    })
}

/// One row of the fit: its group (a stance's tangential or normal rows),
/// the regressors of (L, d, c), their instruments and the left-hand side.
struct Row {
    key: usize,
    x: [f64; 3],
    instrument: [f64; 3],
    y: f64,
}

fn check_lateral(lateral: f64, standard_error: f64) -> Result<(), String> {
    if !(lateral.is_finite() && standard_error.is_finite()) {
        return Err("the fit is not a finite number".into());
    }
    if standard_error > MAX_STANDARD_ERROR_M {
        return Err(format!(
            "the fit leaves the sensor's lateral offset ±{standard_error:.3} m \
             (needs ±{MAX_STANDARD_ERROR_M} m): too little rotation out of the \
             sagittal plane in foot flat"
        ));
    }
    if !(D_RANGE_M.0..=D_RANGE_M.1).contains(&lateral) {
        return Err(format!(
            "the fit puts the sensor {lateral:.3} m lateral of the shank axis, \
             where no shank sensor sits"
        ));
    }
    Ok(())
}

fn check(e: &AnkleEstimate) -> Result<(), String> {
    let (l, d) = (e.sensor_to_ankle_m, e.sensor_forward_m);
    if !(l.is_finite() && d.is_finite() && e.standard_error_m.iter().all(|s| s.is_finite())) {
        return Err("the fit is not a finite number".into());
    }
    if e.standard_error_m.iter().any(|&s| s > MAX_STANDARD_ERROR_M) {
        return Err(format!(
            "the fit leaves the sensor's height ±{:.3} m and forward offset ±{:.3} m \
             (needs ±{MAX_STANDARD_ERROR_M} m): too little motion in foot flat",
            e.standard_error_m[0], e.standard_error_m[1]
        ));
    }
    if !(L_RANGE_M.0..=L_RANGE_M.1).contains(&l) || !(D_RANGE_M.0..=D_RANGE_M.1).contains(&d) {
        return Err(format!(
            "the fit puts the sensor {l:.3} m above and {d:.3} m in front of the ankle, \
             where no shank sensor sits"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_regressors_are_the_rigid_body_lever_terms() {
        // Any rates and any point: the rows reproduce the t and n
        // components of Ω̇ × r + Ω × (Ω × r) for r = (d, L, c).
        let cases = [
            ([0.3, -0.2, -1.1], [2.0, 0.5, -4.0], [0.05, 0.3, -0.04]),
            ([-0.1, 0.4, 0.6], [-1.5, 3.0, 7.0], [-0.02, 0.12, 0.06]),
        ];
        for (w, w_dot, r) in cases {
            let (w, w_dot, r) = (Vector3::from(w), Vector3::from(w_dot), Vector3::from(r));
            let lever = w_dot.cross(&r) + w.cross(&w.cross(&r));
            let (l, d, c) = (r.y, r.x, r.z);
            let rows = lever_regressors(&w, &w_dot);
            for (row, expected) in rows.iter().zip([lever.x, lever.y]) {
                let got = row[0] * l + row[1] * d + row[2] * c;
                assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
            }
        }
    }
}
