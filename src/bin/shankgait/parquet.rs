//! `shankgait batch --parquet DIR` (built with `--features parquet`): the
//! batch's results as the Parquet dataset the Python package's
//! `shankgait.cohort.analyze_files` writes, with the same tables, columns,
//! types and part names (python/shankgait/cohort.py, `_frames.py`):
//!
//! ```text
//! DIR/strides/part-00000.parquet   one row per stride of every analysed file
//! DIR/summary/part-00000.parquet   one row per analysed file and leg
//! DIR/errors/part-00000.parquet    one row per file, or leg, that failed
//! ```
//!
//! Part `i` holds the folder's `i`-th recording (by name), written as soon
//! as its analysis ends. The Python tests read both datasets and compare
//! them table by table.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

use shankgait::result::AnalysisResult;

use crate::Failure;

/// The tables and their folders.
pub const TABLES: [&str; 3] = ["strides", "summary", "errors"];

/// Creates `dir`'s table folders and removes a previous run's parts, as
/// the Python package does.
pub fn prepare(dir: &Path) -> Result<(), String> {
    for table in TABLES {
        let folder = dir.join(table);
        std::fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        let entries =
            std::fs::read_dir(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("part-") && name.ends_with(".parquet") {
                std::fs::remove_file(entry.path())
                    .map_err(|e| format!("{}: {e}", entry.path().display()))?;
            }
        }
    }
    Ok(())
}

/// Columns of one table under construction.
enum Column {
    Text(Vec<Option<String>>),
    Float(Vec<Option<f64>>),
    Int(Vec<Option<i64>>),
    Bool(Vec<Option<bool>>),
}

struct Table {
    names: Vec<&'static str>,
    columns: Vec<Column>,
}

impl Table {
    fn new(schema: &[(&'static str, char)]) -> Table {
        Table {
            names: schema.iter().map(|(name, _)| *name).collect(),
            columns: schema
                .iter()
                .map(|(_, kind)| match kind {
                    's' => Column::Text(Vec::new()),
                    'f' => Column::Float(Vec::new()),
                    'i' => Column::Int(Vec::new()),
                    _ => Column::Bool(Vec::new()),
                })
                .collect(),
        }
    }

    fn column(&mut self, name: &str) -> &mut Column {
        let i = self
            .names
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        &mut self.columns[i]
    }

    fn text(&mut self, name: &str, value: Option<&str>) {
        match self.column(name) {
            Column::Text(v) => v.push(value.map(str::to_string)),
            _ => panic!("{name} is not text"),
        }
    }

    fn float(&mut self, name: &str, value: Option<f64>) {
        match self.column(name) {
            Column::Float(v) => v.push(value),
            _ => panic!("{name} is not float64"),
        }
    }

    fn int(&mut self, name: &str, value: usize) {
        match self.column(name) {
            Column::Int(v) => v.push(Some(value as i64)),
            _ => panic!("{name} is not int64"),
        }
    }

    fn boolean(&mut self, name: &str, value: bool) {
        match self.column(name) {
            Column::Bool(v) => v.push(Some(value)),
            _ => panic!("{name} is not bool"),
        }
    }

    fn write(self, path: &Path) -> Result<(), String> {
        let failed = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let fields: Vec<Field> = self
            .names
            .iter()
            .zip(&self.columns)
            .map(|(name, column)| {
                let kind = match column {
                    Column::Text(_) => DataType::Utf8,
                    Column::Float(_) => DataType::Float64,
                    Column::Int(_) => DataType::Int64,
                    Column::Bool(_) => DataType::Boolean,
                };
                Field::new(*name, kind, true)
            })
            .collect();
        let schema = Arc::new(Schema::new(fields));
        let arrays: Vec<ArrayRef> = self
            .columns
            .into_iter()
            .map(|column| -> ArrayRef {
                match column {
                    Column::Text(v) => Arc::new(StringArray::from(v)),
                    Column::Float(v) => Arc::new(Float64Array::from(v)),
                    Column::Int(v) => Arc::new(Int64Array::from(v)),
                    Column::Bool(v) => Arc::new(BooleanArray::from(v)),
                }
            })
            .collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| failed(&e))?;
        let tmp = path.with_extension("parquet.tmp");
        let file = File::create(&tmp).map_err(|e| failed(&e))?;
        let mut writer = ArrowWriter::try_new(file, schema, None).map_err(|e| failed(&e))?;
        writer.write(&batch).map_err(|e| failed(&e))?;
        writer.close().map_err(|e| failed(&e))?;
        std::fs::rename(&tmp, path).map_err(|e| failed(&e))
    }
}

/// `python/shankgait/_frames.py` STRIDE_COLUMNS after the file.
const STRIDES: &[(&str, char)] = &[
    ("file", 's'),
    ("leg", 's'),
    ("stride", 'i'),
    ("start_s", 'f'),
    ("end_s", 'f'),
    ("duration_s", 'f'),
    ("speed_mps", 'f'),
    ("stride_length_m", 'f'),
    ("incline_pct", 'f'),
    ("toe_off_s", 'f'),
    ("heel_strike_s", 'f'),
    ("stance_s", 'f'),
    ("swing_s", 'f'),
    ("stance_pct", 'f'),
    ("swing_pct", 'f'),
    ("ssr", 'f'),
    ("valid", 'b'),
    ("reject_reason", 's'),
    ("turning", 'b'),
    ("heading_change_deg", 'f'),
    ("stairs", 's'),
];

/// `cohort.SUMMARY_COLUMNS`.
const SUMMARY: &[(&str, char)] = &[
    ("file", 's'),
    ("leg", 's'),
    ("source", 's'),
    ("sample_rate_hz", 'f'),
    ("sensor_to_ankle_m", 'f'),
    ("sensor_forward_m", 'f'),
    ("ankle_source", 's'),
    ("ankle_fit_sensor_to_ankle_m", 'f'),
    ("ankle_fit_forward_m", 'f'),
    ("three_d_strides", 'b'),
    ("model", 's'),
    ("stride_count", 'i'),
    ("speed_mps", 'f'),
    ("speed_sd_mps", 'f'),
    ("stride_length_m", 'f'),
    ("stride_time_s", 'f'),
    ("cadence_steps_per_min", 'f'),
    ("incline_pct", 'f'),
    ("stance_pct", 'f'),
    ("swing_pct", 'f'),
    ("ssr", 'f'),
    ("ambulation", 's'),
    ("rejected_stride_count", 'i'),
    ("walk_distance_m", 'f'),
    ("slr", 'f'),
];

/// `cohort.ERRORS_COLUMNS`.
const ERRORS: &[(&str, char)] = &[("file", 's'), ("leg", 's'), ("kind", 's'), ("message", 's')];

/// The name serde gives a unit enum (`"limited-community"`, `"up"`).
fn serde_name<T: serde::Serialize>(value: &T) -> Option<String> {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
}

/// Writes part `index` of the three tables for the file `name`.
pub fn write_parts(
    dir: &Path,
    index: usize,
    name: &str,
    outcome: &Result<AnalysisResult, Failure>,
) -> Result<(), String> {
    let mut strides = Table::new(STRIDES);
    let mut summary = Table::new(SUMMARY);
    let mut errors = Table::new(ERRORS);
    match outcome {
        Ok(result) => {
            for (leg, r) in result.legs.iter() {
                for (i, s) in r.strides.iter().enumerate() {
                    strides.text("file", Some(name));
                    strides.text("leg", Some(leg.name()));
                    strides.int("stride", i);
                    strides.float("start_s", Some(s.start_s));
                    strides.float("end_s", Some(s.end_s));
                    strides.float("duration_s", Some(s.duration_s));
                    strides.float("speed_mps", s.speed_mps);
                    strides.float("stride_length_m", s.stride_length_m);
                    strides.float("incline_pct", s.incline_pct);
                    strides.float("toe_off_s", s.toe_off_s);
                    strides.float("heel_strike_s", s.heel_strike_s);
                    strides.float("stance_s", s.stance_s);
                    strides.float("swing_s", s.swing_s);
                    strides.float("stance_pct", s.stance_pct);
                    strides.float("swing_pct", s.swing_pct);
                    strides.float("ssr", s.ssr);
                    strides.boolean("valid", s.valid);
                    strides.text("reject_reason", s.reject_reason.as_deref());
                    strides.boolean("turning", s.turning);
                    strides.float("heading_change_deg", s.heading_change_deg);
                    strides.text("stairs", s.stairs.and_then(|d| serde_name(&d)).as_deref());
                }
                let s = &r.summary;
                summary.text("file", Some(name));
                summary.text("leg", Some(leg.name()));
                summary.text("source", Some(&r.source));
                summary.float("sample_rate_hz", Some(r.sample_rate_hz));
                summary.float("sensor_to_ankle_m", Some(r.sensor_to_ankle_m));
                let ankle = r.ankle.as_ref();
                let fit = ankle.and_then(|a| a.fit.as_ref());
                summary.float("sensor_forward_m", ankle.map(|a| a.sensor_forward_m));
                summary.text("ankle_source", ankle.map(|a| a.source.as_str()));
                summary.float(
                    "ankle_fit_sensor_to_ankle_m",
                    fit.map(|f| f.sensor_to_ankle_m),
                );
                summary.float("ankle_fit_forward_m", fit.map(|f| f.sensor_forward_m));
                summary.boolean("three_d_strides", r.three_d_strides);
                summary.text("model", Some(&r.model));
                summary.int("stride_count", s.stride_count);
                summary.float("speed_mps", s.speed_mps);
                summary.float("speed_sd_mps", s.speed_sd_mps);
                summary.float("stride_length_m", s.stride_length_m);
                summary.float("stride_time_s", s.stride_time_s);
                summary.float("cadence_steps_per_min", s.cadence_steps_per_min);
                summary.float("incline_pct", s.incline_pct);
                summary.float("stance_pct", s.stance_pct);
                summary.float("swing_pct", s.swing_pct);
                summary.float("ssr", s.ssr);
                summary.text(
                    "ambulation",
                    s.ambulation.and_then(|a| serde_name(&a)).as_deref(),
                );
                summary.int("rejected_stride_count", r.strides.len() - s.stride_count);
                summary.float("walk_distance_m", r.walk.distance_m);
                summary.float("slr", result.symmetry.slr);
            }
            for failure in &result.failed_legs {
                errors.text("file", Some(name));
                errors.text("leg", Some(failure.leg.name()));
                errors.text("kind", Some("LegNotAnalysed"));
                errors.text("message", Some(&failure.message));
            }
        }
        Err(failure) => {
            errors.text("file", Some(name));
            errors.text("leg", None);
            errors.text("kind", Some(failure.kind));
            errors.text("message", Some(&failure.message));
        }
    }
    let part = format!("part-{index:05}.parquet");
    strides.write(&dir.join("strides").join(&part))?;
    summary.write(&dir.join("summary").join(&part))?;
    errors.write(&dir.join("errors").join(&part))
}
