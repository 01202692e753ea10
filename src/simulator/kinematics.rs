//! Analytic shank kinematics: the angular rate ω(t) as a chain of quintic
//! "smootherstep" pieces between key points (zero slope at every key point,
//! so each key point is an extremum or a plateau), the shank angle θ(t) as its
//! exact integral, and the ankle still on the ground around mid-stance and
//! hanging from a smoothly moving knee in swing. Every derivative is
//! analytic, so the specific force derived from them is exact (no finite
//! differences).
//!
//! Shapes follow the shank angular-velocity profiles in Yang (2011), Fig. 3.2,
//! 4.2 and 4.5; frames and signs follow `docs/conventions.md` §1.

/// Smootherstep S(s) = 10s³ − 15s⁴ + 6s⁵ on s ∈ [0, 1], its slope,
/// curvature and integral: zero slope and curvature at both ends, so pieces
/// joined end to end are C².
#[derive(Debug, Clone, Copy)]
pub(crate) struct Smootherstep {
    pub value: f64,
    pub slope: f64,
    pub curvature: f64,
    pub integral: f64,
}

impl Smootherstep {
    pub fn at(s: f64) -> Self {
        let s2 = s * s;
        let s3 = s2 * s;
        Self {
            value: s3 * (10.0 - 15.0 * s + 6.0 * s2),
            slope: 30.0 * s2 * (1.0 - s) * (1.0 - s),
            curvature: 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
            integral: s2 * s2 * (2.5 - 3.0 * s + s2),
        }
    }
}

/// Shank angle and its derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngularState {
    /// θ, rad (ankle ahead of knee positive).
    pub theta: f64,
    /// ω = dθ/dt, rad/s.
    pub omega: f64,
    /// dω/dt, rad/s².
    pub omega_dot: f64,
    /// d²ω/dt², rad/s³ (the axial rotation follows dω/dt, so its angular
    /// acceleration needs this).
    pub omega_ddot: f64,
}

/// One smootherstep piece of ω between two key points.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OmegaPiece {
    start_s: f64,
    duration_s: f64,
    from_rps: f64,
    to_rps: f64,
    /// Integral of ω from the first key point to `start_s`, rad.
    angle_at_start: f64,
}

impl OmegaPiece {
    fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }

    fn state(&self, t: f64) -> AngularState {
        let s = (t - self.start_s) / self.duration_s;
        let step = Smootherstep::at(s);
        let rise = self.to_rps - self.from_rps;
        AngularState {
            theta: self.angle_at_start
                + self.duration_s * (self.from_rps * s + rise * step.integral),
            omega: self.from_rps + rise * step.value,
            omega_dot: rise * step.slope / self.duration_s,
            omega_ddot: rise * step.curvature / (self.duration_s * self.duration_s),
        }
    }
}

/// ω(t) through key points `(time_s, omega_rps)` with zero slope at each,
/// and θ(t) = ∫ω measured from a reference instant where θ = 0. Outside the
/// key points ω stays at the first / last value (θ then changes linearly).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OmegaProfile {
    pieces: Vec<OmegaPiece>,
    /// Value of ∫ω (from the first key point) at the instant where θ = 0.
    angle_offset: f64,
}

impl OmegaProfile {
    /// `knots`: key points with strictly increasing times (checked by the
    /// caller); `zero_angle_s`: an instant where θ is 0 by definition.
    pub fn new(knots: &[(f64, f64)], zero_angle_s: f64) -> Self {
        let mut angle = 0.0;
        let pieces = knots
            .windows(2)
            .map(|pair| {
                let ((t0, w0), (t1, w1)) = (pair[0], pair[1]);
                let piece = OmegaPiece {
                    start_s: t0,
                    duration_s: t1 - t0,
                    from_rps: w0,
                    to_rps: w1,
                    angle_at_start: angle,
                };
                angle += 0.5 * (t1 - t0) * (w0 + w1);
                piece
            })
            .collect();
        let mut profile = Self {
            pieces,
            angle_offset: 0.0,
        };
        profile.angle_offset = profile.state(zero_angle_s).theta;
        profile
    }

    /// θ, ω and dω/dt at `t` (seconds).
    pub fn state(&self, t: f64) -> AngularState {
        let after = self.pieces.partition_point(|p| p.start_s <= t);
        let piece = match after.checked_sub(1).and_then(|i| self.pieces.get(i)) {
            Some(p) if t <= p.end_s() => p.state(t),
            Some(p) => {
                // Past the last key point: hold the last value.
                let end = p.state(p.end_s());
                AngularState {
                    theta: end.theta + end.omega * (t - p.end_s()),
                    omega: end.omega,
                    omega_dot: 0.0,
                    omega_ddot: 0.0,
                }
            }
            None => match self.pieces.first() {
                Some(p) => AngularState {
                    theta: p.from_rps * (t - p.start_s),
                    omega: p.from_rps,
                    omega_dot: 0.0,
                    omega_ddot: 0.0,
                },
                None => AngularState {
                    theta: 0.0,
                    omega: 0.0,
                    omega_dot: 0.0,
                    omega_ddot: 0.0,
                },
            },
        };
        AngularState {
            theta: piece.theta - self.angle_offset,
            ..piece
        }
    }
}

/// Knee-to-ankle distance, m (≈ 0.246 of body height for a 1.75 m adult;
/// Winter, Biomechanics and Motor Control of Human Movement, segment
/// lengths).
pub(crate) const SHANK_LENGTH_M: f64 = 0.43;

/// Position, velocity and acceleration of a point in the sagittal plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointState {
    /// m.
    pub position: [f64; 2],
    /// m/s.
    pub velocity: [f64; 2],
    /// m/s².
    pub acceleration: [f64; 2],
}

/// The knee of a shank at angular state `angle` whose ankle is still at
/// `ankle` (m): K = a + L_s·u_n(θ), u̇_n = −θ̇·u_t, ü_n = −θ̈·u_t − θ̇²·u_n.
pub(crate) fn knee_over_still_ankle(ankle: [f64; 2], angle: &AngularState) -> PointState {
    let (sin, cos) = angle.theta.sin_cos();
    let (u_n, u_t) = ([-sin, cos], [cos, sin]);
    let (w, w_d) = (angle.omega, angle.omega_dot);
    PointState {
        position: std::array::from_fn(|i| ankle[i] + SHANK_LENGTH_M * u_n[i]),
        velocity: std::array::from_fn(|i| -SHANK_LENGTH_M * w * u_t[i]),
        acceleration: std::array::from_fn(|i| -SHANK_LENGTH_M * (w_d * u_t[i] + w * w * u_n[i])),
    }
}

/// One foot transfer, from heel off (ankle still at its old placement) to
/// foot flat (still at the new one).
///
/// The shank swings about the knee, as in real gait, rather than about the
/// ankle: the knee follows a quintic Hermite path matching the position,
/// velocity and acceleration it has over the still foot at both ends, plus a
/// smooth rise (the thigh flexes in swing), and the ankle hangs from it:
/// a = K − L_s·u_n(θ). So the ankle leaves and lands with zero velocity and
/// acceleration and the knee's acceleration stays moderate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AnkleMove {
    /// Heel off, s.
    pub start_s: f64,
    /// Foot flat, s.
    pub end_s: f64,
    /// The new foot placement (ankle), m.
    pub to: [f64; 2],
    /// Knee over the old foot placement at heel off.
    pub knee_from: PointState,
    /// Knee over the new foot placement at foot flat.
    pub knee_to: PointState,
    /// Peak rise of the knee above the Hermite path in mid-swing, m.
    pub knee_lift_m: f64,
    /// When the heel starts to rise in the stance this move leaves
    /// ([`AnklePath::heel_rise`]), s; `start_s` without a heel rise.
    pub heel_rise_s: f64,
}

/// Quintic Hermite basis on s ∈ [0, 1] (value, d/ds, d²/ds²) for: start
/// position, start slope, start curvature, end position, end slope, end
/// curvature.
fn quintic_hermite(s: f64) -> [[f64; 3]; 6] {
    let (s2, s3, s4, s5) = (s * s, s * s * s, s.powi(4), s.powi(5));
    [
        [
            1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
            -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
            -60.0 * s + 180.0 * s2 - 120.0 * s3,
        ],
        [
            s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
            1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
            -36.0 * s + 96.0 * s2 - 60.0 * s3,
        ],
        [
            0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
            s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4,
            1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3,
        ],
        [
            10.0 * s3 - 15.0 * s4 + 6.0 * s5,
            30.0 * s2 - 60.0 * s3 + 30.0 * s4,
            60.0 * s - 180.0 * s2 + 120.0 * s3,
        ],
        [
            -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
            -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
            -24.0 * s + 84.0 * s2 - 60.0 * s3,
        ],
        [
            0.5 * s3 - s4 + 0.5 * s5,
            1.5 * s2 - 4.0 * s3 + 2.5 * s4,
            3.0 * s - 12.0 * s2 + 10.0 * s3,
        ],
    ]
}

impl AnkleMove {
    fn state(&self, t: f64, angle: &AngularState) -> PointState {
        let h = self.end_s - self.start_s;
        let s = (t - self.start_s) / h;
        let basis = quintic_hermite(s);
        // Rise bump 64·s³(1−s)³: peak 1 at s = ½, zero value, slope and
        // curvature at both ends.
        let r = 1.0 - s;
        let bump = [
            64.0 * s * s * s * r * r * r,
            192.0 * s * s * r * r * (1.0 - 2.0 * s),
            384.0 * s * r * ((1.0 - 2.0 * s).powi(2) - s * r),
        ];
        let (k0, k1) = (&self.knee_from, &self.knee_to);
        let (sin, cos) = angle.theta.sin_cos();
        let (u_n, u_t) = ([-sin, cos], [cos, sin]);
        let (w, w_d) = (angle.omega, angle.omega_dot);
        let mut state = PointState {
            position: [0.0; 2],
            velocity: [0.0; 2],
            acceleration: [0.0; 2],
        };
        for axis in 0..2 {
            // Hermite coefficients scaled to s: slope × h, curvature × h².
            let coeffs = [
                k0.position[axis],
                k0.velocity[axis] * h,
                k0.acceleration[axis] * h * h,
                k1.position[axis],
                k1.velocity[axis] * h,
                k1.acceleration[axis] * h * h,
            ];
            let knee = |order: usize| {
                coeffs
                    .iter()
                    .zip(&basis)
                    .map(|(c, b)| c * b[order])
                    .sum::<f64>()
            };
            let lift = if axis == 1 { self.knee_lift_m } else { 0.0 };
            state.position[axis] = knee(0) + lift * bump[0] - SHANK_LENGTH_M * u_n[axis];
            state.velocity[axis] = (knee(1) + lift * bump[1]) / h + SHANK_LENGTH_M * w * u_t[axis];
            state.acceleration[axis] = (knee(2) + lift * bump[2]) / (h * h)
                + SHANK_LENGTH_M * (w_d * u_t[axis] + w * w * u_n[axis]);
        }
        state
    }
}

/// The ankle over a whole walk: between two moves (foot flat to heel off)
/// it rolls forward by `stance_roll` along a smootherstep, so it leaves each
/// stance `stance_roll` ahead of where it landed; with a `heel_rise` it also
/// moves by that vector along a smootherstep from the next move's
/// `heel_rise_s` to the move (the foot turning about the metatarsal heads);
/// before the first move and after the last one (standing, or the window
/// edges) it is still.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AnklePath {
    /// Where the ankle stands before the first move, m.
    pub start: [f64; 2],
    /// Non-overlapping moves in time order.
    pub moves: Vec<AnkleMove>,
    /// Ankle travel over each stance between two moves (x, y), m; zero
    /// keeps the ankle still, as the thesis' inverted pendulum assumes.
    pub stance_roll: [f64; 2],
    /// Ankle travel (x, y) over each heel rise, m; `None` without one.
    pub heel_rise: Option<[f64; 2]>,
}

impl AnklePath {
    /// The ankle at `t` (s), given the shank's angular state at `t`.
    pub fn state(&self, t: f64, angle: &AngularState) -> PointState {
        let after = self.moves.partition_point(|m| m.start_s <= t);
        let still_at = |position| PointState {
            position,
            velocity: [0.0; 2],
            acceleration: [0.0; 2],
        };
        match after.checked_sub(1).and_then(|i| self.moves.get(i)) {
            Some(m) if t < m.end_s => m.state(t, angle),
            Some(m) => match self.moves.get(after) {
                Some(next) => {
                    let stance_s = next.start_s - m.end_s;
                    let step = Smootherstep::at((t - m.end_s) / stance_s);
                    let roll = self.stance_roll;
                    let rolled = PointState {
                        position: std::array::from_fn(|i| m.to[i] + roll[i] * step.value),
                        velocity: std::array::from_fn(|i| roll[i] * step.slope / stance_s),
                        acceleration: std::array::from_fn(|i| {
                            roll[i] * step.curvature / (stance_s * stance_s)
                        }),
                    };
                    match self.heel_rise {
                        None => rolled,
                        Some(rise) => {
                            let rise_s = next.start_s - next.heel_rise_s;
                            let step =
                                Smootherstep::at(((t - next.heel_rise_s) / rise_s).clamp(0.0, 1.0));
                            PointState {
                                position: std::array::from_fn(|i| {
                                    rolled.position[i] + rise[i] * step.value
                                }),
                                velocity: std::array::from_fn(|i| {
                                    rolled.velocity[i] + rise[i] * step.slope / rise_s
                                }),
                                acceleration: std::array::from_fn(|i| {
                                    rolled.acceleration[i]
                                        + rise[i] * step.curvature / (rise_s * rise_s)
                                }),
                            }
                        }
                    }
                }
                None => still_at(m.to),
            },
            None => still_at(self.start),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference, only to check the analytic derivatives.
    fn derivative(f: impl Fn(f64) -> f64, t: f64) -> f64 {
        let h = 1e-6;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn omega_profile_derivatives_are_consistent() {
        let profile = OmegaProfile::new(&[(0.0, -1.0), (0.3, -2.0), (0.5, 5.0), (0.8, -1.5)], 0.0);
        for &t in &[-0.1, 0.05, 0.2, 0.31, 0.45, 0.6, 0.79, 0.9] {
            let s = profile.state(t);
            let dtheta = derivative(|x| profile.state(x).theta, t);
            let domega = derivative(|x| profile.state(x).omega, t);
            assert!(
                (dtheta - s.omega).abs() < 1e-6,
                "t={t}: {dtheta} vs {}",
                s.omega
            );
            assert!((domega - s.omega_dot).abs() < 1e-5, "t={t}");
            let domega_dot = derivative(|x| profile.state(x).omega_dot, t);
            assert!(
                (domega_dot - s.omega_ddot).abs() < 1e-3,
                "t={t}: {domega_dot} vs {}",
                s.omega_ddot
            );
        }
        assert_eq!(profile.state(0.0).theta, 0.0);
        // Each key point is a flat extremum.
        assert_eq!(profile.state(0.5).omega, 5.0);
        assert_eq!(profile.state(0.5).omega_dot, 0.0);
    }

    #[test]
    fn ankle_move_is_smooth_and_lands() {
        // A shank swinging from −30° to +20° through the move.
        let omega = OmegaProfile::new(&[(0.9, -1.0), (1.3, 4.0), (1.7, -1.0)], 1.0);
        let (from, to) = ([0.0, 0.0], [1.3, 0.05]);
        let m = AnkleMove {
            start_s: 1.0,
            end_s: 1.6,
            to,
            knee_from: knee_over_still_ankle(from, &omega.state(1.0)),
            knee_to: knee_over_still_ankle(to, &omega.state(1.6)),
            knee_lift_m: 0.05,
            heel_rise_s: 1.0,
        };
        let path = AnklePath {
            start: from,
            moves: vec![m],
            stance_roll: [0.0; 2],
            heel_rise: None,
        };
        let at = |t: f64| path.state(t, &omega.state(t));
        assert_consistent_derivatives(&at, &[1.05, 1.15, 1.3, 1.45, 1.55]);
        assert_eq!(at(0.5).position, from);
        assert_eq!(at(2.0).position, to);
        // Leaves and lands with no jump in position, velocity or acceleration.
        for t in [1.0, 1.6] {
            let (before, after) = (at(t - 1e-9), at(t + 1e-9));
            for axis in 0..2 {
                assert!((before.position[axis] - after.position[axis]).abs() < 1e-8);
                assert!((before.velocity[axis] - after.velocity[axis]).abs() < 1e-6);
                assert!((before.acceleration[axis] - after.acceleration[axis]).abs() < 1e-4);
            }
        }
    }

    /// The velocity and acceleration `at` gives at each of `times` are the
    /// numerical derivatives of its position and velocity.
    fn assert_consistent_derivatives(at: &dyn Fn(f64) -> PointState, times: &[f64]) {
        for &t in times {
            let s = at(t);
            for axis in 0..2 {
                let v = derivative(|x| at(x).position[axis], t);
                let a = derivative(|x| at(x).velocity[axis], t);
                assert!((v - s.velocity[axis]).abs() < 1e-6, "t={t}");
                assert!((a - s.acceleration[axis]).abs() < 1e-4, "t={t}");
            }
        }
    }

    /// Where the first move of [`stance_between_two_moves`] ends.
    const FIRST_TO: [f64; 2] = [1.0, 0.0];

    /// A path of two moves, 0–0.6 s to [`FIRST_TO`] and 1.4–2.0 s on to
    /// (2, 0) from `departure`, with a stance between them rolling by
    /// `stance_roll` or lifting by `heel_rise`, the heel rising from
    /// `heel_rise_s`.
    fn stance_between_two_moves(
        omega: &OmegaProfile,
        departure: [f64; 2],
        stance_roll: [f64; 2],
        heel_rise: Option<[f64; 2]>,
        heel_rise_s: f64,
    ) -> AnklePath {
        let second_to = [2.0, 0.0];
        AnklePath {
            start: [0.0, 0.0],
            moves: vec![
                AnkleMove {
                    start_s: 0.0,
                    end_s: 0.6,
                    to: FIRST_TO,
                    knee_from: knee_over_still_ankle([0.0, 0.0], &omega.state(0.0)),
                    knee_to: knee_over_still_ankle(FIRST_TO, &omega.state(0.6)),
                    knee_lift_m: 0.05,
                    heel_rise_s: 0.0,
                },
                AnkleMove {
                    start_s: 1.4,
                    end_s: 2.0,
                    to: second_to,
                    knee_from: knee_over_still_ankle(departure, &omega.state(1.4)),
                    knee_to: knee_over_still_ankle(second_to, &omega.state(2.0)),
                    knee_lift_m: 0.05,
                    heel_rise_s,
                },
            ],
            stance_roll,
            heel_rise,
        }
    }

    #[test]
    fn ankle_rolls_smoothly_through_a_stance_between_two_moves() {
        let omega = OmegaProfile::new(&[(0.0, 3.0), (0.5, -1.0), (1.5, -1.0), (2.0, 3.0)], 1.0);
        let roll = [0.03, 0.0];
        let first_to = FIRST_TO;
        let departure = [first_to[0] + roll[0], first_to[1] + roll[1]];
        let path = stance_between_two_moves(&omega, departure, roll, None, 1.4);
        let at = |t: f64| path.state(t, &omega.state(t));
        for &t in &[0.65, 0.9, 1.0, 1.2, 1.35] {
            let s = at(t);
            let v = derivative(|x| at(x).position[0], t);
            let a = derivative(|x| at(x).velocity[0], t);
            assert!((v - s.velocity[0]).abs() < 1e-6, "t={t}");
            assert!((a - s.acceleration[0]).abs() < 1e-4, "t={t}");
        }
        // Mid-stance: half the roll done at its peak speed 1.875 · roll / stance.
        let middle = at(1.0);
        assert!((middle.position[0] - (first_to[0] + 0.5 * roll[0])).abs() < 1e-12);
        assert!((middle.velocity[0] - 1.875 * roll[0] / 0.8).abs() < 1e-12);
        // No jump where the roll meets the moves.
        for t in [0.6, 1.4] {
            let (before, after) = (at(t - 1e-9), at(t + 1e-9));
            assert!(
                (before.position[0] - after.position[0]).abs() < 1e-8,
                "t={t}"
            );
            assert!(
                (before.velocity[0] - after.velocity[0]).abs() < 1e-6,
                "t={t}"
            );
        }
    }

    #[test]
    fn heel_rise_lifts_the_ankle_smoothly_before_the_move() {
        let omega = OmegaProfile::new(&[(0.0, 3.0), (0.5, -0.2), (1.5, -1.0), (2.0, 3.0)], 1.0);
        let rise = [0.01, 0.02];
        let first_to = FIRST_TO;
        let departure = [first_to[0] + rise[0], first_to[1] + rise[1]];
        let path = stance_between_two_moves(&omega, departure, [0.0; 2], Some(rise), 0.9);
        let at = |t: f64| path.state(t, &omega.state(t));
        // Still from foot flat to the heel rise.
        for t in [0.7, 0.85, 0.9] {
            assert_eq!(at(t).position, first_to);
            assert_eq!(at(t).velocity, [0.0; 2]);
        }
        assert_consistent_derivatives(&at, &[0.95, 1.0, 1.15, 1.3, 1.39]);
        // Half way through the rise, at its peak speed 1.875 · rise / 0.5 s.
        let middle = at(1.15);
        for axis in 0..2 {
            assert!((middle.position[axis] - (first_to[axis] + 0.5 * rise[axis])).abs() < 1e-12);
            assert!((middle.velocity[axis] - 1.875 * rise[axis] / 0.5).abs() < 1e-12);
        }
        // No jump where the rise begins or meets the move.
        for t in [0.9, 1.4] {
            let (before, after) = (at(t - 1e-9), at(t + 1e-9));
            for axis in 0..2 {
                assert!((before.position[axis] - after.position[axis]).abs() < 1e-8);
                assert!((before.velocity[axis] - after.velocity[axis]).abs() < 1e-6);
                assert!((before.acceleration[axis] - after.acceleration[axis]).abs() < 1e-4);
            }
        }
    }
}
