//! The public validation recordings (`shared/data`, see its README) as the
//! real-data tests and the diagnosis examples read them: one place for
//! which files a folder holds, how the `tenmeter` CSVs are mapped and how a
//! MovingReality trial becomes the pipeline's legs. Included by path
//! (`#[path = "support/datasets.rs"]` from `tests/`,
//! `#[path = "../tests/support/datasets.rs"]` from `examples/`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use shankgait::evaluation::{shared_data_dir, TreadmillTrial};
use shankgait::io::{read_file, read_recordings, ColumnMapping, Recordings};
use shankgait::pipeline::{read_inputs, InputFile, Inputs};
use shankgait::{ImuRecording, Leg};

/// The gzipped CSV files of `shared/data/<folder>`, in name order; `None`
/// with a note when the data are absent.
pub fn data_files(folder: &str) -> Option<Vec<PathBuf>> {
    let Some(dir) = shared_data_dir().map(|dir| dir.join(folder)) else {
        eprintln!("skipped: shared/data not found");
        return None;
    };
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("skipped: {} not found", dir.display());
        return None;
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".csv.gz"))
        .collect();
    files.sort();
    Some(files)
}

/// A file's bytes and its recordings, read by `shankgait::io` (with
/// `mapping`, or by detection). Panics naming what cannot be read.
pub fn read(path: &Path, mapping: Option<&ColumnMapping>) -> (Vec<u8>, Recordings) {
    let bytes = read_file(path).unwrap_or_else(|e| panic!("{e}"));
    let name = path.display().to_string();
    let recordings = read_recordings(&name, &bytes, mapping).unwrap_or_else(|e| panic!("{e}"));
    (bytes, recordings)
}

// ---------------------------------------------------------------- tenmeter

/// The gyro count scale of the `tenmeter` recordings established in
/// `docs/tenmeter.md` (a ±2000 deg/s range; the vendor's scale is 1).
pub const TENMETER_GYRO_SCALE: f64 = 2.0;

/// The mapping of `docs/tenmeter.md`, with the gyro count scale as a
/// parameter: [`TENMETER_GYRO_SCALE`] (established) or 1 (the vendor's).
/// Time is the row index, not the `sample` counter: the counter runs
/// without a gap in 65 of the 66 files, and in `NO3_Shank-left_IMU_13` it
/// has a bit error (464 reads 208) that would stop the reader.
pub fn tenmeter_mapping(gyro_scale: f64) -> ColumnMapping {
    let json = format!(
        r#"{{ "single": {{
          "time": {{ "kind": "row_index", "rate_hz": 100 }},
          "acc": {{ "columns": ["acc_x_g", "acc_y_g", "acc_z_g"], "unit": "g" }},
          "gyr": {{ "columns": ["gyr_x_dps", "gyr_y_dps", "gyr_z_dps"],
                    "unit": "dps", "scale": {gyro_scale} }} }} }}"#
    );
    ColumnMapping::from_json(&json).expect("the mapping JSON is valid")
}

/// One `tenmeter` recording: its name (file name without `.csv.gz`), leg
/// and the decompressed CSV.
pub struct TenmeterRecording {
    pub name: String,
    pub leg: Leg,
    pub bytes: Vec<u8>,
}

impl TenmeterRecording {
    /// The recording as the pipeline's input of its leg.
    pub fn inputs(&self) -> Inputs<'_> {
        let file = Some(InputFile {
            name: &self.name,
            bytes: &self.bytes,
        });
        match self.leg {
            Leg::Left => Inputs {
                left: file,
                ..Inputs::default()
            },
            Leg::Right => Inputs {
                right: file,
                ..Inputs::default()
            },
        }
    }

    /// The person (the name's first part, e.g. `NO3`).
    pub fn person(&self) -> &str {
        self.name.split('_').next().unwrap_or("?")
    }
}

/// Every recording of `shared/data/tenmeter`, in name order; `None` with a
/// note when the data are absent.
pub fn tenmeter_recordings() -> Option<Vec<TenmeterRecording>> {
    let files = data_files("tenmeter")?;
    let read = |path: &PathBuf| {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().replace(".csv.gz", ""))
            .unwrap_or_default();
        let leg = if name.contains("left") {
            Leg::Left
        } else {
            Leg::Right
        };
        let bytes = read_file(path).unwrap_or_else(|e| panic!("{e}"));
        TenmeterRecording { name, leg, bytes }
    };
    Some(files.iter().map(read).collect())
}

// ---------------------------------------------------------------- MovingReality

/// `shared/data/movingreality`; `None` with a note when absent.
pub fn movingreality_dir() -> Option<PathBuf> {
    let found = shared_data_dir()
        .map(|dir| dir.join("movingreality"))
        .filter(|dir| dir.is_dir());
    if found.is_none() {
        eprintln!("skipped: shared/data/movingreality not found");
    }
    found
}

/// The two legs of one MovingReality trial in `dir` (one two-sensor
/// file), as the pipeline reads them: (leg, source, recording).
pub fn treadmill_legs(dir: &Path, trial: &TreadmillTrial) -> Vec<(Leg, String, ImuRecording)> {
    let path = dir.join(&trial.file);
    let bytes = read_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let name = path.display().to_string();
    let inputs = Inputs {
        two_leg: Some(InputFile {
            name: &name,
            bytes: &bytes,
        }),
        ..Default::default()
    };
    read_inputs(&inputs, None).unwrap_or_else(|e| panic!("{e}"))
}
