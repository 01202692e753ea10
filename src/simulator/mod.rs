//! Simulated two-leg walks with exact ground truth, for accuracy tests,
//! benchmarks and demos.
//!
//! Shank kinematics are built analytically in the sagittal plane
//! (conventions §1): ω(t) through key points shaped like Yang (2011),
//! Fig. 3.2 / 4.2 / 4.5, θ its exact integral, the ankle still around
//! mid-stance (so the inverted pendulum of Yang §5.2 / Li et al. 2010 holds
//! exactly there), hanging from a smoothly moving knee in swing, and landing
//! one stride further along the incline. The sensor sits `L` above the ankle
//! and `d` in front of the shank axis (d = 0 by default):
//! p = a + L·(−sin θ, cos θ) + d·(cos θ, sin θ), f = p̈ + (0, g),
//! a_t = f·u_t, a_n = f·u_n.
//! A sensor model then adds what real IMUs do (mounting, misalignment, bias,
//! scale, noise, out-of-plane motion, saturation, drops, jitter).
//!
//! In the ideal configuration (`SensorErrors::none()`, zero mid-stance
//! offset) every stride boundary (θ = 0) is the ω stance maximum and falls
//! exactly on a sample instant, so the thesis' assumptions hold exactly.
//!
//! ```
//! use shankgait::simulator::{simulate, SimulationConfig};
//! let sim = simulate(&SimulationConfig::example()).unwrap();
//! assert_eq!(sim.truth.left.steady_strides().count(), 20);
//! assert!((sim.truth.trial.speed_mps - 1.1).abs() < 0.05);
//! ```

pub mod free_living;
mod gait;
mod kinematics;
mod sensor;
mod truth;

pub use free_living::{
    parse_clock_time, plan_free_living, Activity, ActivityMix, EpisodeTruth, FreeLivingChunk,
    FreeLivingChunks, FreeLivingConfig, FreeLivingLegTruth, FreeLivingSimulation, FreeLivingStride,
    FreeLivingTruth, Night, WalkingSpeeds,
};

pub use gait::{
    nominal_stride_time_s, symmetric_stance_fraction, EventLags, GaitPattern, HeelRise,
    Variability, ANKLE_BEHIND_METATARSALS_M, ANKLE_HEIGHT_M,
};
pub use sensor::{drop_samples, DropPattern, MountingPreset, OutOfPlane, SensorErrors};
pub use truth::{LegTruth, StrideTruth, TrialTruth, Truth};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::{ImuRecording, Leg, SagittalSignals};
use gait::{plan_walk, GaitInputs, WalkPlan};
use sensor::{record_leg, DrawnSensor, Shank};

/// Everything that defines a simulated walk. Ranges are checked by
/// [`simulate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationConfig {
    /// Seed of every random draw; the same seed gives the same walk.
    pub seed: u64,
    /// Nominal sample rate, 50–500 Hz.
    pub sample_rate_hz: f64,
    /// Walking speed along the walkway, 0.3–1.8 m/s.
    pub speed_mps: f64,
    /// Walkway slope, −10 … +10 % grade.
    pub incline_pct: f64,
    /// Steady strides per leg, 1–20 000.
    pub steady_strides: usize,
    /// Quiet standing before and after the walk, 0–600 s. With 0 the
    /// recording starts and ends mid-walk (treadmill-like, no gait
    /// initiation or termination).
    pub standing_s: f64,
    /// Symmetric or hemiparetic gait.
    pub gait: GaitPattern,
    /// True gait events after their ω minima, each within ±0.05 s.
    pub event_lags: EventLags,
    /// Stride-to-stride variability (coefficients of variation 0–0.1).
    pub variability: Variability,
    /// θ = 0 instant minus the ω stance-maximum instant, s (±0.05). Zero
    /// makes the thesis' shank-vertical assumption exact; real gait does not
    /// satisfy it exactly.
    pub midstance_offset_s: f64,
    /// Forward travel of the ankle over each foot-flat stance (foot
    /// roll-over), 0–0.1 m along the walkway. Default 0: the ankle is still
    /// at mid-stance, as the thesis' inverted pendulum assumes (§5.2).
    /// The stride truth stays placement to placement, exact when every
    /// stance is alike; with stride-time variability a stride's true
    /// length can differ from it by a fraction of this roll.
    #[serde(default)]
    pub stance_roll_m: f64,
    /// A heel rise before each shank-vertical instant with the shank
    /// nearly stopping there ([`HeelRise`]). Default `None`: the ankle is
    /// still through mid-stance. The stride truth stays placement to
    /// placement, as with `stance_roll_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel_rise: Option<HeelRise>,
    /// Sensor-to-ankle distance along the shank, left and right, 0.05–0.4 m
    /// (the simulated shank is 0.43 m long).
    pub sensor_to_ankle_m: [f64; 2],
    /// Sensor distance in front of the shank axis, left and right, 0–0.1 m
    /// (an anterior-tibia mount sits on the shin, some 3–8 cm in front of
    /// the line from ankle to knee joint). The sensor is the point
    /// (forward, up) = (this, `sensor_to_ankle_m`) of the rigid shank.
    /// Default 0: on the axis, as the thesis' pendulum model assumes.
    #[serde(default)]
    pub sensor_forward_m: [f64; 2],
    /// Sensor distance out from the shank axis to the side away from the
    /// other leg (lateral), left and right, 0–0.1 m (a sensor on the
    /// lateral shank sits some 4–6 cm out from the line from ankle to knee
    /// joint). The sensor is then the point (forward, up, lateral) =
    /// (`sensor_forward_m`, `sensor_to_ankle_m`, this) of the rigid shank;
    /// along z (to the subject's right) that is +this for the right leg and
    /// −this for the left. Default 0: on the axis, as before the field was
    /// added, so existing configurations simulate as they did, bit for bit.
    #[serde(default)]
    pub sensor_lateral_m: [f64; 2],
    /// Sensor mounting, left and right.
    pub mounting: [MountingPreset; 2],
    /// Sensor errors (drawn independently per leg).
    pub errors: SensorErrors,
}

impl SimulationConfig {
    /// The bundled demo: 1.1 m/s on the level, 20 steady strides, 3 s of
    /// standing at both ends, lateral mounts 0.25 m above the ankle,
    /// realistic sensor errors, 100 Hz.
    pub fn example() -> Self {
        Self {
            errors: SensorErrors::realistic(),
            ..Self::ideal(1.1)
        }
    }

    /// An error-free symmetric walk at `speed_mps`: 100 Hz, level, 20
    /// steady strides, 3 s standing, lateral mounts 0.25 m above the ankle.
    pub fn ideal(speed_mps: f64) -> Self {
        Self {
            seed: 1,
            sample_rate_hz: 100.0,
            speed_mps,
            incline_pct: 0.0,
            steady_strides: 20,
            standing_s: 3.0,
            gait: GaitPattern::Symmetric,
            event_lags: EventLags::default(),
            variability: Variability::default(),
            midstance_offset_s: 0.0,
            stance_roll_m: 0.0,
            heel_rise: None,
            sensor_to_ankle_m: [0.25, 0.25],
            sensor_forward_m: [0.0, 0.0],
            sensor_lateral_m: [0.0, 0.0],
            mounting: [MountingPreset::Lateral, MountingPreset::Lateral],
            errors: SensorErrors::none(),
        }
    }

    fn leg_index(leg: Leg) -> usize {
        match leg {
            Leg::Left => 0,
            Leg::Right => 1,
        }
    }

    fn validate(&self) -> Result<()> {
        let check = |ok: bool, what: &str| {
            if ok {
                Ok(())
            } else {
                Err(Error::Option(format!("simulator: {what}")))
            }
        };
        let within = |x: f64, lo: f64, hi: f64| x.is_finite() && x >= lo && x <= hi;
        check(
            within(self.sample_rate_hz, 50.0, 500.0),
            "sample_rate_hz must be 50–500 Hz",
        )?;
        check(
            within(self.speed_mps, 0.3, 1.8),
            "speed_mps must be 0.3–1.8 m/s",
        )?;
        check(
            within(self.incline_pct, -10.0, 10.0),
            "incline_pct must be −10 … +10 % grade",
        )?;
        check(
            (1..=20_000).contains(&self.steady_strides),
            "steady_strides must be 1–20000",
        )?;
        check(
            within(self.standing_s, 0.0, 600.0),
            "standing_s must be 0–600 s",
        )?;
        let lags = self.event_lags;
        check(
            within(lags.heel_strike_s, -0.05, 0.05) && within(lags.toe_off_s, -0.05, 0.05),
            "event lags must be within ±0.05 s",
        )?;
        check(
            within(self.midstance_offset_s, -0.05, 0.05),
            "midstance_offset_s must be within ±0.05 s",
        )?;
        check(
            within(self.stance_roll_m, 0.0, 0.1),
            "stance_roll_m must be 0–0.1 m",
        )?;
        if let Some(rise) = self.heel_rise {
            check(
                within(rise.before_vertical_s, 0.0, 0.3)
                    && within(rise.ankle_rise_m, 0.0, 0.05)
                    && within(rise.midstance_omega_factor, 0.05, 1.0),
                "heel_rise needs before_vertical_s 0–0.3 s, ankle_rise_m 0–0.05 m and \
                 midstance_omega_factor 0.05–1",
            )?;
        }
        let v = self.variability;
        check(
            within(v.speed_cv, 0.0, 0.1) && within(v.stride_time_cv, 0.0, 0.1),
            "variability coefficients must be 0–0.1",
        )?;
        if let GaitPattern::Hemiparetic {
            paretic_stance_pct,
            non_paretic_stance_pct,
            paretic_omega_scale,
            ..
        } = self.gait
        {
            check(
                within(paretic_stance_pct, 45.0, 75.0)
                    && within(non_paretic_stance_pct, 45.0, 75.0),
                "hemiparetic stance percentages must be 45–75 %",
            )?;
            check(
                within(paretic_omega_scale, 0.3, 1.5),
                "paretic_omega_scale must be 0.3–1.5",
            )?;
        }
        check(
            self.sensor_to_ankle_m.iter().all(|&l| within(l, 0.05, 0.4)),
            "sensor_to_ankle_m must be 0.05–0.4 m (below the knee of a 0.43 m shank)",
        )?;
        check(
            self.sensor_forward_m.iter().all(|&d| within(d, 0.0, 0.1)),
            "sensor_forward_m must be 0–0.1 m (on the skin in front of the shank axis)",
        )?;
        check(
            self.sensor_lateral_m.iter().all(|&c| within(c, 0.0, 0.1)),
            "sensor_lateral_m must be 0–0.1 m (on the skin to the outer side of the shank axis)",
        )?;
        for preset in &self.mounting {
            if let MountingPreset::Arbitrary {
                roll_deg,
                pitch_deg,
                yaw_deg,
            } = *preset
            {
                check(
                    [roll_deg, pitch_deg, yaw_deg].iter().all(|a| a.is_finite()),
                    "arbitrary mounting angles must be finite",
                )?;
            }
        }
        let e = &self.errors;
        let non_negative = [
            e.acc_bias_mps2,
            e.gyr_bias_dps,
            e.acc_bias_walk_mps2_per_sqrt_s,
            e.gyr_bias_walk_dps_per_sqrt_s,
            e.acc_noise_mps2_per_sqrt_hz,
            e.gyr_noise_dps_per_sqrt_hz,
            e.out_of_plane.abduction_per_rad,
            e.out_of_plane.axial_rotation_s,
        ];
        check(
            non_negative.iter().all(|&x| within(x, 0.0, 1e3)),
            "sensor error magnitudes must be finite and ≥ 0",
        )?;
        check(
            within(e.misalignment_deg, 0.0, 180.0),
            "misalignment_deg must be 0–180°",
        )?;
        check(within(e.scale_error, 0.0, 0.5), "scale_error must be 0–0.5")?;
        check(
            within(e.out_of_plane.abduction_per_rad, 0.0, 0.5),
            "abduction_per_rad must be 0–0.5",
        )?;
        check(
            within(e.out_of_plane.axial_rotation_s, 0.0, 0.05),
            "axial_rotation_s must be 0–0.05 s",
        )?;
        check(
            [e.acc_range_mps2, e.gyr_range_dps]
                .iter()
                .flatten()
                .all(|&r| r.is_finite() && r > 0.0),
            "sensor ranges must be positive",
        )?;
        check(
            within(e.drop_fraction, 0.0, 0.05),
            "drop_fraction must be 0–0.05",
        )?;
        check(
            within(e.drop_mean_burst_samples, 1.0, 100.0),
            "drop_mean_burst_samples must be 1–100",
        )?;
        if let Some(problem) = e.drop_pattern.problem() {
            check(false, problem)?;
        }
        check(within(e.jitter_s, 0.0, 0.01), "jitter_s must be 0–0.01 s")?;
        Ok(())
    }
}

/// A simulated walk: one recording per leg on one shared (receiver) clock,
/// and its truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Left shank IMU: sensor axes, m/s² and deg/s, shared time stamps.
    pub left: ImuRecording,
    /// Right shank IMU, on the same receiver clock as `left`.
    pub right: ImuRecording,
    /// What an error-free estimator should report.
    pub truth: Truth,
    plan: WalkPlan,
}

impl Simulation {
    /// The recording of one leg.
    pub fn recording(&self, leg: Leg) -> &ImuRecording {
        match leg {
            Leg::Left => &self.left,
            Leg::Right => &self.right,
        }
    }

    /// Both legs' recordings, each named `name`, as
    /// [`crate::pipeline::analyze_recordings`] takes them.
    pub fn legs(&self, name: &str) -> Vec<(Leg, String, ImuRecording)> {
        Leg::BOTH
            .into_iter()
            .map(|leg| (leg, name.to_string(), self.recording(leg).clone()))
            .collect()
    }

    /// Exact sagittal signals of one leg (ω, a_t, a_n, no sensor errors or
    /// out-of-plane motion) on the nominal grid at `sample_rate_hz`, spanning
    /// the recording — for testing the estimation steps after alignment.
    pub fn sagittal_truth(&self, leg: Leg, sample_rate_hz: f64) -> Result<SagittalSignals> {
        if !(sample_rate_hz.is_finite() && (1.0..=100_000.0).contains(&sample_rate_hz)) {
            return Err(Error::Option(
                "sagittal_truth: sample rate must be 1–100000 Hz".into(),
            ));
        }
        let shank = Shank {
            plan: &self.plan.legs[SimulationConfig::leg_index(leg)],
            leg,
            sensor_to_ankle_m: self.truth.leg(leg).sensor_to_ankle_m,
            sensor_forward_m: self.truth.leg(leg).sensor_forward_m,
            sensor_lateral_m: self.truth.leg(leg).sensor_lateral_m,
            out_of_plane: OutOfPlane::default(),
        };
        let duration_s =
            self.plan.sample_count.saturating_sub(1) as f64 / self.truth.sample_rate_hz;
        let count = (duration_s * sample_rate_hz).floor() as usize + 1;
        let mut signals = SagittalSignals {
            t0_s: 0.0,
            sample_rate_hz,
            omega_rps: Vec::with_capacity(count),
            acc_t_mps2: Vec::with_capacity(count),
            acc_n_mps2: Vec::with_capacity(count),
            off_plane_rps: Vec::new(),
            acc_z_mps2: Vec::new(),
            gaps: Vec::new(),
        };
        for k in 0..count {
            let t = k as f64 / sample_rate_hz;
            let (force, rate) = shank.signals(t);
            signals.omega_rps.push(rate.z);
            signals.acc_t_mps2.push(force.x);
            signals.acc_n_mps2.push(force.y);
        }
        Ok(signals)
    }
}

/// Simulates a walk. Errors (never panics) on an out-of-range config.
pub fn simulate(config: &SimulationConfig) -> Result<Simulation> {
    config.validate()?;
    let fs = config.sample_rate_hz;
    let mut gait_rng = StdRng::seed_from_u64(config.seed);
    let plan = plan_walk(
        &GaitInputs {
            sample_rate_hz: fs,
            speed_mps: config.speed_mps,
            incline_pct: config.incline_pct,
            steady_strides: config.steady_strides,
            standing_s: config.standing_s,
            pattern: config.gait,
            lags: config.event_lags,
            variability: config.variability,
            midstance_offset_s: config.midstance_offset_s,
            stance_roll_m: config.stance_roll_m,
            heel_rise: config.heel_rise,
            knee_lift_m: gait::KNEE_LIFT_M,
            stance_fraction: None,
            omega_scale: 1.0,
        },
        &mut gait_rng,
    )?;

    // One receiver clock: both legs share the (jittered) sample instants.
    let max_jitter = 0.45 / fs;
    let times_s: Vec<f64> = (0..plan.sample_count)
        .map(|k| {
            let nominal = k as f64 / fs;
            if config.errors.jitter_s > 0.0 {
                let z: f64 = gait_rng.sample(StandardNormal);
                nominal + (config.errors.jitter_s * z).clamp(-max_jitter, max_jitter)
            } else {
                nominal
            }
        })
        .collect();

    let mut recordings = Vec::with_capacity(2);
    let mut leg_truths = Vec::with_capacity(2);
    for leg in Leg::BOTH {
        let i = SimulationConfig::leg_index(leg);
        // Separate streams per leg so the legs' errors and drops are independent.
        let mut rng = StdRng::seed_from_u64(config.seed ^ (0x5EED_0000_0000_0001 + i as u64));
        let sensor = DrawnSensor::draw(&config.errors, config.mounting[i], leg, &mut rng);
        let shank = Shank {
            plan: &plan.legs[i],
            leg,
            sensor_to_ankle_m: config.sensor_to_ankle_m[i],
            sensor_forward_m: config.sensor_forward_m[i],
            sensor_lateral_m: config.sensor_lateral_m[i],
            out_of_plane: config.errors.out_of_plane,
        };
        let (recording, dropped) =
            record_leg(&shank, &config.errors, &sensor, &times_s, fs, &mut rng);
        recordings.push(recording);
        leg_truths.push(LegTruth {
            sensor_to_ankle_m: config.sensor_to_ankle_m[i],
            sensor_forward_m: config.sensor_forward_m[i],
            sensor_lateral_m: config.sensor_lateral_m[i],
            mounting: std::array::from_fn(|r| std::array::from_fn(|c| sensor.mounting[(r, c)])),
            acc_bias_mps2: sensor.acc_bias.into(),
            gyr_bias_dps: sensor.gyr_bias.into(),
            acc_scale: sensor.acc_scale.into(),
            gyr_scale: sensor.gyr_scale.into(),
            dropped_samples: dropped,
            strides: shank.plan.strides.clone(),
        });
    }
    let (Some(right_truth), Some(left_truth)) = (leg_truths.pop(), leg_truths.pop()) else {
        return Err(Error::Option("internal: expected two legs".into()));
    };
    let (Some(right), Some(left)) = (recordings.pop(), recordings.pop()) else {
        return Err(Error::Option("internal: expected two legs".into()));
    };
    let trial = trial_truth(&left_truth, &right_truth, config);
    Ok(Simulation {
        left,
        right,
        truth: Truth {
            sample_rate_hz: fs,
            left: left_truth,
            right: right_truth,
            trial,
        },
        plan,
    })
}

fn trial_truth(left: &LegTruth, right: &LegTruth, config: &SimulationConfig) -> TrialTruth {
    let steady = |leg: &LegTruth| -> Vec<StrideTruth> { leg.steady_strides().cloned().collect() };
    let (left_steady, right_steady) = (steady(left), steady(right));
    let both = left_steady.iter().chain(&right_steady);
    let (length, duration) = both.fold((0.0, 0.0), |(l, d), s| {
        (l + s.stride_length_m, d + s.duration_s)
    });
    // Every leg has at least one steady stride (`steady_strides` ≥ 1 is
    // validated), so the mean exists.
    let mean_length = |strides: &[StrideTruth]| {
        let lengths: Vec<f64> = strides.iter().map(|s| s.stride_length_m).collect();
        crate::stats::mean(&lengths).unwrap_or(f64::NAN)
    };
    let (left_length, right_length) = (mean_length(&left_steady), mean_length(&right_steady));
    let paretic = config.gait.paretic();
    TrialTruth {
        speed_mps: length / duration,
        incline_pct: config.incline_pct,
        slr: match paretic {
            Some(Leg::Left) | None => left_length / right_length,
            Some(Leg::Right) => right_length / left_length,
        },
        paretic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GRAVITY_MPS2;
    use nalgebra::{Matrix3, Vector3};

    /// Sensor-axis samples of one leg brought back to the shank frame
    /// (t, n, z) with the truth mounting: (time, specific force, rate rad/s).
    fn shank_samples(sim: &Simulation, leg: Leg) -> Vec<(f64, Vector3<f64>, Vector3<f64>)> {
        let m = sim.truth.leg(leg).mounting;
        let mounting = Matrix3::from_fn(|r, c| m[r][c]);
        let rec = sim.recording(leg);
        rec.time_s
            .iter()
            .zip(&rec.acc_mps2)
            .zip(&rec.gyr_dps)
            .map(|((&t, a), g)| {
                let acc = mounting.transpose() * Vector3::from(*a);
                let gyr = mounting.transpose() * Vector3::from(*g).map(f64::to_radians);
                (t, acc, gyr)
            })
            .collect()
    }

    fn leg_plan(sim: &Simulation, leg: Leg) -> &gait::LegPlan {
        &sim.plan.legs[SimulationConfig::leg_index(leg)]
    }

    #[test]
    fn standing_reads_gravity_along_the_shank() {
        let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
        for leg in Leg::BOTH {
            let onset = sim.truth.leg(leg).strides[0].start_s;
            let last = sim.truth.leg(leg).strides.last().unwrap().end_s;
            let standing = shank_samples(&sim, leg)
                .into_iter()
                .filter(|s| s.0 < onset || s.0 > last);
            let mut count = 0;
            for (t, acc, gyr) in standing {
                assert!(
                    acc.x.abs() < 1e-12 && (acc.y - GRAVITY_MPS2).abs() < 1e-12,
                    "{leg} t={t}: {acc:?}"
                );
                assert!(acc.z.abs() < 1e-12 && gyr.norm() < 1e-12, "{leg} t={t}");
                count += 1;
            }
            assert!(count >= 590, "{leg}: {count} standing samples");
        }
    }

    #[test]
    fn strides_open_at_shank_vertical_on_a_sample_at_the_stance_maximum() {
        let config = SimulationConfig::ideal(1.1);
        let sim = simulate(&config).unwrap();
        for leg in Leg::BOTH {
            let plan = leg_plan(&sim, leg);
            let strides = &sim.truth.leg(leg).strides;
            assert_eq!(strides.len(), config.steady_strides + 2);
            assert!(!strides[0].steady && !strides.last().unwrap().steady);
            for s in strides {
                for b in [s.start_s, s.end_s] {
                    assert!(plan.omega.state(b).theta.abs() < 1e-12, "{leg} θ({b})");
                    assert!(
                        sim.left.time_s.contains(&b),
                        "{leg}: {b} not a sample instant"
                    );
                }
            }
            // Mid-stance boundaries (all but the standing start and end):
            // ω there is the maximum over the stance around it.
            for pair in strides.windows(2) {
                let b = pair[1].start_s;
                let w = plan.omega.state(b);
                assert_eq!(w.omega_dot, 0.0);
                let mut t = pair[0].heel_strike_s;
                while t < pair[1].toe_off_s {
                    assert!(
                        plan.omega.state(t).omega <= w.omega + 1e-12,
                        "{leg}: ω({t}) above ω({b})"
                    );
                    t += 0.001;
                }
                assert!(w.omega < 0.0);
                // Inverted pendulum: the ankle is still there.
                let ankle = plan.ankle.state(b, &w);
                assert_eq!((ankle.velocity, ankle.acceleration), ([0.0; 2], [0.0; 2]));
            }
        }
    }

    /// Integrates the noise-free signals per stride as the thesis does
    /// (Eq. 5.1, 5.8 with the inverted-pendulum initial velocity) and returns
    /// (speed, incline %, end-velocity error m/s) per steady stride.
    fn integrate_strides(sim: &Simulation, leg: Leg) -> Vec<(StrideTruth, f64, f64, f64)> {
        integrate_samples(sim, leg, &shank_samples(sim, leg))
    }

    /// The exact sagittal signals at `rate_hz` as shank-frame samples.
    fn sagittal_samples(
        sim: &Simulation,
        leg: Leg,
        rate_hz: f64,
    ) -> Vec<(f64, Vector3<f64>, Vector3<f64>)> {
        let s = sim.sagittal_truth(leg, rate_hz).unwrap();
        (0..s.len())
            .map(|k| {
                let acc = Vector3::new(s.acc_t_mps2[k], s.acc_n_mps2[k], 0.0);
                (s.time_at(k), acc, Vector3::new(0.0, 0.0, s.omega_rps[k]))
            })
            .collect()
    }

    fn integrate_samples(
        sim: &Simulation,
        leg: Leg,
        samples: &[(f64, Vector3<f64>, Vector3<f64>)],
    ) -> Vec<(StrideTruth, f64, f64, f64)> {
        let l = sim.truth.leg(leg).sensor_to_ankle_m;
        let mut out = Vec::new();
        for stride in sim.truth.leg(leg).steady_strides() {
            let run: Vec<_> = samples
                .iter()
                .filter(|s| s.0 >= stride.start_s - 1e-9 && s.0 <= stride.end_s + 1e-9)
                .collect();
            let (mut theta, mut v, mut p) = (0.0, [-l * run[0].2.z, 0.0], [0.0, 0.0]);
            let world = |theta: f64, a: &Vector3<f64>| {
                let (s, c) = theta.sin_cos();
                [c * a.x - s * a.y, s * a.x + c * a.y - GRAVITY_MPS2]
            };
            for w in run.windows(2) {
                let dt = w[1].0 - w[0].0;
                let next_theta = theta + 0.5 * dt * (w[0].2.z + w[1].2.z);
                let (a0, a1) = (world(theta, &w[0].1), world(next_theta, &w[1].1));
                let next_v = [
                    v[0] + 0.5 * dt * (a0[0] + a1[0]),
                    v[1] + 0.5 * dt * (a0[1] + a1[1]),
                ];
                p = [
                    p[0] + 0.5 * dt * (v[0] + next_v[0]),
                    p[1] + 0.5 * dt * (v[1] + next_v[1]),
                ];
                (theta, v) = (next_theta, next_v);
            }
            let omega_end = run[run.len() - 1].2.z;
            let end_error = ((v[0] + l * omega_end).powi(2) + v[1].powi(2)).sqrt();
            let mean = [p[0] / stride.duration_s, p[1] / stride.duration_s];
            out.push((
                stride.clone(),
                mean[0].hypot(mean[1]),
                100.0 * mean[1] / mean[0],
                end_error,
            ));
        }
        out
    }

    #[test]
    fn integrating_the_ideal_signals_recovers_speed_and_incline() {
        for (speed, incline) in [(0.4, 8.0), (1.2, -5.0), (1.7, 0.0)] {
            let config = SimulationConfig {
                sample_rate_hz: 500.0,
                incline_pct: incline,
                steady_strides: 4,
                standing_s: 1.0,
                ..SimulationConfig::ideal(speed)
            };
            let sim = simulate(&config).unwrap();
            for leg in Leg::BOTH {
                for (truth, speed, incline, end_error) in integrate_strides(&sim, leg) {
                    let rel = (speed - truth.speed_mps).abs() / truth.speed_mps;
                    assert!(rel < 1e-3, "{leg} {truth:?}: speed {speed} ({rel:e})");
                    assert!(
                        (incline - truth.incline_pct).abs() < 0.05,
                        "{leg}: incline {incline}"
                    );
                    assert!(
                        end_error < 1e-3,
                        "{leg}: end velocity off by {end_error} m/s"
                    );
                    assert!(
                        (truth.stride_length_m - truth.speed_mps * truth.duration_s).abs() < 1e-12
                    );
                }
            }
        }
    }

    /// Time of the extreme of ω over [from, to], scanned at 0.1 ms.
    fn extreme(plan: &gait::LegPlan, from: f64, to: f64, max: bool) -> (f64, f64) {
        let mut best = (from, plan.omega.state(from).omega);
        let mut t = from;
        while t <= to {
            let w = plan.omega.state(t).omega;
            if (max && w > best.1) || (!max && w < best.1) {
                best = (t, w);
            }
            t += 1e-4;
        }
        best
    }

    #[test]
    fn omega_has_the_thesis_shape_with_events_lagging_the_minima() {
        let lags = EventLags {
            heel_strike_s: 0.015,
            toe_off_s: 0.010,
        };
        let sim = simulate(&SimulationConfig {
            event_lags: lags,
            ..SimulationConfig::ideal(1.1)
        })
        .unwrap();
        for leg in Leg::BOTH {
            let plan = leg_plan(&sim, leg);
            for s in sim.truth.leg(leg).steady_strides() {
                let (peak_t, peak) = extreme(plan, s.toe_off_s, s.heel_strike_s, true);
                assert!((4.0..7.0).contains(&peak), "{leg}: swing peak {peak} rad/s");
                let (to_min_t, to_min) = extreme(plan, s.start_s, peak_t, false);
                let (hs_min_t, hs_min) = extreme(plan, peak_t, s.end_s, false);
                assert!(
                    to_min < -1.0 && hs_min < -1.0,
                    "{leg}: minima {to_min}, {hs_min}"
                );
                assert!(
                    (s.toe_off_s - to_min_t - lags.toe_off_s).abs() < 2e-4,
                    "{leg}: TO lag"
                );
                assert!(
                    (s.heel_strike_s - hs_min_t - lags.heel_strike_s).abs() < 2e-4,
                    "{leg}: HS lag"
                );
                // Negative through stance, with the stance maximum −0.5…−1.5.
                let (_, stance_max) = extreme(plan, s.start_s, s.toe_off_s, true);
                assert!(
                    (-1.5..-0.5).contains(&stance_max),
                    "{leg}: stance max {stance_max}"
                );
            }
        }
    }

    #[test]
    fn hemiparetic_gait_has_the_configured_stance_and_equal_stride_lengths() {
        let sim = simulate(&SimulationConfig {
            gait: GaitPattern::hemiparetic(Leg::Right),
            ..SimulationConfig::ideal(0.8)
        })
        .unwrap();
        let steady = |leg| {
            sim.truth
                .leg(leg)
                .steady_strides()
                .cloned()
                .collect::<Vec<_>>()
        };
        for (leg, stance_pct) in [(Leg::Right, 53.28), (Leg::Left, 59.46)] {
            for s in steady(leg) {
                assert!(
                    (s.stance_pct - stance_pct).abs() < 1e-9,
                    "{leg}: {}",
                    s.stance_pct
                );
                assert!((s.stance_pct + s.swing_pct - 100.0).abs() < 1e-9);
                assert!((s.ssr - s.stance_s / s.swing_s).abs() < 1e-12);
            }
        }
        let peak = |leg| {
            let s = &steady(leg)[3];
            extreme(leg_plan(&sim, leg), s.toe_off_s, s.heel_strike_s, true).1
        };
        assert!(peak(Leg::Right) < 0.8 * peak(Leg::Left));
        assert_eq!(sim.truth.trial.paretic, Some(Leg::Right));
        assert!(
            (sim.truth.trial.slr - 1.0).abs() < 1e-9,
            "SLR {}",
            sim.truth.trial.slr
        );
        assert!((steady(Leg::Left)[0].duration_s - steady(Leg::Right)[0].duration_s).abs() < 1e-9);
    }

    #[test]
    fn without_standing_the_recording_is_mid_walk() {
        let sim = simulate(&SimulationConfig {
            standing_s: 0.0,
            steady_strides: 6,
            ..SimulationConfig::ideal(1.3)
        })
        .unwrap();
        for leg in Leg::BOTH {
            let strides = &sim.truth.leg(leg).strides;
            assert_eq!(strides.len(), 6);
            assert!(strides.iter().all(|s| s.steady));
            let rec = sim.recording(leg);
            assert_eq!(rec.time_s[0], 0.0);
            assert!(
                rec.gyr_dps[0].iter().any(|g| g.abs() > 10.0),
                "{leg} starts still"
            );
            assert!(strides[0].start_s > 0.0 && strides[5].end_s <= *rec.time_s.last().unwrap());
        }
        // The right leg runs about half a stride behind the left.
        let (l, r) = (&sim.truth.left.strides[0], &sim.truth.right.strides[0]);
        assert!(((r.start_s - l.start_s) / l.duration_s - 0.5).abs() < 0.02);
    }

    #[test]
    fn mid_walk_recordings_hold_every_stride_despite_variability() {
        // Found by the property test below: a random first stride used to
        // push the first complete left stride out of the window.
        let sim = simulate(&SimulationConfig {
            seed: 990,
            sample_rate_hz: 50.0,
            standing_s: 0.0,
            steady_strides: 3,
            variability: Variability {
                speed_cv: 0.094,
                stride_time_cv: 0.094,
            },
            ..SimulationConfig::ideal(0.3)
        })
        .unwrap();
        for leg in Leg::BOTH {
            assert_eq!(sim.truth.leg(leg).strides.len(), 3, "{leg}");
        }
    }

    #[test]
    fn offset_and_variability_keep_theta_zero_at_the_boundaries() {
        let config = SimulationConfig {
            midstance_offset_s: 0.03,
            variability: Variability {
                speed_cv: 0.05,
                stride_time_cv: 0.04,
            },
            steady_strides: 40,
            ..SimulationConfig::ideal(1.0)
        };
        let sim = simulate(&config).unwrap();
        for leg in Leg::BOTH {
            let plan = leg_plan(&sim, leg);
            let strides: Vec<_> = sim.truth.leg(leg).steady_strides().collect();
            for s in &strides {
                assert!(plan.omega.state(s.start_s).theta.abs() < 1e-12);
                assert!(plan.omega.state(s.end_s).theta.abs() < 1e-12);
                // The ω stance maximum sits the offset before θ = 0.
                let (max_t, _) = extreme(plan, s.start_s - 0.1, s.start_s + 0.1, true);
                assert!(
                    (s.start_s - max_t - 0.03).abs() < 2e-4,
                    "{leg}: {}",
                    s.start_s - max_t
                );
            }
            let speeds: Vec<f64> = strides.iter().map(|s| s.speed_mps).collect();
            let mean = crate::stats::mean(&speeds).unwrap();
            let sd = crate::stats::sample_sd(&speeds).unwrap();
            assert!(
                (0.02..0.08).contains(&(sd / mean)),
                "{leg}: speed CV {}",
                sd / mean
            );
        }
        // Integration still closes: the offset only moves the ω maximum.
        let fine = simulate(&SimulationConfig {
            sample_rate_hz: 500.0,
            steady_strides: 5,
            ..config
        })
        .unwrap();
        for (truth, speed, _, end_error) in integrate_strides(&fine, Leg::Left) {
            assert!((speed - truth.speed_mps).abs() / truth.speed_mps < 1e-3);
            assert!(end_error < 1e-3);
        }
    }

    #[test]
    fn the_exact_signals_at_1_khz_integrate_to_the_truth() {
        let sim = simulate(&SimulationConfig {
            incline_pct: 10.0,
            steady_strides: 3,
            standing_s: 1.0,
            ..SimulationConfig::ideal(1.8)
        })
        .unwrap();
        for leg in Leg::BOTH {
            for (truth, speed, incline, end_error) in
                integrate_samples(&sim, leg, &sagittal_samples(&sim, leg, 1000.0))
            {
                let rel = (speed - truth.speed_mps).abs() / truth.speed_mps;
                assert!(rel < 1e-4, "{leg}: speed off by {rel:e}");
                assert!(
                    (incline - truth.incline_pct).abs() < 0.01,
                    "{leg}: incline {incline}"
                );
                assert!(
                    end_error < 1e-4,
                    "{leg}: end velocity off by {end_error} m/s"
                );
            }
        }
    }

    #[test]
    fn bias_drift_is_a_random_walk_of_the_configured_size() {
        let sim = simulate(&only(SensorErrors {
            gyr_bias_walk_dps_per_sqrt_s: 0.1,
            ..SensorErrors::none()
        }))
        .unwrap();
        // While standing the signal is constant, so sample-to-sample changes
        // are the walk's increments: SD 0.1 · √(0.01 s) = 0.01 deg/s.
        let rec = &sim.left;
        let steps: Vec<f64> = rec
            .gyr_dps
            .windows(2)
            .zip(&rec.time_s)
            .filter(|(_, t)| **t < 2.9)
            .flat_map(|(w, _)| (0..3).map(move |a| w[1][a] - w[0][a]))
            .collect();
        let sd = crate::stats::rms(&steps).unwrap();
        assert!((sd - 0.01).abs() < 0.001, "increment SD {sd}");
    }

    #[test]
    fn lateral_mounts_mirror_the_gyro_between_legs() {
        let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
        let peak = |rec: &ImuRecording| {
            rec.gyr_dps
                .iter()
                .map(|g| g[2])
                .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a })
        };
        assert!(
            peak(&sim.right) > 250.0,
            "right z peak {}",
            peak(&sim.right)
        );
        assert!(peak(&sim.left) < -250.0, "left z peak {}", peak(&sim.left));
        // Sensor x is along the shank: +g standing on both legs.
        assert!((sim.left.acc_mps2[0][0] - GRAVITY_MPS2).abs() < 1e-12);
        assert!((sim.right.acc_mps2[0][0] - GRAVITY_MPS2).abs() < 1e-12);
    }

    fn only(errors: SensorErrors) -> SimulationConfig {
        SimulationConfig {
            errors,
            ..SimulationConfig::ideal(1.1)
        }
    }

    #[test]
    fn bias_and_scale_are_applied_as_drawn() {
        let sim = simulate(&only(SensorErrors {
            acc_bias_mps2: 0.1,
            gyr_bias_dps: 1.0,
            scale_error: 0.02,
            misalignment_deg: 5.0,
            ..SensorErrors::none()
        }))
        .unwrap();
        for leg in Leg::BOTH {
            let truth = sim.truth.leg(leg);
            let m = Matrix3::from_fn(|r, c| truth.mounting[r][c]);
            assert!((m * m.transpose() - Matrix3::identity()).norm() < 1e-12);
            let nominal = MountingPreset::Lateral.matrix(leg);
            let angle = ((nominal.transpose() * m).trace() - 1.0) / 2.0;
            assert!(
                (angle.acos().to_degrees() - 5.0).abs() < 1e-6,
                "{leg}: misalignment"
            );
            let gravity = m * Vector3::new(0.0, GRAVITY_MPS2, 0.0);
            let rec = sim.recording(leg);
            for axis in 0..3 {
                let expected = gravity[axis] * truth.acc_scale[axis] + truth.acc_bias_mps2[axis];
                assert!((rec.acc_mps2[0][axis] - expected).abs() < 1e-12);
                assert!((rec.gyr_dps[0][axis] - truth.gyr_bias_dps[axis]).abs() < 1e-12);
                assert!(
                    truth.acc_bias_mps2[axis].abs() <= 0.1 && truth.gyr_bias_dps[axis].abs() <= 1.0
                );
                assert!((truth.acc_scale[axis] - 1.0).abs() <= 0.02);
            }
            assert!(truth.gyr_bias_dps.iter().any(|b| b.abs() > 0.05));
        }
    }

    #[test]
    fn realistic_errors_measure_as_configured() {
        let errors = SensorErrors {
            drop_fraction: 0.03,
            ..SensorErrors::realistic()
        };
        let sim = simulate(&SimulationConfig {
            steady_strides: 400,
            ..only(errors)
        })
        .unwrap();
        let nominal = sim.truth.right.strides.last().unwrap().end_s + 3.0;
        let instants = (nominal * 100.0).round() as usize + 1;
        for leg in Leg::BOTH {
            let truth = sim.truth.leg(leg);
            let rec = sim.recording(leg);
            // Drops: as configured, and counted in the truth.
            assert_eq!(rec.len() + truth.dropped_samples, instants);
            let fraction = truth.dropped_samples as f64 / instants as f64;
            assert!(
                (fraction - 0.03).abs() < 0.004,
                "{leg}: drop fraction {fraction}"
            );
            // Jitter: SD of the offset from the nominal instant.
            let offsets: Vec<f64> = rec
                .time_s
                .iter()
                .map(|t| t - (t * 100.0).round() / 100.0)
                .collect();
            let sd = crate::stats::rms(&offsets).unwrap();
            assert!((sd - 0.001).abs() < 0.00005, "{leg}: jitter SD {sd}");
            assert!(rec.time_s.windows(2).all(|w| w[1] > w[0]));
            // Gyro bias from the first 3 s of standing (noise and drift are small).
            let standing: Vec<&[f64; 3]> = rec
                .time_s
                .iter()
                .zip(&rec.gyr_dps)
                .filter(|(t, _)| **t < 2.9)
                .map(|(_, g)| g)
                .collect();
            for axis in 0..3 {
                let axis_values: Vec<f64> = standing.iter().map(|g| g[axis]).collect();
                let mean = crate::stats::mean(&axis_values).unwrap();
                assert!(
                    (mean - truth.gyr_bias_dps[axis]).abs() < 0.05,
                    "{leg}: gyro bias {mean} vs {}",
                    truth.gyr_bias_dps[axis]
                );
            }
        }
        // One receiver clock: where both legs have instant k, its time stamp
        // is the same; the legs drop independently.
        let index = |t: &f64| (t * 100.0).round() as i64;
        let left: std::collections::BTreeMap<i64, f64> =
            sim.left.time_s.iter().map(|t| (index(t), *t)).collect();
        let shared = sim
            .right
            .time_s
            .iter()
            .filter(|t| left.get(&index(t)).is_some_and(|l| l == *t))
            .count();
        let in_left = sim
            .right
            .time_s
            .iter()
            .filter(|t| left.contains_key(&index(t)))
            .count();
        assert_eq!(shared, in_left);
        let (left_drops, right_drops) = (instants - sim.left.len(), instants - sim.right.len());
        let both_dropped = instants - (sim.left.len() + sim.right.len() - shared);
        // Independent 3 % drops coincide on about 0.1 % of the instants.
        assert!(
            both_dropped < left_drops.min(right_drops) / 5,
            "{both_dropped} dropped by both"
        );
    }

    #[test]
    fn saturation_clips_at_the_range() {
        let sim = simulate(&only(SensorErrors {
            gyr_range_dps: Some(200.0),
            acc_range_mps2: Some(12.0),
            ..SensorErrors::none()
        }))
        .unwrap();
        let gyr_max = sim
            .right
            .gyr_dps
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        let acc_max = sim
            .right
            .acc_mps2
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        assert_eq!((gyr_max, acc_max), (200.0, 12.0));
    }

    #[test]
    fn the_same_seed_gives_the_same_walk() {
        let config = SimulationConfig::example();
        let (a, b) = (simulate(&config).unwrap(), simulate(&config).unwrap());
        assert_eq!(a, b);
        let c = simulate(&SimulationConfig { seed: 2, ..config }).unwrap();
        assert_ne!(a.left.acc_mps2, c.left.acc_mps2);
        assert_ne!(a.truth.left.acc_bias_mps2, a.truth.right.acc_bias_mps2);
    }

    #[test]
    fn truth_round_trips_through_json() {
        let sim = simulate(&SimulationConfig::example()).unwrap();
        let json = serde_json::to_string(&sim.truth).unwrap();
        assert!(json.contains("\"stance_pct\"") && json.contains("\"mounting\""));
        let back: Truth = serde_json::from_str(&json).unwrap();
        assert_eq!(back.left.strides.len(), sim.truth.left.strides.len());
        assert_eq!(back.trial, sim.truth.trial);
    }

    #[test]
    fn out_of_range_configs_are_errors() {
        let ideal = SimulationConfig::ideal(1.1);
        let bad = [
            SimulationConfig {
                sample_rate_hz: 20.0,
                ..ideal.clone()
            },
            SimulationConfig {
                sample_rate_hz: f64::NAN,
                ..ideal.clone()
            },
            SimulationConfig {
                speed_mps: 2.5,
                ..ideal.clone()
            },
            SimulationConfig {
                incline_pct: 12.0,
                ..ideal.clone()
            },
            SimulationConfig {
                steady_strides: 0,
                ..ideal.clone()
            },
            SimulationConfig {
                standing_s: -1.0,
                ..ideal.clone()
            },
            SimulationConfig {
                sensor_to_ankle_m: [0.25, 0.0],
                ..ideal.clone()
            },
            SimulationConfig {
                sensor_forward_m: [-0.01, 0.0],
                ..ideal.clone()
            },
            SimulationConfig {
                sensor_lateral_m: [0.0, 0.11],
                ..ideal.clone()
            },
            SimulationConfig {
                midstance_offset_s: 0.2,
                ..ideal.clone()
            },
            SimulationConfig {
                gait: GaitPattern::Hemiparetic {
                    paretic: Leg::Left,
                    paretic_stance_pct: 20.0,
                    non_paretic_stance_pct: 60.0,
                    paretic_omega_scale: 0.8,
                },
                ..ideal.clone()
            },
            SimulationConfig {
                errors: SensorErrors {
                    drop_fraction: 0.2,
                    ..SensorErrors::none()
                },
                ..ideal.clone()
            },
            SimulationConfig {
                errors: SensorErrors {
                    drop_pattern: DropPattern::SinglesAndBursts {
                        burst_share: 0.2,
                        burst_min_samples: 0,
                        burst_max_samples: 5,
                    },
                    ..SensorErrors::none()
                },
                ..ideal.clone()
            },
            SimulationConfig {
                errors: SensorErrors {
                    gyr_range_dps: Some(0.0),
                    ..SensorErrors::none()
                },
                ..ideal.clone()
            },
            SimulationConfig {
                errors: SensorErrors {
                    acc_noise_mps2_per_sqrt_hz: -1.0,
                    ..SensorErrors::none()
                },
                ..ideal.clone()
            },
        ];
        for config in bad {
            assert!(
                matches!(simulate(&config), Err(Error::Option(_))),
                "{config:?}"
            );
        }
        let too_long = SimulationConfig {
            sample_rate_hz: 500.0,
            steady_strides: 20_000,
            ..ideal
        };
        let message = simulate(&too_long).unwrap_err().to_string();
        assert!(message.contains("fewer strides"), "{message}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Any config inside the documented ranges either simulates with θ = 0
        /// at every boundary or is refused with a message; nothing panics.
        #[test]
        fn configs_in_range_simulate_or_are_refused(
            seed in 0u64..1000,
            rate in 50.0f64..500.0,
            speed in 0.3f64..1.8,
            incline in -10.0f64..10.0,
            standing in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0f64..2.0],
            offset in -0.05f64..0.05,
            lag_hs in -0.05f64..0.05,
            lag_to in -0.05f64..0.05,
            hemiparetic in proptest::bool::ANY,
            cv in 0.0f64..0.1,
        ) {
            let config = SimulationConfig {
                seed,
                sample_rate_hz: rate,
                incline_pct: incline,
                steady_strides: 3,
                standing_s: standing,
                gait: if hemiparetic { GaitPattern::hemiparetic(Leg::Left) } else { GaitPattern::Symmetric },
                event_lags: EventLags { heel_strike_s: lag_hs, toe_off_s: lag_to },
                variability: Variability { speed_cv: cv, stride_time_cv: cv },
                midstance_offset_s: offset,
                errors: SensorErrors::realistic(),
                ..SimulationConfig::ideal(speed)
            };
            match simulate(&config) {
                Ok(sim) => {
                    for leg in Leg::BOTH {
                        let plan = leg_plan(&sim, leg);
                        let strides = &sim.truth.leg(leg).strides;
                        proptest::prop_assert!(strides.len() >= 3);
                        for s in strides {
                            proptest::prop_assert!(plan.omega.state(s.start_s).theta.abs() < 1e-9);
                            proptest::prop_assert!(s.toe_off_s > s.start_s && s.heel_strike_s < s.end_s);
                        }
                        let rec = sim.recording(leg);
                        let finite = rec.acc_mps2.iter().chain(&rec.gyr_dps).flatten().all(|x| x.is_finite());
                        proptest::prop_assert!(finite);
                    }
                }
                Err(e) => proptest::prop_assert!(matches!(e, Error::Option(_)), "{e}"),
            }
        }
    }

    #[test]
    fn sagittal_truth_matches_the_ideal_recording() {
        let sim = simulate(&SimulationConfig::ideal(1.1)).unwrap();
        let signals = sim.sagittal_truth(Leg::Left, 100.0).unwrap();
        let samples = shank_samples(&sim, Leg::Left);
        assert_eq!(signals.len(), samples.len());
        for (k, (_, acc, gyr)) in samples.iter().enumerate() {
            assert!((signals.omega_rps[k] - gyr.z).abs() < 1e-9);
            assert!(
                (signals.acc_t_mps2[k] - acc.x).abs() < 1e-9
                    && (signals.acc_n_mps2[k] - acc.y).abs() < 1e-9
            );
        }
        assert!(sim.sagittal_truth(Leg::Left, 0.0).is_err());
    }
}
