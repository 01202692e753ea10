//! The IMU model: from exact shank kinematics to what a strapped-on MEMS
//! sensor reports — 3-D specific force and angular rate in the shank frame
//! (with small out-of-plane shank motion), the mounting rotation into sensor
//! axes, then scale error, bias (optionally drifting), white noise,
//! saturation, and dropped samples.
//!
//! Frames follow `docs/conventions.md` §1 (world x forward, y up, z right;
//! shank frame t, n, z). The thesis aligned its sensors by hand (Yang 2011,
//! Appendix A); here the mounting is arbitrary so the alignment code is
//! exercised.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::Rng;
use rand_distr::{StandardNormal, UnitSphere};
use serde::{Deserialize, Serialize};

use super::gait::LegPlan;
use super::kinematics::AngularState;
use crate::recording::{ImuRecording, Leg};
use crate::GRAVITY_MPS2;

/// How the sensor sits on the shank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MountingPreset {
    /// Lateral shank (Yang 2011, Appendix A): sensor x up along the shank,
    /// z the lateral (outward) axis — to the right on the right leg, to the
    /// left on the left leg — and y = z × x.
    Lateral,
    /// Front of the tibia, like the Xsens MTw data: x up along the shank,
    /// y medio-lateral (to the subject's right), z antero-posterior (forward).
    AnteriorTibia,
    /// Any orientation: sensor axes = Rz(yaw)·Ry(pitch)·Rx(roll) applied to
    /// the shank axes (t, n, z), degrees.
    Arbitrary {
        roll_deg: f64,
        pitch_deg: f64,
        yaw_deg: f64,
    },
}

impl MountingPreset {
    /// The rotation with row i = sensor axis i in shank coordinates (t, n, z),
    /// so that `v_sensor = matrix · v_shank`.
    pub fn matrix(&self, leg: Leg) -> Matrix3<f64> {
        match (*self, leg) {
            (MountingPreset::Lateral, Leg::Right) => {
                Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
            }
            (MountingPreset::Lateral, Leg::Left) => {
                Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0)
            }
            (MountingPreset::AnteriorTibia, _) => {
                Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
            }
            (
                MountingPreset::Arbitrary {
                    roll_deg,
                    pitch_deg,
                    yaw_deg,
                },
                _,
            ) => Rotation3::from_euler_angles(
                roll_deg.to_radians(),
                pitch_deg.to_radians(),
                yaw_deg.to_radians(),
            )
            .matrix()
            .transpose(),
        }
    }
}

/// Out-of-plane shank motion during walking: ab/adduction proportional to
/// the shank angle and internal/external rotation about the shank's long axis
/// leading with ω. Mirrored between legs. Both are zero while standing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct OutOfPlane {
    /// Ab/adduction angle per radian of sagittal shank angle (0.08 gives ≈ 4°
    /// over a 50° stance excursion).
    pub abduction_per_rad: f64,
    /// Axial rotation angle per rad/s of ω, s (0.015 s gives ≈ 5° at a
    /// 6 rad/s swing peak; tibial axial rotation in gait is ≈ 10°).
    pub axial_rotation_s: f64,
}

/// Sensor errors of one IMU, drawn independently per leg from the seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorErrors {
    /// Misalignment from the nominal mount: a rotation of exactly this angle
    /// about a random 3-D axis, degrees.
    pub misalignment_deg: f64,
    /// Accelerometer bias per axis, uniform in ±this, m/s².
    pub acc_bias_mps2: f64,
    /// Gyro bias per axis, uniform in ±this, deg/s.
    pub gyr_bias_dps: f64,
    /// Accelerometer bias random walk, m/s² per √s.
    pub acc_bias_walk_mps2_per_sqrt_s: f64,
    /// Gyro bias random walk, deg/s per √s.
    pub gyr_bias_walk_dps_per_sqrt_s: f64,
    /// Scale error per axis, uniform in ±this (0.02 = 2 %).
    pub scale_error: f64,
    /// Accelerometer white-noise density, m/s²/√Hz; the per-sample SD is this
    /// × √(fs/2) (noise over the Nyquist band).
    pub acc_noise_mps2_per_sqrt_hz: f64,
    /// Gyro white-noise density, deg/s/√Hz.
    pub gyr_noise_dps_per_sqrt_hz: f64,
    /// Out-of-plane shank motion.
    pub out_of_plane: OutOfPlane,
    /// Accelerometer full scale (clipped at ±this), m/s²; `None` = no clipping.
    pub acc_range_mps2: Option<f64>,
    /// Gyro full scale, deg/s; `None` = no clipping.
    pub gyr_range_dps: Option<f64>,
    /// Long-run share of dropped samples (0 – 0.05).
    pub drop_fraction: f64,
    /// Mean length of a run of dropped samples (≥ 1; geometric lengths, so
    /// 2 gives half single drops and half bursts), used by
    /// [`DropPattern::Geometric`].
    pub drop_mean_burst_samples: f64,
    /// How the dropped samples group into runs. Default
    /// [`DropPattern::Geometric`] (runs of mean `drop_mean_burst_samples`),
    /// so configurations written before this field read and simulate as
    /// they did, bit for bit.
    #[serde(default)]
    pub drop_pattern: DropPattern,
    /// SD of the sampling-instant jitter, s (clipped at ±0.45 of a sample
    /// period so time stays increasing). The signals are evaluated at the
    /// jittered instants, so the time stamps are exact but irregular.
    pub jitter_s: f64,
}

impl SensorErrors {
    /// A perfect sensor: exact sagittal signals at exact sample instants.
    pub fn none() -> Self {
        Self {
            misalignment_deg: 0.0,
            acc_bias_mps2: 0.0,
            gyr_bias_dps: 0.0,
            acc_bias_walk_mps2_per_sqrt_s: 0.0,
            gyr_bias_walk_dps_per_sqrt_s: 0.0,
            scale_error: 0.0,
            acc_noise_mps2_per_sqrt_hz: 0.0,
            gyr_noise_dps_per_sqrt_hz: 0.0,
            out_of_plane: OutOfPlane::default(),
            acc_range_mps2: None,
            gyr_range_dps: None,
            drop_fraction: 0.0,
            drop_mean_burst_samples: 1.0,
            drop_pattern: DropPattern::Geometric,
            jitter_s: 0.0,
        }
    }

    /// A typical consumer MEMS IMU after factory calibration, strapped on by
    /// hand and streamed over Bluetooth:
    /// - bias 0.08 m/s² (≈ 8 mg) and 0.8 deg/s: after-calibration offsets of
    ///   MPU-6500/9250, BMI160 and LSM6DS3 class parts are a few mg to tens of
    ///   mg and ±1–3 deg/s, residual after a start-up offset removal ≈ 1 deg/s;
    /// - noise 300 µg/√Hz (0.003 m/s²/√Hz) and 0.01 deg/s/√Hz (MPU-9250
    ///   datasheet values);
    /// - bias random walk 0.001 m/s²/√s and 0.01 deg/s/√s (slow thermal
    ///   drift, ≈ 0.01 m/s² and 0.1 deg/s over a minute);
    /// - scale error ±1.5 % (datasheet sensitivity tolerance ±1–3 %);
    /// - misalignment 4° (hand strapping; the thesis aligned by hand);
    /// - ranges ±16 g and ±2000 deg/s (the largest ranges of these parts);
    /// - 2 % dropped samples in runs of mean 2, and 1 ms time-stamp jitter
    ///   (Bluetooth LE streaming);
    /// - out-of-plane motion as in [`OutOfPlane`].
    pub fn realistic() -> Self {
        Self {
            misalignment_deg: 4.0,
            acc_bias_mps2: 0.08,
            gyr_bias_dps: 0.8,
            acc_bias_walk_mps2_per_sqrt_s: 0.001,
            gyr_bias_walk_dps_per_sqrt_s: 0.01,
            scale_error: 0.015,
            acc_noise_mps2_per_sqrt_hz: 0.003,
            gyr_noise_dps_per_sqrt_hz: 0.01,
            out_of_plane: OutOfPlane {
                abduction_per_rad: 0.08,
                axial_rotation_s: 0.015,
            },
            acc_range_mps2: Some(16.0 * GRAVITY_MPS2),
            gyr_range_dps: Some(2000.0),
            drop_fraction: 0.02,
            drop_mean_burst_samples: 2.0,
            drop_pattern: DropPattern::Geometric,
            jitter_s: 0.001,
        }
    }
}

/// How a sensor's dropped samples group into runs (a run: consecutive
/// samples lost, followed by at least one received).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DropPattern {
    /// Run lengths geometric with mean
    /// [`SensorErrors::drop_mean_burst_samples`] (a two-state Gilbert
    /// channel): many single losses and a tail of long runs.
    #[default]
    Geometric,
    /// What a Bluetooth LE link loses: mostly single packets, and a share of
    /// losses in short bursts (a connection event or two missed). Each run
    /// is a single sample, or with probability `burst_share` a burst of
    /// `burst_min_samples`–`burst_max_samples` samples (uniform).
    SinglesAndBursts {
        /// Share of runs that are bursts, 0–1.
        burst_share: f64,
        /// Shortest burst, samples (≥ 2).
        burst_min_samples: usize,
        /// Longest burst, samples (≥ `burst_min_samples`, ≤ 100).
        burst_max_samples: usize,
    },
}

impl DropPattern {
    /// One fifth of the losses in bursts of 2–5 samples, the rest single:
    /// the loss pattern of the product owner's held-out walks (Bluetooth
    /// LE streaming).
    pub fn bluetooth() -> Self {
        DropPattern::SinglesAndBursts {
            burst_share: 0.2,
            burst_min_samples: 2,
            burst_max_samples: 5,
        }
    }

    /// Checks the pattern's ranges; the reason when out of range.
    pub(crate) fn problem(&self) -> Option<&'static str> {
        match *self {
            DropPattern::Geometric => None,
            DropPattern::SinglesAndBursts {
                burst_share,
                burst_min_samples,
                burst_max_samples,
            } => {
                if !(burst_share.is_finite() && (0.0..=1.0).contains(&burst_share)) {
                    Some("drop burst_share must be 0–1")
                } else if !(2..=burst_max_samples).contains(&burst_min_samples)
                    || burst_max_samples > 100
                {
                    Some("drop bursts must be 2 ≤ burst_min_samples ≤ burst_max_samples ≤ 100")
                } else {
                    None
                }
            }
        }
    }
}

/// The error parameters actually drawn for one sensor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DrawnSensor {
    pub mounting: Matrix3<f64>,
    pub acc_bias: Vector3<f64>,
    pub gyr_bias: Vector3<f64>,
    pub acc_scale: Vector3<f64>,
    pub gyr_scale: Vector3<f64>,
}

fn uniform_vector(rng: &mut impl Rng, half_width: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        if half_width > 0.0 {
            rng.gen_range(-half_width..=half_width)
        } else {
            0.0
        }
    })
}

/// Independent N(0, sd²) components; draws nothing when `sd` is 0 so a
/// perfect sensor consumes no random numbers.
fn gaussian_vector(rng: &mut impl Rng, sd: f64) -> Vector3<f64> {
    if sd > 0.0 {
        Vector3::from_fn(|_, _| sd * rng.sample::<f64, _>(StandardNormal))
    } else {
        Vector3::zeros()
    }
}

impl DrawnSensor {
    pub fn draw(
        errors: &SensorErrors,
        preset: MountingPreset,
        leg: Leg,
        rng: &mut impl Rng,
    ) -> Self {
        let axis: [f64; 3] = rng.sample(UnitSphere);
        let misalignment = Rotation3::from_axis_angle(
            &Unit::new_normalize(Vector3::from(axis)),
            errors.misalignment_deg.to_radians(),
        );
        Self {
            mounting: preset.matrix(leg) * misalignment.matrix(),
            acc_bias: uniform_vector(rng, errors.acc_bias_mps2),
            gyr_bias: uniform_vector(rng, errors.gyr_bias_dps),
            acc_scale: uniform_vector(rng, errors.scale_error).add_scalar(1.0),
            gyr_scale: uniform_vector(rng, errors.scale_error).add_scalar(1.0),
        }
    }
}

/// One shank with its sensor: the motion plan, which leg, where the sensor
/// sits and how the shank moves out of the sagittal plane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Shank<'a> {
    pub plan: &'a LegPlan,
    pub leg: Leg,
    /// Sensor distance above the ankle along the shank, m.
    pub sensor_to_ankle_m: f64,
    /// Sensor distance in front of the shank axis (along t), m.
    pub sensor_forward_m: f64,
    /// Sensor distance out from the shank axis, lateral positive (along z
    /// for the right leg, −z for the left), m.
    pub sensor_lateral_m: f64,
    pub out_of_plane: OutOfPlane,
}

impl Shank<'_> {
    /// Exact specific force (m/s²) and angular rate (rad/s) in the shank
    /// frame (t, n, z) at time `t` (s).
    ///
    /// Shank orientation R = Rz(θ)·Rx(φ)·Ry(ψ) (sagittal angle,
    /// ab/adduction, axial rotation); sensor position p = a + R·(d, L, ±c)
    /// (d forward of the axis, L above the ankle, c lateral); body rate
    /// Ω = Ryᵀ Rxᵀ θ̇ e_z + Ryᵀ φ̇ e_x + ψ̇ e_y; specific force of the
    /// on-axis point f₀ = Rᵀ(p̈₀ + g·e_y), and of the sensor, as for any
    /// point of a rigid body, f = f₀ + Ω̇ × r + Ω × (Ω × r) with r = (d, 0, c)
    /// (c the lateral offset, mirrored onto z).
    pub fn signals(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (axis_force, rate, rate_dot) = shank_frame_signals(
            self.plan,
            self.leg,
            self.sensor_to_ankle_m,
            &self.out_of_plane,
            t,
        );
        let mirror = match self.leg {
            Leg::Right => 1.0,
            Leg::Left => -1.0,
        };
        let lever = Vector3::new(self.sensor_forward_m, 0.0, mirror * self.sensor_lateral_m);
        let force = axis_force + rate_dot.cross(&lever) + rate.cross(&rate.cross(&lever));
        (force, rate)
    }
}

/// The shank's sagittal angle with its out-of-plane companions and their
/// first two derivatives (rad, rad/s, rad/s²): ab/adduction φ = k·θ and
/// axial rotation ψ = c·ω (mirrored between legs).
pub(crate) struct ShankAngles {
    theta: [f64; 3],
    phi: [f64; 3],
    psi: [f64; 3],
}

impl ShankAngles {
    pub fn new(angle: &AngularState, leg: Leg, out_of_plane: &OutOfPlane) -> Self {
        let mirror = match leg {
            Leg::Right => 1.0,
            Leg::Left => -1.0,
        };
        let (theta, theta_d, theta_dd) = (angle.theta, angle.omega, angle.omega_dot);
        let k = mirror * out_of_plane.abduction_per_rad;
        let (phi, phi_d, phi_dd) = (k * theta, k * theta_d, k * theta_dd);
        let psi_dd = mirror * out_of_plane.axial_rotation_s * angle.omega_ddot;
        let psi_d = mirror * out_of_plane.axial_rotation_s * angle.omega_dot;
        let psi = mirror * out_of_plane.axial_rotation_s * angle.omega;
        Self {
            theta: [theta, theta_d, theta_dd],
            phi: [phi, phi_d, phi_dd],
            psi: [psi, psi_d, psi_dd],
        }
    }
}

/// Orientation of the shank frame in the world, R = Rz(θ)·Rx(φ)·Ry(ψ),
/// with the body angular rate Ω (rad/s) and its derivative (rad/s²), both
/// in the shank frame (t, n, z).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ShankRotation {
    pub orientation: Rotation3<f64>,
    pub rate: Vector3<f64>,
    pub rate_dot: Vector3<f64>,
}

impl ShankRotation {
    pub fn new(angles: &ShankAngles) -> Self {
        let [theta, theta_d, theta_dd] = angles.theta;
        let [phi, phi_d, phi_dd] = angles.phi;
        let [psi, psi_d, psi_dd] = angles.psi;
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), psi);
        let orientation = rz * rx * ry;
        // Ω = Ryᵀ Rxᵀ θ̇ e_z + Ryᵀ φ̇ e_x + ψ̇ e_y; differentiating uses
        // d(Rxᵀ)/dt = −[φ̇ e_x]× Rxᵀ and d(Ryᵀ)/dt = −[ψ̇ e_y]× Ryᵀ.
        let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
        let knee_axis = rx.inverse() * ez;
        let rate = ry.inverse() * (knee_axis * theta_d + ex * phi_d) + ey * psi_d;
        let rate_dot = ry.inverse()
            * (knee_axis * theta_dd - (ex * phi_d).cross(&knee_axis) * theta_d + ex * phi_dd)
            - (ey * psi_d).cross(&(ry.inverse() * (knee_axis * theta_d + ex * phi_d)))
            + ey * psi_dd;
        Self {
            orientation,
            rate,
            rate_dot,
        }
    }
}

/// Specific force (m/s²) of the on-axis point `sensor_to_ankle_m` above the
/// ankle, body angular rate (rad/s) and its derivative (rad/s²), all in the
/// shank frame (t, n, z).
fn shank_frame_signals(
    plan: &LegPlan,
    leg: Leg,
    sensor_to_ankle_m: f64,
    out_of_plane: &OutOfPlane,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let angle = plan.omega.state(t);
    let ankle = plan.ankle.state(t, &angle);
    let angles = ShankAngles::new(&angle, leg, out_of_plane);
    let [theta, theta_d, theta_dd] = angles.theta;
    let [phi, phi_d, phi_dd] = angles.phi;

    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    // u(θ, φ) = R·e_n = (−sθ cφ, cθ cφ, sφ) and its partial derivatives.
    let u_t = Vector3::new(-ct * cp, -st * cp, 0.0);
    let u_p = Vector3::new(st * sp, -ct * sp, cp);
    let u_tt = Vector3::new(st * cp, -ct * cp, 0.0);
    let u_pp = Vector3::new(st * cp, -ct * cp, -sp);
    let u_tp = Vector3::new(ct * sp, st * sp, 0.0);
    let u_dd = u_t * theta_dd
        + u_p * phi_dd
        + u_tt * (theta_d * theta_d)
        + u_tp * (2.0 * theta_d * phi_d)
        + u_pp * (phi_d * phi_d);
    let world_force = Vector3::new(
        ankle.acceleration[0],
        ankle.acceleration[1] + GRAVITY_MPS2,
        0.0,
    ) + u_dd * sensor_to_ankle_m;

    let rotation = ShankRotation::new(&angles);
    let force = rotation.orientation.inverse() * world_force;
    (force, rotation.rate, rotation.rate_dot)
}

/// The drop process of one sensor. Both patterns start a run with the
/// same probability p per received sample and follow every run with at
/// least one received sample (1 / p of them on average), so with mean run
/// length m the long-run drop share is m / (m + 1 / p), which is f when
/// p = f / (m·(1 − f)).
enum DropProcess {
    /// Two-state (Gilbert) channel: enter a drop run with probability
    /// `enter`, stay in it with probability `stay`; mean run length
    /// 1 / (1 − stay).
    Gilbert {
        enter: f64,
        stay: f64,
        dropping: bool,
    },
    /// Runs of drawn lengths: `remaining` samples of the current run are
    /// still to drop; `just_ended` forces the received sample after a run.
    Runs {
        enter: f64,
        burst_share: f64,
        burst_samples: std::ops::RangeInclusive<usize>,
        remaining: usize,
        just_ended: bool,
    },
}

impl DropProcess {
    fn new(fraction: f64, mean_burst: f64, pattern: DropPattern) -> Self {
        let run_start_probability = |mean_run: f64| fraction / (mean_run * (1.0 - fraction));
        match pattern {
            DropPattern::Geometric => DropProcess::Gilbert {
                enter: run_start_probability(mean_burst),
                stay: 1.0 - 1.0 / mean_burst,
                dropping: false,
            },
            DropPattern::SinglesAndBursts {
                burst_share,
                burst_min_samples,
                burst_max_samples,
            } => {
                let mean_burst = 0.5 * (burst_min_samples + burst_max_samples) as f64;
                let mean_run = (1.0 - burst_share) + burst_share * mean_burst;
                DropProcess::Runs {
                    enter: run_start_probability(mean_run),
                    burst_share,
                    burst_samples: burst_min_samples..=burst_max_samples,
                    remaining: 0,
                    just_ended: false,
                }
            }
        }
    }

    /// Whether the next sample is dropped.
    fn next(&mut self, rng: &mut impl Rng) -> bool {
        match self {
            DropProcess::Gilbert {
                enter,
                stay,
                dropping,
            } => {
                let p = if *dropping { *stay } else { *enter };
                *dropping = p > 0.0 && rng.gen_bool(p.min(1.0));
                *dropping
            }
            DropProcess::Runs {
                enter,
                burst_share,
                burst_samples,
                remaining,
                just_ended,
            } => {
                if *remaining > 0 {
                    *remaining -= 1;
                    *just_ended = *remaining == 0;
                    return true;
                }
                if std::mem::take(just_ended) || !(*enter > 0.0 && rng.gen_bool(enter.min(1.0))) {
                    return false;
                }
                let length = if *burst_share > 0.0 && rng.gen_bool(*burst_share) {
                    rng.gen_range(burst_samples.clone())
                } else {
                    1
                };
                *remaining = length - 1;
                *just_ended = *remaining == 0;
                true
            }
        }
    }
}

/// `recording` with samples dropped as a sensor with `drop_fraction`
/// (0–0.05 of the samples), run length mean `drop_mean_burst_samples`
/// ([`DropPattern::Geometric`]) and `pattern` loses them, drawn from `rng`:
/// for dropping samples from real recordings the same way the simulator
/// does. Errors on parameters out of the simulator's ranges.
pub fn drop_samples(
    recording: &ImuRecording,
    drop_fraction: f64,
    drop_mean_burst_samples: f64,
    pattern: DropPattern,
    rng: &mut impl Rng,
) -> crate::error::Result<ImuRecording> {
    let problem = if !(drop_fraction.is_finite() && (0.0..=0.05).contains(&drop_fraction)) {
        Some("drop_fraction must be 0–0.05")
    } else if !(drop_mean_burst_samples.is_finite()
        && (1.0..=100.0).contains(&drop_mean_burst_samples))
    {
        Some("drop_mean_burst_samples must be 1–100")
    } else {
        pattern.problem()
    };
    if let Some(problem) = problem {
        return Err(crate::Error::Option(format!("drop_samples: {problem}")));
    }
    let mut drops = DropProcess::new(drop_fraction, drop_mean_burst_samples, pattern);
    let mut kept = ImuRecording::default();
    for ((&t, &acc), &gyr) in recording
        .time_s
        .iter()
        .zip(&recording.acc_mps2)
        .zip(&recording.gyr_dps)
    {
        if !drops.next(rng) {
            kept.push(t, acc, gyr);
        }
    }
    Ok(kept)
}

/// The running state of one sensor: the drawn errors, the bias random
/// walk so far and the drop process, so that samples can be produced one at
/// a time (and a long recording chunk by chunk) with the same result.
pub(crate) struct SensorStream {
    sensor: DrawnSensor,
    errors: SensorErrors,
    acc_noise: f64,
    gyr_noise: f64,
    walk_step: f64,
    acc_bias: Vector3<f64>,
    gyr_bias: Vector3<f64>,
    drops: DropProcess,
}

impl SensorStream {
    pub fn new(errors: &SensorErrors, sensor: &DrawnSensor, sample_rate_hz: f64) -> Self {
        Self {
            sensor: *sensor,
            errors: *errors,
            acc_noise: errors.acc_noise_mps2_per_sqrt_hz * (0.5 * sample_rate_hz).sqrt(),
            gyr_noise: errors.gyr_noise_dps_per_sqrt_hz * (0.5 * sample_rate_hz).sqrt(),
            walk_step: (1.0 / sample_rate_hz).sqrt(),
            acc_bias: sensor.acc_bias,
            gyr_bias: sensor.gyr_bias,
            drops: DropProcess::new(
                errors.drop_fraction,
                errors.drop_mean_burst_samples,
                errors.drop_pattern,
            ),
        }
    }

    /// What the sensor reports for the exact shank-frame specific force
    /// (m/s²) and angular rate (rad/s): sensor axes, m/s² and deg/s, or
    /// `None` when the sample is dropped.
    pub fn measure(
        &mut self,
        force: Vector3<f64>,
        rate: Vector3<f64>,
        rng: &mut impl Rng,
    ) -> Option<([f64; 3], [f64; 3])> {
        let sensor = &self.sensor;
        let errors = &self.errors;
        let clip = |v: Vector3<f64>, range: Option<f64>| match range {
            Some(r) => v.map(|x| x.clamp(-r, r)),
            None => v,
        };
        let acc = (sensor.mounting * force).component_mul(&sensor.acc_scale)
            + self.acc_bias
            + gaussian_vector(rng, self.acc_noise);
        let gyr = (sensor.mounting * rate.map(f64::to_degrees)).component_mul(&sensor.gyr_scale)
            + self.gyr_bias
            + gaussian_vector(rng, self.gyr_noise);
        self.acc_bias +=
            gaussian_vector(rng, errors.acc_bias_walk_mps2_per_sqrt_s * self.walk_step);
        self.gyr_bias += gaussian_vector(rng, errors.gyr_bias_walk_dps_per_sqrt_s * self.walk_step);
        if self.drops.next(rng) {
            return None;
        }
        let acc = clip(acc, errors.acc_range_mps2);
        let gyr = clip(gyr, errors.gyr_range_dps);
        Some(([acc.x, acc.y, acc.z], [gyr.x, gyr.y, gyr.z]))
    }
}

/// Samples one leg's IMU at `times_s` (the shared, possibly jittered
/// instants). Returns the recording and the number of dropped samples.
pub(crate) fn record_leg(
    shank: &Shank,
    errors: &SensorErrors,
    sensor: &DrawnSensor,
    times_s: &[f64],
    sample_rate_hz: f64,
    rng: &mut impl Rng,
) -> (ImuRecording, usize) {
    let mut stream = SensorStream::new(errors, sensor, sample_rate_hz);
    let mut recording = ImuRecording::default();
    let mut dropped = 0;
    for &t in times_s {
        let (force, rate) = shank.signals(t);
        match stream.measure(force, rate, rng) {
            Some((acc, gyr)) => recording.push(t, acc, gyr),
            None => dropped += 1,
        }
    }
    (recording, dropped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulator::{simulate, SimulationConfig};

    /// Orientation and sensor position written out independently of
    /// `shank_frame_signals`, to check it by finite differences.
    fn pose(
        plan: &LegPlan,
        leg: Leg,
        [l, d, c]: [f64; 3],
        oop: &OutOfPlane,
        t: f64,
    ) -> (Rotation3<f64>, Vector3<f64>) {
        let mirror = if leg == Leg::Right { 1.0 } else { -1.0 };
        let angle = plan.omega.state(t);
        let rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), angle.theta)
            * Rotation3::from_axis_angle(
                &Vector3::x_axis(),
                mirror * oop.abduction_per_rad * angle.theta,
            )
            * Rotation3::from_axis_angle(
                &Vector3::y_axis(),
                mirror * oop.axial_rotation_s * angle.omega,
            );
        let ankle = plan.ankle.state(t, &angle).position;
        (
            rotation,
            Vector3::new(ankle[0], ankle[1], 0.0) + rotation * Vector3::new(d, l, mirror * c),
        )
    }

    #[test]
    fn out_of_plane_signals_are_consistent_with_the_motion() {
        let sim = simulate(&SimulationConfig::ideal(1.4)).unwrap();
        let oop = SensorErrors::realistic().out_of_plane;
        let (l, d, c) = (0.3, 0.05, 0.05);
        for leg in Leg::BOTH {
            let plan = &sim.plan.legs[if leg == Leg::Left { 0 } else { 1 }];
            let shank = Shank {
                plan,
                leg,
                sensor_to_ankle_m: l,
                sensor_forward_m: d,
                sensor_lateral_m: c,
                out_of_plane: oop,
            };
            let stride = &sim.truth.leg(leg).strides[4];
            let (mut off_axis, mut sagittal) = (0.0f64, 0.0f64);
            for k in 0..200 {
                let t = stride.start_s + stride.duration_s * (k as f64 + 0.5) / 200.0;
                let (force, rate) = shank.signals(t);
                let h = 1e-4;
                let (r0, p0) = pose(plan, leg, [l, d, c], &oop, t);
                let (r1, p1) = pose(plan, leg, [l, d, c], &oop, t + h);
                let (rm, pm) = pose(plan, leg, [l, d, c], &oop, t - h);
                let skew = r0.matrix().transpose() * (r1.matrix() - rm.matrix()) / (2.0 * h);
                let numeric_rate = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
                let accel = (p1 - 2.0 * p0 + pm) / (h * h);
                let numeric_force = r0.inverse() * (accel + Vector3::y() * GRAVITY_MPS2);
                assert!(
                    (numeric_rate - rate).norm() < 1e-5,
                    "{leg} t={t}: {numeric_rate:?} vs {rate:?}"
                );
                assert!(
                    (numeric_force - force).norm() < 1e-3,
                    "{leg} t={t}: {numeric_force:?} vs {force:?}"
                );
                off_axis = off_axis.max(rate.x.hypot(rate.y));
                sagittal = sagittal.max(rate.z.abs());
            }
            // The out-of-plane motion is visible but small.
            assert!(
                off_axis > 0.02 * sagittal && off_axis < 0.25 * sagittal,
                "{leg}: {off_axis} vs {sagittal}"
            );
        }
    }

    #[test]
    fn presets_are_rotations_with_the_documented_axes() {
        for leg in Leg::BOTH {
            for preset in [
                MountingPreset::Lateral,
                MountingPreset::AnteriorTibia,
                MountingPreset::Arbitrary {
                    roll_deg: 30.0,
                    pitch_deg: -70.0,
                    yaw_deg: 140.0,
                },
            ] {
                let m = preset.matrix(leg);
                assert!((m * m.transpose() - Matrix3::identity()).norm() < 1e-12);
                assert!((m.determinant() - 1.0).abs() < 1e-12);
            }
            // Sensor x reads the shank's long axis n for both fixed presets.
            let n = Vector3::y();
            assert_eq!(MountingPreset::Lateral.matrix(leg) * n, Vector3::x());
            assert_eq!(MountingPreset::AnteriorTibia.matrix(leg) * n, Vector3::x());
        }
        // Anterior tibia: z forward (t), y to the right (z).
        let m = MountingPreset::AnteriorTibia.matrix(Leg::Left);
        assert_eq!(
            (m * Vector3::x(), m * Vector3::z()),
            (Vector3::z(), Vector3::y())
        );
    }

    #[test]
    fn drop_process_has_the_configured_share_and_bursts() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut drops = DropProcess::new(0.05, 3.0, DropPattern::Geometric);
        let flags: Vec<bool> = (0..200_000).map(|_| drops.next(&mut rng)).collect();
        let share = flags.iter().filter(|&&d| d).count() as f64 / flags.len() as f64;
        let runs = flags.windows(2).filter(|w| w[1] && !w[0]).count() as f64;
        assert!((share - 0.05).abs() < 0.004, "share {share}");
        let mean_run = share * flags.len() as f64 / runs;
        assert!((mean_run - 3.0).abs() < 0.2, "mean run {mean_run}");
    }

    #[test]
    fn bluetooth_drops_are_singles_and_short_bursts_in_the_configured_share() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(8);
        let mut drops = DropProcess::new(0.04, 2.0, DropPattern::bluetooth());
        let flags: Vec<bool> = (0..400_000).map(|_| drops.next(&mut rng)).collect();
        let share = flags.iter().filter(|&&d| d).count() as f64 / flags.len() as f64;
        assert!((share - 0.04).abs() < 0.002, "share {share}");
        // Run lengths: every run 1 or 2–5 samples, a fifth of them bursts.
        let mut runs = Vec::new();
        let mut length = 0;
        for &dropped in &flags {
            if dropped {
                length += 1;
            } else if length > 0 {
                runs.push(length);
                length = 0;
            }
        }
        assert!(runs.iter().all(|&r| (1..=5).contains(&r)));
        // Counts within 4 binomial standard deviations of what the pattern
        // draws (about 10 700 runs: a fifth bursts, their lengths uniform).
        let within_4_sd = |count: usize, p: f64| {
            let n = runs.len() as f64;
            (count as f64 - p * n).abs() < 4.0 * (n * p * (1.0 - p)).sqrt()
        };
        let bursts = runs.iter().filter(|&&r| r >= 2).count();
        assert!(
            within_4_sd(bursts, 0.2),
            "{bursts} bursts in {}",
            runs.len()
        );
        for length in 2..=5 {
            let count = runs.iter().filter(|&&r| r == length).count();
            assert!(
                within_4_sd(count, 0.05),
                "{count} runs of {length} in {}",
                runs.len()
            );
        }
    }

    #[test]
    fn a_bad_drop_pattern_is_named() {
        let bad = |burst_share, burst_min_samples, burst_max_samples| {
            DropPattern::SinglesAndBursts {
                burst_share,
                burst_min_samples,
                burst_max_samples,
            }
            .problem()
        };
        assert!(bad(1.5, 2, 5).is_some());
        assert!(bad(f64::NAN, 2, 5).is_some());
        assert!(bad(0.2, 1, 5).is_some());
        assert!(bad(0.2, 6, 5).is_some());
        assert!(bad(0.2, 2, 101).is_some());
        assert_eq!(bad(0.2, 2, 5), None);
        assert_eq!(DropPattern::Geometric.problem(), None);
    }
}
