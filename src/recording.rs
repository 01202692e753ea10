//! The data types that flow through the pipeline: raw samples as read,
//! samples on a uniform time grid, and the sagittal-plane signals the
//! estimation works on (conventions §1).

use serde::{Deserialize, Serialize};

/// Which shank a sensor is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Leg {
    Left,
    Right,
}

impl Leg {
    pub const BOTH: [Leg; 2] = [Leg::Left, Leg::Right];

    pub fn name(self) -> &'static str {
        match self {
            Leg::Left => "left",
            Leg::Right => "right",
        }
    }

    /// 0 for left, 1 for right: the leg's slot in per-leg arrays.
    pub fn index(self) -> usize {
        match self {
            Leg::Left => 0,
            Leg::Right => 1,
        }
    }

    pub fn other(self) -> Leg {
        match self {
            Leg::Left => Leg::Right,
            Leg::Right => Leg::Left,
        }
    }
}

impl std::fmt::Display for Leg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Leg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "left" | "l" => Ok(Leg::Left),
            "right" | "r" => Ok(Leg::Right),
            other => Err(format!("unknown leg '{other}' (expected left or right)")),
        }
    }
}

/// One sensor's samples as recorded: possibly irregular time stamps, in the
/// sensor's own axes, SI accelerations and gyro in deg/s (conventions §2).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImuRecording {
    /// Time stamps, seconds, strictly increasing.
    pub time_s: Vec<f64>,
    /// Specific force, m/s², sensor axes.
    pub acc_mps2: Vec<[f64; 3]>,
    /// Angular rate, deg/s, sensor axes.
    pub gyr_dps: Vec<[f64; 3]>,
}

impl ImuRecording {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    pub fn push(&mut self, time_s: f64, acc_mps2: [f64; 3], gyr_dps: [f64; 3]) {
        self.time_s.push(time_s);
        self.acc_mps2.push(acc_mps2);
        self.gyr_dps.push(gyr_dps);
    }
}

/// A stretch of the time axis where samples were missing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// Time of the last sample before the gap, s.
    pub start_s: f64,
    /// Time of the first sample after the gap, s.
    pub end_s: f64,
    /// Whether the gap was short enough to be filled by interpolation.
    /// Strides overlapping an unbridged gap are rejected.
    pub bridged: bool,
}

/// Samples on a uniform grid `t0_s + k / sample_rate_hz`, sensor axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformRecording {
    pub t0_s: f64,
    pub sample_rate_hz: f64,
    pub acc_mps2: Vec<[f64; 3]>,
    pub gyr_dps: Vec<[f64; 3]>,
    /// Where the input had missing samples (interpolated or not).
    pub gaps: Vec<Gap>,
}

impl UniformRecording {
    pub fn len(&self) -> usize {
        self.acc_mps2.len()
    }

    pub fn is_empty(&self) -> bool {
        self.acc_mps2.is_empty()
    }

    pub fn dt_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    pub fn time_at(&self, index: usize) -> f64 {
        self.t0_s + index as f64 / self.sample_rate_hz
    }
}

/// Sagittal-plane shank signals after alignment (conventions §1): the
/// tangential and normal specific force and the sagittal angular rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SagittalSignals {
    pub t0_s: f64,
    pub sample_rate_hz: f64,
    /// ω = dθ/dt, rad/s, positive peak in mid-swing.
    pub omega_rps: Vec<f64>,
    /// a_t: specific force along the shank's fore-aft axis, m/s².
    pub acc_t_mps2: Vec<f64>,
    /// a_n: specific force along the shank (ankle → knee), m/s².
    pub acc_n_mps2: Vec<f64>,
    /// Angular rate about the shank's fore-aft (t) and long (n) axes,
    /// rad/s: the motion out of the sagittal plane, from which a stride's
    /// change of heading comes ([`crate::activity`]). Empty when not
    /// known (signals made without a 3-axis gyro).
    #[serde(default)]
    pub off_plane_rps: Vec<[f64; 2]>,
    /// Specific force along z (to the subject's right), m/s²: with
    /// `off_plane_rps`, what a stride integrated in 3-D needs
    /// ([`crate::stride3d`]). Empty when not known.
    #[serde(default)]
    pub acc_z_mps2: Vec<f64>,
    /// Gaps carried over from the uniform recording.
    pub gaps: Vec<Gap>,
}

impl SagittalSignals {
    pub fn len(&self) -> usize {
        self.omega_rps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega_rps.is_empty()
    }

    pub fn dt_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    pub fn time_at(&self, index: usize) -> f64 {
        self.t0_s + index as f64 / self.sample_rate_hz
    }
}
