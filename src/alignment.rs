//! Sensor-to-shank alignment: finds, from the data alone, how a 3-axis IMU
//! was strapped to the shank, and projects its samples into the sagittal
//! shank frame of conventions §1 (t fore-aft, n ankle → knee, z = t × n to
//! the subject's right; ω = gyro·z, a_t = acc·t, a_n = acc·n).
//!
//! The thesis aligned the sensor by hand (Yang 2011, Appendix A) and then
//! assumed its axes were the shank's (chapter 3.2, Eq. 3.2; chapter 5.2,
//! Eq. 5.1). Here the mounting is found automatically:
//!
//! 1. **Shank "up"** is the direction of gravity in the sensor while the
//!    shank is vertical: from a quiet-standing window if there is one,
//!    otherwise (or by choice, [`AlignmentOptions::prefer_mid_stance`]) from
//!    the accelerometer averaged around the mid-stance "shank vertical"
//!    instants, which the thesis places at the stance maximum of ω
//!    (chapter 4.2.2) found on ω low-passed at 2.5 Hz (Appendix B,
//!    Table B.1).
//! 2. **The sagittal axis** z is the dominant axis of the gyro while walking:
//!    the principal eigenvector of the gyro's 3×3 second-moment matrix,
//!    restricted to the plane perpendicular to shank-up. The restriction is
//!    physical (the knee and ankle flexion axes are horizontal when the shank
//!    is vertical) and necessary: in the MovingReality recordings of people
//!    after stroke, rotation about the shank's own axis is so large that on
//!    one paretic leg the unrestricted principal axis (58 % of the gyro
//!    energy) lies within 20° of the shank instead of across it.
//! 3. **The sign** of z makes the swing peaks positive (conventions §1):
//!    ω is brief and large in swing and long and small in stance, so its
//!    third central moment is positive in the right sign. That holds for slow
//!    and hemiparetic gait too, where swing peaks are small: over all 234
//!    sensor recordings in `shared/data` the skewness is at least 0.81 on
//!    healthy and elderly legs and 0.17 on the weakest paretic leg
//!    (MovingReality MR003, swing peaks 60–80 deg/s).
//! 4. n is shank-up orthogonalised against z, and t = n × z.
//!
//! A manual override ([`Mounting::from_axes`], [`Mounting::parse`]) exists
//! for sensors whose mounting is known.

use crate::error::{Error, Result};
use crate::filter::{ZeroPhaseLowPass, EDGE_PADDING};
use crate::recording::{SagittalSignals, UniformRecording};
use crate::GRAVITY_MPS2;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// Label used in [`Error::Analysis`] for alignment failures: alignment sees
/// one sensor and does not know which leg it is on, so callers that do know
/// replace it with the leg's name.
pub const UNLABELLED_SENSOR: &str = "sensor";

/// Smallest standard deviation of the low-passed ω while walking, deg/s,
/// below which it is taken as constant: walking swings the shank by tens of
/// deg/s, so anything less is a stuck or saturated gyro.
pub const MIN_WALKING_OMEGA_SD_DPS: f64 = 1.0;

/// Smallest angle, degrees, between the two axes given to
/// [`Mounting::from_axes`]; closer axes do not define a plane reliably.
pub const MIN_MANUAL_AXIS_ANGLE_DEG: f64 = 10.0;

/// Thresholds of the automatic alignment. [`Default`] gives values that work
/// on every recording of the three real data sets in `shared/data`
/// (MovingReality, Marpino, tenmeter).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentOptions {
    /// Shortest still stretch accepted as quiet standing, s. Default 1.0.
    pub standing_min_duration_s: f64,
    /// Largest gyro norm while standing, deg/s. Default 10 (leaves room for
    /// MEMS gyro bias of a few deg/s and postural sway).
    pub standing_max_gyro_dps: f64,
    /// Largest difference between |acc| and g while standing, m/s².
    /// Default 0.6 (about 6 %, for uncalibrated consumer accelerometers).
    pub standing_acc_tolerance_mps2: f64,
    /// Largest standard deviation of any accelerometer axis over the standing
    /// window, m/s². Default 0.5, about 3° of postural sway: people standing
    /// still shift their weight (0.15–0.4 m/s² measured on tenmeter and
    /// Marpino), and the window's mean is what is used.
    pub standing_max_acc_sd_mps2: f64,
    /// Largest angle between the standing gravity and the mean walking
    /// specific force, degrees. Default 45 (the two differ by the mean shank
    /// angle while walking, 10–16° measured on tenmeter). Rejects stillness
    /// with the shank not upright (sensor lying on a table, leg stretched out
    /// while sitting).
    pub standing_max_tilt_deg: f64,
    /// Gyro norm above which a sample counts as walking, deg/s. Default 40
    /// (swing peaks of slow hemiparetic gait are 60–80 deg/s).
    pub walking_min_gyro_dps: f64,
    /// Least total time above `walking_min_gyro_dps`, s. Default 1.0.
    pub walking_min_duration_s: f64,
    /// Low-pass cut-off applied to ω before looking for swing peaks and
    /// mid-stance, Hz. Default 2.5 (thesis Appendix B, Table B.1).
    pub segmentation_cutoff_hz: f64,
    /// A swing peak must exceed this fraction of the 99th percentile of the
    /// low-passed ω. Default 0.5.
    pub swing_peak_fraction: f64,
    /// Shortest time between two swing peaks of one leg (a stride), s.
    /// Default 0.6.
    pub min_stride_s: f64,
    /// Longest, s; longer intervals hold standing or turning and are not
    /// used for mid-stance. Default 4.0.
    pub max_stride_s: f64,
    /// Half width of the window averaged around each mid-stance instant, s.
    /// Default 0.05.
    pub mid_stance_half_window_s: f64,
    /// Fewest mid-stance instants accepted for a gravity estimate. Default 3.
    pub min_mid_stance_instants: usize,
    /// Take shank-up from the mid-stance instants even when there is quiet
    /// standing (standing remains the fallback when there are too few
    /// instants). Default false. Mid-stance gravity makes the thesis'
    /// assumption θ = 0 at the stance maximum of ω (chapter 4.2.2) hold by
    /// construction; standing gravity is the shank's upright posture, which
    /// differs from it by a median 7° (tenmeter), 9° (Marpino) and 11°
    /// (MovingReality), up to 23°, on the recordings in `shared/data`.
    pub prefer_mid_stance: bool,
}

impl Default for AlignmentOptions {
    fn default() -> Self {
        AlignmentOptions {
            standing_min_duration_s: 1.0,
            standing_max_gyro_dps: 10.0,
            standing_acc_tolerance_mps2: 0.6,
            standing_max_acc_sd_mps2: 0.5,
            standing_max_tilt_deg: 45.0,
            walking_min_gyro_dps: 40.0,
            walking_min_duration_s: 1.0,
            segmentation_cutoff_hz: 2.5,
            swing_peak_fraction: 0.5,
            min_stride_s: 0.6,
            max_stride_s: 4.0,
            mid_stance_half_window_s: 0.05,
            min_mid_stance_instants: 3,
            prefer_mid_stance: false,
        }
    }
}

impl AlignmentOptions {
    fn validate(&self) -> Result<()> {
        let positive = [
            ("standing_min_duration_s", self.standing_min_duration_s),
            ("standing_max_gyro_dps", self.standing_max_gyro_dps),
            (
                "standing_acc_tolerance_mps2",
                self.standing_acc_tolerance_mps2,
            ),
            ("standing_max_acc_sd_mps2", self.standing_max_acc_sd_mps2),
            ("standing_max_tilt_deg", self.standing_max_tilt_deg),
            ("walking_min_gyro_dps", self.walking_min_gyro_dps),
            ("walking_min_duration_s", self.walking_min_duration_s),
            ("segmentation_cutoff_hz", self.segmentation_cutoff_hz),
            ("swing_peak_fraction", self.swing_peak_fraction),
            ("min_stride_s", self.min_stride_s),
            ("max_stride_s", self.max_stride_s),
            ("mid_stance_half_window_s", self.mid_stance_half_window_s),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::Option(format!(
                    "alignment option {name} must be a positive number, got {value}"
                )));
            }
        }
        if self.swing_peak_fraction >= 1.0 {
            return Err(Error::Option(format!(
                "alignment option swing_peak_fraction must be below 1, got {}",
                self.swing_peak_fraction
            )));
        }
        if self.min_stride_s >= self.max_stride_s {
            return Err(Error::Option(format!(
                "alignment option min_stride_s ({} s) must be below max_stride_s ({} s)",
                self.min_stride_s, self.max_stride_s
            )));
        }
        if self.min_mid_stance_instants == 0 {
            return Err(Error::Option(
                "alignment option min_mid_stance_instants must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// Where the shank-up direction came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GravitySource {
    /// Averaged over a quiet-standing window, times in s on the recording's
    /// time axis.
    QuietStanding { start_s: f64, end_s: f64 },
    /// Averaged around this many mid-stance (shank vertical) instants.
    MidStance { instants: usize },
    /// Given by the user.
    Manual,
}

/// A mounting against the sensor's own axes ([`Mounting::axes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountingAxes {
    /// The sensor axis (0 = x, 1 = y, 2 = z) nearest the shank axis, and
    /// its sign.
    pub up_axis: usize,
    pub up_sign: f64,
    /// The angle between the shank axis and that sensor axis, degrees.
    pub tilt_deg: f64,
    /// The remaining sensor axis nearest the sagittal axis, and its sign.
    pub sagittal_axis: usize,
    pub sagittal_sign: f64,
    /// The turn about the shank between the sagittal axis and that sensor
    /// axis, degrees.
    pub turn_deg: f64,
}

/// How the sensor sits on the shank: the shank frame's unit vectors in
/// sensor axes (conventions §1), and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mounting {
    /// t: fore-aft, forward when the shank is vertical.
    pub tangential: [f64; 3],
    /// n: along the shank, ankle → knee.
    pub normal: [f64; 3],
    /// z = t × n: the sagittal rotation axis, to the subject's right.
    pub sagittal: [f64; 3],
    /// Where shank-up (hence n and t) came from.
    pub gravity_source: GravitySource,
    /// Share of the walking gyro energy (sum of squares) about z, 0–1; lower
    /// values mean more rotation out of the sagittal plane. `None` when the
    /// mounting was given by hand.
    pub sagittal_energy_fraction: Option<f64>,
    /// Skewness of the low-passed ω while walking, which fixed the sign of z;
    /// values near 0 mean the sign is uncertain. `None` when given by hand.
    pub swing_skewness: Option<f64>,
}

impl Mounting {
    /// A mounting given by hand: the sensor-axis directions of the sagittal
    /// axis (to the subject's right) and of shank-up (ankle → knee), in any
    /// length. `shank_up` is orthogonalised against `sagittal`.
    ///
    /// ```
    /// use shankgait::alignment::Mounting;
    /// let m = Mounting::from_axes([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]).unwrap();
    /// assert_eq!(m.tangential, [0.0, 1.0, 0.0]);
    /// assert!(Mounting::from_axes([1.0, 0.0, 0.0], [2.0, 0.0, 0.0]).is_err());
    /// ```
    pub fn from_axes(sagittal: [f64; 3], shank_up: [f64; 3]) -> Result<Mounting> {
        let z = Vector3::from(sagittal);
        let up = Vector3::from(shank_up);
        for (name, v) in [("sagittal", &z), ("up", &up)] {
            if !(v.iter().all(|c| c.is_finite()) && v.norm() > 0.0) {
                return Err(Error::Option(format!(
                    "the {name} axis must be a non-zero finite vector, got {v:?}",
                    v = v.as_slice()
                )));
            }
        }
        let z = z.normalize();
        let up = up.normalize();
        let angle_deg = z.dot(&up).clamp(-1.0, 1.0).acos().to_degrees();
        let separation_deg = angle_deg.min(180.0 - angle_deg);
        if separation_deg < MIN_MANUAL_AXIS_ANGLE_DEG {
            return Err(Error::Option(format!(
                "the sagittal and up axes are only {separation_deg:.1}° apart; give two axes at \
                 least {MIN_MANUAL_AXIS_ANGLE_DEG}° apart (they are normally perpendicular)"
            )));
        }
        Ok(Self::from_frame(z, up, GravitySource::Manual, None, None))
    }

    /// A mounting given as text, for the command line and the web page.
    ///
    /// Syntax: two comma-separated `key=axis` pairs, keys `sagittal` (the
    /// axis pointing to the subject's right) and `up` (along the shank,
    /// ankle → knee), in any order. An axis is a signed sensor axis
    /// (`+x`, `-y`, `z`; a missing sign means `+`) or three numbers separated
    /// by spaces (`0 0.94 0.34`). Case and spaces around tokens do not
    /// matter.
    ///
    /// ```
    /// use shankgait::alignment::Mounting;
    /// let m = Mounting::parse("sagittal=-z, up=+x").unwrap();
    /// assert_eq!(m.sagittal, [0.0, 0.0, -1.0]);
    /// assert_eq!(m.normal, [1.0, 0.0, 0.0]);
    /// let tilted = Mounting::parse("up=x,sagittal=0 0.94 0.34").unwrap();
    /// assert!((tilted.sagittal[1] - 0.94).abs() < 0.01);
    /// assert!(Mounting::parse("sagittal=-z").is_err());
    /// ```
    pub fn parse(spec: &str) -> Result<Mounting> {
        const SYNTAX: &str =
            "expected e.g. \"sagittal=-z,up=+x\" (axes ±x, ±y, ±z or three numbers)";
        let mut sagittal = None;
        let mut up = None;
        for pair in spec.split(',') {
            let (key, value) = pair.split_once('=').ok_or_else(|| {
                Error::Option(format!(
                    "mounting \"{spec}\": \"{}\" is not key=axis; {SYNTAX}",
                    pair.trim()
                ))
            })?;
            let slot = match key.trim().to_ascii_lowercase().as_str() {
                "sagittal" => &mut sagittal,
                "up" => &mut up,
                other => {
                    return Err(Error::Option(format!(
                        "mounting \"{spec}\": unknown key \"{other}\" (keys are sagittal and \
                         up); {SYNTAX}"
                    )))
                }
            };
            if slot.is_some() {
                return Err(Error::Option(format!(
                    "mounting \"{spec}\": \"{}\" is given twice; {SYNTAX}",
                    key.trim()
                )));
            }
            *slot = Some(parse_axis(value).ok_or_else(|| {
                Error::Option(format!(
                    "mounting \"{spec}\": \"{}\" is not an axis; {SYNTAX}",
                    value.trim()
                ))
            })?);
        }
        match (sagittal, up) {
            (Some(sagittal), Some(up)) => Mounting::from_axes(sagittal, up),
            _ => Err(Error::Option(format!(
                "mounting \"{spec}\" needs both sagittal and up; {SYNTAX}"
            ))),
        }
    }

    /// The mounting against the sensor's own axes: the sensor axis nearest
    /// the shank axis and the tilt between them, and the remaining axis
    /// nearest the sagittal axis with the turn about the shank between them
    /// (what [`Mounting::describe`] says).
    pub fn axes(&self) -> MountingAxes {
        let n = Vector3::from(self.normal);
        let z = Vector3::from(self.sagittal);
        let (up_axis, up_sign) = nearest_axis(&n, None);
        let tilt_deg = n[up_axis].abs().clamp(0.0, 1.0).acos().to_degrees();
        let (sagittal_axis, sagittal_sign) = nearest_axis(&z, Some(up_axis));
        // The turn about the shank is the angle between z and the named
        // sensor axis once both are seen along the shank (projected on the
        // plane perpendicular to n), so it does not mix with the tilt.
        let mut named = Vector3::zeros();
        named[sagittal_axis] = sagittal_sign;
        let in_plane = named - n * named.dot(&n);
        let turn_deg = if in_plane.norm() > 0.0 {
            in_plane.angle(&z).to_degrees()
        } else {
            90.0
        };
        MountingAxes {
            up_axis,
            up_sign,
            tilt_deg,
            sagittal_axis,
            sagittal_sign,
            turn_deg,
        }
    }

    /// A one-line account of the mounting for reports, e.g.
    /// `shank axis ≈ +x (tilted 4°), sagittal axis ≈ +y, turned 19° about the
    /// shank; up from 23 mid-stance instants; 78 % of gyro energy sagittal`.
    ///
    /// ```
    /// use shankgait::alignment::Mounting;
    /// let m = Mounting::parse("sagittal=-z,up=+x").unwrap();
    /// assert_eq!(m.describe(), "shank axis ≈ +x (tilted 0°), sagittal axis ≈ -z, turned 0° about the shank; given by hand");
    /// ```
    pub fn describe(&self) -> String {
        let MountingAxes {
            up_axis,
            up_sign,
            tilt_deg,
            sagittal_axis: sag_axis,
            sagittal_sign: sag_sign,
            turn_deg,
        } = self.axes();
        let source = match &self.gravity_source {
            GravitySource::QuietStanding { start_s, end_s } => {
                format!("up from quiet standing {start_s:.1}–{end_s:.1} s")
            }
            GravitySource::MidStance { instants } => {
                format!("up from {instants} mid-stance instants")
            }
            GravitySource::Manual => "given by hand".to_string(),
        };
        let mut text = format!(
            "shank axis ≈ {} (tilted {tilt_deg:.0}°), sagittal axis ≈ {}, turned {turn_deg:.0}° \
             about the shank; {source}",
            axis_name(up_axis, up_sign),
            axis_name(sag_axis, sag_sign),
        );
        if let Some(fraction) = self.sagittal_energy_fraction {
            text.push_str(&format!(
                "; {:.0} % of gyro energy sagittal",
                100.0 * fraction
            ));
        }
        text
    }

    /// The recording's sagittal-plane signals in this mounting: ω in rad/s
    /// (the recording's gyro is in deg/s), a_t and a_n in m/s², and the
    /// out-of-plane rates and medio-lateral force. Gaps are carried over.
    ///
    /// ```
    /// use shankgait::alignment::Mounting;
    /// use shankgait::UniformRecording;
    /// let rec = UniformRecording {
    ///     t0_s: 0.0, sample_rate_hz: 100.0,
    ///     acc_mps2: vec![[9.81, 0.0, 0.0]], gyr_dps: vec![[0.0, 0.0, -180.0]], gaps: vec![],
    /// };
    /// let s = Mounting::parse("sagittal=-z,up=+x").unwrap().project(&rec);
    /// assert!((s.omega_rps[0] - std::f64::consts::PI).abs() < 1e-12);
    /// assert_eq!((s.acc_t_mps2[0], s.acc_n_mps2[0]), (0.0, 9.81));
    /// ```
    pub fn project(&self, recording: &UniformRecording) -> SagittalSignals {
        self.project_channels(recording, true)
    }

    /// [`Mounting::project`], with the medio-lateral force only when
    /// `medio_lateral` (only a 3-D stride reads it, [`crate::stride3d`]):
    /// leaving it out saves 8 bytes a sample in every copy of the signals.
    pub fn project_channels(
        &self,
        recording: &UniformRecording,
        medio_lateral: bool,
    ) -> SagittalSignals {
        let t = Vector3::from(self.tangential);
        let n = Vector3::from(self.normal);
        let z = Vector3::from(self.sagittal);
        SagittalSignals {
            t0_s: recording.t0_s,
            sample_rate_hz: recording.sample_rate_hz,
            omega_rps: recording
                .gyr_dps
                .iter()
                .map(|g| Vector3::from(*g).dot(&z).to_radians())
                .collect(),
            acc_t_mps2: recording
                .acc_mps2
                .iter()
                .map(|a| Vector3::from(*a).dot(&t))
                .collect(),
            acc_n_mps2: recording
                .acc_mps2
                .iter()
                .map(|a| Vector3::from(*a).dot(&n))
                .collect(),
            off_plane_rps: recording
                .gyr_dps
                .iter()
                .map(|g| {
                    let g = Vector3::from(*g);
                    [g.dot(&t).to_radians(), g.dot(&n).to_radians()]
                })
                .collect(),
            acc_z_mps2: if medio_lateral {
                recording
                    .acc_mps2
                    .iter()
                    .map(|a| Vector3::from(*a).dot(&z))
                    .collect()
            } else {
                Vec::new()
            },
            gaps: recording.gaps.clone(),
        }
    }

    /// Builds the frame from a unit sagittal axis and a shank-up direction
    /// that is not parallel to it.
    fn from_frame(
        z: Vector3<f64>,
        up: Vector3<f64>,
        gravity_source: GravitySource,
        sagittal_energy_fraction: Option<f64>,
        swing_skewness: Option<f64>,
    ) -> Mounting {
        let n = (up - z * up.dot(&z)).normalize();
        let t = n.cross(&z);
        Mounting {
            tangential: t.into(),
            normal: n.into(),
            sagittal: z.into(),
            gravity_source,
            sagittal_energy_fraction,
            swing_skewness,
        }
    }
}

/// `+x`, `-y`, `z`, … or three space-separated numbers.
fn parse_axis(text: &str) -> Option<[f64; 3]> {
    let text = text.trim().to_ascii_lowercase();
    let numbers: Vec<&str> = text.split_whitespace().collect();
    if numbers.len() == 3 {
        let mut v = [0.0; 3];
        for (slot, number) in v.iter_mut().zip(&numbers) {
            *slot = number.parse().ok()?;
        }
        return Some(v);
    }
    let (sign, letter) = match text.strip_prefix('-') {
        Some(rest) => (-1.0, rest),
        None => (1.0, text.strip_prefix('+').unwrap_or(&text)),
    };
    let index = ["x", "y", "z"].iter().position(|&a| a == letter.trim())?;
    let mut v = [0.0; 3];
    v[index] = sign;
    Some(v)
}

/// The sensor axis (index, sign) closest to `v`, optionally excluding one.
fn nearest_axis(v: &Vector3<f64>, excluded: Option<usize>) -> (usize, f64) {
    let mut best = (0, 1.0, f64::NEG_INFINITY);
    for (index, component) in v.iter().enumerate() {
        if Some(index) != excluded && component.abs() > best.2 {
            best = (index, component.signum(), component.abs());
        }
    }
    (best.0, best.1)
}

fn axis_name(index: usize, sign: f64) -> String {
    let letter = ["x", "y", "z"].get(index).copied().unwrap_or("?");
    format!("{}{letter}", if sign < 0.0 { '-' } else { '+' })
}

/// Finds the mounting of one shank sensor from its recording (see the module
/// documentation for the method).
///
/// Errors ([`Error::Analysis`], leg [`UNLABELLED_SENSOR`]): non-finite
/// samples, a recording shorter than `walking_min_duration_s`, no walking
/// (the gyro stays below `walking_min_gyro_dps`), no sagittal rotation (a
/// constant gyro), or — without quiet standing — too few mid-stance instants.
/// Invalid options give [`Error::Option`].
pub fn find_mounting(recording: &UniformRecording, options: &AlignmentOptions) -> Result<Mounting> {
    options.validate()?;
    let fs = recording.sample_rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(Error::Option(format!(
            "sampling rate must be positive, got {fs} Hz"
        )));
    }
    check_samples(recording)?;
    let walking = walking_span(recording, options)?;
    let walk_acc = &recording.acc_mps2[walking.clone()];
    let walk_gyr = &recording.gyr_dps[walking.clone()];
    let moment = gyro_second_moment(walk_gyr, options.walking_min_gyro_dps);

    // The mean specific force over whole strides points roughly along the
    // shank (the shank swings about the vertical and the mean acceleration
    // over a stride is near zero): good enough to pick the sagittal plane
    // before the mid-stance instants are known, and to vet standing windows.
    let walking_up = mean_vector(walk_acc.iter()).ok_or_else(|| {
        analysis_error("the accelerometer reads zero throughout the walk".to_string())
    })?;

    let standing = quiet_standing(recording, &walking_up, options);
    let first_up = standing.as_ref().map_or(walking_up, |s| s.up);
    let first = sagittal_axis(&moment, &first_up, walk_gyr, fs, options)?;
    let instants = if standing.is_none() || options.prefer_mid_stance {
        mid_stance_instants(&first.omega_filtered_dps, fs, options)
    } else {
        Vec::new()
    };
    let enough_instants = instants.len() >= options.min_mid_stance_instants;

    let (up, gravity_source, axis) = match standing {
        Some(window) if !enough_instants => (
            window.up,
            GravitySource::QuietStanding {
                start_s: recording.time_at(window.start),
                end_s: recording.time_at(window.end - 1),
            },
            first,
        ),
        None if !enough_instants => {
            return Err(analysis_error(format!(
                "found no quiet standing and only {} mid-stance instant(s) (needs {}); record \
                 at least {:.0} s of standing still or a few more strides",
                instants.len(),
                options.min_mid_stance_instants,
                options.standing_min_duration_s
            )));
        }
        _ => {
            let up = mid_stance_gravity(walk_acc, &instants, fs, options)?;
            // Refit the sagittal plane to the better shank-up direction.
            let refined = sagittal_axis(&moment, &up, walk_gyr, fs, options)?;
            (
                up,
                GravitySource::MidStance {
                    instants: instants.len(),
                },
                refined,
            )
        }
    };
    Ok(Mounting::from_frame(
        axis.z,
        up,
        gravity_source,
        Some(axis.energy_fraction),
        Some(axis.skewness),
    ))
}

fn analysis_error(message: String) -> Error {
    Error::Analysis {
        leg: UNLABELLED_SENSOR.to_string(),
        message,
    }
}

fn check_samples(recording: &UniformRecording) -> Result<()> {
    if recording.acc_mps2.len() != recording.gyr_dps.len() {
        return Err(analysis_error(format!(
            "the recording has {} accelerometer but {} gyro samples",
            recording.acc_mps2.len(),
            recording.gyr_dps.len()
        )));
    }
    let bad = recording
        .acc_mps2
        .iter()
        .zip(&recording.gyr_dps)
        .position(|(a, g)| !a.iter().chain(g).all(|v| v.is_finite()));
    match bad {
        Some(index) => Err(analysis_error(format!(
            "sample at {:.3} s is not a finite number; fill or cut gaps before alignment",
            recording.time_at(index)
        ))),
        None => Ok(()),
    }
}

/// The index range from the first to the last walking sample (gyro norm
/// above threshold), after checking there is enough walking.
fn walking_span(
    recording: &UniformRecording,
    options: &AlignmentOptions,
) -> Result<std::ops::Range<usize>> {
    let fs = recording.sample_rate_hz;
    let duration_s = recording.len() as f64 / fs;
    if duration_s < options.walking_min_duration_s || recording.len() <= EDGE_PADDING {
        return Err(analysis_error(format!(
            "the recording is too short ({} samples, {duration_s:.2} s) to find the sensor \
             mounting; it needs at least {} s of walking",
            recording.len(),
            options.walking_min_duration_s
        )));
    }
    let moving = |g: &[f64; 3]| Vector3::from(*g).norm() > options.walking_min_gyro_dps;
    let moving_count = recording.gyr_dps.iter().filter(|g| moving(g)).count();
    let moving_s = moving_count as f64 / fs;
    if moving_s < options.walking_min_duration_s {
        let peak_dps = recording
            .gyr_dps
            .iter()
            .map(|g| Vector3::from(*g).norm())
            .fold(0.0, f64::max);
        return Err(analysis_error(format!(
            "no walking found: the gyro exceeds {} deg/s for only {moving_s:.2} s (needs {} s; \
             its largest rate is {peak_dps:.0} deg/s). Is the sensor on the shank, and is its \
             gyro scale right?",
            options.walking_min_gyro_dps, options.walking_min_duration_s
        )));
    }
    let first = recording.gyr_dps.iter().position(&moving).unwrap_or(0);
    let last = recording.gyr_dps.iter().rposition(&moving).unwrap_or(first);
    Ok(first..last + 1)
}

/// Second-moment matrix of the gyro vectors of walking samples, (deg/s)².
fn gyro_second_moment(gyr_dps: &[[f64; 3]], min_norm_dps: f64) -> Matrix3<f64> {
    gyr_dps
        .iter()
        .map(|g| Vector3::from(*g))
        .filter(|g| g.norm() > min_norm_dps)
        .fold(Matrix3::zeros(), |m, g| m + g * g.transpose())
}

fn mean_vector<'a>(vectors: impl Iterator<Item = &'a [f64; 3]>) -> Option<Vector3<f64>> {
    let (sum, count) = vectors.fold((Vector3::zeros(), 0usize), |(s, c), v| {
        (s + Vector3::from(*v), c + 1)
    });
    (count > 0 && sum.norm() > 0.0).then(|| sum / count as f64)
}

/// A quiet-standing window: sample indices `start..end` and the mean
/// specific force there (shank-up times g).
struct StandingWindow {
    start: usize,
    end: usize,
    up: Vector3<f64>,
}

/// The longest still stretch that qualifies as quiet standing with the shank
/// upright, if any.
fn quiet_standing(
    recording: &UniformRecording,
    walking_up: &Vector3<f64>,
    options: &AlignmentOptions,
) -> Option<StandingWindow> {
    let min_len = (options.standing_min_duration_s * recording.sample_rate_hz).ceil() as usize;
    let still = |i: usize| {
        let g = Vector3::from(recording.gyr_dps[i]).norm();
        let a = Vector3::from(recording.acc_mps2[i]).norm();
        g < options.standing_max_gyro_dps
            && (a - GRAVITY_MPS2).abs() < options.standing_acc_tolerance_mps2
    };
    let mut runs = Vec::new();
    let mut start = None;
    for i in 0..=recording.len() {
        match (start, i < recording.len() && still(i)) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                if i - s >= min_len.max(1) {
                    runs.push((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    runs.sort_by_key(|&(s, e)| std::cmp::Reverse(e - s));
    runs.into_iter().find_map(|(run_start, run_end)| {
        // Gravity from the stillest stretch of the run: its edges pass the
        // stillness thresholds while the shank already starts (or still
        // ends) moving, which tilts a whole-run mean (by 0.06° on a slow
        // simulated walk, 0.1 grade points of incline).
        let (start, end) = stillest_window(recording, run_start, run_end, min_len.max(1));
        let samples = &recording.acc_mps2[start..end];
        let up = mean_vector(samples.iter())?;
        let steady = (0..3).all(|axis| {
            let var = samples
                .iter()
                .map(|a| (a[axis] - up[axis]).powi(2))
                .sum::<f64>()
                / samples.len() as f64;
            var.sqrt() < options.standing_max_acc_sd_mps2
        });
        let upright = up.angle(walking_up).to_degrees() < options.standing_max_tilt_deg;
        (steady && upright).then_some(StandingWindow { start, end, up })
    })
}

/// The `len`-sample window of `start..end` with the least gyro motion
/// (smallest summed gyro norm), as sample bounds.
fn stillest_window(
    recording: &UniformRecording,
    start: usize,
    end: usize,
    len: usize,
) -> (usize, usize) {
    let motion: Vec<f64> = recording.gyr_dps[start..end]
        .iter()
        .map(|g| Vector3::from(*g).norm())
        .collect();
    if motion.len() <= len {
        return (start, end);
    }
    let mut sum: f64 = motion[..len].iter().sum();
    let (mut best, mut best_sum) = (0, sum);
    for k in len..motion.len() {
        sum += motion[k] - motion[k - len];
        if sum < best_sum {
            best = k + 1 - len;
            best_sum = sum;
        }
    }
    (start + best, start + best + len)
}

/// The signed sagittal axis and what came with it.
struct SagittalAxis {
    z: Vector3<f64>,
    energy_fraction: f64,
    skewness: f64,
    /// ω about `z`, low-passed at the segmentation cut-off, deg/s, over the
    /// walking span.
    omega_filtered_dps: Vec<f64>,
}

/// Principal axis of the gyro second moment in the plane perpendicular to
/// `up`, signed so that swing peaks are positive.
fn sagittal_axis(
    moment: &Matrix3<f64>,
    up: &Vector3<f64>,
    walk_gyr: &[[f64; 3]],
    fs: f64,
    options: &AlignmentOptions,
) -> Result<SagittalAxis> {
    let up = up.normalize();
    let plane = Matrix3::identity() - up * up.transpose();
    let eigen = SymmetricEigen::new(plane * moment * plane);
    let largest = eigen.eigenvalues.imax();
    let energy = eigen.eigenvalues[largest];
    let total = moment.trace();
    if !(energy > 0.0 && total > 0.0) {
        return Err(analysis_error(
            "the gyro shows no rotation across the shank while walking; the signal looks \
             constant or the sensor turns only about the shank's own axis"
                .to_string(),
        ));
    }
    let axis: Vector3<f64> = eigen.eigenvectors.column(largest).into_owned();
    let omega: Vec<f64> = walk_gyr
        .iter()
        .map(|g| Vector3::from(*g).dot(&axis))
        .collect();
    let filtered = ZeroPhaseLowPass::new(options.segmentation_cutoff_hz, fs)?.apply(&omega)?;
    let (spread_dps, skewness) = spread_and_skewness(&filtered);
    if spread_dps < MIN_WALKING_OMEGA_SD_DPS {
        return Err(analysis_error(format!(
            "ω about the sagittal axis is constant while walking (standard deviation \
             {spread_dps:.2} deg/s); walking swings the shank by tens of deg/s"
        )));
    }
    let sign = if skewness < 0.0 { -1.0 } else { 1.0 };
    Ok(SagittalAxis {
        z: axis * sign,
        energy_fraction: energy / total,
        skewness: skewness * sign,
        omega_filtered_dps: filtered.into_iter().map(|w| w * sign).collect(),
    })
}

/// Standard deviation and skewness (third central moment over the cubed
/// standard deviation) of a non-empty signal whose deviation is non-zero.
fn spread_and_skewness(x: &[f64]) -> (f64, f64) {
    let count = x.len() as f64;
    let mean = x.iter().sum::<f64>() / count;
    let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / count;
    let m3 = x.iter().map(|v| (v - mean).powi(3)).sum::<f64>() / count;
    let sd = m2.sqrt();
    (sd, if sd > 0.0 { m3 / (m2 * sd) } else { 0.0 })
}

/// The value below which `fraction` of the samples lie (nearest rank).
fn quantile(x: &[f64], fraction: f64) -> Option<f64> {
    let mut sorted = x.to_vec();
    let rank = ((fraction * sorted.len() as f64).ceil() as usize)
        .saturating_sub(1)
        .min(sorted.len().checked_sub(1)?);
    let (_, value, _) = sorted.select_nth_unstable_by(rank, f64::total_cmp);
    Some(*value)
}

/// Swing peaks: maxima of the low-passed ω that are the largest within half
/// a minimum stride on either side and exceed a fraction of its 99th
/// percentile.
fn swing_peaks(omega_filtered: &[f64], fs: f64, options: &AlignmentOptions) -> Vec<usize> {
    let Some(high) = quantile(omega_filtered, 0.99) else {
        return Vec::new();
    };
    let threshold = options.swing_peak_fraction * high;
    if threshold <= 0.0 {
        return Vec::new();
    }
    let reach = ((options.min_stride_s / 2.0) * fs).round().max(1.0) as usize;
    (0..omega_filtered.len())
        .filter(|&i| {
            let value = omega_filtered[i];
            let before = &omega_filtered[i.saturating_sub(reach)..i];
            let after =
                &omega_filtered[i + 1..(i + 1).saturating_add(reach).min(omega_filtered.len())];
            value > threshold
                && before.iter().all(|&v| v < value)
                && after.iter().all(|&v| v <= value)
        })
        .collect()
}

/// Mid-stance instants: between consecutive swing peaks one stride apart,
/// the maximum of the low-passed ω between the heel-strike trough (first
/// minimum after the earlier peak) and the toe-off trough (last minimum
/// before the later one). Strides without two distinct troughs are skipped:
/// there the mid-stance maximum is not defined.
fn mid_stance_instants(omega_filtered: &[f64], fs: f64, options: &AlignmentOptions) -> Vec<usize> {
    let peaks = swing_peaks(omega_filtered, fs, options);
    let max_gap = (options.max_stride_s * fs) as usize;
    let mut instants = Vec::new();
    for pair in peaks.windows(2) {
        let (from, to) = (pair[0], pair[1]);
        if to - from > max_gap {
            continue;
        }
        let segment = &omega_filtered[from..=to];
        let heel_strike = (1..segment.len() - 1)
            .find(|&i| segment[i] <= segment[i - 1] && segment[i] < segment[i + 1]);
        let toe_off = (1..segment.len() - 1)
            .rev()
            .find(|&i| segment[i] < segment[i - 1] && segment[i] <= segment[i + 1]);
        if let (Some(hs), Some(to_)) = (heel_strike, toe_off) {
            if to_ > hs + 1 {
                let offset = (hs + 1..to_)
                    .max_by(|&a, &b| segment[a].total_cmp(&segment[b]))
                    .unwrap_or(hs);
                if segment[offset] > segment[hs] && segment[offset] > segment[to_] {
                    instants.push(from + offset);
                }
            }
        }
    }
    instants
}

/// Mean specific force around the mid-stance instants (indices into
/// `walk_acc`).
///
/// At mid-stance the shank still rotates about the ankle (ω ≈ −0.4 to
/// −1 rad/s), so the sensor, L ≈ 0.25 m up the shank, feels a centripetal
/// ω²L ≈ 0.04–0.25 m/s² towards the ankle. That term lies along the shank:
/// it shortens the measured vector by up to ~2.5 % but does not tilt it. The
/// tangential term L·dω/dt vanishes at the ω maximum. What remains is the
/// shank's true tilt at the instant and the ankle's own acceleration (a few
/// degrees, in the sagittal plane), which shifts the θ = 0 reference by that
/// much; out of the plane the direction is fixed by the gyro axis instead.
fn mid_stance_gravity(
    walk_acc: &[[f64; 3]],
    instants: &[usize],
    fs: f64,
    options: &AlignmentOptions,
) -> Result<Vector3<f64>> {
    let half = (options.mid_stance_half_window_s * fs).round() as usize;
    let windows = instants.iter().flat_map(|&i| {
        let start = i.saturating_sub(half);
        let end = (i + 1).saturating_add(half).min(walk_acc.len());
        walk_acc.get(start..end).unwrap_or(&[])
    });
    mean_vector(windows).ok_or_else(|| {
        analysis_error("the accelerometer reads zero at every mid-stance instant".to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};
    use proptest::prelude::Just;
    use rand::{rngs::StdRng, Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};
    use std::f64::consts::PI;

    const FS: f64 = 100.0;

    /// A sagittal walk in shank coordinates (t, n, z): ω in rad/s and the
    /// specific force of a sensor `L` above an ankle pivot.
    struct ShankWalk {
        omega_rps: Vec<f64>,
        acc_t: Vec<f64>,
        acc_n: Vec<f64>,
    }

    /// `standing_s` of quiet standing with the shank at `standing_theta_rad`
    /// from the vertical, then `strides`
    /// strides of `stride_s` with swing taking `swing_share` of each,
    /// starting and ending at mid-stance. From heel strike, stance ω runs
    /// from −c up to −c/2 at mid-stance and back to −c at toe off; swing adds
    /// a half sine whose area cancels the stance's, so θ returns each stride.
    /// θ is integrated in closed form with θ = 0 at mid-stance, as the thesis
    /// assumes, and the specific force follows the inverted pendulum:
    /// a_t = −L·dω/dt + g sin θ, a_n = −L·ω² + g cos θ.
    fn shank_walk(
        standing_s: f64,
        standing_theta_rad: f64,
        strides: usize,
        stride_s: f64,
        swing_share: f64,
        c: f64,
    ) -> ShankWalk {
        const L: f64 = 0.25;
        let (s, w, period) = (1.0 - swing_share, swing_share, stride_s);
        // Stance area c·s·(1 − 1/π) equals the swing area w·(−c + 2(B + c)/π).
        let lift = (c * s * (1.0 - 1.0 / PI) / w + c) * PI / 2.0;
        // ω, dω/dt and θ − θ(heel strike) at phase p ∈ [0, 1) after heel strike.
        let at_phase = |p: f64| -> (f64, f64, f64) {
            if p < s {
                let x = PI * p / s;
                let omega = -c * (1.0 - 0.5 * x.sin());
                let domega = 0.5 * c * (PI / s) * x.cos() / period;
                let theta = -c * period * (p - s / (2.0 * PI) * (1.0 - x.cos()));
                (omega, domega, theta)
            } else {
                let q = p - s;
                let x = PI * q / w;
                let stance_area = -c * period * s * (1.0 - 1.0 / PI);
                let omega = -c + lift * x.sin();
                let domega = lift * (PI / w) * x.cos() / period;
                let theta = stance_area + period * (-c * q + lift * w / PI * (1.0 - x.cos()));
                (omega, domega, theta)
            }
        };
        let theta_heel_strike = -at_phase(s / 2.0).2;
        let n = ((standing_s + strides as f64 * stride_s) * FS).round() as usize;
        let mut walk = ShankWalk {
            omega_rps: Vec::new(),
            acc_t: Vec::new(),
            acc_n: Vec::new(),
        };
        for k in 0..n {
            let t = k as f64 / FS;
            let (omega, domega, theta) = if t < standing_s {
                (0.0, 0.0, standing_theta_rad)
            } else {
                let p = ((t - standing_s) / period + s / 2.0).fract();
                let (omega, domega, dtheta) = at_phase(p);
                (omega, domega, theta_heel_strike + dtheta)
            };
            walk.omega_rps.push(omega);
            walk.acc_t.push(-L * domega + GRAVITY_MPS2 * theta.sin());
            walk.acc_n
                .push(-L * omega * omega + GRAVITY_MPS2 * theta.cos());
        }
        walk
    }

    /// The walk as a sensor turned by `rotation` (columns: t, n, z in sensor
    /// axes) would record it, with optional white noise (deg/s, m/s²).
    fn as_sensor(
        walk: &ShankWalk,
        rotation: &Rotation3<f64>,
        noise: Option<(f64, f64, u64)>,
    ) -> UniformRecording {
        let mut rng = StdRng::seed_from_u64(noise.map_or(0, |n| n.2));
        let gyro_noise = Normal::new(0.0, noise.map_or(0.0, |n| n.0)).unwrap();
        let acc_noise = Normal::new(0.0, noise.map_or(0.0, |n| n.1)).unwrap();
        let mut acc = Vec::new();
        let mut gyr = Vec::new();
        for k in 0..walk.omega_rps.len() {
            let a = rotation * Vector3::new(walk.acc_t[k], walk.acc_n[k], 0.0);
            let g = rotation * Vector3::new(0.0, 0.0, walk.omega_rps[k].to_degrees());
            acc.push([0, 1, 2].map(|i| a[i] + acc_noise.sample(&mut rng)));
            gyr.push([0, 1, 2].map(|i| g[i] + gyro_noise.sample(&mut rng)));
        }
        UniformRecording {
            t0_s: 0.0,
            sample_rate_hz: FS,
            acc_mps2: acc,
            gyr_dps: gyr,
            gaps: vec![],
        }
    }

    fn random_rotation(rng: &mut StdRng) -> Rotation3<f64> {
        let axis = Unit::new_normalize(Vector3::new(
            rng.gen::<f64>() - 0.5,
            rng.gen::<f64>() - 0.5,
            rng.gen::<f64>() - 0.5,
        ));
        Rotation3::from_axis_angle(&axis, rng.gen::<f64>() * 2.0 * PI)
    }

    /// Largest angle, degrees, between the found axes and the true ones.
    fn axis_error_deg(m: &Mounting, rotation: &Rotation3<f64>) -> f64 {
        let truth = rotation.matrix();
        [m.tangential, m.normal, m.sagittal]
            .iter()
            .enumerate()
            .map(|(i, found)| {
                Vector3::from(*found)
                    .angle(&truth.column(i).into_owned())
                    .to_degrees()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn recovers_random_mountings_from_standing_exactly() {
        let walk = shank_walk(2.0, 0.0, 10, 1.1, 0.4, 1.5);
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..20 {
            let rotation = random_rotation(&mut rng);
            let m = find_mounting(
                &as_sensor(&walk, &rotation, None),
                &AlignmentOptions::default(),
            )
            .unwrap();
            assert!(
                matches!(m.gravity_source, GravitySource::QuietStanding { .. }),
                "{:?}",
                m.gravity_source
            );
            let err = axis_error_deg(&m, &rotation);
            assert!(err < 1e-6, "axis error {err}° for {rotation:?}");
        }
    }

    #[test]
    fn recovers_random_mountings_from_mid_stance_without_standing() {
        let walk = shank_walk(0.0, 0.0, 12, 1.1, 0.4, 1.5);
        let mut rng = StdRng::seed_from_u64(11);
        for _ in 0..20 {
            let rotation = random_rotation(&mut rng);
            let m = find_mounting(
                &as_sensor(&walk, &rotation, None),
                &AlignmentOptions::default(),
            )
            .unwrap();
            let GravitySource::MidStance { instants } = m.gravity_source else {
                panic!("expected mid-stance gravity, got {:?}", m.gravity_source)
            };
            assert!(
                instants >= 10,
                "only {instants} mid-stance instants in 12 strides"
            );
            // The sagittal axis is exact; the in-plane tilt is θ at the
            // detected instants plus the pendulum's terms there.
            let z_err = Vector3::from(m.sagittal)
                .angle(&rotation.matrix().column(2).into_owned())
                .to_degrees();
            assert!(z_err < 1e-6, "sagittal axis error {z_err}°");
            let err = axis_error_deg(&m, &rotation);
            assert!(err < 0.01, "axis error {err}°");
        }
    }

    #[test]
    fn slow_hemiparetic_like_gait_with_noise_keeps_the_sign() {
        // Stride 1.8 s, swing 30 %, swing peak ≈ 70 deg/s, stance −11 to −23 deg/s.
        let walk = shank_walk(0.0, 0.0, 8, 1.8, 0.3, 0.4);
        let peak = walk
            .omega_rps
            .iter()
            .cloned()
            .fold(0.0, f64::max)
            .to_degrees();
        assert!(peak < 80.0, "swing peak {peak} deg/s is not slow");
        let mut rng = StdRng::seed_from_u64(3);
        for seed in 0..10 {
            let rotation = random_rotation(&mut rng);
            let rec = as_sensor(&walk, &rotation, Some((2.0, 0.1, seed)));
            let m = find_mounting(&rec, &AlignmentOptions::default()).unwrap();
            let err = axis_error_deg(&m, &rotation);
            assert!(err < 0.5, "axis error {err}° with noise");
            assert!(m.swing_skewness.unwrap() > 0.3);
        }
    }

    #[test]
    fn projection_gives_the_shank_signals_back() {
        let walk = shank_walk(1.5, 0.0, 6, 1.1, 0.4, 1.5);
        let rotation = random_rotation(&mut StdRng::seed_from_u64(5));
        let rec = as_sensor(&walk, &rotation, None);
        let s = find_mounting(&rec, &AlignmentOptions::default())
            .unwrap()
            .project(&rec);
        for k in 0..walk.omega_rps.len() {
            assert!((s.omega_rps[k] - walk.omega_rps[k]).abs() < 1e-9);
            assert!((s.acc_t_mps2[k] - walk.acc_t[k]).abs() < 1e-9);
            assert!((s.acc_n_mps2[k] - walk.acc_n[k]).abs() < 1e-9);
        }
        assert_eq!(s.sample_rate_hz, FS);
    }

    #[test]
    fn unusable_recordings_are_clear_errors() {
        let options = AlignmentOptions::default();
        let constant = |n: usize, gyr: [f64; 3]| UniformRecording {
            t0_s: 0.0,
            sample_rate_hz: FS,
            acc_mps2: vec![[0.0, 9.81, 0.0]; n],
            gyr_dps: vec![gyr; n],
            gaps: vec![],
        };
        let message = |r: Result<Mounting>| match r {
            Err(Error::Analysis { message, .. }) => message,
            other => panic!("expected an analysis error, got {other:?}"),
        };
        assert!(message(find_mounting(&constant(0, [0.0; 3]), &options)).contains("too short"));
        assert!(message(find_mounting(&constant(50, [0.0; 3]), &options)).contains("too short"));
        assert!(
            message(find_mounting(&constant(1000, [1.0, 2.0, 0.5]), &options))
                .contains("no walking")
        );
        // Spinning at a constant rate about the shank axis is not walking in the sagittal plane.
        assert!(find_mounting(&constant(1000, [0.0, 90.0, 0.0]), &options).is_err());
        // A constant rate across the shank has no swing pattern.
        assert!(
            message(find_mounting(&constant(1000, [90.0, 0.0, 0.0]), &options))
                .contains("constant")
        );
        let mut with_nan = constant(1000, [90.0, 0.0, 0.0]);
        with_nan.gyr_dps[500][1] = f64::NAN;
        assert!(message(find_mounting(&with_nan, &options)).contains("5.000 s"));
        let mut bad_rate = constant(1000, [90.0, 0.0, 0.0]);
        bad_rate.sample_rate_hz = 0.0;
        assert!(matches!(
            find_mounting(&bad_rate, &options),
            Err(Error::Option(_))
        ));
        let bad_options = AlignmentOptions {
            min_stride_s: 5.0,
            ..AlignmentOptions::default()
        };
        assert!(matches!(
            find_mounting(&constant(1000, [0.0; 3]), &bad_options),
            Err(Error::Option(_))
        ));
    }

    #[test]
    fn a_still_sensor_lying_flat_is_not_taken_for_standing() {
        // 3 s lying with gravity along the sensor's sagittal axis, then a walk.
        let walk = shank_walk(0.0, 0.0, 10, 1.1, 0.4, 1.5);
        let rotation = Rotation3::identity();
        let mut rec = as_sensor(&walk, &rotation, None);
        let lying = 300;
        rec.acc_mps2.splice(0..0, vec![[0.0, 0.0, 9.81]; lying]);
        rec.gyr_dps.splice(0..0, vec![[0.0; 3]; lying]);
        let m = find_mounting(&rec, &AlignmentOptions::default()).unwrap();
        assert!(
            matches!(m.gravity_source, GravitySource::MidStance { .. }),
            "{:?}",
            m.gravity_source
        );
        assert!(axis_error_deg(&m, &rotation) < 0.5);
    }

    #[test]
    fn manual_mountings_parse_and_reject_nonsense() {
        let m = Mounting::parse(" Up = +X , sagittal=-z ").unwrap();
        assert_eq!(
            (m.normal, m.sagittal, m.tangential),
            ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0])
        );
        assert_eq!(m.gravity_source, GravitySource::Manual);
        let oblique = Mounting::from_axes([0.0, 1.0, 1.0], [1.0, 0.2, 0.0]).unwrap();
        let (t, n, z) = (
            Vector3::from(oblique.tangential),
            Vector3::from(oblique.normal),
            Vector3::from(oblique.sagittal),
        );
        assert!(
            (t.cross(&n) - z).norm() < 1e-12
                && n.dot(&z).abs() < 1e-12
                && (z.norm() - 1.0).abs() < 1e-12
        );
        for bad in [
            "",
            "sagittal=-z",
            "sagittal=-z,up=+z",
            "sagittal=w,up=x",
            "sagittal=-z,up=x,up=y",
            "left=x,up=y",
            "sagittal=1 2,up=x",
            "sagittal=0 0 0,up=x",
            "sagittal=nan 0 1,up=x",
        ] {
            assert!(
                matches!(Mounting::parse(bad), Err(Error::Option(_))),
                "{bad:?} was accepted"
            );
        }
        assert!(Mounting::from_axes([1.0, 0.0, 0.0], [1.0, 0.1, 0.0]).is_err());
    }

    #[test]
    fn description_names_axes_tilt_and_turn() {
        // Sagittal axis turned 20° about the shank (x) from +y towards +z.
        let turn = 20f64.to_radians();
        let m = Mounting::from_axes([0.0, turn.cos(), turn.sin()], [1.0, 0.0, 0.0]).unwrap();
        let text = m.describe();
        assert!(
            text.starts_with(
                "shank axis ≈ +x (tilted 0°), sagittal axis ≈ +y, turned 20° about the shank"
            ),
            "{text}"
        );
        let json = serde_json::to_string(&m).unwrap();
        assert!(
            json.contains("\"gravity_source\":{\"kind\":\"manual\"}"),
            "{json}"
        );
    }

    // ---- Real recordings (shared/data, see its README.md) ----

    use crate::io::test_data::{shared_data, table};
    use crate::io::{read_recordings, ColumnMapping, Recordings};
    use crate::recording::ImuRecording;

    /// The file `shared/data/<relative>` and its sensors, read by
    /// `crate::io` with `mapping` (detection when `None`); `None` when the
    /// data folder is absent.
    fn read_shared(
        relative: &str,
        mapping: Option<&ColumnMapping>,
    ) -> Option<(Vec<u8>, Recordings)> {
        let bytes = shared_data(relative)?;
        let recordings = read_recordings(relative, &bytes, mapping).unwrap();
        Some((bytes, recordings))
    }

    /// One sensor of these 100 Hz exports sample for sample (they have no
    /// dropped rows), on a grid starting at 0.
    fn at_fs(recording: Option<&ImuRecording>) -> UniformRecording {
        let recording = recording.expect("the sensor is in the file");
        UniformRecording {
            t0_s: 0.0,
            sample_rate_hz: FS,
            acc_mps2: recording.acc_mps2.clone(),
            gyr_dps: recording.gyr_dps.clone(),
            gaps: vec![],
        }
    }

    /// The mounting of a real shank sensor (`label` names it in messages),
    /// asserting what every recording here shares (data README): sensor x
    /// within 25° of the shank axis, the sagittal axis mostly along sensor
    /// axis `sagittal_axis` (that component above 0.75), and — when
    /// `from_standing` — gravity taken from the opening quiet standing.
    fn real_shank_mounting(
        rec: &UniformRecording,
        options: &AlignmentOptions,
        sagittal_axis: usize,
        from_standing: bool,
        label: &str,
    ) -> Mounting {
        let m = find_mounting(rec, options).unwrap();
        let d = m.describe();
        eprintln!("{label}: {d}");
        if from_standing {
            assert!(
                matches!(m.gravity_source, GravitySource::QuietStanding { .. }),
                "{label}: {d}"
            );
        }
        assert!(
            angle_to_axis_deg(m.normal, [1.0, 0.0, 0.0]) < 25.0,
            "{label}: {d}"
        );
        assert!(m.sagittal[sagittal_axis].abs() > 0.75, "{label}: {d}");
        m
    }

    fn angle_to_axis_deg(v: [f64; 3], axis: [f64; 3]) -> f64 {
        Vector3::from(v).angle(&Vector3::from(axis)).to_degrees()
    }

    #[test]
    fn movingreality_front_of_tibia_sensors() {
        // One trial per subject; MR003 is the subject whose paretic leg
        // rotates most about the shank.
        for trial in [
            "1019_MR001_2FB",
            "1019_MR002_FBIC",
            "1019_MR003_2FB",
            "1019_MR004_FBPO",
        ] {
            let Some((_, read)) = read_shared(&format!("movingreality/{trial}.csv.gz"), None)
            else {
                return;
            };
            let mut sagittal_y = Vec::new();
            for (leg, recording) in [("left", &read.left), ("right", &read.right)] {
                let rec = at_fs(recording.as_ref());
                let label = format!("{trial} {leg}");
                let options = AlignmentOptions::default();
                let m = real_shank_mounting(&rec, &options, 1, false, &label);
                let d = m.describe();
                assert!(m.swing_skewness.unwrap() > 0.2, "{label}: {d}");
                // Independent check of the sign: the Xsens MTw's z axis is
                // the normal of its case, pointing away from the skin, so on
                // the front of the tibia it points forward, along t. With
                // the sign of z flipped, t would point backward. (0.5, not
                // 1: some sensors are turned up to 39° about the shank.)
                assert!(
                    m.tangential[2] > 0.5,
                    "{trial} {leg}: t = {:?}",
                    m.tangential
                );
                sagittal_y.push(m.sagittal[1]);
            }
            // Both sensors sit the same way on the front of the tibiae, so
            // the subject's right is the same sensor direction on both legs.
            assert!(
                sagittal_y[0].signum() == sagittal_y[1].signum(),
                "{trial}: {sagittal_y:?}"
            );
        }
    }

    /// Marpino: lateral sensors, recordings start with standing, and the feet
    /// carry toe and heel pressure sensors. Truth for the sign: at every
    /// swing peak of ω the foot is in the air, so both its toe and heel
    /// pressures are below the middle of their range (between the 5th and
    /// 95th percentiles over the trial; medians do not work, some people
    /// stand on their heels with the toe sensor unloaded); with the sign
    /// flipped the "peaks" would fall on heel strike and push-off, where one
    /// of the two is loaded.
    #[test]
    fn marpino_swing_peaks_fall_where_the_foot_is_unloaded() {
        // (trial, whether its pressure sensors work: in the two Disability
        // trials they sit saturated at 4092–4094 counts throughout).
        let trials = [
            ("Young__20180518_1", true),
            ("Young__20180518_4", true),
            ("Elderly__20180403_3", true),
            ("Elderly__20180605_4", true),
            ("Additional__Marzia__13", true),
            ("Additional__Disability__Disability1", false),
        ];
        let options = AlignmentOptions::default();
        let marpino = ColumnMapping::marpino_shanks();
        for (trial, pressure_truth) in trials {
            let relative = format!("marpino/{trial}.csv.gz");
            let Some((bytes, read)) = read_shared(&relative, Some(&marpino)) else {
                return;
            };
            let mut sagittal_z = Vec::new();
            for (shank, foot, recording) in [
                ("lshank", "lfoot", &read.left),
                ("rshank", "rfoot", &read.right),
            ] {
                let rec = at_fs(recording.as_ref());
                let m = real_shank_mounting(&rec, &options, 2, true, &format!("{trial} {shank}"));
                sagittal_z.push(m.sagittal[2]);

                if pressure_truth {
                    let (toe, heel) = (format!("{foot}_ext1"), format!("{foot}_ext2"));
                    let pressure = table::named_columns(&relative, &bytes, &[&toe, &heel]);
                    let loaded_above: Vec<f64> = pressure
                        .iter()
                        .map(|p| 0.5 * (quantile(p, 0.05).unwrap() + quantile(p, 0.95).unwrap()))
                        .collect();
                    let omega_dps: Vec<f64> = m
                        .project(&rec)
                        .omega_rps
                        .iter()
                        .map(|w| w.to_degrees())
                        .collect();
                    let filtered = ZeroPhaseLowPass::new(options.segmentation_cutoff_hz, FS)
                        .unwrap()
                        .apply(&omega_dps)
                        .unwrap();
                    let peaks = swing_peaks(&filtered, FS, &options);
                    let airborne = peaks
                        .iter()
                        .filter(|&&k| (0..2).all(|p| pressure[p][k] < loaded_above[p]))
                        .count();
                    eprintln!(
                        "  {airborne} of {} swing peaks with the foot unloaded",
                        peaks.len()
                    );
                    assert!(
                        peaks.len() >= 3,
                        "{trial} {shank}: {} swing peaks",
                        peaks.len()
                    );
                    assert_eq!(airborne, peaks.len(), "{trial} {shank}");
                }
            }
            // Mirror-image lateral mountings: the subject's right is +z on
            // one sensor and −z on the other (data README).
            assert!(
                sagittal_z[0].signum() != sagittal_z[1].signum(),
                "{trial}: {sagittal_z:?}"
            );
        }
    }

    /// tenmeter: lateral MPU9250 sensors, x along the shank, y the sagittal
    /// axis; each recording starts with standing. (The gyro scale question
    /// in the data README does not affect the mounting: it scales ω only.)
    #[test]
    fn tenmeter_lateral_sensors() {
        let options = AlignmentOptions::default();
        for trial in [
            "NO1_Shank-left_IMU_10",
            "NO1_Shank-right_IMU_3",
            "NO4_Shank-left_IMU_4",
            "NO8_Shank-right_IMU_11",
            "NO10_Shank-right_IMU_5",
        ] {
            let relative = format!("tenmeter/{trial}.csv.gz");
            let Some(bytes) = shared_data(&relative) else {
                return;
            };
            // The sample counter carries no rate: 100 Hz (data README).
            let mut mapping = crate::io::detect_layout(&relative, &bytes)
                .unwrap()
                .mapping();
            mapping.set_missing_rate_hz(FS);
            let read = read_recordings(&relative, &bytes, Some(&mapping)).unwrap();
            let rec = at_fs(read.single.as_ref());
            real_shank_mounting(&rec, &options, 1, true, trial);
        }
    }

    #[test]
    fn mid_stance_can_be_preferred_over_a_leaning_stance() {
        // Standing with the shank leaning 6° forward, as people do; the
        // thesis' θ = 0 is at mid-stance.
        let lean_deg: f64 = 6.0;
        let walk = shank_walk(2.0, lean_deg.to_radians(), 10, 1.1, 0.4, 1.5);
        let rotation = random_rotation(&mut StdRng::seed_from_u64(17));
        let rec = as_sensor(&walk, &rotation, None);
        let standing = find_mounting(&rec, &AlignmentOptions::default()).unwrap();
        assert!((axis_error_deg(&standing, &rotation) - lean_deg).abs() < 1e-6);
        let options = AlignmentOptions {
            prefer_mid_stance: true,
            ..AlignmentOptions::default()
        };
        let mid = find_mounting(&rec, &options).unwrap();
        assert!(matches!(
            mid.gravity_source,
            GravitySource::MidStance { .. }
        ));
        assert!(axis_error_deg(&mid, &rotation) < 0.01);
        // Too few strides for mid-stance: standing is the fallback.
        let short = as_sensor(&shank_walk(2.0, 0.0, 2, 1.1, 0.4, 1.5), &rotation, None);
        let fallback = find_mounting(&short, &options).unwrap();
        assert!(matches!(
            fallback.gravity_source,
            GravitySource::QuietStanding { .. }
        ));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Whatever the samples and rate, alignment returns a mounting or an
        /// error; it never panics.
        #[test]
        fn never_panics_on_arbitrary_samples(
            samples in proptest::collection::vec(
                (proptest::array::uniform3(-1e6f64..1e6), proptest::array::uniform3(-2e3f64..2e3)),
                0..400,
            ),
            sample_rate_hz in proptest::prop_oneof![Just(100.0), 0.5f64..500.0],
        ) {
            let rec = UniformRecording {
                t0_s: 0.0,
                sample_rate_hz,
                acc_mps2: samples.iter().map(|s| s.0).collect(),
                gyr_dps: samples.iter().map(|s| s.1).collect(),
                gaps: vec![],
            };
            if let Ok(m) = find_mounting(&rec, &AlignmentOptions::default()) {
                let z = Vector3::from(m.sagittal);
                proptest::prop_assert!((z.norm() - 1.0).abs() < 1e-9);
                proptest::prop_assert!(m.describe().contains("sagittal axis"));
            }
        }
    }
}
