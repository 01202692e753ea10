//! `shankgait._core`: the Python module over the shankgait core (issue #11).
//!
//! Deliberately thin: every function calls the core functions the command
//! line calls (`src/bin/shankgait.rs`) and hands back what the command line
//! prints — the analysis as the exact JSON text of `--format json`, written
//! by the same serializer — so the Python package's `to_dict()` equals the
//! CLI's JSON to the last digit by construction. The DataFrames are shaped
//! from that dict in Python (`shankgait/_frames.py`); nothing is estimated
//! there.
//!
//! Every analysis runs with the GIL released, so Python threads analysing
//! different files run on different cores.
//!
//! Errors are the core's [`shankgait::Error`] variants raised as
//! `ParseError`, `InputError`, `AnalysisError` and `OptionError`, all
//! subclasses of `ShankgaitError` (itself a `ValueError`), with the core's
//! message and its fields as attributes.

use std::io::Read;
use std::str::FromStr;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use shankgait::error_models::{BiasHypothesis, ErrorModel};
use shankgait::io::{self, AccUnit, ChannelUnit, ColumnMapping, GyroUnit, TimeUnit};
use shankgait::pipeline::{self, AnalysisOptions, LegPair};
use shankgait::simulator::{self, FreeLivingConfig, SimulationConfig};
use shankgait::stride::PendulumReference;
use shankgait::{Error, ImuRecording, Leg};

create_exception!(
    _core,
    ShankgaitError,
    PyValueError,
    "Any failure of shankgait on bad input or options; the message is the core's."
);
create_exception!(
    _core,
    ParseError,
    ShankgaitError,
    "The input text could not be read as samples: attributes file, line (1-based), column, reason."
);
create_exception!(
    _core,
    InputError,
    ShankgaitError,
    "The input as a whole is unusable (missing, no rows, missing channels, ...): attributes file, reason."
);
create_exception!(
    _core,
    AnalysisError,
    ShankgaitError,
    "The data were read but cannot be analysed (no walking, too short, ...): attributes leg, reason."
);
create_exception!(
    _core,
    OptionError,
    ShankgaitError,
    "An option given by the caller is out of range or unknown: attribute reason."
);

/// The core's error as the Python exception of its kind, with the core's
/// message (`str(e)` is what the CLI prints after `shankgait: `).
fn to_py_err(py: Python<'_>, error: Error) -> PyErr {
    let text = error.to_string();
    // `into_pyobject` of a String or usize cannot fail (its error type is
    // Infallible): the unwraps never panic.
    let (err, attrs): (PyErr, Vec<(&str, PyObject)>) = match error {
        Error::Parse {
            file,
            line,
            column,
            message,
        } => (
            ParseError::new_err(text),
            vec![
                ("file", file.into_pyobject(py).unwrap().into_any().unbind()),
                ("line", line.into_pyobject(py).unwrap().into_any().unbind()),
                (
                    "column",
                    column.into_pyobject(py).unwrap().into_any().unbind(),
                ),
                (
                    "reason",
                    message.into_pyobject(py).unwrap().into_any().unbind(),
                ),
            ],
        ),
        Error::Input { file, message } => (
            InputError::new_err(text),
            vec![
                ("file", file.into_pyobject(py).unwrap().into_any().unbind()),
                (
                    "reason",
                    message.into_pyobject(py).unwrap().into_any().unbind(),
                ),
            ],
        ),
        Error::Analysis { leg, message } => (
            AnalysisError::new_err(text),
            vec![
                ("leg", leg.into_pyobject(py).unwrap().into_any().unbind()),
                (
                    "reason",
                    message.into_pyobject(py).unwrap().into_any().unbind(),
                ),
            ],
        ),
        Error::Option(message) => (
            OptionError::new_err(text),
            vec![(
                "reason",
                message.into_pyobject(py).unwrap().into_any().unbind(),
            )],
        ),
    };
    for (name, value) in attrs {
        // Setting an attribute on a fresh exception instance cannot fail;
        // if it ever did, the exception still carries the message.
        let _ = err.value(py).setattr(name, value);
    }
    err
}

/// A file-system error on `file`, as the CLI words it (`file: reason`).
fn file_error(file: &str, error: std::io::Error) -> Error {
    Error::Input {
        file: file.to_string(),
        message: error.to_string(),
    }
}

/// The analysis choices common to every input, as `shankgait.analyze`
/// hands them over (a dict with every key; `None` for an option not
/// given): the CLI's `Choices`, with the same defaults and overrides.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Choices {
    sensor_to_ankle_m: Option<f64>,
    sensor_to_ankle_left_m: Option<f64>,
    sensor_to_ankle_right_m: Option<f64>,
    ankle_from_data: bool,
    pendulum_reference: Option<String>,
    model: Option<String>,
    bias: Option<String>,
    paretic: Option<String>,
    mounting_left: Option<String>,
    mounting_right: Option<String>,
    strides_3d: bool,
}

/// A named choice (`model`, `bias`, …) parsed, or its default when not given.
fn named<T: FromStr<Err = String> + Default>(name: Option<&str>) -> Result<T, Error> {
    name.map_or(Ok(T::default()), |name| {
        T::from_str(name).map_err(Error::Option)
    })
}

impl Choices {
    /// The analysis options, with the file mapping (JSON text; `mapping_name`
    /// names it in errors) when the input is a file.
    fn options(
        self,
        mapping_json: Option<&str>,
        mapping_name: &str,
    ) -> Result<AnalysisOptions, Error> {
        let paretic = self
            .paretic
            .map(|name| Leg::from_str(&name).map_err(|e| Error::Option(format!("paretic: {e}"))))
            .transpose()?;
        let mapping = mapping_json
            .map(|json| {
                serde_json::from_str::<ColumnMapping>(json)
                    .map_err(|e| Error::Option(format!("{mapping_name}: {e}")))
            })
            .transpose()?;
        let mut options = AnalysisOptions {
            pendulum_reference: named::<PendulumReference>(self.pendulum_reference.as_deref())?,
            model: named::<ErrorModel>(self.model.as_deref())?,
            bias: named::<BiasHypothesis>(self.bias.as_deref())?,
            three_d_strides: self.strides_3d,
            paretic,
            mounting: LegPair {
                left: self.mounting_left,
                right: self.mounting_right,
            },
            mapping,
            ..AnalysisOptions::default()
        };
        options.choose_sensor_to_ankle(
            self.sensor_to_ankle_m,
            LegPair {
                left: self.sensor_to_ankle_left_m,
                right: self.sensor_to_ankle_right_m,
            },
            self.ankle_from_data,
        );
        Ok(options)
    }
}

/// The result as `shankgait analyze --format json` prints it (without the
/// final newline).
fn result_json(result: &shankgait::result::AnalysisResult) -> Result<String, Error> {
    serde_json::to_string_pretty(result).map_err(|e| Error::Option(e.to_string()))
}

/// Analyses files read from disk as the analysis goes (a recording of any
/// size in bounded memory), exactly as `shankgait analyze [FILE] [--left
/// FILE] [--right FILE]` does; returns the JSON text it prints.
#[pyfunction]
#[pyo3(signature = (file, left, right, choices, *, mapping_json=None, mapping_name="mapping"))]
fn analyze_files(
    py: Python<'_>,
    file: Option<String>,
    left: Option<String>,
    right: Option<String>,
    choices: Choices,
    mapping_json: Option<&str>,
    mapping_name: &str,
) -> PyResult<String> {
    let options = choices
        .options(mapping_json, mapping_name)
        .map_err(|e| to_py_err(py, e))?;
    let files: Vec<(Option<Leg>, String)> = [
        (None, file),
        (Some(Leg::Left), left),
        (Some(Leg::Right), right),
    ]
    .into_iter()
    .filter_map(|(leg, path)| path.map(|path| (leg, path)))
    .collect();
    py.allow_threads(move || {
        let mut sources = Vec::new();
        for (leg, name) in files {
            let file = std::fs::File::open(&name).map_err(|e| file_error(&name, e))?;
            let size = file.metadata().ok().map(|m| m.len());
            sources.push(pipeline::InputSource {
                name,
                leg,
                bytes: Box::new(std::io::BufReader::new(file)),
                size,
            });
        }
        let analysis = pipeline::analyze_sources(sources, &options, &mut |_| {})?;
        result_json(&analysis.result)
    })
    .map_err(|e| to_py_err(py, e))
}

/// Little-endian float64 values from `bytes` (numpy's `'<f8'` buffer).
fn floats(bytes: &[u8], what: &str) -> Result<Vec<f64>, Error> {
    if bytes.len() % 8 != 0 {
        return Err(Error::Option(format!(
            "{what}: {} bytes is not a whole number of float64 values",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect())
}

/// A unit name in the mapping's JSON spelling (`"s"`, `"ms"`, `"us"`;
/// `"mps2"`, `"g"`; `"dps"`, `"rps"`).
fn unit<U: serde::de::DeserializeOwned>(name: &str, what: &str, names: &str) -> Result<U, Error> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        Error::Option(format!(
            "unknown {what} unit '{name}' (expected one of {names})"
        ))
    })
}

/// One leg's samples from Python: leg, source name, and the float64 bytes
/// of time, acc and gyr.
type ArrayLeg<'py> = (
    String,
    String,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
);

/// Samples in memory (numpy arrays as float64 bytes: time `n`, acc and gyr
/// `n × 3` row-major, in the stated units) analysed with
/// `pipeline::analyze_recordings`, the core's entry for recordings already
/// in memory. Units are converted here with the factors the file reader
/// uses (conventions §2: m/s², deg/s, s).
#[pyfunction]
#[pyo3(signature = (legs, choices, *, time_unit="s", acc_unit="mps2", gyr_unit="dps"))]
fn analyze_arrays(
    py: Python<'_>,
    legs: Vec<ArrayLeg<'_>>,
    choices: Choices,
    time_unit: &str,
    acc_unit: &str,
    gyr_unit: &str,
) -> PyResult<String> {
    let prepared = (|| -> Result<_, Error> {
        let options = choices.options(None, "mapping")?;
        let time_unit: TimeUnit = unit(time_unit, "time", "s, ms, us")?;
        let acc_scale = unit::<AccUnit>(acc_unit, "accelerometer", "mps2, g")?.to_internal();
        let gyr_scale = unit::<GyroUnit>(gyr_unit, "gyroscope", "dps, rps")?.to_internal();
        let mut recordings = Vec::new();
        for (leg, source, time, acc, gyr) in &legs {
            let leg = Leg::from_str(leg).map_err(Error::Option)?;
            let time = floats(time.as_bytes(), "time")?;
            let acc = floats(acc.as_bytes(), "acc")?;
            let gyr = floats(gyr.as_bytes(), "gyr")?;
            if acc.len() != 3 * time.len() || gyr.len() != 3 * time.len() {
                return Err(Error::Input {
                    file: source.clone(),
                    message: format!(
                        "{} time stamps but {} accelerometer and {} gyroscope values \
                         (three per time stamp expected)",
                        time.len(),
                        acc.len(),
                        gyr.len()
                    ),
                });
            }
            let triple = |v: &[f64], scale: f64| [v[0] * scale, v[1] * scale, v[2] * scale];
            let recording = ImuRecording {
                time_s: time.iter().map(|t| t / time_unit.per_second()).collect(),
                acc_mps2: acc.chunks_exact(3).map(|v| triple(v, acc_scale)).collect(),
                gyr_dps: gyr.chunks_exact(3).map(|v| triple(v, gyr_scale)).collect(),
            };
            recordings.push((leg, source.clone(), recording));
        }
        Ok((options, recordings))
    })();
    let (options, recordings) = prepared.map_err(|e| to_py_err(py, e))?;
    py.allow_threads(move || {
        let analysis = pipeline::analyze_recordings(&recordings, &options, &mut |_| {})?;
        result_json(&analysis.result)
    })
    .map_err(|e| to_py_err(py, e))
}

/// `shankgait simulate --out OUT [--truth TRUTH] ...`: one simulated walk
/// written as the canonical two-leg CSV; returns the truth's JSON text.
#[pyfunction]
#[pyo3(signature = (
    out, *, speed_mps=None, incline_pct=None, strides=None, rate_hz=None,
    seed=None, ideal=false,
))]
#[allow(clippy::too_many_arguments)]
fn simulate_walk(
    py: Python<'_>,
    out: String,
    speed_mps: Option<f64>,
    incline_pct: Option<f64>,
    strides: Option<usize>,
    rate_hz: Option<f64>,
    seed: Option<u64>,
    ideal: bool,
) -> PyResult<String> {
    py.allow_threads(move || -> Result<String, Error> {
        let mut config = SimulationConfig::example();
        if let Some(v) = speed_mps {
            config.speed_mps = v;
        }
        if let Some(v) = incline_pct {
            config.incline_pct = v;
        }
        if let Some(v) = strides {
            config.steady_strides = v;
        }
        if let Some(v) = rate_hz {
            config.sample_rate_hz = v;
        }
        if let Some(v) = seed {
            config.seed = v;
        }
        if ideal {
            config.errors = simulator::SensorErrors::none();
        }
        let sim = simulator::simulate(&config)?;
        let csv = io::write_canonical_csv(Some(&sim.left), Some(&sim.right));
        std::fs::write(&out, csv).map_err(|e| file_error(&out, e))?;
        serde_json::to_string_pretty(&sim.truth).map_err(|e| Error::Option(e.to_string()))
    })
    .map_err(|e| to_py_err(py, e))
}

/// `shankgait simulate --free-living ...`: hours to days of free living
/// streamed to `out` (gzip when it ends in `.gz`); returns the truth's
/// JSON text. `config_json` is a `FreeLivingConfig` (JSON) to start from.
#[pyfunction]
#[pyo3(signature = (
    out, *, hours=None, days=None, start=None, absolute_time=false,
    non_wear_nights=false, config_json=None, speed_mps=None, rate_hz=None,
    seed=None, ideal=false,
))]
#[allow(clippy::too_many_arguments)]
fn simulate_free_living(
    py: Python<'_>,
    out: String,
    hours: Option<f64>,
    days: Option<f64>,
    start: Option<String>,
    absolute_time: bool,
    non_wear_nights: bool,
    config_json: Option<String>,
    speed_mps: Option<f64>,
    rate_hz: Option<f64>,
    seed: Option<u64>,
    ideal: bool,
) -> PyResult<String> {
    py.allow_threads(move || -> Result<String, Error> {
        let has_config = config_json.is_some();
        let mut config = match &config_json {
            Some(json) => {
                serde_json::from_str(json).map_err(|e| Error::Option(format!("config: {e}")))?
            }
            None => FreeLivingConfig::hours(24.0),
        };
        match (hours, days) {
            (Some(_), Some(_)) => return Err(Error::Option("give hours or days, not both".into())),
            (Some(hours), None) => config.duration_s = hours * 3600.0,
            (None, Some(days)) => config.duration_s = days * 86_400.0,
            _ if has_config => {}
            _ => return Err(Error::Option("free living needs hours or days".into())),
        }
        if let Some(text) = &start {
            config.start_unix_s = Some(simulator::parse_clock_time(text)?);
        }
        if let Some(v) = speed_mps {
            config.speeds.usual_mps = v;
        }
        if let Some(v) = rate_hz {
            config.sample_rate_hz = v;
        }
        if let Some(v) = seed {
            config.seed = v;
        }
        if ideal {
            config.errors = simulator::SensorErrors::none();
        }
        if non_wear_nights {
            config.activities.night = simulator::Night::SensorRemoved;
        }
        let time = match (absolute_time, config.start_unix_s) {
            (false, _) => io::TimeColumn::Relative,
            (true, Some(start_unix_s)) => io::TimeColumn::Unix { start_unix_s },
            (true, None) => return Err(Error::Option("absolute_time needs start".into())),
        };
        let sim = simulator::plan_free_living(&config)?;
        let truth = sim.write_csv(std::path::Path::new(&out), time)?;
        serde_json::to_string_pretty(&truth).map_err(|e| Error::Option(e.to_string()))
    })
    .map_err(|e| to_py_err(py, e))
}

/// `shankgait inspect FILE`: a delimited text file's detected layout (with
/// its exact row count), or a device file's header, as the JSON text the
/// CLI prints (without the final newline).
#[pyfunction]
fn inspect(py: Python<'_>, path: String) -> PyResult<String> {
    py.allow_threads(move || -> Result<String, Error> {
        let name = path.clone();
        let mut file = std::fs::File::open(&path).map_err(|e| file_error(&name, e))?;
        let mut reader = io::RecordingReader::new(&name, None, usize::MAX);
        let mut chunk = vec![0u8; 1 << 20];
        loop {
            let read = file.read(&mut chunk).map_err(|e| file_error(&name, e))?;
            if read == 0 {
                break;
            }
            reader.push(&chunk[..read])?;
            reader.take();
            if reader.device_header().is_some() {
                break;
            }
        }
        if let Some(header) = reader.device_header() {
            return pretty(&serde_json::json!({ "device": header }));
        }
        reader.finish()?;
        let layout = reader.layout().ok_or_else(|| Error::Input {
            file: name.clone(),
            message: "no rows to inspect".into(),
        })?;
        pretty(layout)
    })
    .map_err(|e| to_py_err(py, e))
}

/// Whether the file at `path` holds one sensor only (under `mapping_json`
/// when given): its first rows tell, a device file always does. The test
/// `shankgait batch` makes before it decides a file's legs (a one-leg
/// file's leg then comes from its name).
#[pyfunction]
#[pyo3(signature = (path, *, mapping_json=None, mapping_name="mapping"))]
fn is_one_leg_file(
    py: Python<'_>,
    path: String,
    mapping_json: Option<&str>,
    mapping_name: &str,
) -> PyResult<bool> {
    let mapping = mapping_json
        .map(|json| {
            serde_json::from_str::<ColumnMapping>(json)
                .map_err(|e| Error::Option(format!("{mapping_name}: {e}")))
        })
        .transpose()
        .map_err(|e| to_py_err(py, e))?;
    py.allow_threads(move || -> Result<bool, Error> {
        let name = path.clone();
        let mut file = std::fs::File::open(&path).map_err(|e| file_error(&name, e))?;
        let mut reader = io::RecordingReader::new(&name, mapping.as_ref(), usize::MAX);
        let mut chunk = vec![0u8; 1 << 20];
        loop {
            if let Some(roles) = reader.roles() {
                return Ok(roles.contains(&io::SensorRole::Single));
            }
            let read = file.read(&mut chunk).map_err(|e| file_error(&name, e))?;
            if read == 0 {
                reader.finish()?;
                let roles = reader.roles().unwrap_or_default();
                return Ok(roles.contains(&io::SensorRole::Single));
            }
            reader.push(&chunk[..read])?;
        }
    })
    .map_err(|e| to_py_err(py, e))
}

/// Pretty JSON, as the CLI prints it (without the final newline).
fn pretty<T: serde::Serialize + ?Sized>(value: &T) -> Result<String, Error> {
    serde_json::to_string_pretty(value).map_err(|e| Error::Option(e.to_string()))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "DEFAULT_SENSOR_TO_ANKLE_M",
        pipeline::DEFAULT_SENSOR_TO_ANKLE_M,
    )?;
    m.add("ShankgaitError", py.get_type::<ShankgaitError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("AnalysisError", py.get_type::<AnalysisError>())?;
    m.add("OptionError", py.get_type::<OptionError>())?;
    m.add_function(wrap_pyfunction!(analyze_files, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_walk, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_free_living, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(is_one_leg_file, m)?)?;
    Ok(())
}
