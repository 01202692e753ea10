//! Simulated free-living recordings — hours to a week of two-leg wear,
//! mostly rest with walking bouts — with truth for every stride, to test
//! bout finding, the rejection of non-walking movement and the real-world
//! outcomes of conventions §4.1 (SV95C, walking time, …).
//!
//! A recording is planned as a list of episodes ([`schedule`]): nights of
//! lying with posture shifts, or the sensors off on a table (non-wear:
//! only bias and noise); waking hours of sitting and standing between
//! walking bouts of a few strides to many minutes (varied speeds, ramps,
//! stairs, deliberate turns, gentle curves), shuffling, cycling, seated leg
//! swinging and, if asked, running. Every activity is exact shank
//! kinematics in 3-D ([`pose`]: the shank's orientation and the ankle's
//! motion as smooth functions of time, the specific force and angular rate
//! derived analytically), and every episode begins with a smooth posture
//! change from where the last one ended. Walking is the sagittal model of
//! [`crate::simulator`] laid along a turning path ([`bout`], [`path`]);
//! cycling and leg swinging are in [`activities`].
//!
//! Samples come out chunk by chunk ([`FreeLivingSimulation::chunks`]) in
//! bounded memory: the plan (episodes and stride truth) is small and a
//! bout's kinematics are laid out only while its samples are generated.
//!
//! The defaults describe "a day of mostly sitting, standing and other
//! movement" from the free-living literature:
//! - walking bouts are short and heavy-tailed: steps per bout log-normal
//!   with median 15 and log-SD 1.45, which gives 40 % of bouts under 12
//!   steps and 75 % under 40, as Orendurff et al. (2008, J Rehabil Res Dev
//!   45:1077, two weeks of StepWatch data of adults) found, and a few bouts
//!   of several minutes;
//! - an hour of walking a day (Urbanek et al. 2018, Physiol Meas 39:105009:
//!   10–140 min of sustained walking a day in 50–340 bouts among older
//!   adults), which at the bout sizes above is ≈ 150 bouts;
//! - pauses between activities log-normal with log-SD 2.4, so that with
//!   ≈ 150 bouts in 16 waking hours half the pauses are under ≈ 20 s
//!   (Orendurff et al. 2008: half of all rests lasted 20 s or less) and a
//!   few last hours;
//! - usual walking speed 1.2 m/s, between the usual indoor pace and the
//!   1.31 m/s outdoor usual pace of the meta-analysis of Murtagh et al.
//!   (2021, Sports Med 51:125), varying between bouts by 0.12 m/s and
//!   stride to stride by 3 %;
//! - three quarters of the rest spent sitting, nights lying 23:00–07:00.
//!
//! ```
//! use shankgait::simulator::{plan_free_living, FreeLivingConfig};
//! let config = FreeLivingConfig::hours(1.0);
//! let sim = plan_free_living(&config).unwrap();
//! let truth = sim.truth();
//! assert!(truth.left.real_world.all.bout_count > 0);
//! let mut samples = 0;
//! for chunk in sim.chunks(60.0).unwrap().take(2) {
//!     samples += chunk.unwrap().instants;
//! }
//! assert_eq!(samples, 2 * 6000);
//! ```

mod activities;
mod bout;
mod calendar;
mod path;
mod pose;
mod schedule;
mod stream;
mod truth;

pub use calendar::parse_clock_time;
pub use stream::{FreeLivingChunk, FreeLivingChunks};
pub use truth::{
    EpisodeTruth, FreeLivingLegTruth, FreeLivingStride, FreeLivingTruth, BOUT_LENGTH_EDGES_S,
    MAX_PAUSE_S, MIN_BOUT_STRIDES,
};

use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::sensor::{DrawnSensor, SensorStream};
use super::{EventLags, GaitPattern, MountingPreset, SensorErrors, SimulationConfig, Variability};
use crate::error::{Error, Result};
use crate::recording::Leg;
use bout::GaitStyle;
use schedule::Episode;

/// What a stretch of the recording is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activity {
    /// Seated, feet on the floor, shifting posture now and then.
    Sitting,
    /// Standing still, shanks vertical.
    Standing,
    /// In bed, shanks about horizontal.
    Lying,
    /// The sensors taken off and lying still.
    NonWear,
    /// A walking bout (level, ramps, stairs, turns); its steady strides
    /// count in the outcomes.
    Walking,
    /// Tiny steps (0.05–0.14 m strides, too short to be walking) with
    /// little shank swing.
    Shuffling,
    /// Jogging: strides with a flight phase; never counted as walking.
    Running,
    /// Pedalling a bike.
    Cycling,
    /// Seated, the lower legs swinging from the knees.
    LegSwinging,
}

/// A person's walking speeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WalkingSpeeds {
    /// Mean bout speed, 0.4–1.6 m/s.
    pub usual_mps: f64,
    /// SD of the bout speed between bouts, 0–0.3 m/s (bout speeds are kept
    /// within 0.4–1.7 m/s).
    pub between_bout_sd_mps: f64,
    /// Stride-to-stride coefficient of variation of speed within a bout,
    /// 0–0.1.
    pub within_bout_cv: f64,
    /// Stride-to-stride coefficient of variation of stride time, 0–0.1.
    pub stride_time_cv: f64,
    /// Running (jogging) speed, 2–3.5 m/s.
    pub running_mps: f64,
}

impl Default for WalkingSpeeds {
    fn default() -> Self {
        Self {
            usual_mps: 1.2,
            between_bout_sd_mps: 0.12,
            within_bout_cv: 0.03,
            stride_time_cv: 0.02,
            running_mps: 2.8,
        }
    }
}

/// How nights are spent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "mode")]
pub enum Night {
    /// In bed with the sensors on, turning over now and then.
    Lying {
        /// Mean time between posture shifts, 60–14 400 s (exponential).
        posture_shift_interval_s: f64,
    },
    /// The sensors taken off and left on a table (non-wear).
    SensorRemoved,
}

/// The activities of a day and how much of each. Daily amounts are for a
/// full waking day and scale with the part of it a recording covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActivityMix {
    /// Getting up, hour of the day on the recording's clock, 0–24.
    pub wake_hour: f64,
    /// Going to bed, hour of the day, later than `wake_hour` by 4–22 h.
    pub bed_hour: f64,
    /// How nights (bed to wake) are spent.
    pub night: Night,
    /// Walking time a day (steady walking strides), 0–300 min.
    pub walking_min_per_day: f64,
    /// Median steps per walking bout, 4–400.
    pub bout_steps_median: f64,
    /// Log-SD of the steps per bout (log-normal), 0–2.5.
    pub bout_steps_log_sd: f64,
    /// Longest walking bout, 1–120 min.
    pub max_bout_min: f64,
    /// Log-SD of the pauses between activities (log-normal weights that
    /// share out the waking time left), 0–3.
    pub rest_log_sd: f64,
    /// Share of the pauses spent sitting (the rest standing), 0–1.
    pub sitting_share: f64,
    /// Mean time between posture shifts while sitting, 60–7200 s.
    pub sitting_shift_interval_s: f64,
    /// Deliberate turns (45–180° over 1–3 strides) per 100 walking
    /// strides, 0–30.
    pub turns_per_100_strides: f64,
    /// Share of walking strides on gentle curves, 0–0.5.
    pub curve_share: f64,
    /// Share of walking strides on ramps (±2–8 % grade), 0–0.5.
    pub slope_share: f64,
    /// Flights of stairs (12–16 steps, up and down in turn) a day, 0–50.
    pub stair_flights_per_day: f64,
    /// Shuffling episodes (3–10 tiny strides) a day, 0–200.
    pub shuffling_episodes_per_day: f64,
    /// Cycling episodes a day, 0–5.
    pub cycling_episodes_per_day: f64,
    /// Mean length of a cycling episode, 1–120 min (each 0.5–1.5 × this).
    pub cycling_episode_min: f64,
    /// Seated leg-swinging episodes (15–60 s) a day, 0–50.
    pub leg_swing_episodes_per_day: f64,
    /// Running episodes a day, 0–5.
    pub running_episodes_per_day: f64,
    /// Mean length of a running episode, 1–60 min (each 0.5–1.5 × this).
    pub running_episode_min: f64,
}

impl Default for ActivityMix {
    /// A day of mostly sitting, standing and other movement (module
    /// documentation: where the numbers come from).
    fn default() -> Self {
        Self {
            wake_hour: 7.0,
            bed_hour: 23.0,
            night: Night::Lying {
                posture_shift_interval_s: 1800.0,
            },
            walking_min_per_day: 60.0,
            bout_steps_median: 15.0,
            bout_steps_log_sd: 1.45,
            max_bout_min: 30.0,
            rest_log_sd: 2.4,
            sitting_share: 0.75,
            sitting_shift_interval_s: 900.0,
            turns_per_100_strides: 8.0,
            curve_share: 0.15,
            slope_share: 0.1,
            stair_flights_per_day: 8.0,
            shuffling_episodes_per_day: 20.0,
            cycling_episodes_per_day: 1.0,
            cycling_episode_min: 10.0,
            leg_swing_episodes_per_day: 6.0,
            running_episodes_per_day: 0.0,
            running_episode_min: 10.0,
        }
    }
}

/// Everything that defines a simulated free-living recording. Ranges are
/// checked by [`plan_free_living`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeLivingConfig {
    /// Seed of every random draw.
    pub seed: u64,
    /// Nominal sample rate, 50–500 Hz.
    pub sample_rate_hz: f64,
    /// Length of the recording, 60 s – 7 days (604 800 s).
    pub duration_s: f64,
    /// The recording's clock at its first sample, s since 1970-01-01T00:00
    /// (e.g. 1 772 438 400 for 2026-03-02T08:00). It sets the time of day
    /// the plan starts at and the calendar days of the truth; without it
    /// the recording starts at 08:00 of "day 1".
    #[serde(default)]
    pub start_unix_s: Option<f64>,
    /// Sensor errors (drawn independently per leg).
    pub errors: SensorErrors,
    /// Sensor mounting, left and right.
    pub mounting: [MountingPreset; 2],
    /// Sensor-to-ankle distance along the shank, left and right,
    /// 0.05–0.4 m.
    pub sensor_to_ankle_m: [f64; 2],
    /// Symmetric or hemiparetic gait (ranges as for a single walk).
    pub gait: GaitPattern,
    /// The person's walking speeds ([`WalkingSpeeds::default`] when left
    /// out of a JSON config).
    #[serde(default)]
    pub speeds: WalkingSpeeds,
    /// The day's activities ([`ActivityMix::default`] when left out).
    #[serde(default)]
    pub activities: ActivityMix,
}

impl FreeLivingConfig {
    /// `hours` of the default day from 08:00, 100 Hz, realistic sensor
    /// errors, lateral mounts 0.25 m above the ankle, symmetric gait.
    pub fn hours(hours: f64) -> Self {
        Self {
            seed: 1,
            sample_rate_hz: 100.0,
            duration_s: hours * 3600.0,
            start_unix_s: None,
            errors: SensorErrors::realistic(),
            mounting: [MountingPreset::Lateral, MountingPreset::Lateral],
            sensor_to_ankle_m: [0.25, 0.25],
            gait: GaitPattern::Symmetric,
            speeds: WalkingSpeeds::default(),
            activities: ActivityMix::default(),
        }
    }

    /// `days` of the default day, as [`FreeLivingConfig::hours`].
    pub fn days(days: f64) -> Self {
        Self::hours(24.0 * days)
    }

    fn validate(&self) -> Result<()> {
        let check = |ok: bool, what: &str| {
            if ok {
                Ok(())
            } else {
                Err(Error::Option(format!("free-living simulator: {what}")))
            }
        };
        let within = |x: f64, lo: f64, hi: f64| x.is_finite() && x >= lo && x <= hi;
        check(
            within(self.duration_s, 60.0, 7.0 * 86_400.0),
            "duration_s must be 60 s – 7 days (604800 s)",
        )?;
        check(
            self.start_unix_s.is_none_or(|s| within(s, 0.0, 4.1e9)),
            "start_unix_s must be seconds since 1970 before 2100",
        )?;
        // The sensor, mounting, gait and sample-rate ranges are those of a
        // simulated walk.
        SimulationConfig {
            seed: self.seed,
            sample_rate_hz: self.sample_rate_hz,
            gait: self.gait,
            sensor_to_ankle_m: self.sensor_to_ankle_m,
            mounting: self.mounting,
            errors: self.errors,
            ..SimulationConfig::ideal(1.0)
        }
        .validate()?;
        let s = &self.speeds;
        check(
            within(s.usual_mps, 0.4, 1.6),
            "usual_mps must be 0.4–1.6 m/s",
        )?;
        check(
            within(s.between_bout_sd_mps, 0.0, 0.3),
            "between_bout_sd_mps must be 0–0.3 m/s",
        )?;
        check(
            within(s.within_bout_cv, 0.0, 0.1) && within(s.stride_time_cv, 0.0, 0.1),
            "within_bout_cv and stride_time_cv must be 0–0.1",
        )?;
        check(
            within(s.running_mps, 2.0, 3.5),
            "running_mps must be 2–3.5 m/s",
        )?;
        let m = &self.activities;
        check(
            within(m.wake_hour, 0.0, 24.0)
                && within(m.bed_hour, 0.0, 24.0)
                && within(m.bed_hour - m.wake_hour, 4.0, 22.0),
            "wake_hour and bed_hour must be hours 0–24 with 4–22 h awake",
        )?;
        if let Night::Lying {
            posture_shift_interval_s,
        } = m.night
        {
            check(
                within(posture_shift_interval_s, 60.0, 14_400.0),
                "posture_shift_interval_s must be 60–14400 s",
            )?;
        }
        let ranges = [
            (
                m.walking_min_per_day,
                0.0,
                300.0,
                "walking_min_per_day must be 0–300",
            ),
            (
                m.bout_steps_median,
                4.0,
                400.0,
                "bout_steps_median must be 4–400",
            ),
            (
                m.bout_steps_log_sd,
                0.0,
                2.5,
                "bout_steps_log_sd must be 0–2.5",
            ),
            (m.max_bout_min, 1.0, 120.0, "max_bout_min must be 1–120"),
            (m.rest_log_sd, 0.0, 3.0, "rest_log_sd must be 0–3"),
            (m.sitting_share, 0.0, 1.0, "sitting_share must be 0–1"),
            (
                m.sitting_shift_interval_s,
                60.0,
                7200.0,
                "sitting_shift_interval_s must be 60–7200 s",
            ),
            (
                m.turns_per_100_strides,
                0.0,
                30.0,
                "turns_per_100_strides must be 0–30",
            ),
            (m.curve_share, 0.0, 0.5, "curve_share must be 0–0.5"),
            (m.slope_share, 0.0, 0.5, "slope_share must be 0–0.5"),
            (
                m.stair_flights_per_day,
                0.0,
                50.0,
                "stair_flights_per_day must be 0–50",
            ),
            (
                m.shuffling_episodes_per_day,
                0.0,
                200.0,
                "shuffling_episodes_per_day must be 0–200",
            ),
            (
                m.cycling_episodes_per_day,
                0.0,
                5.0,
                "cycling_episodes_per_day must be 0–5",
            ),
            (
                m.cycling_episode_min,
                1.0,
                120.0,
                "cycling_episode_min must be 1–120",
            ),
            (
                m.leg_swing_episodes_per_day,
                0.0,
                50.0,
                "leg_swing_episodes_per_day must be 0–50",
            ),
            (
                m.running_episodes_per_day,
                0.0,
                5.0,
                "running_episodes_per_day must be 0–5",
            ),
            (
                m.running_episode_min,
                1.0,
                60.0,
                "running_episode_min must be 1–60",
            ),
        ];
        for (value, lo, hi, message) in ranges {
            check(within(value, lo, hi), message)?;
        }
        // Leave at least 40 % of the waking day for rest.
        let busy_min = m.walking_min_per_day * 1.2
            + m.cycling_episodes_per_day * m.cycling_episode_min * 1.5
            + m.running_episodes_per_day * m.running_episode_min * 1.5
            + m.leg_swing_episodes_per_day
            + m.shuffling_episodes_per_day * 0.25;
        check(
            busy_min <= 0.6 * (m.bed_hour - m.wake_hour) * 60.0,
            "the activities would fill more than 60 % of the waking day: less walking, cycling or running",
        )?;
        Ok(())
    }
}

/// A planned free-living recording: its episodes and truth, ready to
/// generate its samples.
pub struct FreeLivingSimulation {
    config: FreeLivingConfig,
    episodes: Vec<Episode>,
    truth: FreeLivingTruth,
    sample_count: usize,
    style: GaitStyle,
    sensor_points: [Vector3<f64>; 2],
    /// Each leg's drawn sensor and its random stream just after the draw.
    sensors: [(DrawnSensor, StdRng); 2],
    clock: StdRng,
}

/// Seed offsets of the random streams, so that legs and clock are
/// independent of each other and of the plan.
const LEG_STREAM: u64 = 0x5EED_0000_0000_0001;
const CLOCK_STREAM: u64 = 0xC10C_0000_0000_0000;

/// Plans a free-living recording: the schedule, every stride's truth and
/// the outcomes. Errors (never panics) on an out-of-range config.
pub fn plan_free_living(config: &FreeLivingConfig) -> Result<FreeLivingSimulation> {
    config.validate()?;
    let fs = config.sample_rate_hz;
    let sample_count = (config.duration_s * fs).round() as usize;
    let style = GaitStyle {
        pattern: config.gait,
        lags: EventLags::default(),
        variability: Variability {
            speed_cv: config.speeds.within_bout_cv,
            stride_time_cv: config.speeds.stride_time_cv,
        },
        out_of_plane: config.errors.out_of_plane,
    };
    let sensor_points = config.sensor_to_ankle_m.map(|l| Vector3::new(0.0, l, 0.0));
    let plan = schedule::plan(config, style, sensor_points, sample_count)?;
    let sensors = [0, 1].map(|i| {
        let mut rng = StdRng::seed_from_u64(config.seed ^ (LEG_STREAM + i as u64));
        let sensor = DrawnSensor::draw(&config.errors, config.mounting[i], Leg::BOTH[i], &mut rng);
        (sensor, rng)
    });
    let duration_s = sample_count as f64 / fs;
    let legs = [0, 1].map(|i| {
        let (sensor, _) = &sensors[i];
        let strides = plan.strides[i].clone();
        let bouts = truth::bouts(&strides);
        let real_world = truth::real_world(
            &strides,
            &bouts,
            duration_s,
            config.start_unix_s,
            &plan.non_wear,
        );
        FreeLivingLegTruth {
            sensor_to_ankle_m: config.sensor_to_ankle_m[i],
            mounting: std::array::from_fn(|r| std::array::from_fn(|c| sensor.mounting[(r, c)])),
            acc_bias_mps2: sensor.acc_bias.into(),
            gyr_bias_dps: sensor.gyr_bias.into(),
            acc_scale: sensor.acc_scale.into(),
            gyr_scale: sensor.gyr_scale.into(),
            dropped_samples: 0,
            strides,
            bouts,
            real_world,
        }
    });
    let [left, right] = legs;
    let truth = FreeLivingTruth {
        sample_rate_hz: fs,
        duration_s,
        start_unix_s: config.start_unix_s,
        max_pause_s: MAX_PAUSE_S,
        episodes: plan
            .episodes
            .iter()
            .map(|e| EpisodeTruth {
                activity: e.activity,
                start_s: e.start as f64 / fs,
                end_s: (e.start + e.samples) as f64 / fs,
            })
            .collect(),
        non_wear: plan.non_wear,
        left,
        right,
    };
    Ok(FreeLivingSimulation {
        config: config.clone(),
        episodes: plan.episodes,
        truth,
        sample_count,
        style,
        sensor_points,
        sensors,
        clock: StdRng::seed_from_u64(config.seed ^ CLOCK_STREAM),
    })
}

impl FreeLivingSimulation {
    /// The truth (before generating: with no dropped samples counted; see
    /// [`FreeLivingSimulation::truth_after`]).
    pub fn truth(&self) -> &FreeLivingTruth {
        &self.truth
    }

    /// The truth with the dropped samples the finished `chunks` counted.
    pub fn truth_after(&self, chunks: &FreeLivingChunks) -> FreeLivingTruth {
        let [left, right] = chunks.dropped_samples();
        let mut truth = self.truth.clone();
        truth.left.dropped_samples = left;
        truth.right.dropped_samples = right;
        truth
    }

    /// Writes the whole recording to `path` as a canonical two-leg CSV
    /// (gzip when the name ends in `.gz`), a minute at a time so that a
    /// week never sits in memory, and returns its truth with the dropped
    /// samples counted. The command line's and the Python package's
    /// `simulate --free-living`.
    pub fn write_csv(
        &self,
        path: &std::path::Path,
        time: crate::io::TimeColumn,
    ) -> Result<FreeLivingTruth> {
        let written = |e: std::io::Error| Error::Input {
            file: path.display().to_string(),
            message: e.to_string(),
        };
        let mut writer =
            crate::io::create_csv_file(path, crate::io::LegColumns::Two, time).map_err(written)?;
        let mut chunks = self.chunks(60.0)?;
        for chunk in chunks.by_ref() {
            let chunk = chunk?;
            writer
                .write_two_legs(&chunk.left, &chunk.right)
                .map_err(written)?;
        }
        writer
            .finish()
            .and_then(crate::io::FileSink::close)
            .map_err(written)?;
        Ok(self.truth_after(&chunks))
    }

    /// The configuration it was planned from.
    pub fn config(&self) -> &FreeLivingConfig {
        &self.config
    }

    /// Nominal sample instants of the recording.
    pub fn sample_count(&self) -> usize {
        self.sample_count
    }

    /// The recording's samples in chunks of `chunk_s` seconds (0.01–3600 s
    /// of nominal instants; the last chunk may be shorter). The samples do
    /// not depend on the chunk length.
    pub fn chunks(&self, chunk_s: f64) -> Result<FreeLivingChunks<'_>> {
        if !(chunk_s.is_finite() && (0.01..=3600.0).contains(&chunk_s)) {
            return Err(Error::Option(
                "free-living simulator: chunks must be 0.01–3600 s".into(),
            ));
        }
        let instants = ((chunk_s * self.config.sample_rate_hz).round() as usize).max(1);
        let legs = self.sensors.clone().map(|(sensor, rng)| {
            (
                rng,
                SensorStream::new(&self.config.errors, &sensor, self.config.sample_rate_hz),
            )
        });
        Ok(FreeLivingChunks::new(
            self,
            instants,
            self.clock.clone(),
            legs,
        ))
    }
}

#[cfg(test)]
mod tests;
