//! The simulator's heel rise before the shank-vertical instant
//! (`SimulationConfig::heel_rise`, `src/simulator/gait.rs`): the stance the
//! MovingReality patients show at speed (docs/accuracy.md §2), the shank
//! nearly stopping at the vertical while the ankle already rises, against
//! the simulator's truth with every pendulum reference (trial speed, and
//! the incline at the instant). docs/accuracy.md
//! §8 has the table this prints.

use shankgait::pipeline::{analyze_recordings, AnalysisOptions};
use shankgait::simulator::{simulate, HeelRise, SensorErrors, SimulationConfig};
use shankgait::stride::PendulumReference;

/// Set from the patients' figures before measuring, not fitted: |ω| at
/// the vertical about a quarter of the simulator's (0.14–0.49 rad/s on
/// the treadmill at 1.2–1.6 m/s), the heel rising 0.1 s before it, the
/// ankle 2 cm up by the time the foot leaves (0.06–0.12 m/s at the
/// vertical, as the patients' ankle gain).
const RISE: HeelRise = HeelRise {
    before_vertical_s: 0.1,
    ankle_rise_m: 0.02,
    midstance_omega_factor: 0.25,
};

/// Trial speed errors (%) of both legs under every reference, and the
/// left leg's incline error (grade points) at the instant.
fn speed_errors(
    speed: f64,
    heel_rise: Option<HeelRise>,
    errors: SensorErrors,
) -> (Vec<[f64; 2]>, f64) {
    let config = SimulationConfig {
        seed: 77,
        standing_s: 0.0,
        heel_rise,
        errors,
        ..SimulationConfig::ideal(speed)
    };
    let sim = simulate(&config).unwrap();
    let mut incline_error = f64::NAN;
    let errors = PendulumReference::ALL
        .iter()
        .map(|&pendulum_reference| {
            let options = AnalysisOptions {
                pendulum_reference,
                ..AnalysisOptions::default()
            };
            let analysis =
                analyze_recordings(&sim.legs("simulated"), &options, &mut |_| {}).unwrap();
            let mut both = [0.0; 2];
            for (k, (leg, result)) in analysis.result.legs.iter().enumerate() {
                let truth = sim.truth.leg(leg);
                let steady: Vec<_> = truth.strides.iter().filter(|s| s.steady).collect();
                let true_speed =
                    steady.iter().map(|s| s.speed_mps).sum::<f64>() / steady.len() as f64;
                both[k] = 100.0 * (result.summary.speed_mps.unwrap() - true_speed) / true_speed;
                if k == 0 && pendulum_reference == PendulumReference::Instant {
                    incline_error = result.summary.incline_pct.unwrap() - config.incline_pct;
                }
            }
            both
        })
        .collect();
    (errors, incline_error)
}

#[test]
fn heel_rise_before_the_vertical_is_what_the_pendulum_misses() {
    println!(
        "| walk | speed m/s | {} | incline error, left, instant |",
        PendulumReference::ALL.map(|r| r.name()).join(" | ")
    );
    let mut rows: Vec<(&str, &str, f64, Vec<[f64; 2]>)> = Vec::new();
    for (label, errors) in [
        ("error-free", SensorErrors::none()),
        ("realistic", SensorErrors::realistic()),
    ] {
        for speed in [0.4, 1.2, 1.6] {
            let stances = [
                ("still ankle", None),
                (
                    "shank nearly stops, ankle still",
                    Some(HeelRise {
                        ankle_rise_m: 0.0,
                        ..RISE
                    }),
                ),
                ("heel rise", Some(RISE)),
            ];
            for (stance, rise) in stances {
                let (errors_pct, incline) = speed_errors(speed, rise, errors);
                let cells: Vec<String> = errors_pct
                    .iter()
                    .map(|[l, r]| format!("{l:+.1} / {r:+.1}"))
                    .collect();
                println!(
                    "| {label}, {stance} | {speed} | {} | {incline:+.2} |",
                    cells.join(" | ")
                );
                rows.push((label, stance, speed, errors_pct));
            }
        }
    }
    let instant = index(PendulumReference::Instant);
    let centred = index(PendulumReference::Centred);
    let corrected = index(PendulumReference::BeforeCorrected);
    for (label, stance, speed, errors_pct) in &rows {
        let worst = |k: usize| errors_pct[k][0].abs().max(errors_pct[k][1].abs());
        match (*label, *stance) {
            // Measured: within 0.1 % whatever the reference; a shank that
            // nearly stops at a still ankle costs nothing.
            ("error-free", "still ankle" | "shank nearly stops, ankle still") => {
                for k in [instant, centred, corrected] {
                    assert!(worst(k) < 0.15, "{speed}: {errors_pct:?}")
                }
            }
            // Measured: at the instant −6.3 / −4.1 / −3.8 % at 0.4 / 1.2 /
            // 1.6 m/s (the ankle's velocity at the vertical, missed at both
            // ends), centred −6.2 / −3.8 / −3.5 %.
            ("error-free", "heel rise") => {
                for k in [instant, centred] {
                    for error in errors_pct[k] {
                        assert!((-7.0..-3.0).contains(&error), "{speed}: {errors_pct:?}");
                    }
                }
                // Measured: the foot flat before both instants, carried
                // with the stride's correction, halves it: −2.9 / −1.9 /
                // −1.8 %.
                for error in errors_pct[corrected] {
                    assert!((-3.5..-1.0).contains(&error), "{speed}: {errors_pct:?}");
                }
            }
            _ => {}
        }
    }
}

fn index(reference: PendulumReference) -> usize {
    PendulumReference::ALL
        .iter()
        .position(|&r| r == reference)
        .unwrap()
}
