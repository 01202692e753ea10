//! Heel and toe events from the Marpino insoles' pressure sensors
//! (`shared/data/marpino`, 100 Hz): the truth of `tests/real_events.rs`
//! and of the heel-off timing in `examples/offset_diagnosis.rs`. Included
//! by path (`#[path = "support/insoles.rs"]`).
#![allow(dead_code)]

/// Insole events. Force-sensitive resistors creep and unload slowly, so a
/// threshold on the whole trial's range is late for toe off (the toe sensor
/// of elderly subjects still reads 20–30 % of its range well into swing).
/// Each event is therefore found in two steps: a crossing of `DETECT` of
/// the trial's range (between its 5th and 95th percentiles) marks a loading
/// or unloading; the event is then the nearest crossing of `THRESHOLD` of
/// the *local* range — between the minimum over `LOCAL_S` on the unloaded
/// side (swing) and the maximum over `LOCAL_S` on the loaded side
/// (stance). Sensors whose range is below `MIN_RANGE_ADC` (saturated or
/// disconnected, as in the two Disability trials) give no truth.
pub const DETECT: f64 = 0.35;
pub const THRESHOLD: f64 = 0.2;
pub const LOCAL_S: f64 = 0.3;
pub const MIN_RANGE_ADC: f64 = 150.0;

/// Times (s) of heel contact (`rising`) or toe off (falling), refined
/// linearly between samples.
pub fn pressure_events(time_s: &[f64], pressure: &[f64], rising: bool) -> Option<Vec<f64>> {
    let mut sorted = pressure.to_vec();
    sorted.sort_by(f64::total_cmp);
    let pct = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
    let (low, high) = (pct(0.05), pct(0.95));
    if high - low < MIN_RANGE_ADC {
        return None;
    }
    let middle = low + DETECT * (high - low);
    let window = (LOCAL_S * 100.0) as usize;
    let n = pressure.len();
    let mut events = Vec::new();
    for i in 1..n {
        let loaded_now = pressure[i] >= middle;
        if loaded_now == (pressure[i - 1] >= middle) || loaded_now != rising {
            continue;
        }
        // Unloaded side: before a heel contact, after a toe off.
        let (unloaded, loaded) = if rising {
            (
                &pressure[i.saturating_sub(window)..i],
                &pressure[i..(i + window).min(n)],
            )
        } else {
            (
                &pressure[i..(i + window).min(n)],
                &pressure[i.saturating_sub(window)..i],
            )
        };
        let lo = unloaded.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = loaded.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi - lo < MIN_RANGE_ADC {
            continue;
        }
        let level = lo + THRESHOLD * (hi - lo);
        // The crossing of the local level nearest to the detection.
        let crosses =
            |k: usize| (pressure[k - 1] < level) == rising && (pressure[k] < level) != rising;
        let crossing = (i.saturating_sub(window).max(1)..(i + window).min(n))
            .filter(|&k| crosses(k))
            .min_by_key(|&k| k.abs_diff(i));
        if let Some(k) = crossing {
            let (a, b) = (pressure[k - 1], pressure[k]);
            events.push(time_s[k - 1] + (level - a) / (b - a) * (time_s[k] - time_s[k - 1]));
        }
    }
    Some(events)
}
