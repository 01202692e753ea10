//! Gait parameters and the stride plan of a walk: where each leg's
//! mid-stance shank-vertical instants, toe offs and heel strikes fall, how far
//! each foot travels, and from that the ω key points and ankle moves of
//! [`super::kinematics`].
//!
//! A stride runs from one mid-stance θ = 0 instant to the next of the same
//! leg (Yang 2011, §3.2.2 and §4.2.5; conventions §4). The ω waveform per
//! stride follows Yang's Fig. 3.2 / 4.2 / 4.5: negative through stance with
//! its stance maximum at mid-stance, a negative minimum just before toe off,
//! a positive mid-swing peak, a negative minimum around heel strike. The
//! swing peak is solved so that θ returns exactly to 0 at the next boundary.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::kinematics::{knee_over_still_ankle, AnkleMove, AnklePath, OmegaProfile};
use super::truth::StrideTruth;
use crate::error::{Error, Result};
use crate::recording::Leg;

/// Which gait is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitPattern {
    /// Both legs alike; stance share from the speed (slow gait, long stance).
    Symmetric,
    /// Post-stroke hemiparetic gait: same stride length and time on both
    /// legs, but a shorter stance and a lower ω swing peak on the paretic leg
    /// (Yang 2011, Table 4.1 and Fig. 4.5).
    Hemiparetic {
        /// The weaker leg.
        paretic: Leg,
        /// Paretic stance share of the stride, % (Table 4.1: 53.28).
        paretic_stance_pct: f64,
        /// Non-paretic stance share of the stride, % (Table 4.1: 59.46).
        non_paretic_stance_pct: f64,
        /// Factor on the paretic leg's ω levels (1 = as the non-paretic leg).
        paretic_omega_scale: f64,
    },
}

impl GaitPattern {
    /// Hemiparetic gait with the group means of Yang 2011, Table 4.1 and an
    /// ω amplitude 0.75 of the non-paretic leg's (Fig. 4.5 shows a clearly
    /// lower paretic swing peak; the thesis gives no number).
    pub fn hemiparetic(paretic: Leg) -> Self {
        GaitPattern::Hemiparetic {
            paretic,
            paretic_stance_pct: 53.28,
            non_paretic_stance_pct: 59.46,
            paretic_omega_scale: 0.75,
        }
    }

    /// The paretic leg, if any.
    pub fn paretic(&self) -> Option<Leg> {
        match *self {
            GaitPattern::Symmetric => None,
            GaitPattern::Hemiparetic { paretic, .. } => Some(paretic),
        }
    }

    /// Stance share (0–1) and ω amplitude factor of `leg` at `speed_mps`.
    fn leg_shape(&self, leg: Leg, speed_mps: f64) -> (f64, f64) {
        match *self {
            GaitPattern::Symmetric => (symmetric_stance_fraction(speed_mps), 1.0),
            GaitPattern::Hemiparetic {
                paretic,
                paretic_stance_pct,
                paretic_omega_scale,
                ..
            } if leg == paretic => (paretic_stance_pct / 100.0, paretic_omega_scale),
            GaitPattern::Hemiparetic {
                non_paretic_stance_pct,
                ..
            } => (non_paretic_stance_pct / 100.0, 1.0),
        }
    }
}

/// Delay of the true gait events after their 10 Hz ω minima. The defaults
/// are the delays measured against heel and toe pressure on the Marpino
/// recordings (young and elderly cohorts; `tests/real_events.rs`): heel
/// contact 4 ms and toe off 47 ms after the minima — the same values
/// [`crate::events::EventParams`] adds to the detected minima, so simulated
/// truth and the product agree on what "heel strike" and "toe off" mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EventLags {
    /// Heel strike minus the ω minimum around it, s.
    pub heel_strike_s: f64,
    /// Toe off minus the ω minimum before it, s.
    pub toe_off_s: f64,
}

impl Default for EventLags {
    fn default() -> Self {
        Self {
            heel_strike_s: 0.004,
            toe_off_s: 0.047,
        }
    }
}

/// Stride-to-stride variability of steady strides (Gaussian, clipped at 3 SD).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Variability {
    /// Coefficient of variation of the stride speed (0.03 = 3 %).
    pub speed_cv: f64,
    /// Coefficient of variation of the stride time.
    pub stride_time_cv: f64,
}

/// A stance that rolls over the forefoot before the shank is vertical, as
/// the MovingReality patients' faster walking shows (docs/accuracy.md §2,
/// "Between-person offsets": at 1.2–1.6 m/s their shanks pass the vertical
/// at 0.14–0.49 rad/s, and the point below the sensor is still moving
/// forward and up there). From `before_vertical_s` before each
/// shank-vertical instant until the ankle leaves the ground, the heel
/// rises: the foot turns about the metatarsal heads, so the ankle (behind
/// and above them, [`ANKLE_HEIGHT_M`], [`ANKLE_BEHIND_METATARSALS_M`])
/// moves up and forward, by `ankle_rise_m` up and
/// `ankle_rise_m · ANKLE_HEIGHT_M / ANKLE_BEHIND_METATARSALS_M` forward
/// across the walkway's slope (the first-order path of a small turn). The
/// mid-stance ω level is scaled by `midstance_omega_factor`. `None` (the
/// default) keeps the ankle still through mid-stance, as the thesis'
/// pendulum assumes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeelRise {
    /// How long before each shank-vertical instant the heel starts to
    /// rise, s (0–0.3; after the stance's foot flat).
    pub before_vertical_s: f64,
    /// The ankle's rise from the heel rise's start to where the simulated
    /// foot leaves the ground, m (0–0.05).
    pub ankle_rise_m: f64,
    /// Factor on the mid-stance ω level (0.05–1): small makes the shank
    /// nearly stop at the vertical.
    pub midstance_omega_factor: f64,
}

/// Height of the ankle joint above the ground, m (0.039 of body height,
/// Winter, Biomechanics and Motor Control of Human Movement, segment
/// lengths; a 1.75 m adult).
pub const ANKLE_HEIGHT_M: f64 = 0.068;
/// Distance of the metatarsal heads in front of the ankle joint, m: about
/// half the foot's length (0.152 of body height, Winter; a 1.75 m adult).
pub const ANKLE_BEHIND_METATARSALS_M: f64 = 0.13;

/// Stride time at `speed_mps`, s: cadence = 64 + 40·v steps/min, a linear
/// relation through typical adult values (≈ 110 steps/min at 1.2 m/s) and
/// slow post-stroke walking (≈ 76 steps/min at 0.3 m/s).
pub fn nominal_stride_time_s(speed_mps: f64) -> f64 {
    120.0 / (64.0 + 40.0 * speed_mps)
}

/// Stance share of a symmetric stride at `speed_mps` (0–1): 60 % at
/// 1.2 m/s, rising to ≈ 65 % in slow walking and 57 % at 1.8 m/s.
pub fn symmetric_stance_fraction(speed_mps: f64) -> f64 {
    (66.0 - 5.0 * speed_mps) / 100.0
}

/// Share of the stance from heel strike to mid-stance θ = 0 (the rest runs
/// to toe off): mid-stance at ≈ 24 % of the cycle when stance is 60 %.
const HEEL_STRIKE_TO_MIDSTANCE: f64 = 0.4;
/// Mid-swing ω peak position as a share of the swing.
const SWING_PEAK_POSITION: f64 = 0.45;
/// Heel off, as a share of mid-stance → toe off counted back from toe off.
const HEEL_OFF_BEFORE_TOE_OFF: f64 = 0.5;
/// Foot flat, as a share of heel strike → mid-stance counted from heel strike.
const FOOT_FLAT_AFTER_HEEL_STRIKE: f64 = 0.4;
/// Rise of the knee in mid-swing above its heel-off → foot-flat path, m
/// (the thigh flexes forward in swing, lifting the knee a few centimetres).
pub(crate) const KNEE_LIFT_M: f64 = 0.05;
/// Most samples per leg a simulation may produce (≈ 5.5 h at 100 Hz, ≈ 110 MB
/// per leg), so a large config fails cleanly instead of exhausting memory.
const MAX_SAMPLES: i64 = 2_000_000;
/// Largest stride-to-stride draw, in standard deviations.
const MAX_DRAW_SD: f64 = 3.0;

/// ω levels of one stride (rad/s), linear in its speed: stance maximum
/// −0.43 … −1.33 over 0.3 … 1.8 m/s, toe-off minimum −0.83 … −2.5, heel-strike
/// minimum −0.6 … −1.9 (shapes of Yang's Fig. 3.2 and 4.5; the swing peak
/// follows from closing θ).
#[derive(Debug, Clone, Copy)]
struct OmegaLevels {
    midstance: f64,
    toe_off_min: f64,
    heel_strike_min: f64,
}

impl OmegaLevels {
    fn new(speed_mps: f64, scale: f64) -> Self {
        Self {
            midstance: -(0.25 + 0.6 * speed_mps) * scale,
            toe_off_min: -(0.5 + 1.1 * speed_mps) * scale,
            heel_strike_min: -(0.35 + 0.85 * speed_mps) * scale,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CycleKind {
    /// Starts from quiet standing.
    Start,
    Steady,
    /// Ends in quiet standing.
    Stop,
}

/// One stride of one leg on the sample grid.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cycle {
    /// Sample index of the opening θ = 0 instant (may be negative for strides
    /// that began before the recording).
    pub start: i64,
    pub end: i64,
    pub kind: CycleKind,
    /// Foot travel along the walkway, m.
    pub distance_m: f64,
    /// Rise of the foot over the stride beyond the walkway's slope (a
    /// step of a stair), m; 0 on a plain walkway.
    pub rise_m: f64,
    /// Stride time the stance / swing durations are laid out on, s.
    pub reference_s: f64,
}

/// Gait inputs the planner needs, taken from the simulation config.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GaitInputs {
    pub sample_rate_hz: f64,
    pub speed_mps: f64,
    pub incline_pct: f64,
    pub steady_strides: usize,
    pub standing_s: f64,
    pub pattern: GaitPattern,
    pub lags: EventLags,
    pub variability: Variability,
    pub midstance_offset_s: f64,
    pub stance_roll_m: f64,
    pub heel_rise: Option<HeelRise>,
    /// Rise of the knee in mid-swing, m ([`KNEE_LIFT_M`] in a walk).
    pub knee_lift_m: f64,
    /// Stance share of every stride (0–1) instead of the one from the
    /// speed and gait pattern (running, shuffling); `None` in a walk.
    pub stance_fraction: Option<f64>,
    /// Factor on every ω level (1 in a walk; small for shuffling).
    pub omega_scale: f64,
}

/// Analytic kinematics and stride truth of one leg.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegPlan {
    pub omega: OmegaProfile,
    pub ankle: AnklePath,
    pub strides: Vec<StrideTruth>,
}

/// Both legs on one nominal sample grid `k / sample_rate_hz`, k = 0 … n−1.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WalkPlan {
    pub legs: [LegPlan; 2],
    pub sample_count: usize,
}

/// A factor 1 + cv·z, z standard normal clipped at ±[`MAX_DRAW_SD`].
pub(crate) fn draw(rng: &mut impl Rng, cv: f64) -> f64 {
    let z: f64 = rng.sample(StandardNormal);
    1.0 + cv * z.clamp(-MAX_DRAW_SD, MAX_DRAW_SD)
}

/// Lays out both legs' strides, ω key points and ankle moves.
pub(crate) fn plan_walk(gait: &GaitInputs, rng: &mut impl Rng) -> Result<WalkPlan> {
    let fs = gait.sample_rate_hz;
    let nominal_s = nominal_stride_time_s(gait.speed_mps);
    let nominal_len = (nominal_s * fs).round() as i64;
    let nominal_distance = gait.speed_mps * nominal_len as f64 / fs;
    let mut steady_length =
        || (nominal_s * draw(rng, gait.variability.stride_time_cv) * fs).round() as i64;

    // Any standing at all is at least one sample, so only 0 means mid-walk.
    let standing = if gait.standing_s > 0.0 {
        ((gait.standing_s * fs).round() as i64).max(1)
    } else {
        0
    };
    let n = gait.steady_strides;
    // Stride boundaries as sample indices. Right boundaries sit half-way
    // between left ones, so the right leg runs half a stride behind.
    let (left_bounds, right_bounds, last_sample) = if standing > 0 {
        let mut left = vec![standing, standing + nominal_len];
        for _ in 0..n {
            let last = left.last().copied().unwrap_or(standing);
            left.push(last + steady_length());
        }
        let last = left.last().copied().unwrap_or(standing);
        left.push(last + nominal_len);
        let mut right = vec![standing];
        right.extend(left.windows(2).skip(1).map(|w| (w[0] + w[1]).div_euclid(2)));
        let last = right.last().copied().unwrap_or(standing);
        right.push(last + nominal_len);
        (left, right, last + nominal_len + standing)
    } else {
        // Mid-walk recording: strides run on past both ends; the window holds
        // n complete strides of each leg.
        let lead = (0.2 * nominal_len as f64).round() as i64;
        // The first complete left stride opens at `lead`, whatever the
        // variability drew for the partial stride before it.
        let mut left = vec![lead - steady_length(), lead];
        for _ in 0..n + 2 {
            let last = left.last().copied().unwrap_or(0);
            left.push(last + steady_length());
        }
        let right: Vec<i64> = left
            .windows(2)
            .map(|w| (w[0] + w[1]).div_euclid(2))
            .collect();
        let end = right.get(n + 1).copied().unwrap_or(0) + lead;
        (left, right, end)
    };

    if last_sample >= MAX_SAMPLES {
        return Err(Error::Option(format!(
            "simulator: the walk would need {} samples per leg at {fs} Hz (at most {MAX_SAMPLES}); \
             use fewer strides, less standing or a lower sample rate",
            last_sample + 1
        )));
    }
    let mut legs = Vec::with_capacity(2);
    for (leg, bounds) in [(Leg::Left, &left_bounds), (Leg::Right, &right_bounds)] {
        let last_index = bounds.len().saturating_sub(2);
        let cycles: Vec<Cycle> = bounds
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let (start, end) = (w[0], w[1]);
                let kind = match (standing > 0, i) {
                    (true, 0) => CycleKind::Start,
                    (true, i) if i == last_index => CycleKind::Stop,
                    _ => CycleKind::Steady,
                };
                let duration_s = (end - start) as f64 / fs;
                // The leading (left) leg starts and the right leg ends with a
                // half stride, so the feet stand side by side at both ends.
                let half_step = (leg == Leg::Left && kind == CycleKind::Start)
                    || (leg == Leg::Right && kind == CycleKind::Stop);
                let (distance_m, reference_s) = match kind {
                    CycleKind::Steady => (
                        gait.speed_mps * draw(rng, gait.variability.speed_cv) * duration_s,
                        duration_s,
                    ),
                    _ if half_step => (0.5 * nominal_distance, nominal_len as f64 / fs),
                    _ => (nominal_distance, nominal_len as f64 / fs),
                };
                Cycle {
                    start,
                    end,
                    kind,
                    distance_m,
                    rise_m: 0.0,
                    reference_s,
                }
            })
            .collect();
        legs.push(plan_leg(leg, &cycles, gait, last_sample)?);
    }
    let [left, right]: [LegPlan; 2] = legs
        .try_into()
        .map_err(|_| Error::Option("internal: expected two legs".into()))?;
    Ok(WalkPlan {
        legs: [left, right],
        sample_count: (last_sample + 1) as usize,
    })
}

/// Event instants of one cycle, s.
#[derive(Debug, Clone, Copy)]
struct CycleEvents {
    start: f64,
    end: f64,
    toe_off: f64,
    heel_strike: f64,
    stance_fraction: f64,
}

/// Lays out one leg's ω key points, ankle moves and stride truth for its
/// `cycles` on the sample grid 0 … `last_sample`.
pub(crate) fn plan_leg(
    leg: Leg,
    cycles: &[Cycle],
    gait: &GaitInputs,
    last_sample: i64,
) -> Result<LegPlan> {
    let fs = gait.sample_rate_hz;
    let off = gait.midstance_offset_s;
    let slope = gait.incline_pct / 100.0;
    let (dir_x, dir_y) = (
        1.0 / (1.0 + slope * slope).sqrt(),
        slope / (1.0 + slope * slope).sqrt(),
    );

    let events: Vec<CycleEvents> = cycles
        .iter()
        .map(|c| {
            let (start, end) = (c.start as f64 / fs, c.end as f64 / fs);
            let speed = c.distance_m / (end - start);
            let stance_fraction = gait
                .stance_fraction
                .unwrap_or_else(|| gait.pattern.leg_shape(leg, speed).0);
            let heel_strike = end - HEEL_STRIKE_TO_MIDSTANCE * stance_fraction * c.reference_s;
            let toe_off = heel_strike - (1.0 - stance_fraction) * c.reference_s;
            CycleEvents {
                start,
                end,
                toe_off,
                heel_strike,
                stance_fraction,
            }
        })
        .collect();
    // Gait initiation and termination swing the shank as a steady stride at
    // the nominal speed would, so the levels at their ends match the
    // neighbouring steady strides.
    let levels = |c: &Cycle| {
        let speed = match c.kind {
            CycleKind::Steady => c.distance_m / ((c.end - c.start) as f64 / fs),
            CycleKind::Start | CycleKind::Stop => gait.speed_mps,
        };
        let levels = OmegaLevels::new(
            speed,
            gait.pattern.leg_shape(leg, speed).1 * gait.omega_scale,
        );
        match gait.heel_rise {
            Some(rise) => OmegaLevels {
                midstance: levels.midstance * rise.midstance_omega_factor,
                ..levels
            },
            None => levels,
        }
    };

    // ω key points; each cycle's swing peak is solved below.
    let mut knots: Vec<(f64, f64)> = Vec::with_capacity(4 * cycles.len() + 1);
    let mut peak_slots = Vec::with_capacity(cycles.len());
    for (i, (c, e)) in cycles.iter().zip(&events).enumerate() {
        let level = levels(c);
        let toe_off_min_s = e.toe_off - gait.lags.toe_off_s;
        if i == 0 {
            knots.push(match c.kind {
                // From standing the shank starts to turn as late as a steady
                // stride's mid-stance → toe-off-minimum stretch allows (the
                // trailing leg stands longer before its first step).
                CycleKind::Start => {
                    let push_off_s =
                        (1.0 - HEEL_STRIKE_TO_MIDSTANCE) * e.stance_fraction * c.reference_s
                            - gait.lags.toe_off_s;
                    (e.start.max(toe_off_min_s - push_off_s), 0.0)
                }
                _ => (e.start - off, level.midstance),
            });
        }
        knots.push((toe_off_min_s, level.toe_off_min));
        peak_slots.push(knots.len());
        let peak_s = e.toe_off + SWING_PEAK_POSITION * (e.heel_strike - e.toe_off);
        knots.push((peak_s, 0.0));
        knots.push((
            e.heel_strike - gait.lags.heel_strike_s,
            level.heel_strike_min,
        ));
        knots.push(match (c.kind, cycles.get(i + 1)) {
            (CycleKind::Stop, _) => (e.end, 0.0),
            (_, Some(next)) => (e.end - off, levels(next).midstance),
            (_, None) => (e.end - off, level.midstance),
        });
    }
    let ordered = knots.windows(2).all(|w| w[1].0 > w[0].0);
    let inside = events.iter().zip(&peak_slots).all(|(e, &slot)| {
        let first = knots.get(slot - 1).map_or(f64::NAN, |k| k.0);
        let last = knots.get(slot + 1).map_or(f64::NAN, |k| k.0);
        first > e.start && last < e.end
    });
    if !ordered || !inside {
        return Err(Error::Option(format!(
            "the gait events overlap at {} m/s and {fs} Hz: reduce the event lags \
             (heel strike {} s, toe off {} s) or the mid-stance offset ({off} s)",
            gait.speed_mps, gait.lags.heel_strike_s, gait.lags.toe_off_s
        )));
    }

    // θ over each stride is linear in its swing peak x: with x = 0 the stride
    // integral is I₀, and the peak's two pieces add x·(t_hs_min − t_to_min)/2.
    let zero_angle_s = events.first().map_or(0.0, |e| e.start);
    let provisional = OmegaProfile::new(&knots, zero_angle_s);
    for (e, &slot) in events.iter().zip(&peak_slots) {
        let integral = provisional.state(e.end).theta - provisional.state(e.start).theta;
        let span =
            knots.get(slot + 1).map_or(0.0, |k| k.0) - knots.get(slot - 1).map_or(0.0, |k| k.0);
        let peak = -integral / (0.5 * span);
        if peak.is_nan() || peak <= 0.0 {
            return Err(Error::Option(format!(
                "no positive swing peak closes the stride at {:.3} s; the stance \
                 share or mid-stance offset is out of range",
                e.start
            )));
        }
        if let Some(knot) = knots.get_mut(slot) {
            knot.1 = peak;
        }
    }
    let omega = OmegaProfile::new(&knots, zero_angle_s);

    let mut travelled = 0.0;
    let mut climbed = 0.0;
    let mut moves: Vec<AnkleMove> = Vec::with_capacity(cycles.len());
    let mut strides = Vec::new();
    let window_end = last_sample as f64 / fs;
    let stance_roll = [gait.stance_roll_m * dir_x, gait.stance_roll_m * dir_y];
    let heel_rise = gait.heel_rise.map(|rise| {
        let (forward, up) = (
            rise.ankle_rise_m * ANKLE_HEIGHT_M / ANKLE_BEHIND_METATARSALS_M,
            rise.ankle_rise_m,
        );
        [forward * dir_x - up * dir_y, forward * dir_y + up * dir_x]
    });
    for (c, e) in cycles.iter().zip(&events) {
        // Every move but the first leaves from a stance the ankle rolled
        // through; the landing spots (and so the stride lengths) stay put.
        let roll = if moves.is_empty() { 0.0 } else { 1.0 };
        let mut from = [
            travelled * dir_x + roll * stance_roll[0],
            travelled * dir_y + climbed + roll * stance_roll[1],
        ];
        travelled += c.distance_m;
        climbed += c.rise_m;
        let to = [travelled * dir_x, travelled * dir_y + climbed];
        let reference_stance = e.stance_fraction * c.reference_s;
        let start_s = e.toe_off
            - HEEL_OFF_BEFORE_TOE_OFF * (1.0 - HEEL_STRIKE_TO_MIDSTANCE) * reference_stance;
        let end_s = e.heel_strike
            + FOOT_FLAT_AFTER_HEEL_STRIKE * HEEL_STRIKE_TO_MIDSTANCE * reference_stance;
        // The heel rises in the stance this move leaves, from before its
        // shank-vertical instant (the cycle's start), after its foot flat.
        let mut heel_rise_s = start_s;
        if let (Some(rise), Some(vector), Some(previous)) =
            (gait.heel_rise, heel_rise, moves.last())
        {
            heel_rise_s = e.start - rise.before_vertical_s;
            if !(heel_rise_s > previous.end_s && heel_rise_s < start_s) {
                return Err(Error::Option(format!(
                    "the heel rise {} s before the shank-vertical instant at {:.3} s falls \
                     outside its stance's foot flat ({:.3}–{start_s:.3} s)",
                    rise.before_vertical_s, e.start, previous.end_s
                )));
            }
            from = [from[0] + vector[0], from[1] + vector[1]];
        }
        moves.push(AnkleMove {
            start_s,
            end_s,
            to,
            knee_from: knee_over_still_ankle(from, &omega.state(start_s)),
            knee_to: knee_over_still_ankle(to, &omega.state(end_s)),
            knee_lift_m: gait.knee_lift_m,
            heel_rise_s,
        });
        if e.start >= 0.0 && e.end <= window_end {
            let duration_s = e.end - e.start;
            let swing_s = e.heel_strike - e.toe_off;
            let stance_s = duration_s - swing_s;
            strides.push(StrideTruth {
                start_s: e.start,
                end_s: e.end,
                duration_s,
                speed_mps: c.distance_m / duration_s,
                stride_length_m: c.distance_m,
                incline_pct: 100.0 * dir_y / dir_x,
                toe_off_s: e.toe_off,
                heel_strike_s: e.heel_strike,
                stance_s,
                swing_s,
                stance_pct: 100.0 * stance_s / duration_s,
                swing_pct: 100.0 * swing_s / duration_s,
                ssr: stance_s / swing_s,
                steady: c.kind == CycleKind::Steady,
            });
        }
    }
    Ok(LegPlan {
        omega,
        ankle: AnklePath {
            start: [0.0, 0.0],
            moves,
            stance_roll,
            heel_rise,
        },
        strides,
    })
}
