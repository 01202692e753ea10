//! Simulated free-living recordings analysed live, and their strides
//! against the simulator's truth: shared by `tests/free_living.rs` and
//! `examples/free_living_3d.rs` (included by path).
#![allow(dead_code)]

use shankgait::pipeline::{Analysis, AnalysisOptions, SampleAnalysis};
use shankgait::result::LegResult;
use shankgait::simulator::{
    plan_free_living, FreeLivingConfig, FreeLivingLegTruth, FreeLivingTruth,
};
use shankgait::Leg;

/// The analysis of a simulated recording, with the days it had completed
/// halfway through and its truth.
pub struct Run {
    pub analysis: Analysis,
    pub halfway_days: shankgait::pipeline::LegPair<Vec<shankgait::result::DayOutcomes>>,
    pub truth: FreeLivingTruth,
}

/// Analyses the recording of `config` under `options`, fed its chunks as
/// they are made (shifted onto `offset_s`, e.g. a Unix start time).
pub fn run(config: &FreeLivingConfig, offset_s: f64, options: &AnalysisOptions) -> Run {
    let sim = plan_free_living(config).unwrap_or_else(|e| panic!("{e}"));
    let mut analysis = SampleAnalysis::new(options).unwrap_or_else(|e| panic!("{e}"));
    for leg in Leg::BOTH {
        analysis.open_leg(leg, "simulated").unwrap();
    }
    let mut chunks = sim.chunks(600.0).unwrap();
    let mut halfway_days = None;
    for chunk in chunks.by_ref() {
        let chunk = chunk.unwrap_or_else(|e| panic!("{e}"));
        for (leg, mut samples) in [(Leg::Left, chunk.left), (Leg::Right, chunk.right)] {
            samples.time_s.iter_mut().for_each(|t| *t += offset_s);
            analysis
                .push(leg, samples)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let done = (chunk.first_instant + chunk.instants) as f64 / config.sample_rate_hz;
        if halfway_days.is_none() && done >= 0.5 * config.duration_s {
            halfway_days = Some(analysis.completed_days());
        }
    }
    let truth = sim.truth_after(&chunks);
    Run {
        analysis: analysis
            .finish(&mut |_| {})
            .unwrap_or_else(|e| panic!("{e}")),
        halfway_days: halfway_days.unwrap_or_default(),
        truth,
    }
}

pub fn legs(run: &Run) -> [(Leg, &LegResult, &FreeLivingLegTruth); 2] {
    let result = &run.analysis.result.legs;
    [
        (Leg::Left, result.left.as_ref().unwrap(), &run.truth.left),
        (Leg::Right, result.right.as_ref().unwrap(), &run.truth.right),
    ]
}

/// The relative speed errors of the counted truth strides matched by a
/// valid estimated stride (both ends within 60 ms), by kind: straight,
/// turning, on stairs.
pub fn stride_errors_by_kind(result: &LegResult, truth: &FreeLivingLegTruth) -> [Vec<f64>; 3] {
    let mut errors: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let valid: Vec<_> = result.strides.iter().filter(|s| s.valid).collect();
    for stride in truth.strides.iter().filter(|s| s.counted) {
        let t = &stride.stride;
        let first = valid.partition_point(|s| s.start_s < t.start_s - 0.06);
        let matched = valid[first..]
            .iter()
            .take(3)
            .find(|s| (s.start_s - t.start_s).abs() < 0.06 && (s.end_s - t.end_s).abs() < 0.06);
        if let Some(speed) = matched.and_then(|s| s.speed_mps) {
            let kind = if stride.stairs.is_some() {
                2
            } else if stride.turning {
                1
            } else {
                0
            };
            errors[kind].push((speed - t.speed_mps) / t.speed_mps);
        }
    }
    errors
}
