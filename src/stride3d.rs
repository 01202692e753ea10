//! Per-stride estimation in 3-D: the stride of [`crate::stride`] without
//! the sagittal projection (issue #9 part 3; `docs/accuracy.md` "3-D
//! strides").
//!
//! The sagittal method (thesis 5.2, Eq. 5.1–5.5) turns the specific force
//! by the shank angle θ alone, so a shank that also ab-/adducts or
//! rotates about its own axis (circumduction after stroke, tibial
//! rotation in every gait) has part of its motion projected away. Here
//! each stride is integrated with the full orientation instead, between
//! the same two mid-stance shank-vertical instants:
//!
//! - **Frame**: the world is the shank frame at the opening instant
//!   (x = t forward, y = n up, z = t × n to the right, conventions §1),
//!   since gravity is along the shank there.
//! - **Orientation**: C(t), body → world, from the gyro's three rates in
//!   the shank frame, one exact rotation per sample step (trapezoidal
//!   rates). The 2-D drift removal (θ(T) = θ(0)) becomes: the constant
//!   gyro bias about t and z that brings the shank axis back to the
//!   vertical at the closing instant (two equations, two unknowns,
//!   Newton). The rate about n is left alone: in a turn the heading
//!   changes, and a bias about the vertical moves no gravity. A stride's
//!   mean body rates do not serve: with rotation about two axes at once
//!   they do not average to zero over a posture that repeats (on the
//!   simulator's out-of-plane motion that shortcut left every error-free
//!   stride tilted 4°).
//! - **Boundary velocities**: the inverted pendulum in 3-D, v = ω × r with
//!   r = L along the shank: (−L·ω_z, 0, L·ω_t) in the shank frame, the
//!   sagittal (−L·ω, 0) plus the sideways velocity of a shank rocking
//!   sideways about the still ankle.
//! - **Error models**, the 3-D forms of thesis 5.2.2: a constant world
//!   bias (`cabgcs`), a constant sensor bias on three axes (`cabscs`), and
//!   the default hypothesis (`cabscs-sm-numeric` with the bias along the
//!   shank axis): a sensor tilted by a small rotation φ about t and z (the
//!   2-D misalignment θ₀ and its frontal twin) plus a bias along the shank,
//!   three unknowns for the three components of the end velocity, solved
//!   exactly by Newton's method as Eq. 5.28–5.30 are in 2-D. Other models
//!   have no 3-D form here.
//! - **Output**: the mean velocity v̄ (3-D); the stride's speed |v̄|, its
//!   length |v̄|·T, and its incline from the vertical against the
//!   horizontal magnitude. The direction of progression is the stride's
//!   own horizontal displacement, so a turning stride's chord needs no
//!   separate factor ([`crate::activity::chord_factors`] is for the
//!   sagittal estimate). [`integrate_stride_3d`] gives beside it the 3-D
//!   mean velocity, the yaw of the progression from the shank's plane and
//!   the shank's tilt at the end, for diagnosis.
//!
//! Measured (`examples/stride3d_report.rs`): on the simulator's
//! out-of-plane shank motion alone the sagittal estimate loses 0.14 %
//! (4.2 % with the motion exaggerated) and this one 0.02 %; turning
//! strides of simulated free-living days are 0.9–1.7 % off instead of
//! 2.5–6.7 %; on the treadmill recordings it reads −0.3 … +1.2 % faster
//! at 1.2–1.6 m/s (+2 … +7 % at 0.4 m/s) than the sagittal integration
//! with the same references at the instants, which is not what separates
//! people, and moves four trials' SLR out of ±0.03 (`docs/accuracy.md`).
//! Its pendulum references are at the instants, so against the sagittal
//! default (references centred over foot flat) its treadmill bias is
//! +0.064 / +0.054 m/s instead of +0.031 / +0.030.

use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3};

use crate::error::{Error, Result};
use crate::error_models::{rejected, BiasHypothesis, ErrorModel, ModelFit, MAX_MISALIGNMENT_RAD};
use crate::stride::{StrideEstimate, StrideOptions, StrideSignals, MIN_FORWARD_VELOCITY_MPS};
use crate::GRAVITY_MPS2;

/// One stride's samples in 3-D: the sagittal channels plus the two
/// off-plane rates and the medio-lateral specific force, one per sample.
#[derive(Debug, Clone, Copy)]
pub struct Stride3dSignals<'a> {
    pub sagittal: StrideSignals<'a>,
    /// Angular rate about the shank's t and n axes, rad/s.
    pub off_plane_rps: &'a [[f64; 2]],
    /// Specific force along z (to the right), m/s².
    pub acc_z_mps2: &'a [f64],
}

/// Whether a model and bias hypothesis have a 3-D form here.
pub fn supports(model: ErrorModel, bias: BiasHypothesis) -> bool {
    match model {
        ErrorModel::Cabgcs | ErrorModel::Cabscs => true,
        ErrorModel::CabscsSmNumeric => bias == BiasHypothesis::ShankAxis,
        ErrorModel::ZeroVelocity | ErrorModel::CabscsSmAnalytic => false,
    }
}

/// [`supports`] as an option error naming the models that have a 3-D form.
pub(crate) fn check_supported(model: ErrorModel, bias: BiasHypothesis) -> Result<()> {
    if supports(model, bias) {
        return Ok(());
    }
    Err(Error::Option(format!(
        "3-D strides have no form of {model} with the {bias} bias (use cabgcs, cabscs or \
         cabscs-sm-numeric with the shank-axis bias)"
    )))
}

/// One stride integrated in 3-D: the estimate, and what only the 3-D
/// integration knows about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stride3d {
    /// The stride's numbers, as [`estimate_stride_3d`] reports them.
    pub estimate: StrideEstimate,
    /// The mean velocity v̄ in the world frame of the module documentation
    /// (the shank frame at the opening shank-vertical instant: x forward,
    /// y up, z to the right), m/s.
    pub mean_velocity_mps: [f64; 3],
    /// The direction of the stride's horizontal progression from the
    /// shank's forward axis at the opening instant, rad, positive to the
    /// right: what the sagittal projection cannot see.
    pub yaw_rad: f64,
    /// The angle between the shank axis and the vertical at the closing
    /// instant after the orientation integration, rad: 0 (to the solver's
    /// tolerance) with the angle drift removed, the gyro's tilt error
    /// without.
    pub end_tilt_rad: f64,
}

/// Estimates one stride in 3-D (module documentation) under
/// `options.model` (one that [`supports`] accepts), with sensor-to-ankle
/// distance `options.sensor_to_ankle_m`: [`integrate_stride_3d`]'s
/// estimate.
///
/// ```
/// use shankgait::stride::{StrideOptions, StrideSignals};
/// use shankgait::stride3d::{estimate_stride_3d, Stride3dSignals};
/// // A shank held still and upright: no progression, no forward stride.
/// let (omega, acc_t, acc_n) = (vec![0.0; 101], vec![0.0; 101], vec![9.81; 101]);
/// let (off_plane, acc_z) = (vec![[0.0, 0.0]; 101], vec![0.0; 101]);
/// let signals = Stride3dSignals {
///     sagittal: StrideSignals { dt_s: 0.01, omega_rps: &omega, acc_t_mps2: &acc_t, acc_n_mps2: &acc_n },
///     off_plane_rps: &off_plane,
///     acc_z_mps2: &acc_z,
/// };
/// assert!(estimate_stride_3d(&signals, &StrideOptions::default()).is_err());
/// ```
///
/// Errors as [`integrate_stride_3d`].
pub fn estimate_stride_3d(
    signals: &Stride3dSignals,
    options: &StrideOptions,
) -> Result<StrideEstimate> {
    integrate_stride_3d(signals, options).map(|stride| stride.estimate)
}

/// Integrates one stride in 3-D (module documentation) under
/// `options.model`: the estimate with the 3-D mean velocity, the yaw of the
/// progression and the end tilt.
///
/// Errors for fewer than 3 samples, channels of different lengths,
/// non-finite samples, a non-positive interval or distance, a model
/// without a 3-D form, a stride whose end tilt or fit cannot be solved (or
/// needs a misalignment beyond [`MAX_MISALIGNMENT_RAD`]), and strides
/// without forward motion.
pub fn integrate_stride_3d(signals: &Stride3dSignals, options: &StrideOptions) -> Result<Stride3d> {
    let (w_b, f_b, dt) = validate(signals, options)?;
    let l = options.sensor_to_ankle_m;
    let n = w_b.len();
    let t = (n - 1) as f64 * dt;
    let bias = if options.remove_angle_drift {
        end_vertical_bias(&w_b, dt).ok_or_else(|| {
            rejected("the shank cannot be brought back to the vertical at the stride's end".into())
        })?
    } else {
        Vector3::zeros()
    };
    let up = Vector3::y();
    let gravity = up * GRAVITY_MPS2;
    let pendulum = |c: &Matrix3<f64>, w: &Vector3<f64>| c * (w - bias).cross(&(up * l));
    // One trapezoidal pass: v (from the start reference), ∫C dt, ∫C f dt,
    // ∫C n̂ dt, and their areas.
    let mut c = Matrix3::identity();
    let v0 = pendulum(&c, &w_b[0]);
    let (mut v, mut v_area) = (v0, Vector3::zeros());
    let (mut d, mut d_area) = (Matrix3::zeros(), Matrix3::zeros());
    let (mut sf, mut sf_area) = (Vector3::zeros(), Vector3::zeros());
    let (mut sn, mut sn_area) = (Vector3::zeros(), Vector3::zeros());
    let half = 0.5 * dt;
    for k in 1..n {
        let next = c * Rotation3::new(half * (w_b[k - 1] + w_b[k] - 2.0 * bias)).matrix();
        let (f_prev, f_next) = (c * f_b[k - 1], next * f_b[k]);
        let v_next = v + half * (f_prev + f_next - 2.0 * gravity);
        let d_next = d + half * (c + next);
        let sf_next = sf + half * (f_prev + f_next);
        let sn_next = sn + half * (c * up + next * up);
        v_area += half * (v + v_next);
        d_area += half * (d + d_next);
        sf_area += half * (sf + sf_next);
        sn_area += half * (sn + sn_next);
        (v, d, sf, sn, c) = (v_next, d_next, sf_next, sn_next, next);
    }
    let v_ref = pendulum(&c, &w_b[n - 1]);
    let mismatch = v - v_ref;
    let no_fit = ModelFit {
        bias_world_mps2: None,
        bias_sensor_mps2: None,
        misalignment_rad: None,
        residual_mps: 0.0,
    };
    let (mean, fit) = match options.model {
        ErrorModel::Cabgcs => {
            // v_c(t) = v(t) − b·t
            let b = mismatch / t;
            let fit = ModelFit {
                bias_world_mps2: Some([b[0], b[1]]),
                ..no_fit
            };
            (v_area / t - b * (t / 2.0), fit)
        }
        ErrorModel::Cabscs => {
            // v_c(t) = v(t) − D(t)·b, D(t) = ∫C dt
            let inverse = (d.determinant().abs() > 1e-9 * t.powi(3))
                .then(|| d.try_inverse())
                .flatten()
                .ok_or_else(|| {
                    rejected("the stride does not determine a bias in sensor axes".into())
                })?;
            let b = inverse * mismatch;
            let fit = ModelFit {
                bias_sensor_mps2: Some([b[0], b[1]]),
                ..no_fit
            };
            (v_area / t - (d_area / t) * b, fit)
        }
        ErrorModel::CabscsSmNumeric => {
            // v(T) = v0 + R(φ)(∫C f − b ∫C n̂) − g·T·ŷ = v_ref(T)
            let rot = |x: &Vector3<f64>| *Rotation3::new(Vector3::new(x[0], 0.0, x[1])).matrix();
            let residual = |x: &Vector3<f64>| v0 + rot(x) * (sf - sn * x[2]) - gravity * t - v_ref;
            let x = newton(residual).ok_or_else(|| {
                rejected("the 3-D misalignment model has no solution for this stride".into())
            })?;
            let tilt = x[0].hypot(x[1]);
            if tilt > MAX_MISALIGNMENT_RAD {
                return Err(rejected(format!(
                    "the fitted 3-D misalignment is {:.1}° (at most {:.0}°): the stride's end \
                     events or the alignment are wrong, not the sensor",
                    tilt.to_degrees(),
                    MAX_MISALIGNMENT_RAD.to_degrees()
                )));
            }
            let fit = ModelFit {
                bias_sensor_mps2: Some([0.0, x[2]]),
                misalignment_rad: Some(x[1]),
                residual_mps: residual(&x).norm(),
                ..no_fit
            };
            (
                v0 + rot(&x) * (sf_area - sn_area * x[2]) / t - gravity * (t / 2.0),
                fit,
            )
        }
        other => {
            return Err(Error::Option(format!(
                "3-D strides have no form of the {other} model (use cabgcs, cabscs or \
                 cabscs-sm-numeric with the shank-axis bias)"
            )))
        }
    };
    let horizontal = mean[0].hypot(mean[2]);
    let up_velocity = mean[1];
    if !(mean[0] >= MIN_FORWARD_VELOCITY_MPS && horizontal.is_finite() && up_velocity.is_finite()) {
        return Err(rejected(format!(
            "the stride's mean forward velocity is {:.3} m/s (needs at least \
             {MIN_FORWARD_VELOCITY_MPS} m/s): not a forward stride",
            mean[0]
        )));
    }
    let speed = horizontal.hypot(up_velocity);
    Ok(Stride3d {
        estimate: StrideEstimate {
            duration_s: t,
            mean_velocity_mps: [horizontal, up_velocity],
            speed_mps: speed,
            stride_length_m: speed * t,
            incline_pct: 100.0 * up_velocity / horizontal,
            fit,
        },
        mean_velocity_mps: mean.into(),
        yaw_rad: mean[2].atan2(mean[0]),
        end_tilt_rad: (c * up).angle(&up),
    })
}

/// The body rates and specific forces in the shank frame (t, n, z), and
/// the sampling interval, after the checks of [`integrate_stride_3d`]
/// (those of the sagittal stride, then the 3-D ones).
type BodySamples = (Vec<Vector3<f64>>, Vec<Vector3<f64>>, f64);

fn validate(signals: &Stride3dSignals, options: &StrideOptions) -> Result<BodySamples> {
    let s = &signals.sagittal;
    crate::stride::validate(s, options)?;
    check_supported(options.model, options.bias)?;
    let n = s.omega_rps.len();
    let lengths = [signals.off_plane_rps.len(), signals.acc_z_mps2.len()];
    if lengths.iter().any(|&m| m != n) {
        return Err(rejected(format!(
            "the stride's channels differ in length (ω has {n} samples, the off-plane \
             rates and a_z {lengths:?})"
        )));
    }
    if n < 3 {
        return Err(rejected(format!(
            "a stride needs at least 3 samples, this one has {n}"
        )));
    }
    let w_b: Vec<Vector3<f64>> = (0..n)
        .map(|k| {
            let [about_t, about_n] = signals.off_plane_rps[k];
            Vector3::new(about_t, about_n, s.omega_rps[k])
        })
        .collect();
    let f_b: Vec<Vector3<f64>> = (0..n)
        .map(|k| Vector3::new(s.acc_t_mps2[k], s.acc_n_mps2[k], signals.acc_z_mps2[k]))
        .collect();
    if let Some(k) = (0..n).find(|&k| !(w_b[k].iter().chain(f_b[k].iter()).all(|v| v.is_finite())))
    {
        return Err(rejected(format!(
            "sample {k} of the stride is not a finite number"
        )));
    }
    Ok((w_b, f_b, s.dt_s))
}

/// The orientation at the end (body → world, the world being the body
/// frame at the start) from body rates `w_b` − `bias`.
fn end_orientation(w_b: &[Vector3<f64>], dt: f64, bias: &Vector3<f64>) -> Matrix3<f64> {
    let mut c = Matrix3::identity();
    for pair in w_b.windows(2) {
        c *= Rotation3::new(0.5 * dt * (pair[0] + pair[1] - 2.0 * bias)).matrix();
    }
    c
}

/// The constant gyro bias about t and z that brings the shank axis back
/// to the vertical at the stride's end (module documentation); `None` when
/// Newton's method does not find one below 1 rad/s.
fn end_vertical_bias(w_b: &[Vector3<f64>], dt: f64) -> Option<Vector3<f64>> {
    let residual = |b: &Vector3<f64>| {
        let end_up = end_orientation(w_b, dt, b) * Vector3::y();
        Vector2::new(end_up[0], end_up[2])
    };
    let mut bias = Vector3::zeros();
    const STEP: f64 = 1e-6;
    for _ in 0..8 {
        let r = residual(&bias);
        if r.norm() < 1e-12 {
            break;
        }
        let mut jacobian = Matrix2::zeros();
        for (column, axis) in [0usize, 2].into_iter().enumerate() {
            let mut shifted = bias;
            shifted[axis] += STEP;
            jacobian.set_column(column, &((residual(&shifted) - r) / STEP));
        }
        let step = jacobian.try_inverse()? * r;
        bias[0] -= step[0];
        bias[2] -= step[1];
    }
    let converged = residual(&bias).norm() < 1e-8;
    (converged && bias.iter().all(|b| b.is_finite()) && bias.norm() < 1.0).then_some(bias)
}

/// Newton's method with a numerical Jacobian for three equations in three
/// unknowns from 0; `None` without convergence to 1e-9.
fn newton(residual: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> Option<Vector3<f64>> {
    let mut x = Vector3::zeros();
    const STEP: f64 = 1e-7;
    for _ in 0..20 {
        let r = residual(&x);
        if !r.iter().all(|v| v.is_finite()) {
            return None;
        }
        if r.norm() < 1e-9 {
            return Some(x);
        }
        let mut jacobian = Matrix3::zeros();
        for i in 0..3 {
            let mut shifted = x;
            shifted[i] += STEP;
            jacobian.set_column(i, &((residual(&shifted) - r) / STEP));
        }
        x -= jacobian.try_inverse()? * r;
    }
    (residual(&x).norm() < 1e-9).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulator::{simulate, SensorErrors, SimulationConfig};
    use crate::stride::estimate_stride;

    /// The first steady strides of an ideal simulated walk at 100 Hz,
    /// projected with the simulator's own mounting: (3-D, sagittal, true)
    /// speeds of each, with the 3-D stride's yaw (rad). Every stride ends
    /// with the shank vertical again.
    fn speeds(errors: SensorErrors, model: ErrorModel) -> Vec<(f64, f64, f64, f64)> {
        let mut config = SimulationConfig::ideal(1.2);
        config.errors = errors;
        config.midstance_offset_s = 0.0;
        let simulation = simulate(&config).unwrap();
        let recording = simulation.recording(crate::Leg::Left);
        let uniform = crate::resample::to_uniform(recording, &Default::default()).unwrap();
        let mounting = crate::alignment::find_mounting(&uniform, &Default::default()).unwrap();
        let signals = mounting.project(&uniform);
        let truth = &simulation.truth.left;
        let options = StrideOptions {
            sensor_to_ankle_m: config.sensor_to_ankle_m[0],
            model,
            ..StrideOptions::default()
        };
        let dt = signals.dt_s();
        truth
            .steady_strides()
            .take(5)
            .map(|stride| {
                let start = ((stride.start_s - signals.t0_s) / dt).round() as usize;
                let end = ((stride.end_s - signals.t0_s) / dt).round() as usize;
                let r = start..=end;
                let sagittal = StrideSignals {
                    dt_s: dt,
                    omega_rps: &signals.omega_rps[r.clone()],
                    acc_t_mps2: &signals.acc_t_mps2[r.clone()],
                    acc_n_mps2: &signals.acc_n_mps2[r.clone()],
                };
                let three_d = Stride3dSignals {
                    sagittal,
                    off_plane_rps: &signals.off_plane_rps[r.clone()],
                    acc_z_mps2: &signals.acc_z_mps2[r],
                };
                let stride_3d = integrate_stride_3d(&three_d, &options).unwrap();
                assert!(stride_3d.end_tilt_rad < 1e-6, "{}", stride_3d.end_tilt_rad);
                (
                    stride_3d.estimate.speed_mps,
                    estimate_stride(&sagittal, &options).unwrap().speed_mps,
                    stride.speed_mps,
                    stride_3d.yaw_rad,
                )
            })
            .collect()
    }

    #[test]
    fn in_the_sagittal_plane_the_3d_stride_is_the_sagittal_one() {
        for model in [
            ErrorModel::Cabgcs,
            ErrorModel::Cabscs,
            ErrorModel::CabscsSmNumeric,
        ] {
            for (three_d, sagittal, _, yaw) in speeds(SensorErrors::none(), model) {
                assert!(
                    (three_d / sagittal - 1.0).abs() < 1e-9,
                    "{model}: 3-D {three_d}, sagittal {sagittal}"
                );
                assert!(yaw.abs() < 1e-9, "{model}: yaw {yaw}");
            }
        }
    }

    #[test]
    fn out_of_plane_motion_is_recovered() {
        // Exaggerated ab-/adduction and axial rotation: the sagittal
        // projection loses several per cent, the 3-D stride nothing.
        let errors = SensorErrors {
            out_of_plane: crate::simulator::OutOfPlane {
                abduction_per_rad: 0.4,
                axial_rotation_s: 0.05,
            },
            ..SensorErrors::none()
        };
        for model in [
            ErrorModel::Cabgcs,
            ErrorModel::Cabscs,
            ErrorModel::CabscsSmNumeric,
        ] {
            for (three_d, sagittal, truth, _) in speeds(errors, model) {
                assert!(
                    (three_d / truth - 1.0).abs() < 2e-3,
                    "{model}: 3-D {three_d} vs {truth}"
                );
                assert!(
                    sagittal / truth - 1.0 < -0.01,
                    "{model}: sagittal {sagittal} vs {truth}"
                );
            }
        }
    }

    #[test]
    fn models_without_a_3d_form_are_an_option_error() {
        let (omega, acc_t, acc_n) = (vec![-1.0; 50], vec![0.0; 50], vec![9.81; 50]);
        let (off_plane, acc_z) = (vec![[0.0, 0.0]; 50], vec![0.0; 50]);
        let signals = Stride3dSignals {
            sagittal: StrideSignals {
                dt_s: 0.01,
                omega_rps: &omega,
                acc_t_mps2: &acc_t,
                acc_n_mps2: &acc_n,
            },
            off_plane_rps: &off_plane,
            acc_z_mps2: &acc_z,
        };
        for (model, bias) in [
            (ErrorModel::ZeroVelocity, BiasHypothesis::ShankAxis),
            (ErrorModel::CabscsSmAnalytic, BiasHypothesis::ShankAxis),
            (ErrorModel::CabscsSmNumeric, BiasHypothesis::EqualAxes),
        ] {
            let options = StrideOptions {
                model,
                bias,
                ..StrideOptions::default()
            };
            let error = estimate_stride_3d(&signals, &options).unwrap_err();
            assert!(matches!(error, Error::Option(_)), "{error}");
        }
        let short = Stride3dSignals {
            acc_z_mps2: &acc_z[1..],
            ..signals
        };
        assert!(estimate_stride_3d(&short, &StrideOptions::default())
            .unwrap_err()
            .to_string()
            .contains("differ in length"));
    }
}
