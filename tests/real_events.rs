//! Gait-event timing and segmentation on real recordings.
//!
//! * Marpino walking data set (GitHub `Marpino/Walking-dataset`, 2018): young,
//!   elderly and additional subjects walking 5 m with heel and toe pressure
//!   insoles. True heel contact and toe off come from the insoles; the
//!   detected HS and TO are compared with them, without and with the
//!   default timing offsets of `EventParams`.
//! * MovingReality (Ensink et al., Sensors 2024): people after stroke on a
//!   treadmill; the share of rejected strides and the reasons.
//!
//! Run with `cargo test --test real_events -- --nocapture` to see the tables.
//! The data are read from `shared/data` (`evaluation::shared_data_dir`; see
//! its README); the tests
//! are skipped with a message when the folder is missing.

use shankgait::events::{detect_strides, EventParams, StrideEvents};
use shankgait::io::ColumnMapping;
use shankgait::{stats, SagittalSignals};
use std::collections::BTreeMap;

#[path = "support/datasets.rs"]
mod datasets;
#[path = "support/insoles.rs"]
mod insoles;
#[path = "support/table.rs"]
mod table;

use datasets::{data_files, read};
use insoles::pressure_events;

fn sagittal(
    t0_s: f64,
    omega_rps: Vec<f64>,
    acc_t_mps2: Vec<f64>,
    acc_n_mps2: Vec<f64>,
) -> SagittalSignals {
    SagittalSignals {
        t0_s,
        sample_rate_hz: 100.0,
        omega_rps,
        acc_t_mps2,
        acc_n_mps2,
        off_plane_rps: vec![],
        acc_z_mps2: vec![],
        gaps: vec![],
    }
}

/// Median and interquartile range (linear interpolation between order
/// statistics, `shankgait::stats::quantile`), s; NaN for no values.
fn median_iqr(values: &[f64]) -> (f64, f64) {
    let quantile = |q: f64| stats::quantile(values, q).unwrap_or(f64::NAN);
    (quantile(0.5), quantile(0.75) - quantile(0.25))
}

// ---------------------------------------------------------------- Marpino

/// detected − true, s, for each detected event with a true event within
/// `MATCH_S`.
const MATCH_S: f64 = 0.15;

fn differences(detected: impl Iterator<Item = f64>, truth: &[f64], out: &mut Vec<f64>) -> usize {
    let mut unmatched = 0;
    for t in detected {
        let nearest = truth
            .iter()
            .map(|&u| t - u)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()));
        match nearest {
            Some(d) if d.abs() <= MATCH_S => out.push(d),
            _ => unmatched += 1,
        }
    }
    unmatched
}

#[derive(Default)]
struct Cohort {
    heel_strike: Vec<f64>,
    toe_off: Vec<f64>,
    unmatched: usize,
    valid_strides: usize,
    rejected_strides: usize,
}

/// Runs the detector on both shanks of every Marpino trial and collects the
/// event timing errors per cohort (file-name prefix).
fn marpino_timing(params: &EventParams) -> Option<BTreeMap<String, Cohort>> {
    let files = data_files("marpino")?;
    let mut cohorts: BTreeMap<String, Cohort> = BTreeMap::new();
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let cohort_name = name.split("__").next().unwrap().to_string();
        let (bytes, recordings) = read(&path, Some(&ColumnMapping::marpino_shanks()));
        let cohort = cohorts.entry(cohort_name).or_default();
        // Shank z is the sagittal axis with opposite signs on the two legs:
        // +z (right) and −z (left) give positive swing peaks in every file.
        for (side, sign, shank) in [("r", 1.0, &recordings.right), ("l", -1.0, &recordings.left)] {
            let shank = shank
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: no {side}shank sensor"));
            let time_s = &shank.time_s;
            let omega = shank
                .gyr_dps
                .iter()
                .map(|g| sign * g[2].to_radians())
                .collect();
            let acc_n = shank.acc_mps2.iter().map(|a| a[0]).collect();
            let acc_t = shank.acc_mps2.iter().map(|a| a[1]).collect();
            let signals = sagittal(time_s[0], omega, acc_t, acc_n);
            let strides = detect_strides(&signals, params).unwrap();
            let (valid, rejected): (Vec<&StrideEvents>, Vec<&StrideEvents>) =
                strides.iter().partition(|s| s.is_valid());
            cohort.valid_strides += valid.len();
            cohort.rejected_strides += rejected.len();
            let (toe, heel) = (format!("{side}foot_ext1"), format!("{side}foot_ext2"));
            let pressure = table::named_columns(&name, &bytes, &[&toe, &heel]);
            let (toe, heel) = (&pressure[0], &pressure[1]);
            // The insole samples pair with the IMU ones row by row.
            assert_eq!(toe.len(), time_s.len(), "{name}: {side}foot rows");
            if let Some(contacts) = pressure_events(time_s, heel, true) {
                let detected = valid.iter().filter_map(|s| s.heel_strike_s);
                cohort.unmatched += differences(detected, &contacts, &mut cohort.heel_strike);
            }
            if let Some(lifts) = pressure_events(time_s, toe, false) {
                let detected = valid.iter().filter_map(|s| s.toe_off_s);
                cohort.unmatched += differences(detected, &lifts, &mut cohort.toe_off);
            }
        }
    }
    Some(cohorts)
}

#[derive(Clone, Copy)]
enum Event {
    HeelStrike,
    ToeOff,
}

impl Event {
    const BOTH: [Event; 2] = [Event::HeelStrike, Event::ToeOff];

    fn name(self) -> &'static str {
        match self {
            Event::HeelStrike => "HS",
            Event::ToeOff => "TO",
        }
    }

    fn of(self, cohort: &Cohort) -> &[f64] {
        match self {
            Event::HeelStrike => &cohort.heel_strike,
            Event::ToeOff => &cohort.toe_off,
        }
    }
}

/// The population cohorts the default offsets are taken from. The
/// Additional cohort is one person (30 trials); pooling it in would let a
/// single subject set the product default.
const POPULATION: [&str; 2] = ["Young", "Elderly"];

fn pooled(cohorts: &BTreeMap<String, Cohort>, event: Event, names: &[&str]) -> Vec<f64> {
    cohorts
        .iter()
        .filter(|(name, _)| names.is_empty() || names.contains(&name.as_str()))
        .flat_map(|(_, c)| event.of(c).iter().copied())
        .collect()
}

fn print_timing(title: &str, cohorts: &BTreeMap<String, Cohort>) {
    println!("\n{title}");
    println!("| cohort | event | n | median (ms) | IQR (ms) |");
    println!("|---|---|---|---|---|");
    let mut rows: Vec<(String, Vec<&str>)> = cohorts
        .keys()
        .map(|k| (k.clone(), vec![k.as_str()]))
        .collect();
    rows.push(("Young+Elderly".into(), POPULATION.to_vec()));
    rows.push(("all".into(), vec![]));
    for (label, names) in &rows {
        for event in Event::BOTH {
            let values = pooled(cohorts, event, names);
            let (median, iqr) = median_iqr(&values);
            println!(
                "| {label} | {} | {} | {:.1} | {:.0} |",
                event.name(),
                values.len(),
                median * 1e3,
                iqr * 1e3
            );
        }
    }
    for (name, c) in cohorts {
        println!(
            "{name}: {} valid, {} rejected strides, {} detected events without a pressure event within {MATCH_S} s",
            c.valid_strides, c.rejected_strides, c.unmatched
        );
    }
}

#[test]
fn marpino_event_timing_against_pressure_insoles() {
    let raw_params = EventParams {
        heel_strike_offset_s: 0.0,
        toe_off_offset_s: 0.0,
        ..EventParams::default()
    };
    let Some(raw) = marpino_timing(&raw_params) else {
        return;
    };
    print_timing(
        "Raw 10 Hz ω minima − pressure events (detected − true)",
        &raw,
    );
    let corrected = marpino_timing(&EventParams::default()).unwrap();
    print_timing("With the default timing offsets", &corrected);

    for event in Event::BOTH {
        let name = event.name();
        let population = pooled(&corrected, event, &POPULATION);
        assert!(
            population.len() >= 150,
            "{name}: only {} matched events",
            population.len()
        );
        let (median, iqr) = median_iqr(&population);
        // The offsets are the young+elderly raw medians rounded to the
        // millisecond, so the corrected median is within that rounding.
        assert!(
            median.abs() <= 0.001,
            "{name}: young+elderly median {median:.4} s after correction"
        );
        // Measured stride-to-stride spread (IQR 35–45 ms); a constant
        // offset cannot reduce it.
        assert!(iqr <= 0.050, "{name}: young+elderly IQR {iqr:.4} s");
        for (cohort, c) in &corrected {
            let (median, _) = median_iqr(event.of(c));
            // The cohorts' own medians lie up to 37 ms from the
            // population default (TO of the single Additional subject).
            assert!(
                median.abs() <= 0.040,
                "{cohort} {name}: median {median:.4} s after correction"
            );
        }
    }
}

// ----------------------------------------------------------- MovingReality

#[test]
fn movingreality_hemiparetic_segmentation() {
    let Some(files) = data_files("movingreality") else {
        return;
    };
    let params = EventParams::default();
    let mut total = 0;
    let mut total_rejected = 0;
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    let mut too_few: Vec<String> = Vec::new();
    println!("\n| trial | leg | strides | rejected | median stride (s) |");
    println!("|---|---|---|---|---|");
    for path in files {
        let name = path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .replace(".csv.gz", "");
        let (_, recordings) = read(&path, None);
        for (leg, recording) in [("left", &recordings.left), ("right", &recordings.right)] {
            let recording = recording
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: no {leg} sensor"));
            // Sensor y is the medio-lateral axis; +y gives positive swing
            // peaks on both legs in all 18 trials.
            let omega = recording
                .gyr_dps
                .iter()
                .map(|g| g[1].to_radians())
                .collect();
            let acc = |axis: usize| recording.acc_mps2.iter().map(|a| a[axis]).collect();
            let signals = sagittal(recording.time_s[0], omega, acc(2), acc(0));
            let strides = detect_strides(&signals, &params).unwrap();
            let rejected: Vec<&StrideEvents> = strides.iter().filter(|s| !s.is_valid()).collect();
            for s in &rejected {
                let reason = s.rejection.as_ref().unwrap().to_string();
                // Group by the reason's kind, not its numbers.
                let kind: String = reason
                    .chars()
                    .filter(|c| !c.is_ascii_digit() && *c != '.')
                    .collect();
                *reasons.entry(kind).or_default() += 1;
            }
            let durations: Vec<f64> = strides
                .iter()
                .filter(|s| s.is_valid())
                .map(|s| s.duration_s())
                .collect();
            let median = stats::median(&durations).unwrap_or(f64::NAN);
            println!(
                "| {name} | {leg} | {} | {} | {median:.2} |",
                strides.len(),
                rejected.len()
            );
            // Measured minimum: 34 valid of 86 (MR001's paretic left leg at
            // 0.4 m/s, whose heel strike often shows no ω minimum at all).
            if durations.len() < 30 {
                too_few.push(format!("{name} {leg}: {} valid strides", durations.len()));
            }
            total += strides.len();
            total_rejected += rejected.len();
        }
    }
    let fraction = total_rejected as f64 / total as f64;
    println!(
        "\nrejected {total_rejected} of {total} strides ({:.1}%)",
        100.0 * fraction
    );
    for (reason, count) in &reasons {
        println!("  {count:5}  {reason}");
    }
    assert!(
        too_few.is_empty(),
        "fewer than 30 valid strides: {too_few:?}"
    );
    // Measured: 5.4 % (247 of 4570), initiation strides included.
    assert!(
        fraction <= 0.08,
        "rejected {:.1}% of strides",
        100.0 * fraction
    );
}
