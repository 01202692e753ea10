//! The five sensor-error models that correct one stride's integrated
//! velocity so that it ends where the stride's reference velocity says it
//! must (thesis chapter 5.2.2, Eq. 5.6–5.30 with the errata of
//! `docs/conventions.md` §5; Li et al., J Biomech 2010 for `zero-velocity`).
//!
//! Every model is a constant correction of the world-frame acceleration
//! `R(θ₀)·R(θ)·(a_s − b_s) − [0; g] − b_w` started from an initial velocity
//! `v₀`, so a fitted model is one [`Compensation`]; its parameters are found
//! from the stride's end integrals ([`RunningIntegrals`]) and the
//! inverted-pendulum reference velocities ([`ReferenceVelocities`]):
//!
//! | model | unknowns | equation |
//! |---|---|---|
//! | `zero-velocity` | world bias b_w | v(0) = v(T) = 0, linear drift removal (Li et al. 2010) |
//! | `cabgcs` | world bias b_w | b_w = (v_int(T) − v_ref(T)) / T (Eq. 5.10) |
//! | `cabscs` | sensor biases (b_t, b_n) | ∫R(θ)dτ · b_s = v_int(T) − v_ref(T) (Eq. 5.15; Eq. 5.16–5.17 print the sign reversed) |
//! | `cabscs-sm-analytic` | θ₀, b along `d` | small-angle linearisation (Eq. 5.21–5.27) |
//! | `cabscs-sm-numeric` | θ₀, b along `d` | R(θ₀)(F − b·G) = w solved exactly (Eq. 5.20, 5.28) |
//!
//! with F = ∫R(θ)a_s dτ, G = ∫R(θ)d dτ and w = v_ref(T) − v_ref(0) + [0; gT].
//!
//! The misalignment models have three physical unknowns (θ₀, b_t, b_n) and
//! two equations, so the bias direction `d` in sensor axes is a hypothesis
//! ([`BiasHypothesis`]). The thesis takes equal biases on both axes; a
//! bias along the shank only is the alternative the tests exercise. A bias
//! along the tangential axis alone is nearly indistinguishable from a
//! misalignment (both mainly shift the horizontal velocity, because the
//! integrated specific force points up), so that hypothesis is usually
//! rejected as ill-conditioned (all but one of 2714 MovingReality treadmill
//! strides in an exploratory run).
//!
//! Why Levenberg–Marquardt for `cabscs-sm-numeric` although |F − bG| = |w|
//! gives b from a quadratic and θ₀ from an angle difference in closed form:
//! the issue asks for the thesis' numerical least-squares solution (it used
//! MATLAB's `fminunc` on Eq. 5.29), and the same solver keeps working when
//! more unknowns or more equations (a third bias, several strides) make the
//! system over-determined and no closed form exists. The closed form is the
//! test oracle; the two agree within 1e-9 in the tests.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, Matrix2, Vector2, U2};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::GRAVITY_MPS2;

/// Smallest |sin| of the angle between the two columns of the 2×2 system
/// of the misalignment models. Below it the two unknowns explain nearly the
/// same velocity error, and measurement noise would be amplified more than
/// ten-fold into θ₀ and b: the stride is rejected instead.
pub const MIN_COLUMN_SINE: f64 = 0.1;

/// Smallest length of the mean shank direction `(1/T)∫(cos θ, sin θ)dτ`
/// for `cabscs`. It is ~0.95 for walking; a shank that turned through a
/// large part of a circle leaves the sensor biases undetermined.
pub const MIN_MEAN_DIRECTION: f64 = 0.5;

/// Largest sensor misalignment the misalignment models accept, rad (20°).
/// The thesis assumes < 5° (Eq. 5.21); a fit far beyond that means the
/// stride's end events or the sensor alignment are wrong, not the sensor.
/// (In an exploratory run on MovingReality treadmill strides with a crude
/// alignment the fitted θ₀ had medians of 9–16°; above 20° the 0.4 m/s
/// strides gave meaningless inclines.)
pub const MAX_MISALIGNMENT_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Largest end-velocity mismatch, m/s, a solved misalignment model may
/// leave. An exact solution leaves ~1e-15; more means Eq. 5.20 has no
/// solution for this stride (the least-squares point is not a fit).
pub const MAX_RESIDUAL_MPS: f64 = 1e-6;

/// Which sensor-error model corrects the integration drift.
///
/// Names are those of the command line and JSON (conventions §3):
///
/// ```
/// use shankgait::error_models::ErrorModel;
/// let model: ErrorModel = "cabscs-sm-numeric".parse().unwrap();
/// assert_eq!(model, ErrorModel::default());
/// assert_eq!(ErrorModel::Cabgcs.to_string(), "cabgcs");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorModel {
    /// Zero initial and final velocity, linear drift removal (Li et al. 2010,
    /// thesis chapter 3). Underestimates speed by the mid-stance velocity.
    ZeroVelocity,
    /// Constant acceleration bias in the global coordinate system (Eq. 5.6–5.11).
    Cabgcs,
    /// Constant acceleration biases in the sensor coordinate system (Eq. 5.12–5.18).
    Cabscs,
    /// CABSCS plus sensor misalignment, small-angle solution (Eq. 5.19–5.27).
    CabscsSmAnalytic,
    /// CABSCS plus sensor misalignment, exact numerical solution (Eq. 5.19, 5.20, 5.28–5.30).
    #[default]
    CabscsSmNumeric,
}

impl ErrorModel {
    /// Every model, in the thesis' order.
    pub const ALL: [ErrorModel; 5] = [
        ErrorModel::ZeroVelocity,
        ErrorModel::Cabgcs,
        ErrorModel::Cabscs,
        ErrorModel::CabscsSmAnalytic,
        ErrorModel::CabscsSmNumeric,
    ];

    /// The command-line and JSON name.
    pub fn name(self) -> &'static str {
        match self {
            ErrorModel::ZeroVelocity => "zero-velocity",
            ErrorModel::Cabgcs => "cabgcs",
            ErrorModel::Cabscs => "cabscs",
            ErrorModel::CabscsSmAnalytic => "cabscs-sm-analytic",
            ErrorModel::CabscsSmNumeric => "cabscs-sm-numeric",
        }
    }
}

/// Direction `d` in sensor axes (t, n) of the one accelerometer bias the
/// misalignment models can identify besides θ₀ (the bias is `b·d`).
///
/// ```
/// use shankgait::error_models::BiasHypothesis;
/// assert_eq!(BiasHypothesis::default().direction(), [0.0, 1.0]);
/// assert_eq!("equal-axes".parse::<BiasHypothesis>().unwrap().direction(), [1.0, 1.0]);
/// assert_eq!("shank-axis".parse::<BiasHypothesis>().unwrap().direction(), [0.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BiasHypothesis {
    /// a_t.bias = a_n.bias (the thesis' assumption before Eq. 5.20).
    EqualAxes,
    /// A bias along the shank (normal axis) only. The default: the
    /// accelerometer's scale error on the gravity-dominated shank axis acts
    /// as a bias along it (1.5 % of g is 0.15 m/s², more than a typical
    /// offset), and on the simulator with realistic errors this hypothesis
    /// cuts the trial incline error from 0.42 to 0.28 grade points RMS
    /// (largest 1.08 → 0.58) at the same speed accuracy (`docs/accuracy.md`).
    #[default]
    ShankAxis,
    /// A bias along the tangential axis only; nearly collinear with θ₀,
    /// so most strides are rejected as ill-conditioned.
    TangentialAxis,
}

impl BiasHypothesis {
    /// Every hypothesis.
    pub const ALL: [BiasHypothesis; 3] = [
        BiasHypothesis::EqualAxes,
        BiasHypothesis::ShankAxis,
        BiasHypothesis::TangentialAxis,
    ];

    /// The command-line and JSON name.
    pub fn name(self) -> &'static str {
        match self {
            BiasHypothesis::EqualAxes => "equal-axes",
            BiasHypothesis::ShankAxis => "shank-axis",
            BiasHypothesis::TangentialAxis => "tangential-axis",
        }
    }

    /// The bias direction `d = (d_t, d_n)` in sensor axes, dimensionless.
    pub fn direction(self) -> [f64; 2] {
        match self {
            BiasHypothesis::EqualAxes => [1.0, 1.0],
            BiasHypothesis::ShankAxis => [0.0, 1.0],
            BiasHypothesis::TangentialAxis => [1.0, 0.0],
        }
    }
}

/// Display and parsing by [`ErrorModel::name`] / [`BiasHypothesis::name`].
macro_rules! named_choice {
    ($type:ty, $what:literal) => {
        impl ::std::fmt::Display for $type {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $type {
            type Err = String;
            fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
                let wanted = s.trim().to_ascii_lowercase();
                <$type>::ALL
                    .into_iter()
                    .find(|choice| choice.name() == wanted)
                    .ok_or_else(|| {
                        let names: Vec<&str> = <$type>::ALL.iter().map(|c| c.name()).collect();
                        format!(
                            "unknown {} '{}' (expected one of {})",
                            $what,
                            s,
                            names.join(", ")
                        )
                    })
            }
        }
    };
}
pub(crate) use named_choice;
named_choice!(ErrorModel, "error model");
named_choice!(BiasHypothesis, "bias hypothesis");

/// What a model found on one stride, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelFit {
    /// Constant bias in world axes (x, y), m/s² (`zero-velocity`, `cabgcs`).
    pub bias_world_mps2: Option<[f64; 2]>,
    /// Constant bias in sensor axes (t, n), m/s² (`cabscs` and the
    /// misalignment models, where it is `b·d`).
    pub bias_sensor_mps2: Option<[f64; 2]>,
    /// Sensor misalignment θ₀ at the stride start, rad (misalignment models).
    pub misalignment_rad: Option<f64>,
    /// |v_comp(T) − target|, m/s: how far the corrected velocity ends from
    /// the model's own end condition (zero for `zero-velocity`, the
    /// inverted-pendulum velocity otherwise). Rounding-small for the exact
    /// models; the linearisation error for `cabscs-sm-analytic`.
    pub residual_mps: f64,
}

/// Integrals over a stride from its start to a time t (θ(0) = 0 at the
/// start), everything the models need. Integrated once more over the whole
/// stride (`StrideIntegrals::area`) each field gains a factor of seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunningIntegrals {
    /// ∫ 1 dτ = t, s.
    pub time_s: f64,
    /// ∫ R(θ)·[a_t; a_n] dτ: the measured specific force in world axes, integrated, m/s.
    pub specific_force_mps: [f64; 2],
    /// ∫ [cos θ; sin θ] dτ, s: the first column of ∫R(θ)dτ (the second is its
    /// quarter turn, [−sin; cos]).
    pub direction_s: [f64; 2],
}

impl std::ops::Add for RunningIntegrals {
    type Output = RunningIntegrals;
    fn add(self, other: RunningIntegrals) -> RunningIntegrals {
        RunningIntegrals {
            time_s: self.time_s + other.time_s,
            specific_force_mps: add(self.specific_force_mps, other.specific_force_mps),
            direction_s: add(self.direction_s, other.direction_s),
        }
    }
}

impl std::ops::Mul<f64> for RunningIntegrals {
    type Output = RunningIntegrals;
    fn mul(self, factor: f64) -> RunningIntegrals {
        RunningIntegrals {
            time_s: self.time_s * factor,
            specific_force_mps: scale(self.specific_force_mps, factor),
            direction_s: scale(self.direction_s, factor),
        }
    }
}

/// The whole-stride integrals: their values at the end and their areas.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StrideIntegrals {
    /// The running integrals at t = T.
    pub end: RunningIntegrals,
    /// ∫₀ᵀ of the running integrals (units × s): gives the mean velocity
    /// without a second pass over the samples.
    pub area: RunningIntegrals,
}

/// Sensor velocities the stride must start and end with, world axes, m/s
/// (inverted pendulum at the shank-vertical events, Eq. 5.5 with the sign
/// of conventions §1: v = (−L·ω, 0)).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReferenceVelocities {
    /// v_ref(0), m/s.
    pub start_mps: [f64; 2],
    /// v_ref(T), m/s.
    pub end_mps: [f64; 2],
}

/// A fitted correction: the compensated world velocity is
/// `v(t) = v₀ + R(θ₀)·(∫R(θ)a_s dτ − ∫R(θ)dτ·b_s) − ([0; g] + b_w)·t`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Compensation {
    /// v₀, world axes, m/s.
    pub initial_velocity_mps: [f64; 2],
    /// θ₀, rad.
    pub misalignment_rad: f64,
    /// b_s in sensor axes (t, n), m/s².
    pub bias_sensor_mps2: [f64; 2],
    /// b_w in world axes (x, y), m/s².
    pub bias_world_mps2: [f64; 2],
}

impl Compensation {
    /// The compensated velocity at the time the running integrals reach, m/s.
    pub fn velocity(&self, at: &RunningIntegrals) -> [f64; 2] {
        add(self.initial_velocity_mps, self.change(at))
    }

    /// The stride's mean compensated velocity (1/T)∫₀ᵀ v dt, m/s (Eq. 5.2).
    /// Exactly the trapezoid mean of [`Compensation::velocity`] over the
    /// samples, because the velocity is linear in the running integrals.
    pub fn mean_velocity(&self, integrals: &StrideIntegrals) -> [f64; 2] {
        let change_area = self.change(&integrals.area);
        add(
            self.initial_velocity_mps,
            scale(change_area, 1.0 / integrals.end.time_s),
        )
    }

    /// The velocity change the corrected acceleration integrates to; linear
    /// in `at`, which is what lets the mean use the areas.
    fn change(&self, at: &RunningIntegrals) -> [f64; 2] {
        let bias_integral = rotate(at.direction_s, self.bias_sensor_mps2);
        let sensor_part = sub(at.specific_force_mps, bias_integral);
        let world = rotate(cos_sin(self.misalignment_rad), sensor_part);
        let constant = [
            self.bias_world_mps2[0],
            self.bias_world_mps2[1] + GRAVITY_MPS2,
        ];
        sub(world, scale(constant, at.time_s))
    }
}

/// Fits `model` to one stride: `end` are the running integrals at t = T,
/// `references` the inverted-pendulum velocities, `hypothesis` the bias
/// direction of the misalignment models (ignored by the others).
///
/// Errors when the stride does not determine the model's unknowns
/// (ill-conditioned system), when Eq. 5.20 has no solution, or when the
/// misalignment found exceeds [`MAX_MISALIGNMENT_RAD`].
pub fn fit(
    model: ErrorModel,
    hypothesis: BiasHypothesis,
    end: &RunningIntegrals,
    references: &ReferenceVelocities,
) -> Result<(Compensation, ModelFit)> {
    if !(end.time_s.is_finite() && end.time_s > 0.0) {
        return Err(rejected(format!(
            "the stride lasts {} s; a model needs a positive duration",
            end.time_s
        )));
    }
    let target = match model {
        ErrorModel::ZeroVelocity => ReferenceVelocities::default(),
        _ => *references,
    };
    let uncorrected = Compensation {
        initial_velocity_mps: target.start_mps,
        ..Compensation::default()
    };
    // v_int(T) − v_ref(T): the drift every model must remove.
    let drift = sub(uncorrected.velocity(end), target.end_mps);
    let compensation = match model {
        ErrorModel::ZeroVelocity | ErrorModel::Cabgcs => Compensation {
            bias_world_mps2: scale(drift, 1.0 / end.time_s),
            ..uncorrected
        },
        ErrorModel::Cabscs => Compensation {
            bias_sensor_mps2: fit_sensor_biases(end, drift)?,
            ..uncorrected
        },
        ErrorModel::CabscsSmAnalytic | ErrorModel::CabscsSmNumeric => {
            let system = MisalignmentSystem::new(end, &target, hypothesis);
            let linearised = system.solve_linearised()?;
            let solution = match model {
                ErrorModel::CabscsSmNumeric => system.solve_exact(linearised)?,
                _ => linearised,
            };
            system.compensation(solution, target.start_mps)?
        }
    };
    let residual = norm(sub(compensation.velocity(end), target.end_mps));
    let fit = ModelFit {
        bias_world_mps2: matches!(model, ErrorModel::ZeroVelocity | ErrorModel::Cabgcs)
            .then_some(compensation.bias_world_mps2),
        bias_sensor_mps2: matches!(
            model,
            ErrorModel::Cabscs | ErrorModel::CabscsSmAnalytic | ErrorModel::CabscsSmNumeric
        )
        .then_some(compensation.bias_sensor_mps2),
        misalignment_rad: matches!(
            model,
            ErrorModel::CabscsSmAnalytic | ErrorModel::CabscsSmNumeric
        )
        .then_some(compensation.misalignment_rad),
        residual_mps: residual,
    };
    Ok((compensation, fit))
}

/// `cabscs`: solves ∫R(θ)dτ · b_s = v_int(T) − v_ref(T) (Eq. 5.15; the sign
/// follows from v_comp(T) = v_int(T) − ∫R(θ)dτ·b_s = v_ref(T)).
fn fit_sensor_biases(end: &RunningIntegrals, drift: [f64; 2]) -> Result<[f64; 2]> {
    let [c, s] = end.direction_s;
    let squared = c * c + s * s;
    let mean_direction = squared.sqrt() / end.time_s;
    if mean_direction.is_nan() || mean_direction < MIN_MEAN_DIRECTION {
        return Err(rejected(format!(
            "the shank turned too far during the stride to identify sensor-axis biases \
             (mean direction length {mean_direction:.3} < {MIN_MEAN_DIRECTION})"
        )));
    }
    // ∫R dτ is a scaled rotation: its inverse is the transpose over c² + s².
    Ok(scale(rotate([c, -s], drift), 1.0 / squared))
}

/// The misalignment models' system R(θ₀)(F − b·G) = w in the unknowns
/// (θ₀, b) (Eq. 5.20 with v_ref(0) restored).
#[derive(Debug, Clone, Copy)]
struct MisalignmentSystem {
    /// F = ∫R(θ)a_s dτ, m/s.
    force: Vector2<f64>,
    /// G = ∫R(θ)d dτ, s.
    bias_response: Vector2<f64>,
    /// w = v_ref(T) − v_ref(0) + [0; gT], m/s.
    target: Vector2<f64>,
    /// d, for reporting b·d.
    direction: [f64; 2],
}

impl MisalignmentSystem {
    fn new(
        end: &RunningIntegrals,
        references: &ReferenceVelocities,
        hypothesis: BiasHypothesis,
    ) -> Self {
        let direction = hypothesis.direction();
        let bias_response = rotate(end.direction_s, direction);
        let change = sub(references.end_mps, references.start_mps);
        MisalignmentSystem {
            force: Vector2::from(end.specific_force_mps),
            bias_response: Vector2::from(bias_response),
            target: Vector2::new(change[0], change[1] + GRAVITY_MPS2 * end.time_s),
            direction,
        }
    }

    /// R(θ₀)(F − b·G) − w, m/s.
    fn residual(&self, solution: &Vector2<f64>) -> Vector2<f64> {
        let [theta0, bias] = [solution[0], solution[1]];
        rotation(theta0) * (self.force - self.bias_response * bias) - self.target
    }

    /// ∂residual/∂(θ₀, b): [quarter turn of R(θ₀)(F − bG), −R(θ₀)G].
    fn jacobian(&self, solution: &Vector2<f64>) -> Matrix2<f64> {
        let [theta0, bias] = [solution[0], solution[1]];
        let turn = rotation(theta0 + std::f64::consts::FRAC_PI_2);
        Matrix2::from_columns(&[
            turn * (self.force - self.bias_response * bias),
            -(rotation(theta0) * self.bias_response),
        ])
    }

    /// Eq. 5.26–5.27 with the errata: R(θ₀) ≈ I + θ₀·J, the θ₀·b product of
    /// Eq. 5.24 dropped, which leaves [J·F, −G]·(θ₀, b) = w − F
    /// (w − F = v_ref(T) − v_int(T)). It is one Newton step from (0, 0).
    fn solve_linearised(&self) -> Result<Vector2<f64>> {
        let origin = Vector2::zeros();
        let matrix = self.jacobian(&origin);
        ensure_well_conditioned(&matrix)?;
        matrix
            .lu()
            .solve(&-self.residual(&origin))
            .ok_or_else(|| rejected("the misalignment system is singular".to_string()))
    }

    /// The exact solution by Levenberg–Marquardt from `start` (the
    /// linearised solution), with the analytic Jacobian.
    fn solve_exact(&self, start: Vector2<f64>) -> Result<Vector2<f64>> {
        let (solved, report) = LevenbergMarquardt::new().minimize(MisalignmentProblem {
            system: *self,
            solution: start,
        });
        if !report.termination.was_successful() {
            return Err(rejected(format!(
                "the misalignment fit did not converge ({:?})",
                report.termination
            )));
        }
        let residual = self.residual(&solved.solution).norm();
        if residual.is_nan() || residual > MAX_RESIDUAL_MPS {
            return Err(rejected(format!(
                "no misalignment and bias reproduce the stride's end velocity \
                 (best fit misses by {residual:.2e} m/s)"
            )));
        }
        // The solution must also be well determined where it was found.
        ensure_well_conditioned(&self.jacobian(&solved.solution))?;
        Ok(solved.solution)
    }

    fn compensation(
        &self,
        solution: Vector2<f64>,
        initial_velocity_mps: [f64; 2],
    ) -> Result<Compensation> {
        let [theta0, bias] = [solution[0], solution[1]];
        if theta0.is_nan() || theta0.abs() > MAX_MISALIGNMENT_RAD {
            return Err(rejected(format!(
                "the fitted sensor misalignment {:.1}° exceeds {:.0}°: check the sensor \
                 alignment and the stride's shank-vertical events",
                theta0.to_degrees(),
                MAX_MISALIGNMENT_RAD.to_degrees()
            )));
        }
        Ok(Compensation {
            initial_velocity_mps,
            misalignment_rad: theta0,
            bias_sensor_mps2: scale(self.direction, bias),
            bias_world_mps2: [0.0; 2],
        })
    }
}

/// Eq. 5.20 as a least-squares problem for the `levenberg-marquardt` crate.
struct MisalignmentProblem {
    system: MisalignmentSystem,
    /// (θ₀ in rad, b in m/s²).
    solution: Vector2<f64>,
}

impl LeastSquaresProblem<f64, U2, U2> for MisalignmentProblem {
    type ParameterStorage = Owned<f64, U2>;
    type ResidualStorage = Owned<f64, U2>;
    type JacobianStorage = Owned<f64, U2, U2>;

    fn set_params(&mut self, solution: &Vector2<f64>) {
        self.solution = *solution;
    }

    fn params(&self) -> Vector2<f64> {
        self.solution
    }

    fn residuals(&self) -> Option<Vector2<f64>> {
        Some(self.system.residual(&self.solution))
    }

    fn jacobian(&self) -> Option<Matrix2<f64>> {
        Some(self.system.jacobian(&self.solution))
    }
}

/// Checks that the columns of a misalignment system (the velocity effects
/// of θ₀ and of b) are far enough from parallel ([`MIN_COLUMN_SINE`]); the
/// sine of their angle does not depend on the unknowns' units.
fn ensure_well_conditioned(matrix: &Matrix2<f64>) -> Result<()> {
    let lengths = matrix.column(0).norm() * matrix.column(1).norm();
    let sine = matrix.determinant().abs() / lengths;
    if sine >= MIN_COLUMN_SINE {
        Ok(())
    } else {
        Err(rejected(format!(
            "misalignment and bias cannot be told apart on this stride \
             (column sine {sine:.3} < {MIN_COLUMN_SINE}); try another bias hypothesis or model"
        )))
    }
}

/// The error for a stride the models cannot handle; the pipeline records
/// the message as the stride's reject reason.
pub(crate) fn rejected(message: String) -> Error {
    Error::Analysis {
        leg: "stride".to_string(),
        message,
    }
}

fn rotation(angle_rad: f64) -> Matrix2<f64> {
    let (sin, cos) = angle_rad.sin_cos();
    Matrix2::new(cos, -sin, sin, cos)
}

/// (cos θ, sin θ).
pub(crate) fn cos_sin(angle_rad: f64) -> [f64; 2] {
    let (sin, cos) = angle_rad.sin_cos();
    [cos, sin]
}

/// [[c, −s], [s, c]]·v: a rotation when (c, s) is a unit vector, ∫R(θ)dτ·v
/// when it is ∫(cos θ, sin θ)dτ.
pub(crate) fn rotate([c, s]: [f64; 2], [x, y]: [f64; 2]) -> [f64; 2] {
    [c * x - s * y, s * x + c * y]
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn scale(a: [f64; 2], factor: f64) -> [f64; 2] {
    [a[0] * factor, a[1] * factor]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use levenberg_marquardt::differentiate_numerically;

    /// Running integrals of a made-up stride of 1.1 s whose mean shank
    /// direction is 5.7° forward and whose specific force integrates to
    /// nearly g·T upward.
    fn stride_end() -> RunningIntegrals {
        RunningIntegrals {
            time_s: 1.1,
            specific_force_mps: [0.31, 10.9],
            direction_s: [1.05, 0.105],
        }
    }

    fn pendulum() -> ReferenceVelocities {
        ReferenceVelocities {
            start_mps: [0.14, 0.0],
            end_mps: [0.12, 0.0],
        }
    }

    /// The exact solution of R(θ₀)(F − bG) = w: |F − bG| = |w| is a
    /// quadratic in b (root of smaller |b|), then θ₀ is the angle from
    /// F − bG to w. Independent of the solver under test.
    fn closed_form(system: &MisalignmentSystem) -> Option<(f64, f64)> {
        let (f, g, w) = (system.force, system.bias_response, system.target);
        let (fg, gg, c) = (f.dot(&g), g.dot(&g), f.dot(&f) - w.dot(&w));
        let discriminant = fg * fg - gg * c;
        if discriminant < 0.0 {
            return None;
        }
        // c / (fg ± √disc) is the smaller root without cancellation.
        let bias = c / (fg + fg.signum() * discriminant.sqrt());
        let rotated = f - g * bias;
        let angle = w[1].atan2(w[0]) - rotated[1].atan2(rotated[0]);
        let theta0 = angle.sin().atan2(angle.cos());
        Some((theta0, bias))
    }

    #[test]
    fn names_match_the_command_line_and_json() {
        let names: Vec<String> = ErrorModel::ALL.iter().map(|m| m.to_string()).collect();
        assert_eq!(
            names,
            [
                "zero-velocity",
                "cabgcs",
                "cabscs",
                "cabscs-sm-analytic",
                "cabscs-sm-numeric"
            ]
        );
        for model in ErrorModel::ALL {
            let json = serde_json::to_string(&model).unwrap();
            assert_eq!(json, format!("\"{model}\""));
            assert_eq!(model.name().parse::<ErrorModel>().unwrap(), model);
        }
        for hypothesis in BiasHypothesis::ALL {
            assert_eq!(
                hypothesis.name().parse::<BiasHypothesis>().unwrap(),
                hypothesis
            );
        }
        assert_eq!(
            " CABGCS ".parse::<ErrorModel>().unwrap(),
            ErrorModel::Cabgcs
        );
        let message = "kalman".parse::<ErrorModel>().unwrap_err();
        assert!(message.contains("kalman") && message.contains("cabscs-sm-numeric"));
        assert_eq!(ErrorModel::default(), ErrorModel::CabscsSmNumeric);
        assert_eq!(BiasHypothesis::default(), BiasHypothesis::ShankAxis);
    }

    #[test]
    fn every_model_ends_at_its_reference_velocity() {
        let end = stride_end();
        for model in ErrorModel::ALL {
            let (compensation, fit) = fit(model, BiasHypothesis::EqualAxes, &end, &pendulum())
                .unwrap_or_else(|e| panic!("{model}: {e}"));
            let target = match model {
                ErrorModel::ZeroVelocity => [0.0, 0.0],
                _ => pendulum().end_mps,
            };
            let reached = compensation.velocity(&end);
            let miss = norm(sub(reached, target));
            assert!((miss - fit.residual_mps).abs() < 1e-15);
            let allowed = match model {
                // The linearisation's error, reported rather than hidden.
                ErrorModel::CabscsSmAnalytic => 1e-2,
                _ => 1e-12,
            };
            assert!(
                miss < allowed,
                "{model}: misses its end velocity by {miss} m/s"
            );
        }
    }

    #[test]
    fn fit_reports_only_what_the_model_estimates() {
        let end = stride_end();
        let report = |model| {
            fit(model, BiasHypothesis::ShankAxis, &end, &pendulum())
                .unwrap()
                .1
        };
        let world = report(ErrorModel::Cabgcs);
        assert!(world.bias_world_mps2.is_some() && world.bias_sensor_mps2.is_none());
        assert!(world.misalignment_rad.is_none());
        let sensor = report(ErrorModel::Cabscs);
        assert!(sensor.bias_sensor_mps2.is_some() && sensor.misalignment_rad.is_none());
        let misaligned = report(ErrorModel::CabscsSmNumeric);
        assert!(misaligned.misalignment_rad.is_some() && misaligned.bias_world_mps2.is_none());
        // Shank-axis hypothesis: the bias lies on the normal axis only.
        assert_eq!(misaligned.bias_sensor_mps2.map(|b| b[0]), Some(0.0));
    }

    #[test]
    fn levenberg_marquardt_agrees_with_the_closed_form() {
        for hypothesis in [BiasHypothesis::EqualAxes, BiasHypothesis::ShankAxis] {
            let system = MisalignmentSystem::new(&stride_end(), &pendulum(), hypothesis);
            let start = system.solve_linearised().unwrap();
            let solved = system.solve_exact(start).unwrap();
            let (theta0, bias) = closed_form(&system).unwrap();
            assert!(
                (solved[0] - theta0).abs() < 1e-9,
                "{hypothesis}: θ₀ {} vs {theta0}",
                solved[0]
            );
            assert!(
                (solved[1] - bias).abs() < 1e-9,
                "{hypothesis}: b {} vs {bias}",
                solved[1]
            );
        }
    }

    #[test]
    fn analytic_jacobian_matches_numerical_differentiation() {
        let system = MisalignmentSystem::new(&stride_end(), &pendulum(), BiasHypothesis::EqualAxes);
        let mut problem = MisalignmentProblem {
            system,
            solution: Vector2::new(0.07, -0.3),
        };
        let numerical = differentiate_numerically(&mut problem).unwrap();
        let analytic = problem.jacobian().unwrap();
        assert!(
            (numerical - analytic).amax() < 1e-6,
            "{numerical} vs {analytic}"
        );
    }

    #[test]
    fn linearised_solution_is_close_to_the_exact_one_for_small_errors() {
        // Build w from a known θ₀ = 3°, b = 0.2 m/s²; the small-angle
        // solution must land near it, the exact one on it.
        let end = stride_end();
        let truth = Vector2::new(3f64.to_radians(), 0.2);
        let mut system = MisalignmentSystem::new(&end, &pendulum(), BiasHypothesis::EqualAxes);
        system.target = rotation(truth[0]) * (system.force - system.bias_response * truth[1]);
        let linearised = system.solve_linearised().unwrap();
        let exact = system.solve_exact(linearised).unwrap();
        assert!((exact - truth).amax() < 1e-12);
        assert!((linearised[0] - truth[0]).abs() < 0.2f64.to_radians());
        assert!((linearised[1] - truth[1]).abs() < 0.05);
    }

    #[test]
    fn unreachable_end_velocity_is_an_error_not_a_fit() {
        // |F − bG| never drops to |w| here: no θ₀, b solve Eq. 5.20.
        let end = RunningIntegrals {
            time_s: 1.0,
            specific_force_mps: [0.0, 10.0],
            direction_s: [1.0, 0.0],
        };
        let references = ReferenceVelocities {
            start_mps: [0.0, 0.0],
            end_mps: [0.0, -4.81],
        };
        let system = MisalignmentSystem::new(&end, &references, BiasHypothesis::EqualAxes);
        assert!(closed_form(&system).is_none());
        let error = fit(
            ErrorModel::CabscsSmNumeric,
            BiasHypothesis::EqualAxes,
            &end,
            &references,
        )
        .unwrap_err();
        assert!(error.to_string().contains("end velocity"), "{error}");
    }

    #[test]
    fn tangential_bias_and_misalignment_are_indistinguishable_on_an_upright_shank() {
        // A still, upright shank: F = (0, gT), G = (T, 0), J·F = (−gT, 0).
        let end = RunningIntegrals {
            time_s: 1.0,
            specific_force_mps: [0.0, GRAVITY_MPS2],
            direction_s: [1.0, 0.0],
        };
        for model in [ErrorModel::CabscsSmAnalytic, ErrorModel::CabscsSmNumeric] {
            let error = fit(
                model,
                BiasHypothesis::TangentialAxis,
                &end,
                &ReferenceVelocities::default(),
            )
            .unwrap_err();
            assert!(
                error.to_string().contains("cannot be told apart"),
                "{error}"
            );
        }
    }

    #[test]
    fn sensor_biases_need_a_shank_that_does_not_turn_full_circle() {
        let end = RunningIntegrals {
            time_s: 1.0,
            specific_force_mps: [0.0, 0.0],
            direction_s: [1e-17, -2e-17],
        };
        let error = fit(
            ErrorModel::Cabscs,
            BiasHypothesis::EqualAxes,
            &end,
            &ReferenceVelocities::default(),
        )
        .unwrap_err();
        assert!(error.to_string().contains("turned too far"), "{error}");
    }

    #[test]
    fn large_misalignment_is_rejected() {
        let end = stride_end();
        let mut references = pendulum();
        // An end velocity that needs the sensor turned by ~30°.
        let turned = rotation(30f64.to_radians()) * Vector2::from(end.specific_force_mps);
        references.end_mps = [
            references.start_mps[0] + turned[0],
            turned[1] - GRAVITY_MPS2 * end.time_s,
        ];
        let error = fit(
            ErrorModel::CabscsSmNumeric,
            BiasHypothesis::ShankAxis,
            &end,
            &references,
        )
        .unwrap_err();
        assert!(error.to_string().contains("exceeds 20°"), "{error}");
    }

    #[test]
    fn zero_duration_is_an_error() {
        let end = RunningIntegrals::default();
        for model in ErrorModel::ALL {
            assert!(fit(model, BiasHypothesis::EqualAxes, &end, &pendulum()).is_err());
        }
    }
}
