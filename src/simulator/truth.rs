//! Ground truth of a simulated walk, serialisable as a JSON truth file beside
//! the CSV. Stride quantities follow the definitions of `docs/conventions.md`
//! §4 (Yang 2011, §4.2.5): a stride runs between consecutive mid-stance
//! shank-vertical instants of one leg, swing = toe off → heel strike inside
//! it, stance = the rest.

use serde::{Deserialize, Serialize};

use crate::recording::Leg;

/// One stride of one leg, exactly as the estimator should report it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrideTruth {
    /// Mid-stance shank-vertical instant (θ = 0) that opens the stride, s.
    pub start_s: f64,
    /// The next mid-stance shank-vertical instant of the same leg, s.
    pub end_s: f64,
    /// `end_s − start_s`, s.
    pub duration_s: f64,
    /// |mean sensor velocity| = |p(end) − p(start)| / duration, m/s.
    pub speed_mps: f64,
    /// `speed_mps × duration_s`, m.
    pub stride_length_m: f64,
    /// 100 · v̄_y / v̄_x, % grade.
    pub incline_pct: f64,
    /// Toe off inside the stride, s.
    pub toe_off_s: f64,
    /// Heel strike inside the stride, s.
    pub heel_strike_s: f64,
    /// Duration minus swing, s.
    pub stance_s: f64,
    /// Toe off → heel strike, s.
    pub swing_s: f64,
    /// 100 · stance / duration, %.
    pub stance_pct: f64,
    /// 100 · swing / duration, %.
    pub swing_pct: f64,
    /// Stance / swing ratio.
    pub ssr: f64,
    /// False for gait initiation and termination strides.
    pub steady: bool,
}

/// Everything known about one leg's sensor and strides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegTruth {
    /// Distance from the ankle to the sensor along the shank, m.
    pub sensor_to_ankle_m: f64,
    /// Distance of the sensor in front of the shank axis, m.
    #[serde(default)]
    pub sensor_forward_m: f64,
    /// Distance of the sensor out from the shank axis, lateral positive
    /// (along z for the right leg, −z for the left), m. Left out of the
    /// file when 0, so truth files written before it read and write the same.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sensor_lateral_m: f64,
    /// Rotation actually used (preset × misalignment): row i is sensor axis i
    /// in shank coordinates (t, n, z), so `v_sensor = mounting · v_shank`.
    pub mounting: [[f64; 3]; 3],
    /// Accelerometer bias at the start of the trial, sensor axes, m/s².
    pub acc_bias_mps2: [f64; 3],
    /// Gyro bias at the start of the trial, sensor axes, deg/s.
    pub gyr_bias_dps: [f64; 3],
    /// Accelerometer scale factor per sensor axis (1 = exact).
    pub acc_scale: [f64; 3],
    /// Gyro scale factor per sensor axis (1 = exact).
    pub gyr_scale: [f64; 3],
    /// Number of nominal sample instants this leg dropped.
    pub dropped_samples: usize,
    /// Complete strides inside the recording, in time order.
    pub strides: Vec<StrideTruth>,
}

/// Trial-level truth over the steady strides of both legs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialTruth {
    /// Σ stride length / Σ duration over steady strides of both legs, m/s.
    pub speed_mps: f64,
    /// Walking inclination, % grade.
    pub incline_pct: f64,
    /// Mean steady stride length, paretic / non-paretic for hemiparetic gait,
    /// otherwise left / right (conventions §4).
    pub slr: f64,
    /// The paretic leg of a hemiparetic gait.
    pub paretic: Option<Leg>,
}

/// The full truth file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Nominal sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Left leg.
    pub left: LegTruth,
    /// Right leg.
    pub right: LegTruth,
    /// Over both legs.
    pub trial: TrialTruth,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl LegTruth {
    /// The steady strides: gait initiation and termination left out.
    pub fn steady_strides(&self) -> impl Iterator<Item = &StrideTruth> {
        self.strides.iter().filter(|s| s.steady)
    }
}

impl Truth {
    /// The truth of one leg.
    pub fn leg(&self, leg: Leg) -> &LegTruth {
        match leg {
            Leg::Left => &self.left,
            Leg::Right => &self.right,
        }
    }
}
