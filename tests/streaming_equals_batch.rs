//! The streaming estimator gives the batch analysis' strides: simulated
//! two-leg walks with realistic sensor errors and dropped samples, streamed
//! in random chunk sizes, against the batch analysis of the same samples
//! under the mounting the stream fixed (`src/streaming.rs` explains the
//! window and what may differ).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use shankgait::events::EventParams;
use shankgait::pipeline::{analyze_recordings, AnalysisOptions};
use shankgait::result::StrideResult;
use shankgait::simulator::{simulate, GaitPattern, SimulationConfig};
use shankgait::streaming::{
    settling_samples, FinishedStride, ImuSample, StreamingAnalyzer, StreamingOptions,
};
use shankgait::{ImuRecording, Leg};

#[path = "support/datasets.rs"]
mod datasets;

/// Streams both legs, interleaved in random chunks of 1 to `max_chunk`
/// samples, and returns the strides with the options batch must use.
fn stream(
    recordings: &[(Leg, Vec<ImuSample>)],
    streaming: StreamingOptions,
    max_chunk: usize,
    seed: u64,
) -> (Vec<FinishedStride>, AnalysisOptions) {
    stream_with(
        AnalysisOptions::default(),
        recordings,
        streaming,
        max_chunk,
        seed,
    )
}

/// [`stream`] with analysis options.
fn stream_with(
    options: AnalysisOptions,
    recordings: &[(Leg, Vec<ImuSample>)],
    streaming: StreamingOptions,
    max_chunk: usize,
    seed: u64,
) -> (Vec<FinishedStride>, AnalysisOptions) {
    let mut live = StreamingAnalyzer::new(options, streaming).unwrap();
    let mut rng = StdRng::seed_from_u64(seed);
    let mut next = vec![0usize; recordings.len()];
    let mut strides = Vec::new();
    while next
        .iter()
        .zip(recordings)
        .any(|(&k, (_, samples))| k < samples.len())
    {
        let which = rng.gen_range(0..recordings.len());
        let (leg, samples) = &recordings[which];
        let from = next[which];
        let to = (from + rng.gen_range(1..=max_chunk)).min(samples.len());
        strides.extend(live.push(*leg, &samples[from..to]).unwrap());
        next[which] = to;
    }
    let batch_options = live.batch_options();
    strides.extend(live.finish().unwrap());
    (strides, batch_options)
}

fn close(a: Option<f64>, b: Option<f64>, relative: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= relative * a.abs().max(b.abs()).max(1e-12),
        (None, None) => true,
        _ => false,
    }
}

fn within(a: Option<f64>, b: Option<f64>, absolute: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() < absolute,
        (a, b) => a == b,
    }
}

/// The final (not provisional) strides of `leg`, in time order.
fn finals_of(streamed: &[FinishedStride], leg: Leg) -> Vec<&FinishedStride> {
    let mut mine: Vec<&FinishedStride> = streamed
        .iter()
        .filter(|s| s.leg == leg && !s.provisional)
        .collect();
    mine.sort_by(|a, b| a.result.start_s.total_cmp(&b.result.start_s));
    mine
}

/// How a complete stride `r` differs from `b` beyond the agreement the
/// stream promises (events to 1e-9 s, so the same sample indices; numbers
/// to 1e-6 relative): one line per difference, empty when they agree.
fn differences(r: &StrideResult, b: &StrideResult) -> Vec<String> {
    let mut found = Vec::new();
    if r.reject_reason != b.reject_reason || r.valid != b.valid {
        found.push(format!(
            "reason {:?} vs {:?}",
            r.reject_reason, b.reject_reason
        ));
    }
    for (name, x, y) in [
        ("start", Some(r.start_s), Some(b.start_s)),
        ("end", Some(r.end_s), Some(b.end_s)),
        ("toe off", r.toe_off_s, b.toe_off_s),
        ("heel strike", r.heel_strike_s, b.heel_strike_s),
    ] {
        if !within(x, y, 1e-9) {
            found.push(format!("{name} {x:?} vs {y:?}"));
        }
    }
    for (name, x, y) in [
        ("speed", r.speed_mps, b.speed_mps),
        ("length", r.stride_length_m, b.stride_length_m),
        ("incline", r.incline_pct, b.incline_pct),
        ("ssr", r.ssr, b.ssr),
    ] {
        if !close(x, y, 1e-6) {
            found.push(format!("{name} {x:?} vs {y:?}"));
        }
    }
    found
}

/// Streamed (final strides only) against batch: complete strides exactly
/// ([`differences`]); initiation and termination by reason and their
/// shank-vertical end. Returns the latency of each complete stride, s
/// (`None` for initiation and termination).
fn assert_same(leg: Leg, streamed: &[&FinishedStride], batch: &[StrideResult]) -> Vec<Option<f64>> {
    let list = |strides: &mut dyn Iterator<Item = &StrideResult>| {
        strides
            .map(|r| format!("{:.2}–{:.2} {:?}", r.start_s, r.end_s, r.reject_reason))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        streamed.len(),
        batch.len(),
        "{leg}: streamed\n{}\nbatch\n{}",
        list(&mut streamed.iter().map(|s| &s.result)),
        list(&mut batch.iter())
    );
    let mut latencies = Vec::new();
    for (s, b) in streamed.iter().zip(batch) {
        let r = &s.result;
        assert!(!s.provisional);
        let reason = r.reject_reason.as_deref().unwrap_or("");
        let what = format!("{leg} stride at {:.2} s ({reason})", b.start_s);
        assert_eq!(r.reject_reason, b.reject_reason, "{what}");
        match reason {
            "gait initiation" => {
                assert!((r.end_s - b.end_s).abs() < 1e-9, "{what}");
                latencies.push(None);
            }
            "gait termination" => {
                assert!((r.start_s - b.start_s).abs() < 1e-9, "{what}");
                latencies.push(None);
            }
            _ => {
                let found = differences(r, b);
                assert!(found.is_empty(), "{what}: {}", found.join("; "));
                latencies.push(Some(s.available_at_s - r.end_s));
            }
        }
    }
    latencies
}

/// The early reports of one leg against the batch strides: how many
/// there were, how many equal a batch stride exactly ([`differences`]),
/// and the latency of each, s. A provisional stride matches the batch
/// stride with the same start and end; one with no such stride (a
/// boundary the settled filters moved) is counted as not equal.
struct Provisional {
    count: usize,
    equal: usize,
    latencies_s: Vec<f64>,
}

fn compare_provisional(streamed: &[&FinishedStride], batch: &[StrideResult]) -> Provisional {
    let mut equal = 0;
    for p in streamed {
        let same_stride = batch.iter().find(|b| {
            (b.start_s - p.result.start_s).abs() < 1e-9 && (b.end_s - p.result.end_s).abs() < 1e-9
        });
        if let Some(b) = same_stride {
            let found = differences(&p.result, b);
            if found.is_empty() {
                equal += 1;
            } else {
                eprintln!(
                    "provisional stride at {:.2} s: {}",
                    b.start_s,
                    found.join("; ")
                );
            }
        } else {
            eprintln!(
                "provisional stride {:.2}–{:.2} s has no batch stride",
                p.result.start_s, p.result.end_s
            );
        }
    }
    Provisional {
        count: streamed.len(),
        equal,
        latencies_s: streamed
            .iter()
            .map(|s| s.available_at_s - s.result.end_s)
            .collect(),
    }
}

fn realistic_walk(seed: u64, strides: usize) -> SimulationConfig {
    let mut config = SimulationConfig::example();
    config.seed = seed;
    config.steady_strides = strides;
    config
}

/// Both legs of a simulated walk; `then` appends a second walk after it
/// (on the same clocks, 6 s of standing between: two bouts).
fn recordings(
    config: &SimulationConfig,
    then: Option<&SimulationConfig>,
) -> Vec<(Leg, ImuRecording)> {
    let first = simulate(config).unwrap();
    let second = then.map(|c| simulate(c).unwrap());
    Leg::BOTH
        .iter()
        .map(|&leg| {
            let mut recording = first.recording(leg).clone();
            if let Some(second) = &second {
                let offset_s = recording.time_s.last().copied().unwrap() + 0.01;
                let more = second.recording(leg);
                for k in 0..more.len() {
                    recording.push(offset_s + more.time_s[k], more.acc_mps2[k], more.gyr_dps[k]);
                }
            }
            (leg, recording)
        })
        .collect()
}

/// What one streamed walk gave, strides ending after the mounting was
/// fixed (earlier ones wait for it): the latencies of the final complete
/// strides, s, and the early reports against batch.
struct Streamed {
    final_latencies_s: Vec<f64>,
    provisional: Provisional,
}

/// Streams and analyses `legs` and asserts the final strides equal batch.
fn check(
    legs: &[(Leg, ImuRecording)],
    streaming: StreamingOptions,
    max_chunk: usize,
    seed: u64,
) -> Streamed {
    let samples: Vec<(Leg, Vec<ImuSample>)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, ImuSample::from_recording(recording)))
        .collect();
    let (streamed, batch_options) = stream(&samples, streaming, max_chunk, seed);
    let named: Vec<(Leg, String, ImuRecording)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, leg.to_string(), recording.clone()))
        .collect();
    let batch = analyze_recordings(&named, &batch_options, &mut |_| {}).unwrap();
    let after_mounting = |s: &&FinishedStride| s.result.end_s > streaming.mounting_after_s;
    let mut out = Streamed {
        final_latencies_s: Vec::new(),
        provisional: Provisional {
            count: 0,
            equal: 0,
            latencies_s: Vec::new(),
        },
    };
    for (leg, _) in legs {
        let theirs = &batch.result.legs.get(*leg).as_ref().unwrap().strides;
        let mine = finals_of(&streamed, *leg);
        let all = assert_same(*leg, &mine, theirs);
        out.final_latencies_s.extend(
            all.iter()
                .zip(&mine)
                .filter(|(_, s)| after_mounting(s))
                .filter_map(|(latency, _)| *latency),
        );
        let early: Vec<&FinishedStride> = streamed
            .iter()
            .filter(|s| s.leg == *leg && s.provisional)
            .filter(after_mounting)
            .collect();
        let provisional = compare_provisional(&early, theirs);
        out.provisional.count += provisional.count;
        out.provisional.equal += provisional.equal;
        out.provisional.latencies_s.extend(provisional.latencies_s);
    }
    out
}

/// The longest a final stride can wait after its closing SV event when fed
/// sample by sample at 100 Hz, s: the detector's decision reach, the 2.5 Hz
/// filter's settling margin, one final-pass interval (0.5 s) and one update
/// interval with one sample.
fn final_latency_bound_s() -> f64 {
    let settling_s = settling_samples(2.5, 100.0, 1e-13).unwrap() as f64 / 100.0;
    let streaming = StreamingOptions::default();
    EventParams::default().decision_reach_s()
        + settling_s
        + 0.5
        + streaming.update_interval_s
        + 0.01
}

/// Median and largest of the latencies, s.
fn median_and_worst(values: Vec<f64>) -> (f64, f64) {
    let median = shankgait::stats::median(&values).expect("some strides were closed");
    (
        median,
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

#[test]
fn streamed_in_random_chunks_equals_batch() {
    let hemiparetic = SimulationConfig {
        gait: GaitPattern::hemiparetic(Leg::Left),
        speed_mps: 0.6,
        ..realistic_walk(4, 12)
    };
    let cases = [
        (
            "normal, chunks of 1–40",
            recordings(&realistic_walk(1, 20), None),
            40,
        ),
        (
            "normal, chunks of 1",
            recordings(&realistic_walk(2, 20), None),
            1,
        ),
        (
            "two bouts, chunks of 1–300",
            recordings(&realistic_walk(3, 8), Some(&realistic_walk(5, 8))),
            300,
        ),
        (
            "hemiparetic 0.6 m/s, chunks of 1–40",
            recordings(&hemiparetic, None),
            40,
        ),
    ];
    for (i, (name, legs, max_chunk)) in cases.iter().enumerate() {
        let streamed = check(legs, StreamingOptions::default(), *max_chunk, 7 + i as u64);
        let (median, worst) = median_and_worst(streamed.final_latencies_s);
        let early = streamed.provisional;
        let (early_median, early_worst) = median_and_worst(early.latencies_s);
        eprintln!(
            "{name}: final strides {median:.2} s after the closing shank-vertical event \
             (worst {worst:.2} s); provisional {early_median:.2} s (worst {early_worst:.2} s), \
             {} of {} equal to batch",
            early.equal, early.count
        );
        // Measured with single samples: final 12.43 s median, 14.26 s worst.
        // A final stride waits until its decision cannot change: the
        // decision reach past its end (11 s by default), the 2.76 s
        // settling of the 2.5 Hz filter and up to one final-pass interval;
        // chunks add up to their length.
        // Provisional: 0.55 s median, 0.56 s worst at 1.1 m/s (0.35 s from
        // the shank-vertical event to toe off, then 0.2 s until the 2.5 Hz
        // ω of the next swing has turned positive past the swing floor),
        // every one equal to batch (31 of 31 in both normal walks).
        if *max_chunk == 1 {
            assert!(
                worst <= final_latency_bound_s(),
                "{name}: worst latency {worst:.2} s"
            );
            assert!(
                early_worst < 0.6,
                "{name}: worst provisional latency {early_worst:.2} s"
            );
        }
        assert!(
            early.count > 0 && early.equal as f64 >= 0.95 * early.count as f64,
            "{name}: {} of {} provisional strides equal to batch",
            early.equal,
            early.count
        );
    }
}

/// How soon a provisional stride comes at slow, normal and brisk walking,
/// fed sample by sample: after the closing SV event the shank must reach
/// toe off and begin its swing, which takes longer the slower the walk.
#[test]
fn provisional_latency_grows_as_walking_slows() {
    // Measured: 0.69 s median at 0.6 m/s, 0.55 s at 1.1 m/s, 0.46 s at
    // 1.6 m/s; every provisional stride equal to its batch stride.
    for (speed_mps, bound_s) in [(0.6, 0.72), (1.1, 0.58), (1.6, 0.5)] {
        let config = SimulationConfig {
            speed_mps,
            ..realistic_walk(51, 20)
        };
        let streamed = check(
            &recordings(&config, None),
            StreamingOptions::default(),
            1,
            51,
        );
        let early = streamed.provisional;
        let (median, worst) = median_and_worst(early.latencies_s);
        eprintln!(
            "{speed_mps} m/s: provisional {median:.2} s (worst {worst:.2} s), {} of {} equal to batch",
            early.equal, early.count
        );
        assert!(
            median < bound_s,
            "{speed_mps} m/s: provisional median {median:.2} s"
        );
        assert_eq!(early.equal, early.count, "{speed_mps} m/s");
    }
}

#[test]
fn with_a_looser_settling_tolerance_strides_still_agree() {
    let streaming = StreamingOptions {
        settling_tolerance: 1e-6,
        ..StreamingOptions::default()
    };
    let mut latencies = Vec::new();
    for seed in 10..14 {
        latencies.extend(
            check(
                &recordings(&realistic_walk(seed, 20), None),
                streaming,
                1,
                seed,
            )
            .final_latencies_s,
        );
    }
    let (median, worst) = median_and_worst(latencies);
    // The same strides and events, with a settling margin of 1.31 s instead
    // of 2.76 s (measured on these four walks: latency median 12.33 s,
    // worst 12.79 s; the decision reach dominates).
    eprintln!("tolerance 1e-6: latency median {median:.2} s, worst {worst:.2} s");
}

/// A one-hour session (about 3250 strides a leg) in chunks of 1–40: the
/// same strides as batch, and the buffers stay small. About a minute in a
/// debug build: `cargo test --test streaming_equals_batch -- --ignored`.
#[test]
#[ignore]
fn one_hour_session_keeps_memory_bounded() {
    let started = std::time::Instant::now();
    let legs = recordings(&realistic_walk(21, 3250), None);
    let duration_s = legs[0].1.time_s.last().copied().unwrap();
    assert!(duration_s > 3600.0, "{duration_s} s");
    let samples: Vec<(Leg, Vec<ImuSample>)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, ImuSample::from_recording(recording)))
        .collect();
    let mut live =
        StreamingAnalyzer::new(AnalysisOptions::default(), StreamingOptions::default()).unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    let mut streamed = Vec::new();
    let mut next = [0usize; 2];
    let mut most_after_mounting = [0usize; 2];
    while next.iter().zip(&samples).any(|(&k, (_, s))| k < s.len()) {
        let which = rng.gen_range(0..2);
        let (leg, leg_samples) = &samples[which];
        let to = (next[which] + rng.gen_range(1..=40)).min(leg_samples.len());
        streamed.extend(live.push(*leg, &leg_samples[next[which]..to]).unwrap());
        next[which] = to;
        if live.mounting(*leg).is_some() {
            let held = live.buffered_samples(*leg).0;
            most_after_mounting[which] = most_after_mounting[which].max(held);
        }
    }
    let most: Vec<usize> = Leg::BOTH
        .iter()
        .map(|&leg| live.buffered_samples(leg).1)
        .collect();
    let batch_options = live.batch_options();
    streamed.extend(live.finish().unwrap());
    let streaming_s = started.elapsed().as_secs_f64();
    let named: Vec<(Leg, String, ImuRecording)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, leg.to_string(), recording.clone()))
        .collect();
    let batch = analyze_recordings(&named, &batch_options, &mut |_| {}).unwrap();
    for leg in Leg::BOTH {
        let mine = finals_of(&streamed, leg);
        let theirs = &batch.result.legs.get(leg).as_ref().unwrap().strides;
        assert!(theirs.len() > 3000);
        assert_same(leg, &mine, theirs);
    }
    eprintln!(
        "one hour: {} strides; most raw samples held {most:?} (after the mounting was fixed \
         {most_after_mounting:?}); simulation and streaming {streaming_s:.0} s, total {:.0} s",
        streamed.len(),
        started.elapsed().as_secs_f64()
    );
    // The window: 2 × 276 settling samples, the 0.5 s pre-roll, the
    // decision reach (11 s), the median stride time's history (30 s),
    // three of the longest (4 s) strides and a swing threshold's reach
    // (4 s): 6302 samples, plus one chunk. Measured: at most MEASURED
    // samples after the mounting was fixed; 10 s (1000 samples) plus a
    // chunk before the mounting is known.
    let p = EventParams::default();
    let window_s = 0.5
        + p.decision_reach_s()
        + p.stride_time_history_s
        + 3.0 * p.max_stride_s
        + p.statistics_window_s
        + shankgait::events::SWING_LOBE_REACH_S;
    let bound = 2 * 276 + (window_s * 100.0).ceil() as usize + 40;
    for held in most_after_mounting {
        assert!(held <= bound, "{held} samples held, more than {bound}");
    }
}

/// The first complete stride of a walk lies over a gap too long to bridge:
/// the initiation segment's length is the median stride time at that
/// rejected stride, from the valid ones after it, so the stream must hold
/// the initiation back until those are decided.
#[test]
fn a_walk_starting_with_a_rejected_stride_still_gets_its_initiation() {
    let mut legs = recordings(&realistic_walk(31, 20), None);
    let named: Vec<(Leg, String, ImuRecording)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, leg.to_string(), recording.clone()))
        .collect();
    let before = analyze_recordings(&named, &AnalysisOptions::default(), &mut |_| {}).unwrap();
    for (leg, recording) in &mut legs {
        let strides = &before.result.legs.get(*leg).as_ref().unwrap().strides;
        let first = strides.iter().find(|s| s.valid).unwrap();
        // 0.2 s missing in the middle of it.
        let middle_s = 0.5 * (first.start_s + first.end_s);
        let keep: Vec<usize> = (0..recording.len())
            .filter(|&k| (recording.time_s[k] - middle_s).abs() > 0.1)
            .collect();
        *recording = ImuRecording {
            time_s: keep.iter().map(|&k| recording.time_s[k]).collect(),
            acc_mps2: keep.iter().map(|&k| recording.acc_mps2[k]).collect(),
            gyr_dps: keep.iter().map(|&k| recording.gyr_dps[k]).collect(),
        };
    }
    check(&legs, StreamingOptions::default(), 20, 3);
}

/// Two sensors with their own clocks (offsets of seconds, ±50 ppm drift)
/// whose samples reach the host late by BLE connection-interval waits: each
/// leg's device time stamps, mapped to the host axis by its own
/// [`DeviceClock`] fit (frozen after 5 s, so times never move), give the
/// strides the batch analysis finds on the true sample instants.
#[test]
fn two_device_clocks_share_the_host_axis() {
    use shankgait::clock::{ClockEstimate, ClockOptions, DeviceClock};
    let legs = recordings(&realistic_walk(41, 20), None);
    let mut rng = StdRng::seed_from_u64(41);
    let mut live =
        StreamingAnalyzer::new(AnalysisOptions::default(), StreamingOptions::default()).unwrap();
    let mut streamed = Vec::new();
    for ((leg, recording), (offset_s, drift)) in legs.iter().zip([(17.25, 50e-6), (-3.5, -50e-6)]) {
        let mut clock = DeviceClock::new(ClockOptions::default()).unwrap();
        let mut frozen: Option<ClockEstimate> = None;
        let mut pending: Vec<(f64, ImuSample)> = Vec::new();
        for k in 0..recording.len() {
            let host_s = recording.time_s[k];
            let device_stamp_s = (host_s - offset_s) / (1.0 + drift) + 100.0;
            let wait_s = 0.0075 - host_s.rem_euclid(0.0075) + rng.gen_range(0.0..0.0005);
            let time = clock
                .observe(Some(device_stamp_s), None, host_s + wait_s)
                .unwrap();
            let sample = ImuSample {
                time_s: 0.0,
                acc_mps2: recording.acc_mps2[k],
                gyr_dps: recording.gyr_dps[k],
            };
            pending.push((time.device_s, sample));
            if frozen.is_none() && time.device_s >= 5.0 {
                frozen = clock.estimate();
            }
            if let Some(fit) = frozen {
                let mapped: Vec<ImuSample> = pending
                    .drain(..)
                    .map(|(device_s, sample)| ImuSample {
                        time_s: fit.to_host_s(device_s),
                        ..sample
                    })
                    .collect();
                streamed.extend(live.push(*leg, &mapped).unwrap());
            }
        }
    }
    streamed.extend(live.finish().unwrap());
    let named: Vec<(Leg, String, ImuRecording)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, leg.to_string(), recording.clone()))
        .collect();
    let truth = analyze_recordings(&named, &AnalysisOptions::default(), &mut |_| {}).unwrap();
    let mut worst_s: f64 = 0.0;
    for leg in Leg::BOTH {
        let mine = finals_of(&streamed, leg);
        let theirs = &truth.result.legs.get(leg).as_ref().unwrap().strides;
        assert_eq!(mine.len(), theirs.len(), "{leg}");
        for (s, b) in mine.iter().zip(theirs) {
            if b.valid {
                for (x, y) in [
                    (s.result.start_s, b.start_s),
                    (s.result.heel_strike_s.unwrap(), b.heel_strike_s.unwrap()),
                ] {
                    worst_s = worst_s.max((x - y).abs());
                }
            }
        }
    }
    // Measured within 1.1 ms when the shank-vertical event was the 2.5 Hz
    // maximum; refined on the flatter-topped 10 Hz ω, the ~1 ms clock error
    // can move one boundary by a sample: measured 10.1 ms. A misplaced leg
    // or a wrong offset would be off by tens of milliseconds or more.
    eprintln!(
        "worst stride start / heel strike difference on the host axis {:.2} ms",
        worst_s * 1e3
    );
    assert!(worst_s < 0.012, "{worst_s} s");
}

/// Real recordings streamed sample by sample (people after stroke on a
/// treadmill, MovingReality; Xsens MTw at 100 Hz with its dropped samples).
///
/// Two decisions of the detector rest on statistics of the whole recording
/// that the stream knows only from its window (module doc of
/// `src/streaming.rs`): the swing-peak threshold and the median stride
/// time. On steady gait they agree; on MR001's circumducting paretic leg,
/// whose strides last anything from 1.1 to 3.3 s, some accept/reject
/// decisions differ. So here every stride must have the same boundaries
/// and events as in batch, strides both accept the same numbers, and the
/// differing decisions are counted.
#[test]
fn real_treadmill_recordings_streamed_match_batch() {
    use shankgait::evaluation::movingreality_trials;
    let dir = datasets::movingreality_dir()
        .expect("shared/data beside the repository (or SHANKGAIT_DATA)");
    let (mut strides, mut decided_otherwise, mut early, mut early_equal) = (0, 0, 0, 0);
    let (mut final_latencies_s, mut early_latencies_s) = (Vec::new(), Vec::new());
    for trial in movingreality_trials(&dir).expect("manifest.json") {
        let legs = datasets::treadmill_legs(&dir, &trial);
        let samples: Vec<(Leg, Vec<ImuSample>)> = legs
            .iter()
            .map(|(leg, _, recording)| (*leg, ImuSample::from_recording(recording)))
            .collect();
        let (streamed, batch_options) = stream(&samples, StreamingOptions::default(), 1, 1);
        let batch = analyze_recordings(&legs, &batch_options, &mut |_| {}).unwrap();
        let mut trial_differs = 0;
        for (leg, ..) in &legs {
            let theirs = &batch.result.legs.get(*leg).as_ref().unwrap().strides;
            let mine = |provisional: bool| {
                streamed
                    .iter()
                    .filter(move |s| s.leg == *leg && s.provisional == provisional)
            };
            let finals: Vec<&FinishedStride> = mine(false).collect();
            let complete = |reason: &Option<String>| {
                reason
                    .as_deref()
                    .is_none_or(|r| r != "gait initiation" && r != "gait termination")
            };
            for b in theirs.iter().filter(|b| complete(&b.reject_reason)) {
                let what = format!("{}, {leg} stride at {:.2} s", trial.file, b.start_s);
                let Some(s) = finals
                    .iter()
                    .find(|s| (s.result.start_s - b.start_s).abs() < 1e-9)
                else {
                    // Only the recording's first stride may be taken for
                    // the walk's initiation instead (the median decides).
                    let initiation = finals.iter().any(|s| {
                        s.result.reject_reason.as_deref() == Some("gait initiation")
                            && (s.result.end_s - b.end_s).abs() < 1e-9
                    });
                    assert!(initiation, "{what}: not streamed");
                    trial_differs += 1;
                    continue;
                };
                let found = differences(&s.result, b);
                let events_differ = found.iter().any(|d| {
                    ["start", "end", "toe off", "heel strike"]
                        .iter()
                        .any(|e| d.starts_with(e))
                });
                assert!(!events_differ, "{what}: {}", found.join("; "));
                if s.result.valid && b.valid {
                    assert!(found.is_empty(), "{what}: {}", found.join("; "));
                }
                strides += 1;
                if !found.is_empty() {
                    trial_differs += 1;
                } else if s.result.end_s > 10.0 {
                    final_latencies_s.push(s.available_at_s - s.result.end_s);
                }
            }
            // Streamed segments batch does not have (an initiation where
            // batch found the walk already under way, say).
            trial_differs += finals
                .iter()
                .filter(|s| {
                    !theirs.iter().any(|b| {
                        (s.result.start_s - b.start_s).abs() < 1e-9
                            && (s.result.end_s - b.end_s).abs() < 1e-9
                    })
                })
                .count();
            let early_reports: Vec<&FinishedStride> =
                mine(true).filter(|s| s.result.end_s > 10.0).collect();
            let compared = compare_provisional(&early_reports, theirs);
            early += compared.count;
            early_equal += compared.equal;
            early_latencies_s.extend(compared.latencies_s);
        }
        eprintln!("{}: {trial_differs} decisions differ", trial.file);
        decided_otherwise += trial_differs;
    }
    let (median, worst) = median_and_worst(final_latencies_s);
    let (early_median, early_worst) = median_and_worst(early_latencies_s);
    // Measured: 2723 strides, none decided otherwise; final strides
    // 13.98 s median; provisional 0.54 s median, 2572 of 2628 equal to batch.
    assert_eq!(
        decided_otherwise, 0,
        "{decided_otherwise} of {strides} decisions differ"
    );
    assert!(
        worst <= final_latency_bound_s(),
        "final latency {worst:.2} s"
    );
    assert!(
        early_equal as f64 >= 0.95 * early as f64 && early_median < 0.6,
        "{early_equal} of {early} provisional strides equal to batch, median {early_median:.2} s"
    );
    eprintln!(
        "treadmill: {strides} strides, {decided_otherwise} accept/reject decisions differ; \
         final strides {median:.2} s after the closing shank-vertical event (worst {worst:.2} s); \
         provisional {early_median:.2} s (worst {early_worst:.2} s), {early_equal} of {early} \
         equal to batch"
    );
}

#[test]
fn three_d_strides_streamed_equal_batch() {
    // The 3-D strides (`three_d_strides`) take two more filtered channels
    // through the same windows; the live estimator must still give batch's
    // final strides, and the option must change them.
    let legs = recordings(&realistic_walk(1, 20), None);
    let samples: Vec<(Leg, Vec<ImuSample>)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, ImuSample::from_recording(recording)))
        .collect();
    let named: Vec<(Leg, String, ImuRecording)> = legs
        .iter()
        .map(|(leg, recording)| (*leg, leg.to_string(), recording.clone()))
        .collect();
    let options = AnalysisOptions {
        three_d_strides: true,
        ..AnalysisOptions::default()
    };
    let (streamed, batch_options) =
        stream_with(options, &samples, StreamingOptions::default(), 40, 11);
    assert!(batch_options.three_d_strides);
    let batch = analyze_recordings(&named, &batch_options, &mut |_| {}).unwrap();
    let sagittal = analyze_recordings(
        &named,
        &AnalysisOptions {
            three_d_strides: false,
            ..batch_options.clone()
        },
        &mut |_| {},
    )
    .unwrap();
    for (leg, _) in &legs {
        let theirs = &batch.result.legs.get(*leg).unwrap().strides;
        assert_same(*leg, &finals_of(&streamed, *leg), theirs);
        let plane = &sagittal.result.legs.get(*leg).unwrap().strides;
        let changed = theirs
            .iter()
            .zip(plane)
            .filter(|(a, b)| a.speed_mps.is_some() && a.speed_mps != b.speed_mps)
            .count();
        assert!(changed > 0, "{leg}: the 3-D option changed no stride");
    }
}
