//! WebAssembly binding (wasm-bindgen) of the analysis, used by the browser
//! page's Web Worker (`pkg/worker.js`) and by portals through the npm package.
//!
//! A thin layer over [`crate::pipeline`]: bytes go in, options and results
//! cross as plain JS values (serde-wasm-bindgen in its JSON-compatible mode,
//! so the result object is exactly the conventions §4 JSON that
//! `shankgait analyze --format json` prints), and errors become JS `Error`s
//! carrying the core's message. No estimation happens here.
//!
//! Panics: the core returns errors and is not meant to panic. Should it, the
//! hook installed here logs the message and leaves it in the global
//! `__shankgaitPanicMessage` before the module traps, so the worker can show
//! it and replace itself: a trapped module is never used again.
//!
//! ```js
//! import init, { AnalysisInputs, analyze } from './shankgait.js';
//! await init();
//! const inputs = new AnalysisInputs();
//! inputs.set('two_leg', 'walk.csv', new TextEncoder().encode(csvText));
//! const analysis = analyze(inputs, { model: 'cabscs-sm-numeric' }, (fraction, stage) => {});
//! console.log(analysis.result().legs.left.summary.speed_mps);
//! ```

use std::sync::Once;

use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::error::Error;
use crate::io::{ColumnMapping, DetectedLayout};
use crate::pipeline::{self, Analysis, AnalysisOptions, InputFile, Inputs};
use crate::recording::Leg;

/// Global the panic hook writes the panic message to; `pkg/worker.js` reads it
/// after a trap without calling into the module again.
const PANIC_MESSAGE_GLOBAL: &str = "__shankgaitPanicMessage";

/// Install the panic hook once; every exported entry point calls this first,
/// so it holds whichever function a caller uses first.
fn install_panic_hook() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        std::panic::set_hook(Box::new(|info| record_panic(&info.to_string())));
    });
}

fn record_panic(message: &str) {
    web_sys::console::error_1(&JsValue::from_str(message));
    // Setting a property on the global only fails if the global is frozen;
    // the message is still on the console then.
    let _ = js_sys::Reflect::set(
        &js_sys::global(),
        &JsValue::from_str(PANIC_MESSAGE_GLOBAL),
        &JsValue::from_str(message),
    );
}

fn js_error(error: Error) -> JsError {
    JsError::new(&error.to_string())
}

/// A Rust value as a plain JS value: objects, not `Map`s, and `null` for
/// `None`, the same shape as the JSON the CLI prints.
fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsError> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|error| JsError::new(&format!("could not hand the value to JavaScript: {error}")))
}

fn parse_leg(name: &str) -> Result<Leg, JsError> {
    name.parse::<Leg>()
        .map_err(|message| JsError::new(&message))
}

/// A JS object from `(key, value)` pairs, for results holding typed arrays.
fn js_object(entries: &[(&str, JsValue)]) -> Result<js_sys::Object, JsError> {
    let object = js_sys::Object::new();
    for (key, value) in entries {
        js_sys::Reflect::set(&object, &JsValue::from_str(key), value)
            .map_err(|_| JsError::new("could not build a result object"))?;
    }
    Ok(object)
}

/// The core's default [`AnalysisOptions`] (the CLI's defaults), so the page
/// fills its form from the same values instead of repeating them.
#[wasm_bindgen(js_name = defaultOptions)]
pub fn default_options() -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&AnalysisOptions::default())
}

/// Names of the error models, in the order the thesis introduces them
/// (chapter 5), as accepted by `options.model`.
#[wasm_bindgen(js_name = errorModels)]
pub fn error_models() -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&crate::error_models::ErrorModel::ALL)
}

/// Names of the bias hypotheses of the `cabscs-sm-*` models, as accepted
/// by `options.bias` (`crate::error_models::BiasHypothesis`).
#[wasm_bindgen(js_name = biasHypotheses)]
pub fn bias_hypotheses() -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&crate::error_models::BiasHypothesis::ALL)
}

/// Names of where the pendulum boundary conditions are taken, as accepted
/// by `options.pendulum_reference` (`crate::stride::PendulumReference`;
/// docs/accuracy.md §7).
#[wasm_bindgen(js_name = pendulumReferences)]
pub fn pendulum_references() -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&crate::stride::PendulumReference::ALL)
}

/// Check a manual mounting before it goes into `options.mounting.left` or
/// `.right` and describe it in one line; the error is the core's own
/// message, the one the analysis would give.
///
/// * `spec` — e.g. `"sagittal=-z,up=+x"` (syntax of
///   [`crate::alignment::Mounting::parse`]).
#[wasm_bindgen(js_name = describeMounting)]
pub fn describe_mounting(spec: &str) -> Result<String, JsError> {
    install_panic_hook();
    crate::alignment::Mounting::parse(spec)
        .map(|mounting| mounting.describe())
        .map_err(js_error)
}

/// What [`inspect`] hands JavaScript: a delimited text file's detected
/// layout and the mapping it stands for (ready to be edited and sent back
/// as `options.mapping`), or a device file's header.
#[derive(Serialize)]
#[serde(untagged)]
enum Inspection {
    Table {
        layout: DetectedLayout,
        mapping: ColumnMapping,
    },
    Device {
        device: crate::io::CwaHeader,
    },
}

/// Detect the layout of a file: `{layout, mapping}` with the columns, units
/// and sampling rate found, and the column mapping the page can show, edit
/// and send back in the options; or `{device}`, the header of an Axivity
/// CWA device file (one sensor; nothing to map).
///
/// * `name` — the file's name, used in messages.
/// * `bytes` — the file's content, or its first whole lines (detection reads
///   the first 20 000 rows; `layout.row_count` counts the rows given); of a
///   device file, its first kilobyte or more.
#[wasm_bindgen]
pub fn inspect(name: &str, bytes: &[u8]) -> Result<JsValue, JsError> {
    install_panic_hook();
    if crate::io::looks_like_cwa(bytes) {
        let mut decoder = crate::io::CwaDecoder::new(name);
        let mut ignored = crate::ImuRecording::default();
        let head = &bytes[..bytes.len().min(crate::io::CWA_HEADER_LEN)];
        decoder.push(head, &mut ignored).map_err(js_error)?;
        let device = decoder
            .header()
            .cloned()
            .ok_or_else(|| JsError::new(&format!("{name}: the device file's header is cut off")))?;
        return to_js(&Inspection::Device { device });
    }
    let layout = pipeline::inspect(&InputFile { name, bytes }).map_err(js_error)?;
    let mapping = layout.mapping();
    to_js(&Inspection::Table { layout, mapping })
}

/// One input file held in WASM memory until the analysis consumes it
/// (for callers that have the bytes already; the page streams files into
/// [`FileAnalysisHandle`] instead).
struct OwnedFile {
    name: String,
    bytes: Vec<u8>,
}

impl OwnedFile {
    fn as_input(&self) -> InputFile<'_> {
        InputFile {
            name: &self.name,
            bytes: &self.bytes,
        }
    }
}

/// The files of one analysis: either a two-leg file or a left and/or right
/// file. JS hands each file's bytes over with [`AnalysisInputs::set`] and can
/// drop its own copy at once; [`analyze`] consumes the inputs, freeing them.
#[wasm_bindgen]
#[derive(Default)]
pub struct AnalysisInputs {
    two_leg: Option<OwnedFile>,
    left: Option<OwnedFile>,
    right: Option<OwnedFile>,
}

#[wasm_bindgen]
impl AnalysisInputs {
    #[wasm_bindgen(constructor)]
    pub fn new() -> AnalysisInputs {
        AnalysisInputs::default()
    }

    /// Put a file in a slot.
    ///
    /// * `slot` — `"two_leg"`, `"left"` or `"right"`.
    /// * `name` — the file's name, used in messages.
    /// * `bytes` — the CSV content (copied into WASM memory).
    pub fn set(&mut self, slot: &str, name: String, bytes: Vec<u8>) -> Result<(), JsError> {
        let target = match slot {
            "two_leg" => &mut self.two_leg,
            "left" => &mut self.left,
            "right" => &mut self.right,
            other => {
                return Err(JsError::new(&format!(
                    "unknown input slot '{other}' (expected two_leg, left or right)"
                )))
            }
        };
        *target = Some(OwnedFile { name, bytes });
        Ok(())
    }
}

/// Analyse the inputs.
///
/// * `inputs` — consumed: their bytes are freed as soon as they are read.
/// * `options` — an [`AnalysisOptions`] object; missing fields (or
///   `undefined`) take the CLI defaults (conventions §3).
/// * `progress` — optional `(fraction: number, stage: string) => void`,
///   called as the analysis proceeds (fraction 0…1).
#[wasm_bindgen]
pub fn analyze(
    inputs: AnalysisInputs,
    options: JsValue,
    progress: Option<js_sys::Function>,
) -> Result<AnalysisHandle, JsError> {
    install_panic_hook();
    let options = parse_options(options)?;
    let mut report = progress_reporter(progress);
    let borrowed = Inputs {
        two_leg: inputs.two_leg.as_ref().map(OwnedFile::as_input),
        left: inputs.left.as_ref().map(OwnedFile::as_input),
        right: inputs.right.as_ref().map(OwnedFile::as_input),
    };
    let analysis = pipeline::analyze(&borrowed, &options, &mut report).map_err(js_error)?;
    Ok(AnalysisHandle { analysis })
}

/// [`AnalysisOptions`] from a JS object; missing fields (or `undefined`)
/// take the CLI defaults.
fn parse_options(options: JsValue) -> Result<AnalysisOptions, JsError> {
    if options.is_undefined() || options.is_null() {
        return Ok(AnalysisOptions::default());
    }
    serde_wasm_bindgen::from_value(options)
        .map_err(|error| JsError::new(&format!("invalid options: {error}")))
}

/// Calls `progress(fraction, stage)` for each step, when given.
fn progress_reporter(progress: Option<js_sys::Function>) -> impl FnMut(pipeline::Progress) {
    move |step: pipeline::Progress| {
        if let Some(callback) = &progress {
            // A failing progress display must not abort the analysis; the
            // result (or its error) still reaches the caller.
            let _ = callback.call2(
                &JsValue::NULL,
                &JsValue::from_f64(step.fraction),
                &JsValue::from_str(step.stage),
            );
        }
    }
}

/// An analysis fed its files chunk by chunk — the page's worker reads each
/// `File.stream()` and pushes the chunks — so that a recording of any
/// length (a week of free living) is analysed in bounded memory: the file
/// is never whole in memory, on either side of the boundary.
///
/// ```js
/// const analysis = new FileAnalysis(options);
/// const file = analysis.open('two_leg', blob.name);
/// for await (const chunk of blob.stream()) analysis.push(file, chunk);
/// analysis.endFile(file);
/// const handle = analysis.finish(); // an AnalysisHandle
/// ```
#[wasm_bindgen(js_name = FileAnalysis)]
pub struct FileAnalysisHandle {
    /// `None` once finished.
    inner: Option<pipeline::FileAnalysis>,
}

#[wasm_bindgen(js_class = FileAnalysis)]
impl FileAnalysisHandle {
    /// * `options` — as for [`analyze`].
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue) -> Result<FileAnalysisHandle, JsError> {
        install_panic_hook();
        let options = parse_options(options)?;
        Ok(FileAnalysisHandle {
            inner: Some(pipeline::FileAnalysis::new(&options).map_err(js_error)?),
        })
    }

    fn analysis(&mut self) -> Result<&mut pipeline::FileAnalysis, JsError> {
        self.inner
            .as_mut()
            .ok_or_else(|| JsError::new("this analysis has finished"))
    }

    /// Adds a file; returns its number for `push` and `endFile`.
    ///
    /// * `slot` — `"two_leg"`, `"left"` or `"right"`.
    /// * `name` — the file's name, used in messages.
    pub fn open(&mut self, slot: &str, name: &str) -> Result<usize, JsError> {
        let leg = match slot {
            "two_leg" => None,
            "left" => Some(Leg::Left),
            "right" => Some(Leg::Right),
            other => {
                return Err(JsError::new(&format!(
                    "unknown input slot '{other}' (expected two_leg, left or right)"
                )))
            }
        };
        Ok(self.analysis()?.open_file(name, leg))
    }

    /// The next bytes of file `file` (copied; the caller may reuse them).
    pub fn push(&mut self, file: usize, bytes: &[u8]) -> Result<(), JsError> {
        self.analysis()?.push(file, bytes).map_err(js_error)
    }

    /// The end of file `file`.
    #[wasm_bindgen(js_name = endFile)]
    pub fn end_file(&mut self, file: usize) -> Result<(), JsError> {
        self.analysis()?.end_file(file).map_err(js_error)
    }

    /// `{left, right}`, each `{samples, newest_s}` or `null`: how far the
    /// analysis of each leg has got.
    #[wasm_bindgen(js_name = readSoFar)]
    pub fn read_so_far(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct LegProgress {
            samples: usize,
            newest_s: Option<f64>,
        }
        let analysis = self
            .inner
            .as_ref()
            .ok_or_else(|| JsError::new("this analysis has finished"))?;
        let leg = |leg: Leg| {
            let (samples, newest_s) = analysis.read_so_far(leg);
            (samples > 0).then_some(LegProgress { samples, newest_s })
        };
        to_js(&pipeline::LegPair {
            left: leg(Leg::Left),
            right: leg(Leg::Right),
        })
    }

    /// `{left, right}`: the real-world outcomes (`per_day` entries of the
    /// result) of every day complete so far, per leg; call it as often as
    /// wanted, it recomputes them from the strides so far.
    #[wasm_bindgen(js_name = completedDays)]
    pub fn completed_days(&self) -> Result<JsValue, JsError> {
        let analysis = self
            .inner
            .as_ref()
            .ok_or_else(|| JsError::new("this analysis has finished"))?;
        to_js(&analysis.completed_days())
    }

    /// Ends the analysis: the last strides, and the result with its plots.
    pub fn finish(&mut self) -> Result<AnalysisHandle, JsError> {
        let analysis = self
            .inner
            .take()
            .ok_or_else(|| JsError::new("this analysis has finished"))?;
        let analysis = analysis.finish(&mut |_| {}).map_err(js_error)?;
        Ok(AnalysisHandle { analysis })
    }
}

/// Simulates `hours` of free living (a day of mostly sitting, standing
/// and lying with walking bouts, turns, stairs, shuffling, cycling; two
/// legs at 100 Hz with realistic sensor errors, on a clock that starts at
/// 2026-03-02 08:00) and analyses it as it is made: the page's "example
/// day", so a long recording is one click away without one being stored.
///
/// * `hours` — 1 to 168.
/// * `options` — as for [`analyze`].
/// * `progress` — optional `(fraction, stage) => void`.
/// * `partial` — optional `(days) => void`, called with `{left, right}` of
///   the days complete so far (as `FileAnalysis.completedDays()`).
#[wasm_bindgen(js_name = analyzeExampleDay)]
pub fn analyze_example_day(
    hours: f64,
    options: JsValue,
    progress: Option<js_sys::Function>,
    partial: Option<js_sys::Function>,
) -> Result<AnalysisHandle, JsError> {
    install_panic_hook();
    if !(1.0..=168.0).contains(&hours) {
        return Err(JsError::new(&format!(
            "the example lasts 1 to 168 hours, not {hours}"
        )));
    }
    let options = parse_options(options)?;
    let start_unix_s = crate::simulator::parse_clock_time(EXAMPLE_START).map_err(js_error)?;
    let config = crate::simulator::FreeLivingConfig {
        seed: 7,
        start_unix_s: Some(start_unix_s),
        ..crate::simulator::FreeLivingConfig::hours(hours)
    };
    let sim = crate::simulator::plan_free_living(&config).map_err(js_error)?;
    let mut analysis = pipeline::SampleAnalysis::new(&options).map_err(js_error)?;
    for leg in Leg::BOTH {
        analysis
            .open_leg(leg, "example day (simulated)")
            .map_err(js_error)?;
    }
    let mut report = progress_reporter(progress);
    let total = sim.sample_count().max(1) as f64;
    let mut next_partial = EXAMPLE_PARTIAL_EVERY_S;
    for chunk in sim.chunks(EXAMPLE_CHUNK_S).map_err(js_error)? {
        let chunk = chunk.map_err(js_error)?;
        let done = (chunk.first_instant + chunk.instants) as f64;
        for (leg, mut samples) in [(Leg::Left, chunk.left), (Leg::Right, chunk.right)] {
            samples.time_s.iter_mut().for_each(|t| *t += start_unix_s);
            analysis.push(leg, samples).map_err(js_error)?;
        }
        report(pipeline::Progress {
            fraction: 0.95 * done / total,
            stage: "simulating and analysing the example day",
        });
        if let Some(callback) = &partial {
            if done / config.sample_rate_hz >= next_partial {
                next_partial += EXAMPLE_PARTIAL_EVERY_S;
                let _ = callback.call1(&JsValue::NULL, &to_js(&analysis.completed_days())?);
            }
        }
    }
    let analysis = analysis.finish(&mut report).map_err(js_error)?;
    Ok(AnalysisHandle { analysis })
}

/// The example day's clock at its first sample.
const EXAMPLE_START: &str = "2026-03-02T08:00";
/// Seconds of the example simulated at a time.
const EXAMPLE_CHUNK_S: f64 = 300.0;
/// Simulated seconds between two reports of the days complete.
const EXAMPLE_PARTIAL_EVERY_S: f64 = 3600.0;

/// A finished analysis, kept in WASM memory so plots can ask for more detail
/// (ω traces, per-stride velocity profiles) without recomputing.
#[wasm_bindgen]
pub struct AnalysisHandle {
    analysis: Analysis,
}

#[wasm_bindgen]
impl AnalysisHandle {
    /// The result object (conventions §4), as `shankgait analyze --format json`.
    pub fn result(&self) -> Result<JsValue, JsError> {
        to_js(&self.analysis.result)
    }

    /// What a patient's visit keeps of this analysis: a few hundred bytes
    /// however long the recording ([`crate::longitudinal::VisitSummary`]);
    /// an error without a valid stride. Taken here rather than from a
    /// result object handed back, which would need the whole result's
    /// deserializer in the module (75 KB).
    #[wasm_bindgen(js_name = visitSummary)]
    pub fn visit_summary(&self) -> Result<JsValue, JsError> {
        to_js(
            &crate::longitudinal::VisitSummary::from_result(&self.analysis.result)
                .map_err(js_error)?,
        )
    }

    /// `{t0_s, sample_rate_hz, omega_dps: Float32Array}`: the low-passed ω of
    /// a leg in deg/s for plotting, or `null` when the leg was not analysed.
    ///
    /// * `leg` — `"left"` or `"right"`.
    #[wasm_bindgen(js_name = omegaTrace)]
    pub fn omega_trace(&self, leg: &str) -> Result<JsValue, JsError> {
        let Some(trace) = self.analysis.omega_trace(parse_leg(leg)?) else {
            return Ok(JsValue::NULL);
        };
        Ok(js_object(&[
            ("t0_s", JsValue::from_f64(trace.t0_s)),
            ("sample_rate_hz", JsValue::from_f64(trace.sample_rate_hz)),
            (
                "omega_dps",
                js_sys::Float32Array::from(&trace.omega_dps[..]).into(),
            ),
        ])?
        .into())
    }

    /// The velocity over one stride under every error model (thesis Fig.
    /// 5.2/5.5): an array of `{model, t_s, vx_mps, vy_mps}` with
    /// `Float64Array`s (s, m/s, m/s).
    ///
    /// * `leg` — `"left"` or `"right"`.
    /// * `stride` — index into `result.legs[leg].strides`.
    #[wasm_bindgen(js_name = velocityProfiles)]
    pub fn velocity_profiles(&self, leg: &str, stride: usize) -> Result<js_sys::Array, JsError> {
        let profiles = self
            .analysis
            .velocity_profiles(parse_leg(leg)?, stride)
            .map_err(js_error)?;
        profiles
            .iter()
            .map(|profile| {
                js_object(&[
                    ("model", to_js(&profile.model)?),
                    ("t_s", js_sys::Float64Array::from(&profile.t_s[..]).into()),
                    (
                        "vx_mps",
                        js_sys::Float64Array::from(&profile.vx_mps[..]).into(),
                    ),
                    (
                        "vy_mps",
                        js_sys::Float64Array::from(&profile.vy_mps[..]).into(),
                    ),
                ])
                .map(JsValue::from)
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------
// Live capture (the page's live view, `pkg/live/`): device bytes are decoded
// by the core's protocol parsers (`crate::protocols`), put on the session's
// time axis by `crate::clock`, analysed by `crate::streaming`, and exported
// with `crate::io::write_canonical_csv`. JavaScript only moves bytes.
// ---------------------------------------------------------------------------

use crate::arrival_time::{ArrivalStamper, ArrivalTimeOptions};
use crate::clock::{ClockEstimate, ClockOptions, DeviceClock};
use crate::protocols::{decoder_for, Decoder, DeviceKind, DeviceSample};
use crate::recording::ImuRecording;
use crate::streaming::{FinishedStride, ImuSample, StreamingAnalyzer, StreamingOptions};

/// Names of the device kinds a decoder exists for (`movella-dot`, …), as
/// [`LiveSensor::new`] accepts them.
#[wasm_bindgen(js_name = deviceKinds)]
pub fn device_kinds() -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&DeviceKind::ALL)
}

/// The next control-point step that gets a Polar sensor's ACC and GYRO
/// streaming ([`crate::protocols::polar::PmdSession::next_step`]), from the
/// control-point indications received on this connection so far, in
/// arrival order (Rust reads them; the page only writes and waits).
///
/// Returns `{write, wait, rate_hz}`: `write` (a `Uint8Array`) is the next
/// request for the control point; `wait: true` means a response continues
/// in the next indication; `rate_hz` (Hz) is set once both streams run.
/// Fails with a message to show when the sensor refused a request or a
/// response cannot be read.
#[wasm_bindgen(js_name = polarNextStep)]
pub fn polar_next_step(responses: js_sys::Array) -> Result<js_sys::Object, JsError> {
    use crate::protocols::polar::{PmdSession, PmdStep};
    install_panic_hook();
    let mut session = PmdSession::default();
    for response in responses.iter() {
        let bytes = response
            .dyn_into::<js_sys::Uint8Array>()
            .map_err(|_| JsError::new("control-point responses must be Uint8Arrays"))?;
        session.push_response(&bytes.to_vec()).map_err(js_error)?;
    }
    let (write, wait, rate_hz) = match session.next_step().map_err(js_error)? {
        PmdStep::Write(request) => (
            js_sys::Uint8Array::from(&request[..]).into(),
            false,
            JsValue::NULL,
        ),
        PmdStep::Wait => (JsValue::NULL, true, JsValue::NULL),
        PmdStep::Streaming { rate_hz } => (JsValue::NULL, false, f64::from(rate_hz).into()),
    };
    js_object(&[
        ("write", write),
        ("wait", wait.into()),
        ("rate_hz", rate_hz),
    ])
}

/// Samples as three flat typed arrays: `time_s` (s), `acc_mps2` and
/// `gyr_dps` (three values per sample, sensor axes, m/s² and deg/s).
fn samples_object(time_s: &[f64], acc: &[f64], gyr: &[f64]) -> Result<js_sys::Object, JsError> {
    js_object(&[
        ("time_s", js_sys::Float64Array::from(time_s).into()),
        ("acc_mps2", js_sys::Float64Array::from(acc).into()),
        ("gyr_dps", js_sys::Float64Array::from(gyr).into()),
    ])
}

/// Samples of one link placed on the session's time axis, gathered as the
/// columns [`samples_object`] takes. Times must increase: a sample not
/// after the last one kept (a clock step back, a re-sent packet) is
/// counted in `out_of_order` and dropped.
struct PlacedSamples {
    time_s: Vec<f64>,
    acc: Vec<f64>,
    gyr: Vec<f64>,
}

impl PlacedSamples {
    fn with_capacity(samples: usize) -> Self {
        PlacedSamples {
            time_s: Vec::with_capacity(samples),
            acc: Vec::with_capacity(3 * samples),
            gyr: Vec::with_capacity(3 * samples),
        }
    }

    fn push(
        &mut self,
        time_s: f64,
        sample: &DeviceSample,
        last_time_s: &mut Option<f64>,
        out_of_order: &mut u64,
    ) {
        if last_time_s.is_some_and(|last| time_s <= last) {
            *out_of_order += 1;
            return;
        }
        *last_time_s = Some(time_s);
        self.time_s.push(time_s);
        self.acc.extend_from_slice(&sample.acc_mps2);
        self.gyr.extend_from_slice(&sample.gyr_dps);
    }

    fn into_object(self) -> Result<js_sys::Object, JsError> {
        samples_object(&self.time_s, &self.acc, &self.gyr)
    }
}

/// Flat typed arrays (as [`samples_object`] makes them) back into samples;
/// errors when the lengths do not match.
fn samples_from_flat(time_s: &[f64], acc: &[f64], gyr: &[f64]) -> Result<Vec<ImuSample>, JsError> {
    if acc.len() != 3 * time_s.len() || gyr.len() != 3 * time_s.len() {
        return Err(JsError::new(&format!(
            "samples need three acceleration and three angular-rate values per time stamp: \
             got {} times, {} acceleration and {} angular-rate values",
            time_s.len(),
            acc.len(),
            gyr.len()
        )));
    }
    Ok(time_s
        .iter()
        .zip(acc.chunks_exact(3).zip(gyr.chunks_exact(3)))
        .map(|(&time_s, (a, g))| ImuSample {
            time_s,
            acc_mps2: [a[0], a[1], a[2]],
            gyr_dps: [g[0], g[1], g[2]],
        })
        .collect())
}

/// What [`LiveSensor::stats`] reports: the decoder's counters plus what the
/// time mapping left out.
#[derive(Serialize)]
struct LiveSensorStats {
    #[serde(flatten)]
    decoder: crate::protocols::DecoderStats,
    /// Samples the sequence numbers (or, for WitMotion, the arrivals) say
    /// were lost on the link.
    samples_lost: u64,
    /// Samples left out because their time did not come after the previous
    /// one (a device clock reset or a repeated packet) or could not be placed.
    samples_out_of_order: u64,
    /// The device's clock mapping once fixed: host s at device time 0.
    clock_offset_s: Option<f64>,
    /// Devices timed from arrivals (WitMotion): the sampling rate found,
    /// Hz, once fixed.
    arrival_rate_hz: Option<f64>,
}

/// One connected sensor: its protocol decoder and its clock. Bytes go in as
/// they arrive; samples come out on the session's time axis.
///
/// Sample times are device time (unwrapped by [`DeviceClock`]) plus an offset
/// fixed at the first sample (its arrival minus its device time; the module
/// docs of `crate::clock` say why a fixed map is used while streaming): they
/// never move once given, a reconnection keeps the device's clock running so
/// the time lost shows as a gap, and the drift left (tens of ppm) is far below
/// what the resampler snaps to the nominal rate. The offset carries the first
/// packet's link delay (one BLE connection interval at most, 7.5–50 ms)
/// into the alignment of the two legs.
///
/// WitMotion sends neither time stamps nor sequence numbers: its samples are
/// timed from their arrivals by [`ArrivalStamper`] (`crate::arrival_time`),
/// which holds them back for the first 3 s of a connection while it
/// estimates the device's true rate, then gives them out on that rate.
#[wasm_bindgen]
pub struct LiveSensor {
    decoder: Box<dyn Decoder>,
    clock: DeviceClock,
    fixed_map: Option<ClockEstimate>,
    last_time_s: Option<f64>,
    /// Arrival of the latest bytes, s (session axis).
    last_arrival_s: Option<f64>,
    samples_lost: u64,
    samples_out_of_order: u64,
    decoded: Vec<DeviceSample>,
    /// For devices without time stamps or sequence numbers of their own
    /// (WitMotion): times from the packets' arrivals instead of the clock.
    arrival_stamper: Option<ArrivalStamper<DeviceSample>>,
}

#[wasm_bindgen]
impl LiveSensor {
    /// A sensor of `kind` (one of [`device_kinds`]).
    ///
    /// * `nominal_rate_hz` — the rate the device was set to, Hz; for
    ///   WitMotion (no time stamps, no sequence numbers) the starting point
    ///   of the rate estimated from the arrivals, which must lie within
    ///   ±5 % of it.
    /// * `after_s` — the leg's last sample time so far, s, when this is a
    ///   new connection of a leg already recorded: samples not after it are
    ///   left out (and counted), so the leg's time axis keeps increasing
    ///   even if a device clock runs fast against the host's.
    /// * `known_rate_hz` — for WitMotion, the rate an earlier connection of
    ///   the same device found (`stats().arrival_rate_hz`), Hz: this
    ///   connection is then timed at it and its samples flow after half a
    ///   second instead of a new 3 s calibration
    ///   ([`ArrivalTimeOptions::known_rate_hz`]). Ignored for other kinds.
    #[wasm_bindgen(constructor)]
    pub fn new(
        kind: &str,
        nominal_rate_hz: f64,
        after_s: Option<f64>,
        known_rate_hz: Option<f64>,
    ) -> Result<LiveSensor, JsError> {
        install_panic_hook();
        let kind: DeviceKind = kind.parse().map_err(js_error)?;
        if !(nominal_rate_hz.is_finite() && nominal_rate_hz > 0.0) {
            return Err(JsError::new(&format!(
                "the sensor's sampling rate must be a positive number of Hz, got {nominal_rate_hz}"
            )));
        }
        let clock = DeviceClock::new(ClockOptions {
            nominal_period_s: 1.0 / nominal_rate_hz,
            // The decoders unwrap their counters and clocks already.
            sequence_modulus: 1 << 32,
            time_wrap_s: None,
        })
        .map_err(js_error)?;
        // WitMotion counts its samples itself; the count × the nominal
        // period would carry the device's rate error into every duration.
        let arrival_stamper = match kind {
            DeviceKind::WitMotionBle | DeviceKind::WitMotionSerial => Some(
                ArrivalStamper::new(ArrivalTimeOptions {
                    nominal_rate_hz,
                    known_rate_hz,
                    ..ArrivalTimeOptions::default()
                })
                .map_err(js_error)?,
            ),
            _ => None,
        };
        Ok(LiveSensor {
            arrival_stamper,
            decoder: decoder_for(kind),
            clock,
            fixed_map: None,
            last_time_s: after_s.filter(|t| t.is_finite()),
            last_arrival_s: None,
            samples_lost: 0,
            samples_out_of_order: 0,
            decoded: Vec::new(),
        })
    }

    /// Decode one BLE notification or one chunk read from a serial port
    /// (any boundaries) and return the samples it completed as
    /// `{time_s, acc_mps2, gyr_dps}` (see [`samples_object`]).
    ///
    /// * `bytes` — as received.
    /// * `arrival_s` — when they arrived, s on the session's time axis.
    pub fn push(&mut self, bytes: &[u8], arrival_s: f64) -> Result<js_sys::Object, JsError> {
        self.decoded.clear();
        self.decoder.push_packet(bytes, &mut self.decoded);
        self.last_arrival_s = Some(arrival_s);
        self.place_decoded(arrival_s)
    }

    /// End of this connection: the samples a decoder held back waiting for
    /// a continuation (Movesense sends a packet's second part separately),
    /// as [`LiveSensor::push`] returns them.
    pub fn finish(&mut self) -> Result<js_sys::Object, JsError> {
        self.decoded.clear();
        self.decoder.finish(&mut self.decoded);
        if self.arrival_stamper.is_some() {
            return self.place_by_arrival(None);
        }
        // Their time comes from the fixed map; the arrival only feeds the
        // clock fit, which is no longer used once the map is fixed.
        let arrival_s = self.last_arrival_s.unwrap_or_default();
        self.place_decoded(arrival_s)
    }
}

impl LiveSensor {
    /// Puts the samples just decoded on the session's time axis.
    fn place_decoded(&mut self, arrival_s: f64) -> Result<js_sys::Object, JsError> {
        if self.arrival_stamper.is_some() {
            return self.place_by_arrival(Some(arrival_s));
        }
        let mut placed = PlacedSamples::with_capacity(self.decoded.len());
        for sample in &self.decoded {
            // Give the clock the time stamp when there is one: a sequence
            // number may count frames rather than samples.
            let sequence = match sample.device_time_s {
                Some(_) => None,
                None => sample.sequence.map(u64::from),
            };
            let Ok(device) = self
                .clock
                .observe(sample.device_time_s, sequence, arrival_s)
            else {
                self.samples_out_of_order += 1;
                continue;
            };
            self.samples_lost += device.dropped_before;
            let map = match self.fixed_map {
                Some(map) => map,
                None => match self.clock.estimate() {
                    Some(estimate) => *self.fixed_map.insert(estimate),
                    None => continue,
                },
            };
            placed.push(
                map.to_host_s(device.device_s),
                sample,
                &mut self.last_time_s,
                &mut self.samples_out_of_order,
            );
        }
        placed.into_object()
    }
}

impl LiveSensor {
    /// Times the samples just decoded from their arrival (`None`: the
    /// connection ends) with [`ArrivalStamper`]: they come out once the
    /// rate is fixed (after its calibration) and once a late packet is
    /// decided on, so a call may return samples of earlier packets, or none.
    fn place_by_arrival(&mut self, arrival_s: Option<f64>) -> Result<js_sys::Object, JsError> {
        let Some(stamper) = self.arrival_stamper.as_mut() else {
            return samples_object(&[], &[], &[]);
        };
        let mut timed = Vec::new();
        let (lost_before, discarded_before) = (stamper.samples_lost(), stamper.samples_discarded());
        let placed = match arrival_s {
            Some(arrival_s) => stamper.push(arrival_s, self.decoded.drain(..), &mut timed),
            None => stamper.finish(&mut timed),
        };
        self.samples_lost += stamper.samples_lost().saturating_sub(lost_before);
        // A calibration refused (a rate far from the nominal one) drops its
        // samples: they could not be placed.
        self.samples_out_of_order += stamper.samples_discarded().saturating_sub(discarded_before);
        placed.map_err(js_error)?;
        let mut out = PlacedSamples::with_capacity(timed.len());
        for (t, sample) in &timed {
            out.push(
                *t,
                sample,
                &mut self.last_time_s,
                &mut self.samples_out_of_order,
            );
        }
        out.into_object()
    }
}

#[wasm_bindgen]
impl LiveSensor {
    /// The link's counters: the decoder's (`frames`, `samples`,
    /// `checksum_errors`, `bytes_skipped`, `malformed_frames`,
    /// `ignored_frames`, `unpaired_halves`) plus `samples_lost`,
    /// `samples_out_of_order`, `clock_offset_s` and `arrival_rate_hz`.
    pub fn stats(&self) -> Result<JsValue, JsError> {
        to_js(&LiveSensorStats {
            decoder: *self.decoder.stats(),
            samples_lost: self.samples_lost,
            samples_out_of_order: self.samples_out_of_order,
            clock_offset_s: self.fixed_map.map(|map| map.offset_s),
            arrival_rate_hz: self.arrival_stamper.as_ref().and_then(|s| s.rate_hz()),
        })
    }
}

/// A finished stride as JavaScript sees it: the leg, the conventions §4
/// stride object, and when it came out.
#[derive(Serialize)]
struct LiveStride<'a> {
    leg: Leg,
    stride: &'a crate::result::StrideResult,
    /// Newest sample time of the leg when the stride came out, s.
    available_at_s: f64,
    /// An early report that the final one of the same stride replaces
    /// ([`FinishedStride::provisional`]).
    provisional: bool,
}

fn strides_to_js(strides: &[FinishedStride]) -> Result<JsValue, JsError> {
    let live: Vec<LiveStride> = strides
        .iter()
        .map(|s| LiveStride {
            leg: s.leg,
            stride: &s.result,
            available_at_s: s.available_at_s,
            provisional: s.provisional,
        })
        .collect();
    to_js(&live)
}

/// The streaming analysis of a live session ([`StreamingAnalyzer`]): the
/// same strides as the batch analysis, each as soon as it is certain, and
/// each reported early (provisionally) as soon as the next swing begins.
#[wasm_bindgen]
pub struct LiveAnalysis {
    /// `None` once [`LiveAnalysis::finish`] has consumed it.
    analyzer: Option<StreamingAnalyzer>,
}

impl LiveAnalysis {
    fn analyzer(&mut self) -> Result<&mut StreamingAnalyzer, JsError> {
        self.analyzer
            .as_mut()
            .ok_or_else(|| JsError::new("this live analysis has finished; start a new session"))
    }
}

#[wasm_bindgen]
impl LiveAnalysis {
    /// * `options` — [`AnalysisOptions`] (missing fields take the CLI
    ///   defaults).
    /// * `streaming` — [`StreamingOptions`] (missing fields take their
    ///   defaults).
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue, streaming: JsValue) -> Result<LiveAnalysis, JsError> {
        install_panic_hook();
        let options: AnalysisOptions = from_js_or_default(options, "options")?;
        let streaming: StreamingOptions = from_js_or_default(streaming, "streaming options")?;
        let analyzer = StreamingAnalyzer::new(options, streaming).map_err(js_error)?;
        Ok(LiveAnalysis {
            analyzer: Some(analyzer),
        })
    }

    /// Add samples of one leg (flat arrays as [`LiveSensor::push`] returns
    /// them) and return the strides they finish: an array of
    /// `{leg, stride, available_at_s}` with `stride` the conventions §4
    /// stride object.
    pub fn push(
        &mut self,
        leg: &str,
        time_s: &[f64],
        acc_mps2: &[f64],
        gyr_dps: &[f64],
    ) -> Result<JsValue, JsError> {
        let leg = parse_leg(leg)?;
        let samples = samples_from_flat(time_s, acc_mps2, gyr_dps)?;
        let strides = self.analyzer()?.push(leg, &samples).map_err(js_error)?;
        strides_to_js(&strides)
    }

    /// End the session and return the strides not yet out (gait
    /// termination included), as [`LiveAnalysis::push`] does.
    pub fn finish(&mut self) -> Result<JsValue, JsError> {
        let analyzer = self
            .analyzer
            .take()
            .ok_or_else(|| JsError::new("this live analysis has already finished"))?;
        strides_to_js(&analyzer.finish().map_err(js_error)?)
    }

    /// The mounting found for `leg` (`{tangential, normal, sagittal,
    /// gravity_source, sagittal_energy_fraction, …}`), or `null` until found.
    pub fn mounting(&mut self, leg: &str) -> Result<JsValue, JsError> {
        let leg = parse_leg(leg)?;
        match self.analyzer()?.mounting(leg) {
            Some(mounting) => to_js(mounting),
            None => Ok(JsValue::NULL),
        }
    }

    /// The rate to plot for `leg`, deg/s, one value per sample of the flat
    /// `gyr_dps` array: the sagittal angular rate ω (conventions §1) once
    /// the mounting is known, `null` before.
    #[wasm_bindgen(js_name = sagittalRate)]
    pub fn sagittal_rate(&mut self, leg: &str, gyr_dps: &[f64]) -> Result<JsValue, JsError> {
        let leg = parse_leg(leg)?;
        let Some(mounting) = self.analyzer()?.mounting(leg) else {
            return Ok(JsValue::NULL);
        };
        let axis = mounting.sagittal;
        let omega: Vec<f64> = gyr_dps
            .chunks_exact(3)
            .map(|g| g[0] * axis[0] + g[1] * axis[1] + g[2] * axis[2])
            .collect();
        Ok(js_sys::Float64Array::from(&omega[..]).into())
    }

    /// The options whose batch analysis of the recorded samples gives the
    /// stream's strides: the analysis options with the mountings found as
    /// manual overrides.
    #[wasm_bindgen(js_name = batchOptions)]
    pub fn batch_options(&mut self) -> Result<JsValue, JsError> {
        to_js(&self.analyzer()?.batch_options())
    }
}

fn from_js_or_default<T: Default + serde::de::DeserializeOwned>(
    value: JsValue,
    what: &str,
) -> Result<T, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(T::default());
    }
    serde_wasm_bindgen::from_value(value)
        .map_err(|error| JsError::new(&format!("invalid {what}: {error}")))
}

/// A recorded session's samples, gathered leg by leg (from the page's
/// store) and written as canonical CSV (conventions §2) for export and for
/// the batch analysis at the end of a walk.
#[wasm_bindgen]
#[derive(Default)]
pub struct SessionRecording {
    left: ImuRecording,
    right: ImuRecording,
}

#[wasm_bindgen]
impl SessionRecording {
    #[wasm_bindgen(constructor)]
    pub fn new() -> SessionRecording {
        install_panic_hook();
        SessionRecording::default()
    }

    /// Append samples of one leg, in time order (flat arrays as
    /// [`LiveSensor::push`] returns them).
    pub fn append(
        &mut self,
        leg: &str,
        time_s: &[f64],
        acc_mps2: &[f64],
        gyr_dps: &[f64],
    ) -> Result<(), JsError> {
        let recording = match parse_leg(leg)? {
            Leg::Left => &mut self.left,
            Leg::Right => &mut self.right,
        };
        let samples = samples_from_flat(time_s, acc_mps2, gyr_dps)?;
        // Checked before anything is added, so a refused chunk leaves the
        // recording as it was.
        let mut previous = recording.time_s.last().copied();
        for sample in &samples {
            if let Some(last) = previous.filter(|&last| sample.time_s <= last) {
                return Err(JsError::new(&format!(
                    "the {leg} samples must come in time order: {} s follows {last} s",
                    sample.time_s
                )));
            }
            previous = Some(sample.time_s);
        }
        for sample in samples {
            recording.push(sample.time_s, sample.acc_mps2, sample.gyr_dps);
        }
        Ok(())
    }

    /// Time of the last sample held for `leg`, s, or `undefined` before the first.
    #[wasm_bindgen(js_name = lastTime)]
    pub fn last_time(&self, leg: &str) -> Result<Option<f64>, JsError> {
        Ok(match parse_leg(leg)? {
            Leg::Left => self.left.time_s.last().copied(),
            Leg::Right => self.right.time_s.last().copied(),
        })
    }

    /// Samples held for `leg`.
    #[wasm_bindgen(js_name = sampleCount)]
    pub fn sample_count(&self, leg: &str) -> Result<usize, JsError> {
        Ok(match parse_leg(leg)? {
            Leg::Left => self.left.len(),
            Leg::Right => self.right.len(),
        })
    }

    /// The session as canonical CSV: a two-leg file when both legs have
    /// samples, a one-leg file otherwise (with `time_s,acc_x_mps2,…`).
    #[wasm_bindgen(js_name = canonicalCsv)]
    pub fn canonical_csv(&self) -> String {
        fn if_recorded(recording: &ImuRecording) -> Option<&ImuRecording> {
            (!recording.is_empty()).then_some(recording)
        }
        crate::io::write_canonical_csv(if_recorded(&self.left), if_recorded(&self.right))
    }
}

/// A patient's visits over time: one series per metric and the latest
/// visit against the previous and the first of its test, walking speed
/// judged against the population's published MDC and MCID
/// ([`crate::longitudinal::compare_visits`]).
///
/// * `visits` — `[{id, date: "YYYY-MM-DD", test, summary}]`, any order,
///   `summary` as an analysis' `visitSummary()` made it.
/// * `population` — `"stroke"`.
#[wasm_bindgen(js_name = compareVisits)]
pub fn compare_visits(visits: JsValue, population: &str) -> Result<JsValue, JsError> {
    install_panic_hook();
    let visits: Vec<crate::longitudinal::Visit> = serde_wasm_bindgen::from_value(visits)
        .map_err(|error| JsError::new(&format!("invalid visits: {error}")))?;
    let population = crate::longitudinal::Population::parse(population).map_err(js_error)?;
    to_js(&crate::longitudinal::compare_visits(&visits, population).map_err(js_error)?)
}

/// The thresholds of change in walking speed of a population, with their
/// sources, for the pages' explanatory text.
#[wasm_bindgen(js_name = changeThresholds)]
pub fn change_thresholds(population: &str) -> Result<JsValue, JsError> {
    install_panic_hook();
    let population = crate::longitudinal::Population::parse(population).map_err(js_error)?;
    to_js(&population.thresholds())
}

/// Bland–Altman agreement of paired measurements (thesis 4.2.7):
/// `{bias, sd, lower_limit, upper_limit, n}` of `estimates − references`
/// (same unit as the inputs, e.g. m/s for IMU speed against stopwatch speed).
#[wasm_bindgen(js_name = blandAltman)]
pub fn bland_altman(estimates: &[f64], references: &[f64]) -> Result<JsValue, JsError> {
    install_panic_hook();
    to_js(&crate::stats::bland_altman(estimates, references).map_err(js_error)?)
}
