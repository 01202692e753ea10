//! Samples per second the streaming estimator sustains: two legs of a
//! simulated walk at 100 Hz (realistic sensor errors, default
//! `cabscs-sm-numeric` model) pushed in chunks of 10 samples (a BLE
//! notification carries a few) and of single samples, through `finish`.
//! Criterion reports the throughput in samples (elements) per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use shankgait::pipeline::AnalysisOptions;
use shankgait::simulator::{self, SimulationConfig};
use shankgait::streaming::{ImuSample, StreamingAnalyzer, StreamingOptions};
use shankgait::Leg;

/// Streams both legs, alternating `chunk`-sample chunks, and returns the
/// number of strides reported.
fn stream(legs: &[(Leg, Vec<ImuSample>)], chunk: usize) -> usize {
    StreamingAnalyzer::new(AnalysisOptions::default(), StreamingOptions::default())
        .and_then(|live| live.replay(legs, chunk))
        .expect("the simulated walk streams")
        .len()
}

fn benches(c: &mut Criterion) {
    let mut config = SimulationConfig::example();
    // About five minutes of walking.
    config.steady_strides = 270;
    let sim = simulator::simulate(&config).expect("the example configuration simulates");
    let legs: Vec<(Leg, Vec<ImuSample>)> = Leg::BOTH
        .iter()
        .map(|&leg| (leg, ImuSample::from_recording(sim.recording(leg))))
        .collect();
    let samples: usize = legs.iter().map(|(_, s)| s.len()).sum();

    let mut group = c.benchmark_group("streaming_two_legs_100hz");
    group.sample_size(10);
    group.throughput(Throughput::Elements(samples as u64));
    for chunk in [10, 1] {
        group.bench_function(format!("chunks of {chunk}"), |b| {
            b.iter(|| stream(&legs, chunk))
        });
    }
    group.finish();
}

criterion_group!(streaming_benches, benches);
criterion_main!(streaming_benches);
