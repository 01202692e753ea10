//! Wall time of the streaming estimator on the walk `benches/streaming.rs`
//! uses (two legs at 100 Hz, realistic sensor errors with 2 % dropped
//! samples, 270 strides: about five minutes), with the stride-shape gap
//! fill ([`shankgait::gap_fill`]) on and off, for machines too small for
//! the criterion run. Each case is run `RUNS` times, alternating; the
//! fastest and the median run are printed, and the same for the batch
//! analysis of the whole walk (`analyze_recordings`, the chunked driver
//! on the same window code). `final-only` leaves the
//! provisional reports out, to tell the final passes' cost from theirs.
//!
//! `cargo run --release --example streaming_cost [RUNS] [final-only]`

use std::time::Instant;

use shankgait::pipeline::{analyze_recordings, AnalysisOptions};
use shankgait::resample::GapPolicy;
use shankgait::simulator::{self, SimulationConfig};
use shankgait::streaming::{ImuSample, StreamingAnalyzer, StreamingOptions};
use shankgait::Leg;

/// Streams both legs in alternating `chunk`-sample chunks through
/// `finish`; returns the strides reported (provisional and final).
fn stream(
    legs: &[(Leg, Vec<ImuSample>)],
    chunk: usize,
    options: &AnalysisOptions,
    streaming: StreamingOptions,
) -> usize {
    StreamingAnalyzer::new(options.clone(), streaming)
        .and_then(|live| live.replay(legs, chunk))
        .expect("the simulated walk streams")
        .len()
}

/// The fastest and the median of `times_ms`, ms.
fn fastest_and_median(times_ms: &mut [f64]) -> (f64, f64) {
    times_ms.sort_by(f64::total_cmp);
    (times_ms[0], times_ms[times_ms.len() / 2])
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(5);
    let streaming = StreamingOptions {
        provisional: !args.iter().any(|a| a == "final-only"),
        ..StreamingOptions::default()
    };
    let mut config = SimulationConfig::example();
    config.steady_strides = 270;
    let sim = simulator::simulate(&config).expect("the example configuration simulates");
    let legs: Vec<(Leg, Vec<ImuSample>)> = Leg::BOTH
        .iter()
        .map(|&leg| (leg, ImuSample::from_recording(sim.recording(leg))))
        .collect();
    let samples: usize = legs.iter().map(|(_, s)| s.len()).sum();
    let duration_s = sim.left.time_s.last().copied().unwrap_or_default();
    println!("{samples} samples, {duration_s:.0} s of walking, {runs} runs per case");
    let with_fill = |stride_shape| AnalysisOptions {
        gaps: GapPolicy {
            stride_shape,
            ..GapPolicy::default()
        },
        ..AnalysisOptions::default()
    };
    for chunk in [10, 1] {
        let mut times_ms = [Vec::new(), Vec::new()];
        let mut strides = [0, 0];
        for _ in 0..runs.max(1) {
            for (case, stride_shape) in [false, true].into_iter().enumerate() {
                let options = with_fill(stride_shape);
                let started = Instant::now();
                strides[case] = stream(&legs, chunk, &options, streaming);
                times_ms[case].push(started.elapsed().as_secs_f64() * 1e3);
            }
        }
        for (case, name) in ["line (fill off)", "stride shape"].into_iter().enumerate() {
            let (fastest, median) = fastest_and_median(&mut times_ms[case]);
            println!(
                "chunks of {chunk}, {name}: fastest {fastest:.0} ms ({:.0} k samples/s), \
                 median {median:.0} ms, {} strides reported",
                samples as f64 / fastest,
                strides[case]
            );
        }
    }
    let recordings: Vec<_> = Leg::BOTH
        .iter()
        .map(|&leg| (leg, leg.to_string(), sim.recording(leg).clone()))
        .collect();
    let mut times_ms = [Vec::new(), Vec::new()];
    for _ in 0..runs.max(1) {
        for (case, stride_shape) in [false, true].into_iter().enumerate() {
            let started = Instant::now();
            analyze_recordings(&recordings, &with_fill(stride_shape), &mut |_| {})
                .expect("the walk analyses");
            times_ms[case].push(started.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (case, name) in ["line (fill off)", "stride shape"].into_iter().enumerate() {
        let (fastest, median) = fastest_and_median(&mut times_ms[case]);
        println!(
            "batch, {name}: fastest {fastest:.0} ms ({:.0} k samples/s), median {median:.0} ms",
            samples as f64 / fastest
        );
    }
}
