//! Change over time on simulated visits with known speed: walks at 0.6, 0.7
//! and 0.85 m/s (the #10 example: a person improving from limited community
//! to community ambulation), each analysed as a clinic would, summarised
//! as a visit and compared. The truth decides what the verdicts must be.

use shankgait::longitudinal::{compare_visits, Population, SpeedVerdict, Visit, VisitSummary};
use shankgait::pipeline::{analyze_recordings, AnalysisOptions};
use shankgait::simulator::{simulate, SimulationConfig};
use shankgait::Leg;

fn visit(id: &str, date: &str, speed_mps: f64, seed: u64) -> Visit {
    let config = SimulationConfig {
        seed,
        speed_mps,
        steady_strides: 12,
        ..SimulationConfig::example()
    };
    let sim = simulate(&config).expect("simulates");
    let analysis = analyze_recordings(
        &[
            (Leg::Left, "left".into(), sim.left),
            (Leg::Right, "right".into(), sim.right),
        ],
        &AnalysisOptions::default(),
        &mut |_| {},
    )
    .expect("analyses");
    Visit {
        id: id.into(),
        date: date.into(),
        test: "10mwt".into(),
        summary: VisitSummary::from_result(&analysis.result).expect("summarises"),
    }
}

#[test]
fn three_simulated_visits_show_the_trend_and_a_meaningful_last_change() {
    let truth = [0.6, 0.7, 0.85];
    let visits: Vec<Visit> = [
        ("v1", "2026-03-02"),
        ("v2", "2026-03-09"),
        ("v3", "2026-03-16"),
    ]
    .iter()
    .zip(truth)
    .zip([21, 22, 23])
    .map(|((&(id, date), speed), seed)| visit(id, date, speed, seed))
    .collect();
    let trend = compare_visits(&visits, Population::Stroke).expect("compares");

    let speed = trend
        .series
        .iter()
        .find(|s| s.metric == "speed_both")
        .expect("speed series");
    for (point, true_speed) in speed.points.iter().zip(truth) {
        let error = (point.value - true_speed) / true_speed;
        println!(
            "{}: {:.4} m/s (truth {true_speed}), SD {:?}",
            point.date, point.value, point.sd
        );
        assert!(
            error.abs() < 0.03,
            "{}: {:.4} against {true_speed}",
            point.date,
            point.value
        );
        assert!(point.sd.is_some_and(|sd| sd > 0.0 && sd < 0.1), "{point:?}");
    }
    for metric in [
        "stride_length_left",
        "stride_length_right",
        "cadence_left",
        "slr",
        "ssr_right",
    ] {
        let series = trend
            .series
            .iter()
            .find(|s| s.metric == metric)
            .expect(metric);
        assert_eq!(series.points.len(), 3, "{metric}");
    }

    let last = trend
        .since_previous
        .expect("a previous visit")
        .speed
        .expect("speeds");
    println!("since previous: {}", last.words);
    assert_eq!(last.verdict, SpeedVerdict::ImprovedCategory);
    assert!(last.clinically_meaningful);
    let overall = trend
        .since_first
        .expect("a first visit")
        .speed
        .expect("speeds");
    println!("since first: {}", overall.words);
    assert_eq!(overall.verdict, SpeedVerdict::ImprovedBeyondMcid);
    assert!(
        (overall.delta_mps - 0.25).abs() < 0.03,
        "{}",
        overall.delta_mps
    );
}

#[test]
fn two_visits_at_the_same_speed_show_no_change() {
    let visits = [
        visit("a", "2026-03-02", 0.7, 31),
        visit("b", "2026-03-09", 0.7, 32),
    ];
    let comparison = compare_visits(&visits, Population::Stroke)
        .unwrap()
        .since_previous
        .unwrap();
    let speed = comparison.speed.unwrap();
    assert_eq!(
        speed.verdict,
        SpeedVerdict::NoDetectableChange,
        "{}",
        speed.words
    );
    // Same gait, other sensor errors: stride length and cadence within the
    // stride-to-stride variation.
    for metric in comparison
        .metrics
        .iter()
        .filter(|m| m.metric.starts_with("cadence"))
    {
        assert_eq!(metric.detectable, Some(false), "{}", metric.words);
    }
}
