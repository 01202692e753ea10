//! One walking bout of free living — from standing to standing, with
//! varied speed, ramps, a flight of stairs, deliberate turns and gentle
//! curves — or a bout of shuffling or running, laid out as exact shank
//! kinematics of both legs.
//!
//! The bout is planned in steps, left and right alternating (step k lands
//! in left stride k/2 for even k, right stride (k − 1)/2 for odd k). Each
//! step's placement P_k (forward, along the path) and floor height H_k are
//! chosen first; a leg's stride then runs from its placement P_{k−2} to
//! P_k, rising H_k − H_{k−2}. So a stride's length is the sum of two
//! consecutive steps, the feet never drift apart over a long bout, and on
//! stairs every step lands on a tread (rise 0.17 m, going 0.28 m, ≈ 61 %
//! grade; step over step, one riser per step). Each leg's stride is then
//! the sagittal walk of [`crate::simulator`] (`plan_leg`: ω key points of
//! Yang 2011 Fig. 3.2, the ankle still around mid-stance, the knee on a
//! quintic path in swing), which keeps the inverted pendulum exact at
//! every mid-stance, on stairs too.
//!
//! Turns and curves bend the sagittal walk onto a [`WalkPath`]: the shank's
//! heading is the path's heading at its ankle, so it changes only while the
//! foot swings and each stance stays still. With the sagittal orientation
//! R_s (angle, ab/adduction, axial rotation) and heading ψ the shank's
//! orientation is R = Ry(ψ)·R_s, its body rate Ω = Ω_s + ψ̇·R_sᵀe_y and
//! Ω̇ = Ω̇_s + ψ̈·R_sᵀe_y − ψ̇·Ω_s × R_sᵀe_y; for θ alone, Ω =
//! (ψ̇ sin θ, ψ̇ cos θ, θ̇) in (t, n, z).

use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::path::{HeadingChange, WalkPath};
use super::pose::{heading_rotation, shank_orientation, Pose, ShankState};
use crate::error::{Error, Result};
use crate::recording::Leg;
use crate::result::StairDirection;
use crate::simulator::gait::{
    draw, nominal_stride_time_s, plan_leg, Cycle, CycleKind, GaitInputs, LegPlan, KNEE_LIFT_M,
};
use crate::simulator::sensor::{ShankAngles, ShankRotation};
use crate::simulator::{EventLags, GaitPattern, OutOfPlane, StrideTruth, Variability};

/// Stair rise, m, and going, m: a common domestic stair (building codes
/// allow rises up to 0.19–0.22 m and goings from 0.22–0.25 m).
pub(crate) const STAIR_RISE_M: f64 = 0.17;
pub(crate) const STAIR_GOING_M: f64 = 0.28;
/// Lateral distance between the feet, m (adult step width ≈ 0.1 m).
const STEP_WIDTH_M: f64 = 0.1;
/// Quiet standing inside the bout's plan before the first and after the
/// last stride, s.
const STANDING_S: f64 = 0.5;
/// Stride times on stairs, s (stair cadence ≈ 85–110 steps/min).
const STAIR_STRIDE_S: [f64; 2] = [1.1, 1.4];
/// Speed in a deliberate turn relative to the bout's (people slow down to
/// turn).
const TURN_SPEED_FACTOR: f64 = 0.8;
/// Shuffling: stride length, m, and stride time, s. Steps too short to
/// be walking: below the 0.15 m floor the Mobilise-D consensus puts on a
/// walking stride (its stride selection rules, `mobgap`).
const SHUFFLE_STRIDE_M: [f64; 2] = [0.05, 0.14];

const SHUFFLE_STRIDE_S: [f64; 2] = [1.0, 1.4];
/// Shuffling keeps the foot near the floor (knee lift, m) with a small
/// shank swing (factor on every ω level) and a long stance (share).
const SHUFFLE_KNEE_LIFT_M: f64 = 0.01;
const SHUFFLE_OMEGA_SCALE: f64 = 0.4;
const SHUFFLE_STANCE: f64 = 0.7;
/// Running: stance share (≈ 35–40 % of the stride at jogging speeds) and a
/// higher knee lift, m.
const RUNNING_STANCE: f64 = 0.38;
const RUNNING_KNEE_LIFT_M: f64 = 0.08;

/// What kind of stepping a bout is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BoutKind {
    Walking,
    Shuffling,
    Running,
}

/// A flight of stairs inside a walking bout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct StairFlight {
    /// Number of risers (each step climbs one).
    pub risers: usize,
    pub direction: StairDirection,
}

/// How often a walking bout turns, curves and slopes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathMix {
    /// Deliberate turns (45–180° over 1–3 strides) per 100 strides.
    pub turns_per_100_strides: f64,
    /// Share of strides on gentle curves (10–40° over 4–10 strides).
    pub curve_share: f64,
    /// Share of strides on ramps (±2–8 % grade over 4–15 strides).
    pub slope_share: f64,
}

/// A bout as the day plan keeps it: small, and laid out again identically
/// from its seed whenever its samples are generated.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BoutSpec {
    pub kind: BoutKind,
    pub seed: u64,
    /// Steady strides per leg, ≥ 1 (plus gait initiation and termination).
    pub steady_strides: usize,
    /// The bout's walking speed, m/s (or running speed).
    pub speed_mps: f64,
    pub stairs: Option<StairFlight>,
    pub path_mix: PathMix,
}

/// The gait of the person, shared by every bout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GaitStyle {
    pub pattern: GaitPattern,
    pub lags: EventLags,
    pub variability: Variability,
    pub out_of_plane: OutOfPlane,
}

/// Where a bout starts: the midpoint between the feet (world, m; y is the
/// floor) and the direction the person faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub centre: Vector3<f64>,
    pub heading_rad: f64,
}

impl Placement {
    /// The standing pose of leg `leg_index` (0 left, 1 right) here.
    pub fn standing(&self, leg_index: usize) -> Pose {
        Pose {
            ankle: self.centre
                + heading_rotation(self.heading_rad) * Vector3::new(0.0, 0.0, lateral_m(leg_index)),
            orientation: shank_orientation(self.heading_rad, 0.0, 0.0, 0.0),
        }
    }
}

fn lateral_m(leg_index: usize) -> f64 {
    if leg_index == 0 {
        -0.5 * STEP_WIDTH_M
    } else {
        0.5 * STEP_WIDTH_M
    }
}

/// What the truth records of a stride beyond its [`StrideTruth`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StrideMarks {
    pub turning: bool,
    pub heading_change_deg: f64,
    pub stairs: Option<StairDirection>,
}

/// A laid-out bout.
#[derive(Debug, Clone)]
pub(crate) struct Bout {
    legs: [LegPlan; 2],
    path: WalkPath,
    floor_m: f64,
    out_of_plane: OutOfPlane,
    sample_rate_hz: f64,
    /// Samples the bout's plan spans (standing at both ends included).
    pub sample_count: usize,
    /// Per leg: every stride (times local to the bout, geometry in the
    /// world) with its marks.
    pub strides: [Vec<(StrideTruth, StrideMarks)>; 2],
    /// Where the person stands at the end.
    pub end: Placement,
}

/// The planned steps of a bout: placements, floor heights and stride
/// targets.
struct StepPlan {
    /// Left boundaries (sample indices) of the bout's left strides.
    left_bounds: Vec<i64>,
    right_bounds: Vec<i64>,
    placements: Vec<f64>,
    heights: Vec<f64>,
    changes: Vec<HeadingChange>,
    last_sample: i64,
}

/// A labelled run of steady strides (1-based left stride indices).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stretch {
    Turn { change_rad: f64 },
    Curve { change_rad: f64 },
    Ramp { grade: f64 },
}

fn uniform(rng: &mut StdRng, range: [f64; 2]) -> f64 {
    rng.gen_range(range[0]..=range[1])
}

impl BoutSpec {
    /// Lays the bout out from `start` on the grid of `sample_rate_hz`, the
    /// sensors `sensor_points` (shank frame, per leg) giving the stride
    /// truth's sensor displacement.
    pub fn build(
        &self,
        style: &GaitStyle,
        sample_rate_hz: f64,
        start: Placement,
        sensor_points: &[Vector3<f64>; 2],
    ) -> Result<Bout> {
        let fs = sample_rate_hz;
        let n = self.steady_strides;
        if n == 0 {
            return Err(Error::Option(
                "internal: a bout needs a steady stride".into(),
            ));
        }
        let mut rng = StdRng::seed_from_u64(self.seed);
        let steps = self.plan_steps(style, fs, &mut rng)?;
        let (knee_lift_m, stance_fraction, omega_scale) = match self.kind {
            BoutKind::Walking => (KNEE_LIFT_M, None, 1.0),
            BoutKind::Shuffling => (
                SHUFFLE_KNEE_LIFT_M,
                Some(SHUFFLE_STANCE),
                SHUFFLE_OMEGA_SCALE,
            ),
            BoutKind::Running => (RUNNING_KNEE_LIFT_M, Some(RUNNING_STANCE), 1.0),
        };
        let inputs = GaitInputs {
            sample_rate_hz: fs,
            speed_mps: self.speed_mps,
            incline_pct: 0.0,
            steady_strides: n,
            standing_s: STANDING_S,
            pattern: style.pattern,
            lags: style.lags,
            variability: style.variability,
            midstance_offset_s: 0.0,
            stance_roll_m: 0.0,
            heel_rise: None,
            knee_lift_m,
            stance_fraction,
            omega_scale,
        };
        let mut legs = Vec::with_capacity(2);
        for (leg_index, leg) in Leg::BOTH.into_iter().enumerate() {
            let bounds = if leg_index == 0 {
                &steps.left_bounds
            } else {
                &steps.right_bounds
            };
            let last_cycle = bounds.len() - 2;
            let cycles: Vec<Cycle> = bounds
                .windows(2)
                .enumerate()
                .map(|(i, w)| {
                    // Leg `leg_index`'s stride i lands step 2i + leg_index,
                    // from the same leg's previous step.
                    let k = 2 * i + leg_index;
                    let (from_x, from_y) = match k.checked_sub(2) {
                        Some(j) => (steps.placements[j], steps.heights[j]),
                        None => (0.0, 0.0),
                    };
                    let kind = match i {
                        0 => CycleKind::Start,
                        i if i == last_cycle => CycleKind::Stop,
                        _ => CycleKind::Steady,
                    };
                    let duration_s = (w[1] - w[0]) as f64 / fs;
                    let reference_s = match kind {
                        CycleKind::Steady => duration_s,
                        _ => self.nominal_stride_s(),
                    };
                    Cycle {
                        start: w[0],
                        end: w[1],
                        kind,
                        distance_m: steps.placements[k] - from_x,
                        rise_m: steps.heights[k] - from_y,
                        reference_s,
                    }
                })
                .collect();
            legs.push(plan_leg(leg, &cycles, &inputs, steps.last_sample)?);
        }
        let [left, right]: [LegPlan; 2] = legs
            .try_into()
            .map_err(|_| Error::Option("internal: expected two legs".into()))?;
        // The path is horizontal at height 0; the floor is added on placing.
        let ground = Vector3::new(start.centre.x, 0.0, start.centre.z);
        let path = WalkPath::new(ground, start.heading_rad, steps.changes);
        let last = steps.placements.len() - 1;
        let end_x = steps.placements[last];
        let mut bout = Bout {
            legs: [left, right],
            floor_m: start.centre.y,
            out_of_plane: style.out_of_plane,
            sample_rate_hz: fs,
            sample_count: (steps.last_sample + 1) as usize,
            strides: [Vec::new(), Vec::new()],
            end: Placement {
                centre: path.centre(end_x) + Vector3::y() * (start.centre.y + steps.heights[last]),
                heading_rad: path
                    .heading(end_x)
                    .heading_rad
                    .rem_euclid(std::f64::consts::TAU),
            },
            path,
        };
        let strides = [0, 1].map(|i| bout.stride_truth(i, &sensor_points[i]));
        bout.strides = strides;
        Ok(bout)
    }

    /// Stride time of gait initiation and termination, s.
    fn nominal_stride_s(&self) -> f64 {
        match self.kind {
            BoutKind::Shuffling => 0.5 * (SHUFFLE_STRIDE_S[0] + SHUFFLE_STRIDE_S[1]),
            BoutKind::Walking | BoutKind::Running => nominal_stride_time_s(self.speed_mps),
        }
    }

    /// Which left strides (1-based, steady) carry which stretch, and where
    /// the stair flight's first step is.
    fn label_strides(&self, rng: &mut StdRng) -> (Vec<Option<Stretch>>, Option<usize>) {
        let n = self.steady_strides;
        let mut labels = vec![None; n + 1];
        // The flight: at least 3 strides of approach and 2 after the landing.
        let first_stair_step = self.stairs.and_then(|flight| {
            let lo = 6;
            let hi = (2 * n + 2).checked_sub(flight.risers + 4)?;
            (hi >= lo).then(|| rng.gen_range(lo..=hi))
        });
        let stair_strides = |i: usize| match (first_stair_step, self.stairs) {
            // Left stride i spans steps 2i − 1 … 2i + 1 of both legs.
            (Some(k), Some(flight)) => 2 * i + 2 >= k && 2 * i <= k + flight.risers + 1,
            _ => false,
        };
        if self.kind != BoutKind::Walking {
            return (labels, first_stair_step);
        }
        let mix = self.path_mix;
        let mut i = 2;
        while i < n {
            let u: f64 = rng.gen();
            let turn_p = mix.turns_per_100_strides / 100.0;
            let (length, stretch) = if u < turn_p {
                let angle_deg: f64 = match rng.gen_range(0..20) {
                    0..=3 => 45.0,
                    4..=11 => 90.0,
                    12..=14 => 135.0,
                    _ => 180.0,
                };
                let length = if angle_deg <= 90.0 {
                    rng.gen_range(1..=2)
                } else {
                    rng.gen_range(2..=3)
                };
                let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                let change_rad = sign * angle_deg.to_radians();
                (length, Stretch::Turn { change_rad })
            } else if u < turn_p + mix.curve_share / 7.0 {
                let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                let change_rad = sign * uniform(rng, [10.0, 40.0]).to_radians();
                (rng.gen_range(4..=10), Stretch::Curve { change_rad })
            } else if u < turn_p + mix.curve_share / 7.0 + mix.slope_share / 9.5 {
                let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                let grade = sign * uniform(rng, [0.02, 0.08]);
                (rng.gen_range(4..=15), Stretch::Ramp { grade })
            } else {
                i += 1;
                continue;
            };
            let end = (i + length).min(n);
            if (i..end).any(stair_strides) {
                i += 1;
                continue;
            }
            for label in &mut labels[i..end] {
                *label = Some(stretch);
            }
            i = end + 1;
        }
        (labels, first_stair_step)
    }

    fn plan_steps(&self, style: &GaitStyle, fs: f64, rng: &mut StdRng) -> Result<StepPlan> {
        let n = self.steady_strides;
        let (labels, first_stair_step) = self.label_strides(rng);
        let cv = style.variability;
        let on_stairs = |k: usize| match (first_stair_step, self.stairs) {
            (Some(first), Some(flight)) => (first..first + flight.risers).contains(&k),
            _ => false,
        };
        let stair_stride_s = uniform(rng, STAIR_STRIDE_S);
        let shuffle = [
            uniform(rng, SHUFFLE_STRIDE_M),
            uniform(rng, SHUFFLE_STRIDE_S),
        ];
        let speed_of = |i: usize| match labels.get(i).copied().flatten() {
            Some(Stretch::Turn { .. }) => self.speed_mps * TURN_SPEED_FACTOR,
            _ => self.speed_mps,
        };
        let stride_s_of = |i: usize, rng: &mut StdRng| {
            if (on_stairs(2 * i) || on_stairs(2 * i + 1)) && self.kind == BoutKind::Walking {
                stair_stride_s * draw(rng, cv.stride_time_cv)
            } else if self.kind == BoutKind::Shuffling {
                shuffle[1] * draw(rng, cv.stride_time_cv)
            } else {
                nominal_stride_time_s(speed_of(i)) * draw(rng, cv.stride_time_cv)
            }
        };
        // Left boundaries: standing, initiation, n steady, termination.
        let samples = |s: f64| (s * fs).round() as i64;
        let standing = samples(STANDING_S).max(1);
        let nominal = samples(self.nominal_stride_s());
        let mut left_bounds = vec![standing, standing + nominal];
        for i in 1..=n {
            let last = left_bounds[left_bounds.len() - 1];
            left_bounds.push(last + samples(stride_s_of(i, rng)).max(2));
        }
        let last = left_bounds[left_bounds.len() - 1];
        left_bounds.push(last + nominal);
        let mut right_bounds = vec![standing];
        right_bounds.extend(
            left_bounds
                .windows(2)
                .skip(1)
                .map(|w| (w[0] + w[1]).div_euclid(2)),
        );
        let last_right = right_bounds[right_bounds.len() - 1];
        right_bounds.push(last_right + nominal);
        let last_sample = last_right + nominal + standing;

        // Steps 0 … 2n + 3: step k is the landing of left stride k/2 (even
        // k) or right stride (k − 1)/2 (odd k).
        let step_count = 2 * n + 4;
        let duration_of_step = |k: usize| {
            let (bounds, i) = if k % 2 == 0 {
                (&left_bounds, k / 2)
            } else {
                (&right_bounds, k / 2)
            };
            (bounds[i + 1] - bounds[i]) as f64 / fs
        };
        let mut placements = Vec::with_capacity(step_count);
        let mut heights = Vec::with_capacity(step_count);
        let (mut at, mut height) = (0.0, 0.0);
        for k in 0..step_count {
            let stride = (k / 2).clamp(1, n);
            let initiation_or_termination = k < 2 || k >= 2 * n + 2;
            let step = if k == step_count - 1 {
                // The closing step brings the right foot beside the left.
                0.0
            } else if initiation_or_termination {
                0.5 * speed_of(stride) * self.nominal_stride_s()
            } else if self.kind == BoutKind::Shuffling {
                0.5 * shuffle[0] * draw(rng, cv.speed_cv)
            } else {
                0.5 * speed_of(stride) * duration_of_step(k) * draw(rng, cv.speed_cv)
            };
            match (first_stair_step, self.stairs) {
                (Some(first), Some(flight)) if on_stairs(k) => {
                    let j = (k - first + 1) as f64;
                    let sign = match flight.direction {
                        StairDirection::Up => 1.0,
                        StairDirection::Down => -1.0,
                    };
                    let base = first.saturating_sub(1);
                    at = placements.get(base).copied().unwrap_or(0.0) + j * STAIR_GOING_M;
                    height = heights.get(base).copied().unwrap_or(0.0) + sign * j * STAIR_RISE_M;
                }
                _ => {
                    at += step;
                    if let Some(Some(Stretch::Ramp { grade })) = labels.get(stride) {
                        if !initiation_or_termination {
                            height += grade * step;
                        }
                    }
                }
            }
            placements.push(at);
            heights.push(height);
        }

        // Turns and curves span the path between the placements that open
        // and close their strides.
        let mut changes = Vec::new();
        let mut i = 1;
        while i <= n {
            let Some(stretch) = labels[i] else {
                i += 1;
                continue;
            };
            let mut end = i;
            while end < n && labels[end + 1] == Some(stretch) {
                end += 1;
            }
            let (change_rad, turn) = match stretch {
                Stretch::Turn { change_rad } => (change_rad, true),
                Stretch::Curve { change_rad } => (change_rad, false),
                Stretch::Ramp { .. } => {
                    i = end + 1;
                    continue;
                }
            };
            let (from, to) = (placements[2 * i - 1], placements[2 * end + 1]);
            if to > from {
                changes.push(HeadingChange {
                    start_m: from,
                    length_m: to - from,
                    change_rad,
                    turn,
                });
            }
            i = end + 1;
        }
        Ok(StepPlan {
            left_bounds,
            right_bounds,
            placements,
            heights,
            changes,
            last_sample,
        })
    }
}

impl Bout {
    /// Leg `leg_index`'s shank at `t` (s, local to the bout's plan).
    pub fn state(&self, leg_index: usize, t: f64) -> ShankState {
        let plan = &self.legs[leg_index];
        let leg = Leg::BOTH[leg_index];
        let angle = plan.omega.state(t);
        let sagittal = plan.ankle.state(t, &angle);
        let rotation = ShankRotation::new(&ShankAngles::new(&angle, leg, &self.out_of_plane));
        let (ankle, [heading, heading_d, heading_dd]) =
            self.path
                .place(&sagittal, lateral_m(leg_index), self.floor_m);
        let up = rotation.orientation.inverse() * Vector3::y();
        ShankState {
            ankle,
            orientation: heading_rotation(heading) * rotation.orientation,
            rate: rotation.rate + up * heading_d,
            rate_dot: rotation.rate_dot + up * heading_dd - rotation.rate.cross(&up) * heading_d,
        }
    }

    /// Where leg `leg_index` stands when the bout is over.
    pub fn end_pose(&self, leg_index: usize) -> Pose {
        self.state(
            leg_index,
            (self.sample_count - 1) as f64 / self.sample_rate_hz,
        )
        .pose()
    }

    /// Every stride of leg `leg_index` with its world geometry: the sensor
    /// point's displacement from one mid-stance to the next gives speed,
    /// length and incline (conventions §4).
    fn stride_truth(
        &self,
        leg_index: usize,
        sensor: &Vector3<f64>,
    ) -> Vec<(StrideTruth, StrideMarks)> {
        self.legs[leg_index]
            .strides
            .iter()
            .map(|s| {
                let (from, to) = (
                    self.state(leg_index, s.start_s),
                    self.state(leg_index, s.end_s),
                );
                let displacement = to.position_of(sensor) - from.position_of(sensor);
                let length = displacement.norm();
                let horizontal = displacement.x.hypot(displacement.z);
                let rise = displacement.y;
                let x = |t: f64| {
                    let plan = &self.legs[leg_index];
                    plan.ankle.state(t, &plan.omega.state(t)).position[0]
                };
                let (x0, x1) = (x(s.start_s), x(s.end_s));
                let heading_change =
                    self.path.heading(x1).heading_rad - self.path.heading(x0).heading_rad;
                let stairs = (rise.abs() >= STAIR_RISE_M - 1e-9).then_some(if rise > 0.0 {
                    StairDirection::Up
                } else {
                    StairDirection::Down
                });
                let truth = StrideTruth {
                    speed_mps: length / s.duration_s,
                    stride_length_m: length,
                    incline_pct: 100.0 * rise / horizontal,
                    ..s.clone()
                };
                let marks = StrideMarks {
                    turning: self.path.turns_between(x0, x1),
                    heading_change_deg: heading_change.to_degrees(),
                    stairs,
                };
                (truth, marks)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::pose::tests::{assert_consistent, strapdown};
    use super::*;
    use crate::simulator::sensor::Shank;
    use crate::simulator::SensorErrors;

    fn style() -> GaitStyle {
        GaitStyle {
            pattern: GaitPattern::Symmetric,
            lags: EventLags::default(),
            variability: Variability {
                speed_cv: 0.03,
                stride_time_cv: 0.02,
            },
            out_of_plane: SensorErrors::realistic().out_of_plane,
        }
    }

    fn walk(seed: u64, steady_strides: usize, path_mix: PathMix) -> BoutSpec {
        BoutSpec {
            kind: BoutKind::Walking,
            seed,
            steady_strides,
            speed_mps: 1.2,
            stairs: None,
            path_mix,
        }
    }

    const STRAIGHT: PathMix = PathMix {
        turns_per_100_strides: 0.0,
        curve_share: 0.0,
        slope_share: 0.0,
    };
    const TURNING: PathMix = PathMix {
        turns_per_100_strides: 30.0,
        curve_share: 0.3,
        slope_share: 0.0,
    };
    const POINTS: [Vector3<f64>; 2] = [Vector3::new(0.0, 0.25, 0.0), Vector3::new(0.0, 0.3, 0.0)];

    fn at(heading_rad: f64) -> Placement {
        Placement {
            centre: Vector3::new(3.0, 0.4, -2.0),
            heading_rad,
        }
    }

    #[test]
    fn a_straight_bout_at_any_heading_is_the_sagittal_walk() {
        // The shank-frame signals do not depend on the heading, and equal
        // those of the sagittal model of `simulate` for the same plan.
        let spec = walk(7, 12, STRAIGHT);
        let (north, west) = (
            spec.build(&style(), 100.0, at(0.0), &POINTS).unwrap(),
            spec.build(&style(), 100.0, at(1.3), &POINTS).unwrap(),
        );
        for (leg_index, point) in POINTS.iter().enumerate() {
            let shank = Shank {
                plan: &north.legs[leg_index],
                leg: Leg::BOTH[leg_index],
                sensor_to_ankle_m: point.y,
                sensor_forward_m: 0.0,
                sensor_lateral_m: 0.0,
                out_of_plane: style().out_of_plane,
            };
            for k in 0..north.sample_count {
                let t = k as f64 / 100.0;
                let (force, rate) = north.state(leg_index, t).signals_at(point);
                let (force_w, rate_w) = west.state(leg_index, t).signals_at(point);
                let (force_s, rate_s) = shank.signals(t);
                assert!((force - force_w).norm() < 1e-9 && (rate - rate_w).norm() < 1e-12);
                assert!(
                    (force - force_s).norm() < 1e-9,
                    "t={t}: {force:?} vs {force_s:?}"
                );
                assert!((rate - rate_s).norm() < 1e-12);
            }
        }
        // Rotated truth: same strides, same speeds.
        for leg_index in 0..2 {
            for ((a, _), (b, _)) in north.strides[leg_index]
                .iter()
                .zip(&west.strides[leg_index])
            {
                assert!((a.speed_mps - b.speed_mps).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn turning_walks_are_physically_consistent() {
        let bout = walk(11, 16, TURNING)
            .build(&style(), 100.0, at(0.5), &POINTS)
            .unwrap();
        assert!(!bout.path.changes_for_test().is_empty());
        let duration = bout.sample_count as f64 / 100.0;
        for leg_index in 0..2 {
            let times = (1..400).map(|k| duration * k as f64 / 400.0);
            assert_consistent(
                |t| bout.state(leg_index, t),
                times,
                Vector3::new(0.03, 0.25, 0.02),
                2e-3,
            );
        }
    }

    #[test]
    fn turning_strides_integrate_back_to_their_path() {
        let bout = walk(3, 20, TURNING)
            .build(&style(), 100.0, at(-0.7), &POINTS)
            .unwrap();
        let mut turning = 0;
        for (leg_index, &point) in POINTS.iter().enumerate() {
            for (stride, marks) in &bout.strides[leg_index] {
                let run = strapdown(
                    |t| bout.state(leg_index, t),
                    point,
                    stride.start_s,
                    stride.end_s,
                    20_000,
                );
                let (from, to) = (
                    bout.state(leg_index, stride.start_s),
                    bout.state(leg_index, stride.end_s),
                );
                let truth = to.position_of(&point) - from.position_of(&point);
                assert!((truth.norm() - stride.stride_length_m).abs() < 1e-12);
                assert!(
                    (run.displacement - truth).norm() < 1e-4 * truth.norm(),
                    "leg {leg_index} at {}: {:?} vs {truth:?}",
                    stride.start_s,
                    run.displacement
                );
                // It ends at mid-stance on the inverted pendulum.
                assert!((run.velocity - to.velocity_of(&point)).norm() < 1e-4);
                // The gyro integrates to the true orientation, turn included.
                let miss = (run.orientation.matrix() - to.orientation.matrix()).norm();
                assert!(miss < 1e-6, "orientation off by {miss}");
                if marks.turning && marks.heading_change_deg.abs() > 30.0 {
                    turning += 1;
                }
            }
        }
        assert!(turning >= 2, "{turning} turning strides");
    }

    #[test]
    fn stairs_rise_a_riser_a_step() {
        for direction in [StairDirection::Up, StairDirection::Down] {
            let spec = BoutSpec {
                stairs: Some(StairFlight {
                    risers: 14,
                    direction,
                }),
                ..walk(5, 20, STRAIGHT)
            };
            let bout = spec.build(&style(), 100.0, at(0.2), &POINTS).unwrap();
            let sign = if direction == StairDirection::Up {
                1.0
            } else {
                -1.0
            };
            assert!((bout.end.centre.y - (0.4 + sign * 14.0 * STAIR_RISE_M)).abs() < 1e-12);
            for (leg_index, &point) in POINTS.iter().enumerate() {
                let on_stairs: Vec<&StrideTruth> = bout.strides[leg_index]
                    .iter()
                    .filter(|(_, m)| m.stairs == Some(direction))
                    .map(|(s, _)| s)
                    .collect();
                // 14 risers, one a step: 7 strides of two, plus the entry
                // and exit strides of one riser (the leading leg has one).
                assert!((7..=8).contains(&on_stairs.len()), "{}", on_stairs.len());
                let full: Vec<&&StrideTruth> = on_stairs
                    .iter()
                    .filter(|s| {
                        (s.incline_pct.abs() - 100.0 * STAIR_RISE_M / STAIR_GOING_M).abs() < 1e-9
                    })
                    .collect();
                assert!(full.len() >= 5);
                for stride in full {
                    let run = strapdown(
                        |t| bout.state(leg_index, t),
                        point,
                        stride.start_s,
                        stride.end_s,
                        20_000,
                    );
                    assert!((run.displacement.y - sign * 2.0 * STAIR_RISE_M).abs() < 1e-4);
                    let horizontal = run.displacement.x.hypot(run.displacement.z);
                    assert!((horizontal - 2.0 * STAIR_GOING_M).abs() < 1e-4);
                }
            }
        }
    }

    #[test]
    fn shuffling_and_running_have_their_stride_sizes() {
        let shuffle = BoutSpec {
            kind: BoutKind::Shuffling,
            speed_mps: 0.08,
            ..walk(9, 8, STRAIGHT)
        }
        .build(&style(), 100.0, at(0.0), &POINTS)
        .unwrap();
        let run = BoutSpec {
            kind: BoutKind::Running,
            speed_mps: 3.0,
            ..walk(9, 8, STRAIGHT)
        }
        .build(&style(), 100.0, at(0.0), &POINTS)
        .unwrap();
        for leg_index in 0..2 {
            for (s, _) in shuffle.strides[leg_index].iter().filter(|(s, _)| s.steady) {
                assert!(
                    (0.04..0.15).contains(&s.stride_length_m),
                    "{}",
                    s.stride_length_m
                );
                assert!((s.stance_pct - 70.0).abs() < 1e-9);
            }
            for (s, _) in run.strides[leg_index].iter().filter(|(s, _)| s.steady) {
                assert!((2.6..3.4).contains(&s.speed_mps), "{}", s.speed_mps);
                assert!((s.stance_pct - 38.0).abs() < 1e-9);
            }
        }
    }
}
