//! Per-stride estimation: walking speed, stride length and inclination of
//! one stride from the shank's sagittal signals (thesis chapter 5.2.1–5.2.2,
//! Eq. 5.1–5.5; Li et al., J Biomech 2010).
//!
//! A stride runs from one mid-stance shank-vertical event to the next,
//! both samples included. The shank angle θ is the trapezoidal integral of
//! ω from θ(0) = 0; the measured specific force is projected to world axes
//! (Eq. 5.1) and integrated from the inverted-pendulum velocity
//! v_ref(0) = (−L·ω(0), 0) (Eq. 5.5, sign per conventions §1). A sensor
//! error model ([`crate::error_models`]) then makes the velocity end at
//! v_ref(T) = (−L·ω(T), 0), and the stride's mean velocity v̄ gives
//! speed |v̄|, stride length |v̄|·T and incline 100·v̄_y/v̄_x (Eq. 5.2–5.4).
//!
//! One pass over the samples accumulates every integral the models and the
//! mean need ([`StrideIntegrals`]); no allocation happens in
//! [`estimate_stride`]. [`velocity_profile`] runs the same pass and keeps
//! the per-sample values for plots (thesis Fig. 5.2, 5.5).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::error_models::{
    cos_sin, fit, rejected, rotate, BiasHypothesis, Compensation, ErrorModel, ModelFit,
    ReferenceVelocities, RunningIntegrals, StrideIntegrals,
};

/// Default sensor-to-ankle distance, m: a mid-shank adult placement
/// (conventions §3; thesis 5.2.3 measured 0.276 ± 0.032 m).
pub const DEFAULT_SENSOR_TO_ANKLE_M: f64 = 0.25;

/// Slowest mean forward velocity reported as a stride, m/s. Below it the
/// incline v̄_y/v̄_x is dominated by noise (and by rounding for a still
/// shank); 2 cm/s is well under the slowest walking in a 10-metre walk test.
pub const MIN_FORWARD_VELOCITY_MPS: f64 = 0.02;

/// One stride's samples, from one shank-vertical event to the next inclusive.
#[derive(Debug, Clone, Copy)]
pub struct StrideSignals<'a> {
    /// Sampling interval, s (> 0).
    pub dt_s: f64,
    /// ω = dθ/dt, rad/s, negative in stance, positive peak in swing.
    pub omega_rps: &'a [f64],
    /// a_t: specific force along the shank's tangential (fore-aft) axis, m/s².
    pub acc_t_mps2: &'a [f64],
    /// a_n: specific force along the shank (ankle → knee), m/s²; +g standing.
    pub acc_n_mps2: &'a [f64],
}

/// How a stride is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrideOptions {
    /// L: distance from the sensor to the ankle joint along the shank, m (> 0).
    pub sensor_to_ankle_m: f64,
    /// d: the sensor's distance in front of the shank axis, m (0 on the
    /// axis, as the thesis' pendulum assumes): the pendulum velocity is
    /// ω × (d, L) ([`crate::ankle`] finds both from the data).
    pub sensor_forward_m: f64,
    /// The sensor-error model correcting the integration drift.
    pub model: ErrorModel,
    /// The bias direction of the misalignment models.
    pub bias: BiasHypothesis,
    /// Removes a constant gyro bias from a stride by making the integrated
    /// shank angle return to its start value: both ends of a stride are
    /// shank-vertical events, the assumption the end reference velocity
    /// already makes. Not in the thesis (its models leave gyro errors
    /// alone). On by default: on the simulator with realistic sensor errors
    /// it more than halves the trial speed %RMSE, 2.1 % → 0.9 %
    /// (`docs/accuracy.md`), because a 0.8 deg/s gyro bias tilts the
    /// projection by almost a degree by the end of a stride. Segments that
    /// do not end shank-vertical ([`estimate_segment`]) are left alone.
    pub remove_angle_drift: bool,
    /// Where the pendulum boundary conditions are taken: at the
    /// shank-vertical instants, or over foot-flat samples next to them
    /// ([`PendulumReference`], [`StillSpans`],
    /// [`estimate_stride_over_stance`]).
    pub pendulum_reference: PendulumReference,
    /// Integrates each stride in 3-D ([`crate::stride3d`]) where the
    /// off-plane channels are known, instead of in the sagittal plane. Off
    /// by default (`docs/accuracy.md`, "3-D strides": it recovers the
    /// simulator's out-of-plane motion and turns, but changes the real
    /// treadmill strides by −0.3 … +1.2 % at speed against the sagittal
    /// integration with the same instant references, and worsens their
    /// SLR). Its references are at the instants whatever
    /// [`StrideOptions::pendulum_reference`] says.
    /// Read by the stride measurement, not by
    /// [`estimate_stride`], which is the sagittal method.
    pub three_d: bool,
}

/// Where a stride's pendulum boundary conditions v_ref = ω × (d, L) are
/// taken (docs/accuracy.md §7).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PendulumReference {
    /// At the shank-vertical instant alone (thesis Eq. 5.5).
    Instant,
    /// Start over the foot flat after the opening instant (a quarter of
    /// the way to toe off), end over the foot flat before the closing one
    /// (halfway back to heel strike).
    AfterBefore,
    /// Both over a span centred on their instant (at most half the cap
    /// each side, and no longer than either foot-flat span): the default,
    /// docs/accuracy.md §7. A tilt error at the detected instant adds as
    /// much to the velocity carried from before it as it takes from the
    /// velocity carried from after it, so it cancels to first order.
    #[default]
    Centred,
    /// Both over the foot flat before their instant (halfway back to heel
    /// strike; the opening one over the samples ending the previous
    /// stride), where the ankle is still even when the heel already rises
    /// at the instant, carried to the instant with the stride's own fitted
    /// sensor-error correction ([`StillSpans::corrected`];
    /// docs/accuracy.md §8).
    BeforeCorrected,
}

impl PendulumReference {
    /// Every variant.
    pub const ALL: [PendulumReference; 4] = [
        PendulumReference::Instant,
        PendulumReference::AfterBefore,
        PendulumReference::Centred,
        PendulumReference::BeforeCorrected,
    ];

    /// The command line's name.
    pub fn name(self) -> &'static str {
        match self {
            PendulumReference::Instant => "instant",
            PendulumReference::AfterBefore => "after-before",
            PendulumReference::Centred => "centred",
            PendulumReference::BeforeCorrected => "before-corrected",
        }
    }
}

crate::error_models::named_choice!(PendulumReference, "pendulum reference");

/// Foot-flat samples around a stride's shank-vertical ends, each end's
/// instant included: `start_before` samples before the opening instant and
/// `start_after` after it, `end_before` before the closing instant and
/// `end_after` after it. All 0 is the instants alone. `corrected`
/// integrates the spans with the stride's own fitted sensor-error
/// correction ([`estimate_stride_over_stance`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StillSpans {
    pub start_before: usize,
    pub start_after: usize,
    pub end_before: usize,
    pub end_after: usize,
    pub corrected: bool,
}

impl StillSpans {
    /// No sample on either side of either instant: the boundary
    /// conditions at the instants alone, corrected or not.
    pub fn is_instants(&self) -> bool {
        self.start_before + self.start_after + self.end_before + self.end_after == 0
    }
}

/// A stride's samples with `lead` samples before its opening
/// shank-vertical instant and `lag` after its closing one: the stride is
/// `signals[lead..len − lag]`.
#[derive(Debug, Clone, Copy)]
pub struct StanceSignals<'a> {
    pub signals: StrideSignals<'a>,
    pub lead: usize,
    pub lag: usize,
}

impl<'a> StanceSignals<'a> {
    /// The stride alone (empty when `lead` and `lag` overlap).
    pub fn stride(&self) -> StrideSignals<'a> {
        let n = self.signals.omega_rps.len();
        let range = self.lead.min(n)..n.saturating_sub(self.lag).max(self.lead.min(n));
        StrideSignals {
            dt_s: self.signals.dt_s,
            omega_rps: &self.signals.omega_rps[range.clone()],
            acc_t_mps2: &self.signals.acc_t_mps2[range.clone()],
            acc_n_mps2: &self.signals.acc_n_mps2[range],
        }
    }
}

impl Default for StrideOptions {
    fn default() -> Self {
        StrideOptions {
            sensor_to_ankle_m: DEFAULT_SENSOR_TO_ANKLE_M,
            sensor_forward_m: 0.0,
            model: ErrorModel::default(),
            bias: BiasHypothesis::default(),
            remove_angle_drift: true,
            pendulum_reference: PendulumReference::default(),
            three_d: false,
        }
    }
}

/// One stride's estimate (conventions §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrideEstimate {
    /// T, s.
    pub duration_s: f64,
    /// v̄ = (1/T)∫v dt in world axes (x forward, y up), m/s (Eq. 5.2).
    pub mean_velocity_mps: [f64; 2],
    /// |v̄|, m/s (Eq. 5.3).
    pub speed_mps: f64,
    /// |v̄|·T, m.
    pub stride_length_m: f64,
    /// 100·v̄_y/v̄_x, % grade, positive uphill (Eq. 5.4).
    pub incline_pct: f64,
    /// What the error model found.
    pub fit: ModelFit,
}

/// Estimates speed, stride length and incline of one stride.
///
/// ```
/// use shankgait::stride::{estimate_stride, StrideOptions, StrideSignals};
/// // A shank held still and upright for 1 s at 100 Hz: no progression,
/// // so there is no forward stride to report.
/// let omega = vec![0.0; 101];
/// let acc_t = vec![0.0; 101];
/// let acc_n = vec![9.81; 101];
/// let signals = StrideSignals { dt_s: 0.01, omega_rps: &omega, acc_t_mps2: &acc_t, acc_n_mps2: &acc_n };
/// assert!(estimate_stride(&signals, &StrideOptions::default()).is_err());
/// ```
///
/// Errors for fewer than 3 samples, channels of different lengths,
/// non-finite samples, non-positive `dt_s` or sensor-to-ankle distance, a
/// fit the stride does not determine, and strides without forward motion.
pub fn estimate_stride(signals: &StrideSignals, options: &StrideOptions) -> Result<StrideEstimate> {
    let gyro_bias_rps = gyro_bias_rps(signals, options);
    let references = pendulum_references(signals, options, gyro_bias_rps)?;
    estimate_with(signals, options, &references, gyro_bias_rps)
}

/// [`estimate_stride`] with the pendulum boundary conditions taken over
/// the foot-flat samples `spans` around the stride's ends (the stride is
/// `stance.stride()`, and `stance` holds the samples the spans reach
/// before and after it): the start velocity is the one that makes the
/// integrated velocity's mean over the start span equal the mean pendulum
/// velocity ω × (d, L) there, and the end velocity the mean pendulum
/// velocity over the end span carried to the end by the integrated
/// acceleration. The ankle is still over the whole span, not only at the
/// shank-vertical instant, so the mean is less sensitive to that instant's
/// exact timing and to ω's noise at one sample; the integration over the
/// short span (a tenth of a second or so) adds little drift. θ is 0 at the
/// opening instant, the gyro bias the stride's alone. Without spans, or
/// when `stance` does not hold them, the instants.
///
/// With [`StillSpans::corrected`] the spans' integration is corrected as
/// the stride's is: the stride is fitted with the references the raw
/// integration gives, the references are taken again with that fit's
/// correction (misalignment and biases) applied over the spans, and so on
/// for [`CORRECTED_PASSES`] passes: a span away from its instant then
/// carries the sensor's errors as the error model finds them, not the
/// detected instant's tilt error at g·θ₀ per second.
pub fn estimate_stride_over_stance(
    stance: &StanceSignals,
    options: &StrideOptions,
    spans: StillSpans,
) -> Result<StrideEstimate> {
    let signals = stance.stride();
    let gyro_bias_rps = gyro_bias_rps(&signals, options);
    let references = references_over_stance(stance, options, gyro_bias_rps, spans)?;
    estimate_with(&signals, options, &references, gyro_bias_rps)
}

/// The boundary velocities over `spans`, or at the instants without them.
fn references_over_stance(
    stance: &StanceSignals,
    options: &StrideOptions,
    gyro_bias_rps: f64,
    spans: StillSpans,
) -> Result<ReferenceVelocities> {
    let signals = stance.stride();
    if spans.is_instants() {
        return pendulum_references(&signals, options, gyro_bias_rps);
    }
    validate(&signals, options)?;
    let Some(track) = StanceTrack::new(stance, options, gyro_bias_rps, spans) else {
        return pendulum_references(&signals, options, gyro_bias_rps);
    };
    let mut references = track.references(spans, &Compensation::default())?;
    if spans.corrected {
        for _ in 0..CORRECTED_PASSES {
            let (_, compensation, _) =
                fit_stride(&signals, options, &references, gyro_bias_rps, |_| {})?;
            references = track.references(spans, &compensation)?;
        }
    }
    Ok(references)
}

/// Fits of a stride whose span references are corrected
/// ([`StillSpans::corrected`]) before its last: measured converged after 2
/// (the treadmill's biases, limits and SLR equal to 3 decimals with 4;
/// docs/accuracy.md §8).
pub const CORRECTED_PASSES: usize = 2;

/// What the span references read at every sample of a stance: the running
/// integrals from the opening instant (θ = 0 there, time negative before
/// it) and the pendulum velocity R(θ)·ω × (d, L) in the opening instant's
/// world axes.
struct StanceTrack {
    running: Vec<RunningIntegrals>,
    pendulum: Vec<[f64; 2]>,
    first: usize,
    last: usize,
}

impl StanceTrack {
    /// `None` when `stance` does not hold the stride and `spans`.
    fn new(
        stance: &StanceSignals,
        options: &StrideOptions,
        gyro_bias_rps: f64,
        spans: StillSpans,
    ) -> Option<Self> {
        let signals = &stance.signals;
        let n = signals.omega_rps.len();
        let stride = stance.stride();
        let (first, last) = (stance.lead, n.saturating_sub(stance.lag + 1));
        let fits = n >= 3
            && stride.omega_rps.len() >= 3
            && signals.acc_t_mps2.len() == n
            && signals.acc_n_mps2.len() == n
            && spans.start_before <= first
            && first + spans.start_after + spans.end_before < last
            && last + spans.end_after < n;
        if !fits {
            return None;
        }
        let half_dt = 0.5 * signals.dt_s;
        // θ from every sample, 0 at the opening instant.
        let mut theta = vec![0.0; n];
        for k in 1..n {
            theta[k] = theta[k - 1]
                + half_dt * (signals.omega_rps[k - 1] + signals.omega_rps[k] - 2.0 * gyro_bias_rps);
        }
        let theta_first = theta[first];
        let mut running = Vec::with_capacity(n);
        let mut pendulum = Vec::with_capacity(n);
        let mut total = RunningIntegrals::default();
        let mut previous: Option<RunningIntegrals> = None;
        for (k, &angle) in theta.iter().enumerate() {
            let angle = angle - theta_first;
            let here = integrand(angle, signals.acc_t_mps2[k], signals.acc_n_mps2[k]);
            if let Some(previous) = previous {
                total = total + (previous + here) * half_dt;
            }
            running.push(total);
            previous = Some(here);
            let omega = signals.omega_rps[k] - gyro_bias_rps;
            let lever = [
                -options.sensor_to_ankle_m * omega,
                options.sensor_forward_m * omega,
            ];
            pendulum.push(rotate(cos_sin(angle), lever));
        }
        let origin = running[first] * -1.0;
        for at in &mut running {
            *at = *at + origin;
        }
        Some(StanceTrack {
            running,
            pendulum,
            first,
            last,
        })
    }

    /// The boundary velocities of [`estimate_stride_over_stance`], the
    /// spans integrated with `compensation`'s correction (none with its
    /// default).
    fn references(
        &self,
        spans: StillSpans,
        compensation: &Compensation,
    ) -> Result<ReferenceVelocities> {
        let (first, last) = (self.first, self.last);
        // The corrected velocity change u(k) since the opening instant.
        let change = |k: usize| {
            let v = compensation.velocity(&self.running[k]);
            let v0 = compensation.initial_velocity_mps;
            [v[0] - v0[0], v[1] - v0[1]]
        };
        // v(k) = v(first) + u(k): the start velocity whose mean over the
        // span is the pendulum's; v(last) = v(k) + (u(last) − u(k))
        // likewise.
        let mean = |range: std::ops::RangeInclusive<usize>| {
            let count = range.clone().count() as f64;
            let sum = range.fold([0.0, 0.0], |s, k| {
                let u = change(k);
                [
                    s[0] + self.pendulum[k][0] - u[0],
                    s[1] + self.pendulum[k][1] - u[1],
                ]
            });
            [sum[0] / count, sum[1] / count]
        };
        let start_mps = mean(first - spans.start_before..=first + spans.start_after);
        let [x, y] = mean(last - spans.end_before..=last + spans.end_after);
        let total = change(last);
        let end_mps = [x + total[0], y + total[1]];
        if !(start_mps.iter().chain(&end_mps).all(|v| v.is_finite())) {
            return Err(rejected(
                "the stance's reference velocity is not a finite number".to_string(),
            ));
        }
        Ok(ReferenceVelocities { start_mps, end_mps })
    }
}

/// Estimates a segment of walking that is not a stride between two
/// shank-vertical events, on the same integration path and error model as
/// [`estimate_stride`] but with the caller's boundary velocities: gait
/// initiation (still at the start, inverted pendulum at the end) and
/// termination (the reverse), see [`crate::walk`]. θ is integrated from 0
/// at the first sample, so the accelerations must be given in the frame in
/// which the shank is upright at that sample.
///
/// Same errors as [`estimate_stride`].
pub fn estimate_segment(
    signals: &StrideSignals,
    options: &StrideOptions,
    references: &ReferenceVelocities,
) -> Result<StrideEstimate> {
    estimate_with(signals, options, references, 0.0)
}

/// [`estimate_segment`] with ω read as ω − `gyro_bias_rps`.
fn estimate_with(
    signals: &StrideSignals,
    options: &StrideOptions,
    references: &ReferenceVelocities,
    gyro_bias_rps: f64,
) -> Result<StrideEstimate> {
    let (integrals, compensation, fit) =
        fit_stride(signals, options, references, gyro_bias_rps, |_| {})?;
    let mean = compensation.mean_velocity(&integrals);
    let [forward, up] = mean;
    if !(forward >= MIN_FORWARD_VELOCITY_MPS && forward.is_finite() && up.is_finite()) {
        return Err(rejected(format!(
            "the stride's mean forward velocity is {forward:.3} m/s (needs at least \
             {MIN_FORWARD_VELOCITY_MPS} m/s): not a forward stride"
        )));
    }
    let duration = integrals.end.time_s;
    let speed = forward.hypot(up);
    Ok(StrideEstimate {
        duration_s: duration,
        mean_velocity_mps: mean,
        speed_mps: speed,
        stride_length_m: speed * duration,
        incline_pct: 100.0 * up / forward,
        fit,
    })
}

/// The compensated sensor velocity v_comp at every sample of the stride,
/// world axes (x, y), m/s: the curves of thesis Fig. 5.2 and 5.5, with the
/// boundary conditions at the instants. Same errors as [`estimate_stride`]
/// except the forward-motion check.
pub fn velocity_profile(signals: &StrideSignals, options: &StrideOptions) -> Result<Vec<[f64; 2]>> {
    let gyro_bias_rps = gyro_bias_rps(signals, options);
    let references = pendulum_references(signals, options, gyro_bias_rps)?;
    profile_with(signals, options, &references, gyro_bias_rps)
}

/// [`velocity_profile`] with the boundary conditions over `spans`, as
/// [`estimate_stride_over_stance`] takes them: the curve whose mean is that
/// estimate's mean velocity.
pub fn velocity_profile_over_stance(
    stance: &StanceSignals,
    options: &StrideOptions,
    spans: StillSpans,
) -> Result<Vec<[f64; 2]>> {
    let signals = stance.stride();
    let gyro_bias_rps = gyro_bias_rps(&signals, options);
    let references = references_over_stance(stance, options, gyro_bias_rps, spans)?;
    profile_with(&signals, options, &references, gyro_bias_rps)
}

/// The velocity profile of `signals` compensated to `references`.
fn profile_with(
    signals: &StrideSignals,
    options: &StrideOptions,
    references: &ReferenceVelocities,
    gyro_bias_rps: f64,
) -> Result<Vec<[f64; 2]>> {
    let mut running = Vec::with_capacity(signals.omega_rps.len());
    let (_, compensation, _) = fit_stride(signals, options, references, gyro_bias_rps, |at| {
        running.push(*at)
    })?;
    let profile: Vec<[f64; 2]> = running.iter().map(|at| compensation.velocity(at)).collect();
    match profile
        .iter()
        .position(|v| !(v[0].is_finite() && v[1].is_finite()))
    {
        Some(index) => Err(rejected(format!(
            "the velocity at sample {index} overflows: the stride's readings are out of range"
        ))),
        None => Ok(profile),
    }
}

/// The path shared by [`estimate_segment`] and [`velocity_profile`]:
/// validates, integrates ω − `gyro_bias_rps` and the accelerations (showing
/// `visit` the running integrals at every sample) and fits the model to
/// `references`.
fn fit_stride(
    signals: &StrideSignals,
    options: &StrideOptions,
    references: &ReferenceVelocities,
    gyro_bias_rps: f64,
    mut visit: impl FnMut(&RunningIntegrals),
) -> Result<(StrideIntegrals, Compensation, ModelFit)> {
    validate(signals, options)?;
    let integrals = integrate(signals, gyro_bias_rps, |_, at| visit(at));
    let (compensation, fit) = fit(options.model, options.bias, &integrals.end, references)?;
    Ok((integrals, compensation, fit))
}

/// The checks of [`estimate_stride`] on the interval, the distance and the
/// channels (also those of the sagittal channels of a 3-D stride).
pub(crate) fn validate(signals: &StrideSignals, options: &StrideOptions) -> Result<()> {
    let dt = signals.dt_s;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Option(format!(
            "the sampling interval must be a positive number of seconds, got {dt}"
        )));
    }
    let length = options.sensor_to_ankle_m;
    if !(length.is_finite() && length > 0.0) {
        return Err(Error::Option(format!(
            "the sensor-to-ankle distance must be a positive number of metres, got {length}"
        )));
    }
    let channels = [
        ("ω", signals.omega_rps),
        ("a_t", signals.acc_t_mps2),
        ("a_n", signals.acc_n_mps2),
    ];
    let samples = signals.omega_rps.len();
    for (name, values) in channels {
        if values.len() != samples {
            return Err(rejected(format!(
                "the stride's channels differ in length (ω has {samples} samples, {name} has {})",
                values.len()
            )));
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(rejected(format!(
                "{name} sample {index} of the stride is not a finite number"
            )));
        }
    }
    Ok(())
}

/// The integrand of [`RunningIntegrals`] at one sample of angle θ.
fn integrand(theta_rad: f64, acc_t_mps2: f64, acc_n_mps2: f64) -> RunningIntegrals {
    let direction = cos_sin(theta_rad);
    RunningIntegrals {
        time_s: 1.0,
        specific_force_mps: rotate(direction, [acc_t_mps2, acc_n_mps2]),
        direction_s: direction,
    }
}

/// The shank angle θ at every sample of `signals`, rad, as
/// [`estimate_stride`] integrates it: trapezoidal from θ = 0 at the first
/// sample, of ω − `gyro_bias_rps` (a stride's [`gyro_bias_rps`] makes it end
/// at 0 too). Over the shortest channel.
///
/// ```
/// use shankgait::stride::{angle_profile_rad, StrideSignals};
/// let (omega, acc) = (vec![1.0, 1.0, 3.0], vec![0.0; 3]);
/// let signals = StrideSignals { dt_s: 0.5, omega_rps: &omega, acc_t_mps2: &acc, acc_n_mps2: &acc };
/// assert_eq!(angle_profile_rad(&signals, 1.0), vec![0.0, 0.0, 0.5]);
/// ```
pub fn angle_profile_rad(signals: &StrideSignals, gyro_bias_rps: f64) -> Vec<f64> {
    let mut angles = Vec::with_capacity(signals.omega_rps.len());
    integrate(signals, gyro_bias_rps, |theta, _| angles.push(theta));
    angles
}

/// The constant gyro bias, rad/s, that [`estimate_stride`] removes from a
/// stride ([`StrideOptions::remove_angle_drift`]): the one that makes its
/// trapezoidal shank angle end where it started; 0 when `options` leave
/// the drift alone.
pub fn gyro_bias_rps(signals: &StrideSignals, options: &StrideOptions) -> f64 {
    let omega = signals.omega_rps;
    let steps = omega.len().saturating_sub(1);
    if !options.remove_angle_drift || steps == 0 {
        return 0.0;
    }
    let sum: f64 = omega.windows(2).map(|pair| pair[0] + pair[1]).sum();
    0.5 * sum / steps as f64
}

/// One trapezoidal pass: θ from ω − `gyro_bias_rps`, then the running
/// integrals and their areas (over the shortest channel; [`validate`] makes
/// them equal), showing `visit` θ and the running integrals at every sample.
fn integrate(
    signals: &StrideSignals,
    gyro_bias_rps: f64,
    mut visit: impl FnMut(f64, &RunningIntegrals),
) -> StrideIntegrals {
    let half_dt = 0.5 * signals.dt_s;
    let samples = signals
        .omega_rps
        .iter()
        .zip(signals.acc_t_mps2)
        .zip(signals.acc_n_mps2);
    let mut running = RunningIntegrals::default();
    let mut area = RunningIntegrals::default();
    let mut theta = 0.0;
    // ω and integrand of the previous sample; none before the first.
    let mut previous: Option<(f64, RunningIntegrals)> = None;
    for ((&omega, &a_t), &a_n) in samples {
        let current = match previous {
            None => integrand(theta, a_t, a_n),
            Some((previous_omega, previous_integrand)) => {
                theta += half_dt * (previous_omega + omega - 2.0 * gyro_bias_rps);
                let current = integrand(theta, a_t, a_n);
                let next = running + (previous_integrand + current) * half_dt;
                area = area + (running + next) * half_dt;
                running = next;
                current
            }
        };
        visit(theta, &running);
        previous = Some((omega, current));
    }
    StrideIntegrals { end: running, area }
}

/// v_ref = ω × (d, L) = (−L·ω, d·ω) at the first and last sample (Eq. 5.5
/// with the sign of conventions §1 and the sensor's forward offset d: the
/// shank pivots about the still ankle at θ = 0). Errors for strides of
/// fewer than 3 samples.
fn pendulum_references(
    signals: &StrideSignals,
    options: &StrideOptions,
    gyro_bias_rps: f64,
) -> Result<ReferenceVelocities> {
    let [first, _, .., last] = signals.omega_rps else {
        return Err(rejected(format!(
            "a stride needs at least 3 samples, this one has {}",
            signals.omega_rps.len()
        )));
    };
    Ok(ReferenceVelocities {
        start_mps: options.pendulum_velocity_mps(first - gyro_bias_rps),
        end_mps: options.pendulum_velocity_mps(last - gyro_bias_rps),
    })
}

impl StrideOptions {
    /// The sensor's velocity at a shank-vertical instant with the ankle
    /// still, world axes (x, y), m/s: ω × (d, L) = (−L·ω, d·ω) for ω in
    /// rad/s (Eq. 5.5 with the sign of conventions §1, plus the forward
    /// offset d).
    pub fn pendulum_velocity_mps(&self, omega_rps: f64) -> [f64; 2] {
        let [x, _] = pendulum_velocity_mps(self.sensor_to_ankle_m, omega_rps);
        [x, self.sensor_forward_m * omega_rps]
    }
}

/// The inverted-pendulum sensor velocity at a shank-vertical instant,
/// world axes (x, y), m/s: (−L·ω, 0) (Eq. 5.5 with the sign of
/// conventions §1). `sensor_to_ankle_m` is L in m, `omega_rps` is ω in rad/s.
///
/// ```
/// use shankgait::stride::pendulum_velocity_mps;
/// // Mid-stance ω = −4 rad/s with the sensor 0.25 m above the ankle: 1 m/s forward.
/// assert_eq!(pendulum_velocity_mps(0.25, -4.0), [1.0, 0.0]);
/// ```
pub fn pendulum_velocity_mps(sensor_to_ankle_m: f64, omega_rps: f64) -> [f64; 2] {
    [-sensor_to_ankle_m * omega_rps, 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GRAVITY_MPS2;
    use std::f64::consts::TAU;

    /// Sensor errors injected into a synthetic stride: the readings are
    /// a_s = R(θ)ᵀ·R(−θ₀)·(f + b_w) + b_s for the true specific force f.
    #[derive(Clone, Copy, Default)]
    struct SensorErrors {
        misalignment_rad: f64,
        bias_world_mps2: [f64; 2],
        bias_sensor_mps2: [f64; 2],
    }

    /// An exact stride: 1.1 s at 1 kHz, shank angle
    /// θ = −0.3 sin u + 0.106 sin 2u (u = 2πt/T, so θ(0) = θ(T) = 0 and
    /// ω(0) = ω(T) ≈ −0.5 rad/s), the ankle still except between 35 % and
    /// 80 % of the stride, when it moves `stride_m` forward and
    /// `stride_m·slope` up along a C² profile.
    struct SyntheticStride {
        dt_s: f64,
        omega_rps: Vec<f64>,
        acc_t_mps2: Vec<f64>,
        acc_n_mps2: Vec<f64>,
        true_velocity_mps: Vec<[f64; 2]>,
        mean_velocity_mps: [f64; 2],
    }

    const DURATION_S: f64 = 1.1;
    const SENSOR_TO_ANKLE_M: f64 = 0.3;
    const ANGLE_AMPLITUDES_RAD: [f64; 2] = [-0.3, 0.106];

    impl SyntheticStride {
        fn new(stride_m: f64, slope: f64, errors: SensorErrors) -> Self {
            let samples = 1101;
            let dt_s = DURATION_S / (samples - 1) as f64;
            let rate = TAU / DURATION_S;
            let (lift_off, set_down) = (0.35 * DURATION_S, 0.8 * DURATION_S);
            let swing = set_down - lift_off;
            let mut stride = SyntheticStride {
                dt_s,
                omega_rps: Vec::new(),
                acc_t_mps2: Vec::new(),
                acc_n_mps2: Vec::new(),
                true_velocity_mps: Vec::new(),
                mean_velocity_mps: [stride_m / DURATION_S, stride_m * slope / DURATION_S],
            };
            for k in 0..samples {
                let t = k as f64 * dt_s;
                let u = rate * t;
                let [a1, a2] = ANGLE_AMPLITUDES_RAD;
                let theta = a1 * u.sin() + a2 * (2.0 * u).sin();
                let omega = rate * (a1 * u.cos() + 2.0 * a2 * (2.0 * u).cos());
                let alpha = -rate * rate * (a1 * u.sin() + 4.0 * a2 * (2.0 * u).sin());
                // Ankle progress s(τ) = τ − sin(2πτ)/2π: still, with zero
                // acceleration, at both ends of the swing.
                let tau = ((t - lift_off) / swing).clamp(0.0, 1.0);
                let progress_rate = (1.0 - (TAU * tau).cos()) / swing;
                let progress_acc = TAU * (TAU * tau).sin() / (swing * swing);
                let direction = [1.0, slope];
                let (sin, cos) = theta.sin_cos();
                let l = SENSOR_TO_ANKLE_M;
                // p = ankle + L(−sin θ, cos θ).
                let velocity = [
                    stride_m * progress_rate * direction[0] - l * omega * cos,
                    stride_m * progress_rate * direction[1] - l * omega * sin,
                ];
                let acceleration = [
                    stride_m * progress_acc * direction[0]
                        + l * (-cos * alpha + sin * omega * omega),
                    stride_m * progress_acc * direction[1]
                        + l * (-sin * alpha - cos * omega * omega),
                ];
                let force = [
                    acceleration[0] + errors.bias_world_mps2[0],
                    acceleration[1] + GRAVITY_MPS2 + errors.bias_world_mps2[1],
                ];
                let in_shank_frame = rotate(cos_sin(-errors.misalignment_rad), force);
                let [a_t, a_n] = rotate([cos, -sin], in_shank_frame);
                stride.omega_rps.push(omega);
                stride.acc_t_mps2.push(a_t + errors.bias_sensor_mps2[0]);
                stride.acc_n_mps2.push(a_n + errors.bias_sensor_mps2[1]);
                stride.true_velocity_mps.push(velocity);
            }
            stride
        }

        fn level() -> Self {
            SyntheticStride::new(1.3, 0.0, SensorErrors::default())
        }

        fn signals(&self) -> StrideSignals<'_> {
            StrideSignals {
                dt_s: self.dt_s,
                omega_rps: &self.omega_rps,
                acc_t_mps2: &self.acc_t_mps2,
                acc_n_mps2: &self.acc_n_mps2,
            }
        }

        fn true_speed_mps(&self) -> f64 {
            self.mean_velocity_mps[0].hypot(self.mean_velocity_mps[1])
        }

        fn true_incline_pct(&self) -> f64 {
            100.0 * self.mean_velocity_mps[1] / self.mean_velocity_mps[0]
        }

        fn estimate(&self, model: ErrorModel, bias: BiasHypothesis) -> Result<StrideEstimate> {
            let options = StrideOptions {
                sensor_to_ankle_m: SENSOR_TO_ANKLE_M,
                model,
                bias,
                ..StrideOptions::default()
            };
            estimate_stride(&self.signals(), &options)
        }

        /// Asserts speed within 0.1 % and incline within 0.05 grade points.
        fn assert_recovered(&self, model: ErrorModel, bias: BiasHypothesis) -> StrideEstimate {
            let estimate = self
                .estimate(model, bias)
                .unwrap_or_else(|e| panic!("{model}/{bias}: {e}"));
            let speed_error = estimate.speed_mps / self.true_speed_mps() - 1.0;
            let incline_error = estimate.incline_pct - self.true_incline_pct();
            assert!(
                speed_error.abs() < 1e-3,
                "{model}/{bias}: speed off by {speed_error:e}"
            );
            assert!(
                incline_error.abs() < 0.05,
                "{model}/{bias}: incline off by {incline_error}"
            );
            let length = estimate.speed_mps * DURATION_S;
            assert!((estimate.stride_length_m - length).abs() < 1e-12);
            assert!((estimate.duration_s - DURATION_S).abs() < 1e-12);
            estimate
        }
    }

    const PENDULUM_MODELS: [ErrorModel; 4] = [
        ErrorModel::Cabgcs,
        ErrorModel::Cabscs,
        ErrorModel::CabscsSmAnalytic,
        ErrorModel::CabscsSmNumeric,
    ];

    #[test]
    fn error_free_stride_is_recovered_by_every_pendulum_model() {
        for stride in [
            SyntheticStride::level(),
            SyntheticStride::new(1.2, 0.1, SensorErrors::default()),
        ] {
            for model in PENDULUM_MODELS {
                for bias in [BiasHypothesis::EqualAxes, BiasHypothesis::ShankAxis] {
                    stride.assert_recovered(model, bias);
                }
            }
        }
    }

    #[test]
    fn zero_velocity_underestimates_by_the_mid_stance_velocity() {
        let stride = SyntheticStride::level();
        let estimate = stride
            .estimate(ErrorModel::ZeroVelocity, BiasHypothesis::default())
            .unwrap();
        let mid_stance = SENSOR_TO_ANKLE_M * stride.omega_rps[0].abs();
        let shortfall = stride.mean_velocity_mps[0] - estimate.mean_velocity_mps[0];
        assert!(
            mid_stance > 0.1,
            "the test stride should have a visible bias"
        );
        assert!(
            (shortfall / mid_stance - 1.0).abs() < 1e-3,
            "shortfall {shortfall} m/s, L·|ω(0)| = {mid_stance} m/s"
        );
    }

    #[test]
    fn world_frame_bias_is_removed_by_cabgcs() {
        let bias = [0.15, -0.2];
        let errors = SensorErrors {
            bias_world_mps2: bias,
            ..SensorErrors::default()
        };
        let stride = SyntheticStride::new(1.3, 0.05, errors);
        let estimate = stride.assert_recovered(ErrorModel::Cabgcs, BiasHypothesis::default());
        let found = estimate.fit.bias_world_mps2.unwrap();
        assert!(
            (found[0] - bias[0]).abs() < 1e-5 && (found[1] - bias[1]).abs() < 1e-5,
            "{found:?}"
        );
    }

    #[test]
    fn sensor_frame_bias_is_removed_by_cabscs() {
        let bias = [0.12, -0.25];
        let errors = SensorErrors {
            bias_sensor_mps2: bias,
            ..SensorErrors::default()
        };
        let stride = SyntheticStride::new(1.3, 0.05, errors);
        let estimate = stride.assert_recovered(ErrorModel::Cabscs, BiasHypothesis::default());
        let found = estimate.fit.bias_sensor_mps2.unwrap();
        assert!(
            (found[0] - bias[0]).abs() < 1e-5 && (found[1] - bias[1]).abs() < 1e-5,
            "{found:?}"
        );
    }

    #[test]
    fn misalignment_with_equal_biases_is_removed_by_the_numeric_solution() {
        let (theta0, bias) = (3f64.to_radians(), 0.2);
        let errors = SensorErrors {
            misalignment_rad: theta0,
            bias_sensor_mps2: [bias, bias],
            ..SensorErrors::default()
        };
        let stride = SyntheticStride::new(1.3, 0.05, errors);
        let numeric =
            stride.assert_recovered(ErrorModel::CabscsSmNumeric, BiasHypothesis::EqualAxes);
        let found_angle = numeric.fit.misalignment_rad.unwrap();
        let found_bias = numeric.fit.bias_sensor_mps2.unwrap();
        assert!((found_angle - theta0).abs() < 1e-6, "θ₀ = {found_angle}");
        assert!((found_bias[0] - bias).abs() < 1e-5 && found_bias[0] == found_bias[1]);

        // The small-angle solution (Eq. 5.27) is close in speed, not in
        // incline: measured +0.35 % and −1.26 grade points here, because the
        // dropped θ₀²·gT/2 and θ₀·b terms (~0.03 m/s) land in v̄_y.
        let analytic = stride
            .estimate(ErrorModel::CabscsSmAnalytic, BiasHypothesis::EqualAxes)
            .unwrap();
        let speed_error = analytic.speed_mps / stride.true_speed_mps() - 1.0;
        let incline_error = analytic.incline_pct - stride.true_incline_pct();
        assert!(
            speed_error.abs() < 5e-3,
            "analytic speed off by {speed_error:e}"
        );
        assert!(
            incline_error.abs() < 1.5,
            "analytic incline off by {incline_error}"
        );
        assert!(
            analytic.fit.residual_mps > 1e-3,
            "the linearisation leaves a residual"
        );

        // A model without misalignment cannot absorb the 3° rotation.
        let cabscs = stride
            .estimate(ErrorModel::Cabscs, BiasHypothesis::default())
            .unwrap();
        let cabscs_incline_error = cabscs.incline_pct - stride.true_incline_pct();
        assert!(
            cabscs_incline_error.abs() > 2.0,
            "cabscs incline off by {cabscs_incline_error}"
        );
    }

    #[test]
    fn misalignment_with_shank_axis_bias_needs_the_shank_axis_hypothesis() {
        let (theta0, bias) = (-4f64.to_radians(), 0.3);
        let errors = SensorErrors {
            misalignment_rad: theta0,
            bias_sensor_mps2: [0.0, bias],
            ..SensorErrors::default()
        };
        let stride = SyntheticStride::new(1.3, 0.08, errors);
        let estimate =
            stride.assert_recovered(ErrorModel::CabscsSmNumeric, BiasHypothesis::ShankAxis);
        assert!((estimate.fit.misalignment_rad.unwrap() - theta0).abs() < 1e-6);
        // The thesis' equal-axes hypothesis misreads the same stride: it
        // keeps the speed (measured +0.11 %) but misses the incline
        // (measured −1.68 grade points).
        let wrong = stride
            .estimate(ErrorModel::CabscsSmNumeric, BiasHypothesis::EqualAxes)
            .unwrap();
        let wrong_incline = wrong.incline_pct - stride.true_incline_pct();
        assert!(
            wrong_incline.abs() > 1.0,
            "equal-axes incline off by {wrong_incline}"
        );
    }

    #[test]
    fn tangential_hypothesis_cannot_separate_bias_from_misalignment_in_walking() {
        // With the integrated specific force pointing up, a tangential bias
        // and a misalignment both shift only the horizontal velocity; on
        // this symmetric stride the two columns are exactly parallel.
        let stride = SyntheticStride::level();
        for model in [ErrorModel::CabscsSmAnalytic, ErrorModel::CabscsSmNumeric] {
            let error = stride
                .estimate(model, BiasHypothesis::TangentialAxis)
                .unwrap_err();
            assert!(
                error.to_string().contains("cannot be told apart"),
                "{model}: {error}"
            );
        }
    }

    #[test]
    fn angle_drift_removal_cancels_a_constant_gyro_bias() {
        let mut stride = SyntheticStride::level();
        let gyro_bias_rps = 1f64.to_radians();
        for omega in &mut stride.omega_rps {
            *omega += gyro_bias_rps;
        }
        let options = |remove_angle_drift| StrideOptions {
            sensor_to_ankle_m: SENSOR_TO_ANKLE_M,
            remove_angle_drift,
            ..StrideOptions::default()
        };
        let truth = stride.true_speed_mps();
        let corrected = estimate_stride(&stride.signals(), &options(true)).unwrap();
        assert!(
            (corrected.speed_mps / truth - 1.0).abs() < 1e-3,
            "{corrected:?}"
        );
        assert!((corrected.incline_pct - stride.true_incline_pct()).abs() < 0.05);
        // Without the correction the 1 deg/s bias costs measurably more.
        let thesis = estimate_stride(&stride.signals(), &options(false)).unwrap();
        let thesis_error = (thesis.speed_mps / truth - 1.0).abs();
        assert!(thesis_error > 3e-3, "uncorrected error {thesis_error}");
    }

    #[test]
    fn signs_follow_the_conventions() {
        for slope in [0.1, -0.1] {
            let stride = SyntheticStride::new(1.3, slope, SensorErrors::default());
            let estimate = stride
                .estimate(ErrorModel::default(), BiasHypothesis::default())
                .unwrap();
            assert!(estimate.mean_velocity_mps[0] > 1.0);
            assert_eq!(estimate.incline_pct.signum(), slope.signum());
        }
        // The mid-stance reference is forward: ω < 0 in stance.
        let stride = SyntheticStride::level();
        assert!(stride.omega_rps[0] < 0.0);
        let profile = velocity_profile(&stride.signals(), &StrideOptions::default()).unwrap();
        assert!(profile[0][0] > 0.0 && profile[0][1] == 0.0);
    }

    #[test]
    fn velocity_profile_follows_the_true_velocity_and_gives_the_mean() {
        let stride = SyntheticStride::new(1.3, 0.05, SensorErrors::default());
        let options = StrideOptions {
            sensor_to_ankle_m: SENSOR_TO_ANKLE_M,
            model: ErrorModel::CabscsSmNumeric,
            bias: BiasHypothesis::EqualAxes,
            ..StrideOptions::default()
        };
        let profile = velocity_profile(&stride.signals(), &options).unwrap();
        assert_eq!(profile.len(), stride.omega_rps.len());
        let worst = profile
            .iter()
            .zip(&stride.true_velocity_mps)
            .map(|(v, truth)| (v[0] - truth[0]).hypot(v[1] - truth[1]))
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "profile off by up to {worst} m/s");
        // Its trapezoid mean is the estimate's mean velocity.
        let estimate = estimate_stride(&stride.signals(), &options).unwrap();
        let sum = profile.windows(2).fold([0.0, 0.0], |acc, pair| {
            [
                acc[0] + pair[0][0] + pair[1][0],
                acc[1] + pair[0][1] + pair[1][1],
            ]
        });
        let mean = [
            sum[0] * 0.5 * stride.dt_s / DURATION_S,
            sum[1] * 0.5 * stride.dt_s / DURATION_S,
        ];
        assert!((mean[0] - estimate.mean_velocity_mps[0]).abs() < 1e-12);
        assert!((mean[1] - estimate.mean_velocity_mps[1]).abs() < 1e-12);
    }

    #[test]
    fn velocity_profile_over_stance_gives_the_mean_of_the_estimate_over_stance() {
        let stride = SyntheticStride::new(1.3, 0.05, SensorErrors::default());
        // The inner stride, with 6 samples each side for spans of 3 either
        // side of both its ends.
        let stance = StanceSignals {
            signals: stride.signals(),
            lead: 6,
            lag: 6,
        };
        let options = StrideOptions::default();
        let inner = stance.stride();
        let at_instants = estimate_stride(&inner, &options).unwrap();
        for corrected in [false, true] {
            let spans = StillSpans {
                start_before: 3,
                start_after: 3,
                end_before: 3,
                end_after: 3,
                corrected,
            };
            let profile = velocity_profile_over_stance(&stance, &options, spans).unwrap();
            assert_eq!(profile.len(), inner.omega_rps.len());
            let estimate = estimate_stride_over_stance(&stance, &options, spans).unwrap();
            // The spans must change the estimate, or the test would prove
            // nothing.
            assert_ne!(estimate.mean_velocity_mps, at_instants.mean_velocity_mps);
            let duration_s = (profile.len() - 1) as f64 * inner.dt_s;
            for axis in 0..2 {
                let sum: f64 = profile
                    .windows(2)
                    .map(|pair| pair[0][axis] + pair[1][axis])
                    .sum();
                let mean = sum * 0.5 * inner.dt_s / duration_s;
                assert!((mean - estimate.mean_velocity_mps[axis]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn bad_input_gives_errors_that_say_what_is_wrong() {
        let stride = SyntheticStride::level();
        let options = StrideOptions::default();
        let expect = |signals: StrideSignals, options: &StrideOptions, words: &str| {
            let message = estimate_stride(&signals, options).unwrap_err().to_string();
            assert!(
                message.contains(words),
                "'{message}' should mention '{words}'"
            );
            assert!(velocity_profile(&signals, options).is_err());
        };
        let good = stride.signals();
        expect(
            StrideSignals {
                omega_rps: &stride.omega_rps[..2],
                acc_t_mps2: &stride.acc_t_mps2[..2],
                acc_n_mps2: &stride.acc_n_mps2[..2],
                ..good
            },
            &options,
            "at least 3",
        );
        expect(
            StrideSignals {
                omega_rps: &[],
                acc_t_mps2: &[],
                acc_n_mps2: &[],
                ..good
            },
            &options,
            "at least 3",
        );
        expect(
            StrideSignals {
                acc_t_mps2: &stride.acc_t_mps2[1..],
                ..good
            },
            &options,
            "differ in length",
        );
        let mut broken = stride.acc_n_mps2.clone();
        broken[17] = f64::NAN;
        expect(
            StrideSignals {
                acc_n_mps2: &broken,
                ..good
            },
            &options,
            "a_n sample 17",
        );
        expect(
            StrideSignals { dt_s: 0.0, ..good },
            &options,
            "sampling interval",
        );
        expect(
            StrideSignals {
                dt_s: f64::INFINITY,
                ..good
            },
            &options,
            "sampling interval",
        );
        for length in [0.0, -0.2, f64::NAN] {
            let options = StrideOptions {
                sensor_to_ankle_m: length,
                ..options
            };
            expect(good, &options, "sensor-to-ankle");
        }
    }

    #[test]
    fn degenerate_strides_are_errors_not_numbers() {
        // A shank spinning one full turn: sensor-axis biases are undetermined.
        let samples = 101;
        let omega = vec![TAU; samples];
        let acc_t = vec![0.0; samples];
        let acc_n = vec![GRAVITY_MPS2; samples];
        let spinning = StrideSignals {
            dt_s: 0.01,
            omega_rps: &omega,
            acc_t_mps2: &acc_t,
            acc_n_mps2: &acc_n,
        };
        for model in [
            ErrorModel::Cabscs,
            ErrorModel::CabscsSmAnalytic,
            ErrorModel::CabscsSmNumeric,
        ] {
            let options = StrideOptions {
                model,
                ..StrideOptions::default()
            };
            let result = estimate_stride(&spinning, &options);
            assert!(result.is_err(), "{model}: {result:?}");
        }
        // Standing still: no forward stride, and tangential bias is
        // indistinguishable from misalignment.
        let still = vec![0.0; samples];
        let standing = StrideSignals {
            omega_rps: &still,
            ..spinning
        };
        for model in ErrorModel::ALL {
            for bias in BiasHypothesis::ALL {
                let options = StrideOptions {
                    model,
                    bias,
                    ..StrideOptions::default()
                };
                assert!(
                    estimate_stride(&standing, &options).is_err(),
                    "{model}/{bias}"
                );
            }
        }
        // Huge but finite readings never come out as NaN or infinity.
        let huge = vec![1e308; samples];
        let overflowing = StrideSignals {
            acc_t_mps2: &huge,
            acc_n_mps2: &huge,
            ..standing
        };
        for model in ErrorModel::ALL {
            let options = StrideOptions {
                model,
                ..StrideOptions::default()
            };
            if let Ok(estimate) = estimate_stride(&overflowing, &options) {
                assert!(estimate.speed_mps.is_finite() && estimate.incline_pct.is_finite());
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn any_input_gives_finite_numbers_or_an_error(
            dt_s in -0.01f64..0.1,
            sensor_to_ankle_m in -0.1f64..1.0,
            samples in proptest::collection::vec(
                (-20f64..20.0, -50f64..50.0, proptest::prop_oneof![-50f64..50.0, -1e300f64..1e300]),
                0..40,
            ),
            model_index in 0usize..5,
            bias_index in 0usize..3,
        ) {
            let omega: Vec<f64> = samples.iter().map(|s| s.0).collect();
            let acc_t: Vec<f64> = samples.iter().map(|s| s.1).collect();
            let acc_n: Vec<f64> = samples.iter().map(|s| s.2).collect();
            let signals = StrideSignals { dt_s, omega_rps: &omega, acc_t_mps2: &acc_t, acc_n_mps2: &acc_n };
            let options = StrideOptions {
                sensor_to_ankle_m,
                sensor_forward_m: 0.0,
                model: ErrorModel::ALL[model_index],
                bias: BiasHypothesis::ALL[bias_index],
                remove_angle_drift: model_index % 2 == 0,
                pendulum_reference: PendulumReference::Instant,
                three_d: false,
            };
            if let Ok(estimate) = estimate_stride(&signals, &options) {
                proptest::prop_assert!(estimate.speed_mps.is_finite() && estimate.incline_pct.is_finite());
                proptest::prop_assert!(estimate.stride_length_m.is_finite());
            }
            if let Ok(profile) = velocity_profile(&signals, &options) {
                proptest::prop_assert!(profile.iter().flatten().all(|v| v.is_finite()));
            }
        }
    }
}
