//! The `shankgait` binary on good and bad input (conventions §3): exit
//! status 0 on success; on bad input a non-zero status, nothing on stdout
//! and exactly one line on stderr naming the file and, where it applies,
//! the line and column. `--format json` carries the keys of conventions §4,
//! `--format csv` one row per stride, and what `simulate` writes `analyze`
//! reads.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use shankgait::io::{read_recordings, write_canonical_csv};
use shankgait::ImuRecording;

/// A directory of its own for one test, removed afterwards.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("shankgait-cli-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        Scratch(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct Outcome {
    status: Option<i32>,
    stdout: String,
    stderr: String,
}

fn shankgait(args: &[&str]) -> Outcome {
    let output = Command::new(env!("CARGO_BIN_EXE_shankgait"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run shankgait: {e}"));
    Outcome {
        status: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

fn p(path: &Path) -> &str {
    path.to_str()
        .unwrap_or_else(|| panic!("non-UTF-8 temp path"))
}

/// The one line a failed run printed, after checking the contract: status
/// `status`, empty stdout, exactly one stderr line.
fn failure(args: &[&str], status: i32) -> String {
    let out = shankgait(args);
    assert_eq!(out.status, Some(status), "{args:?}: stderr {}", out.stderr);
    assert_eq!(out.stdout, "", "{args:?}");
    assert_eq!(
        out.stderr.lines().count(),
        1,
        "{args:?}: stderr is not one line:\n{}",
        out.stderr
    );
    let line = out.stderr.trim_end_matches('\n');
    line.strip_prefix("shankgait: ")
        .unwrap_or_else(|| panic!("{args:?}: no 'shankgait: ' prefix: {line}"))
        .to_string()
}

/// The stdout of a run that must succeed with nothing on stderr.
fn success(args: &[&str]) -> String {
    let out = shankgait(args);
    assert_eq!(out.status, Some(0), "{args:?}: stderr {}", out.stderr);
    assert_eq!(out.stderr, "", "{args:?}");
    out.stdout
}

/// `shankgait simulate` into `dir`: the walk file and its truth.
fn simulate(dir: &Scratch, name: &str, extra: &[&str]) -> (PathBuf, Value) {
    let (walk, truth) = (dir.path(name), dir.path(&format!("{name}.truth.json")));
    let mut args = vec!["simulate", "--out", p(&walk), "--truth", p(&truth)];
    args.extend_from_slice(extra);
    let stdout = success(&args);
    assert!(
        stdout.starts_with(&format!("wrote {}", walk.display())),
        "{stdout}"
    );
    let truth_text = std::fs::read_to_string(&truth).unwrap_or_else(|e| panic!("{e}"));
    let truth = serde_json::from_str(&truth_text).unwrap_or_else(|e| panic!("truth JSON: {e}"));
    (walk, truth)
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}):\n{text}"))
}

fn number(value: &Value, what: &str) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {value}"))
}

/// The text with the cell of `column` on 1-based `line` replaced.
fn with_cell(text: &str, line: usize, column: &str, value: &str) -> String {
    let index = text
        .lines()
        .next()
        .and_then(|h| h.split(',').position(|c| c == column))
        .unwrap_or_else(|| panic!("no column {column}"));
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[line - 1].split(',').map(str::to_string).collect();
    cells[index] = value.to_string();
    lines[line - 1] = cells.join(",");
    lines.join("\n") + "\n"
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Both legs of a two-leg file.
fn legs_of(path: &Path) -> (ImuRecording, ImuRecording) {
    let read =
        read_recordings(p(path), read(path).as_bytes(), None).unwrap_or_else(|e| panic!("{e}"));
    match (read.left, read.right) {
        (Some(left), Some(right)) => (left, right),
        _ => panic!("{} is not a two-leg file", path.display()),
    }
}

fn dead_like(recording: &ImuRecording) -> ImuRecording {
    let mut dead = ImuRecording::default();
    for &t in &recording.time_s {
        dead.push(t, [shankgait::GRAVITY_MPS2, 0.0, 0.0], [0.0; 3]);
    }
    dead
}

#[test]
fn json_has_the_required_keys_and_the_truth() {
    let dir = Scratch::new("json");
    let (walk, truth) = simulate(&dir, "walk.csv", &["--seed", "3"]);
    let result = json(&success(&["analyze", "--format", "json", p(&walk)]));
    let truth_speed = number(&truth["trial"]["speed_mps"], "truth speed");
    for leg in ["left", "right"] {
        let r = &result["legs"][leg];
        assert_eq!(number(&r["sample_rate_hz"], "rate"), 100.0);
        assert_eq!(number(&r["sensor_to_ankle_m"], "L"), 0.25);
        assert_eq!(r["model"], "cabscs-sm-numeric");
        let strides = r["strides"]
            .as_array()
            .unwrap_or_else(|| panic!("{leg} strides is not a list"));
        assert!(!strides.is_empty());
        for stride in strides {
            let valid = stride["valid"]
                .as_bool()
                .unwrap_or_else(|| panic!("valid is not a bool: {stride}"));
            for key in [
                "start_s",
                "end_s",
                "duration_s",
                "speed_mps",
                "stride_length_m",
                "incline_pct",
                "toe_off_s",
                "heel_strike_s",
                "stance_s",
                "swing_s",
                "stance_pct",
                "swing_pct",
                "ssr",
            ] {
                let value = stride
                    .get(key)
                    .unwrap_or_else(|| panic!("{leg} stride has no {key}: {stride}"));
                let always = ["start_s", "end_s", "duration_s"].contains(&key);
                if valid || always {
                    assert!(value.is_number(), "{leg} stride {key}: {value}");
                }
            }
            assert!(stride.get("reject_reason").is_some(), "{stride}");
            assert_eq!(valid, stride["reject_reason"].is_null(), "{stride}");
        }
        let summary = &r["summary"];
        for key in [
            "stride_count",
            "speed_mps",
            "speed_sd_mps",
            "stride_length_m",
            "cadence_steps_per_min",
            "incline_pct",
            "stance_pct",
            "swing_pct",
            "ssr",
        ] {
            assert!(summary[key].is_number(), "{leg} summary {key}: {summary}");
        }
        assert_eq!(number(&summary["stride_count"], "count"), 20.0, "{leg}");
        let speed = number(&summary["speed_mps"], "speed");
        assert!(
            (speed - truth_speed).abs() < 0.05,
            "{leg}: {speed} vs {truth_speed}"
        );
    }
    let symmetry = &result["symmetry"];
    assert!(symmetry["slr"].is_number(), "{symmetry}");
    assert!(symmetry.get("paretic").is_some(), "{symmetry}");
    assert!(result.get("failed_legs").is_none(), "no leg failed");
}

#[test]
fn csv_has_a_header_and_one_row_per_stride() {
    let dir = Scratch::new("csv");
    let (walk, _) = simulate(&dir, "walk.csv", &["--strides", "8"]);
    let result = json(&success(&["analyze", "--format", "json", p(&walk)]));
    let strides: usize = ["left", "right"]
        .iter()
        .map(|leg| {
            result["legs"][leg]["strides"]
                .as_array()
                .map_or(0, Vec::len)
        })
        .sum();
    let csv = success(&["analyze", "--format", "csv", p(&walk)]);
    let mut lines = csv.lines();
    let header = lines.next().unwrap_or_default();
    assert!(header.starts_with("leg,start_s,end_s,duration_s,speed_mps,stride_length_m"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), strides);
    let columns = header.split(',').count();
    for row in &rows {
        assert!(
            row.starts_with("left,") || row.starts_with("right,"),
            "{row}"
        );
        // The reject reason is quoted and may hold commas: count up to it.
        let before_reason = row.split(",\"").next().unwrap_or_default();
        assert_eq!(before_reason.split(',').count(), columns - 1, "{row}");
    }
    let text = success(&["analyze", p(&walk)]);
    assert!(
        text.contains("left leg (") && text.contains("right leg ("),
        "{text}"
    );
}

#[test]
fn simulate_writes_what_analyze_reads_at_50_and_500_hz() {
    let dir = Scratch::new("rates");
    for rate in ["50", "500"] {
        let (walk, truth) = simulate(
            &dir,
            &format!("walk{rate}.csv"),
            &["--rate", rate, "--strides", "10"],
        );
        let result = json(&success(&["analyze", "--format", "json", p(&walk)]));
        let truth_speed = number(&truth["trial"]["speed_mps"], "truth speed");
        for leg in ["left", "right"] {
            let summary = &result["legs"][leg]["summary"];
            assert_eq!(
                number(&summary["stride_count"], "count"),
                10.0,
                "{rate} Hz {leg}"
            );
            let speed = number(&summary["speed_mps"], "speed");
            assert!(
                (speed - truth_speed).abs() < 0.05,
                "{rate} Hz {leg}: {speed} vs {truth_speed}"
            );
        }
    }
    let error = failure(
        &["simulate", "--out", p(&dir.path("w10.csv")), "--rate", "10"],
        1,
    );
    assert_eq!(
        error,
        "invalid option: simulator: sample_rate_hz must be 50–500 Hz"
    );
}

#[test]
fn ten_hz_and_milliseconds_as_seconds_are_clear_errors() {
    let dir = Scratch::new("slow");
    let (walk, _) = simulate(
        &dir,
        "walk.csv",
        &["--rate", "50", "--strides", "5", "--ideal"],
    );
    let (left, right) = legs_of(&walk);
    let every_fifth = |r: &ImuRecording| {
        let mut out = ImuRecording::default();
        for k in (0..r.len()).step_by(5) {
            out.push(r.time_s[k], r.acc_mps2[k], r.gyr_dps[k]);
        }
        out
    };
    let slow = dir.write(
        "slow.csv",
        &write_canonical_csv(Some(&every_fifth(&left)), Some(&every_fifth(&right))),
    );
    assert_eq!(
        failure(&["analyze", p(&slow)], 1),
        format!(
            "both legs ({}): the time stamps give 10.000 Hz sampling; the analysis needs more \
             than 20 Hz (twice its 10 Hz filter cut-off)",
            slow.display()
        )
    );
    let in_ms = |r: &ImuRecording| ImuRecording {
        time_s: r.time_s.iter().map(|t| t * 1000.0).collect(),
        ..r.clone()
    };
    let ms = dir.write(
        "ms.csv",
        &write_canonical_csv(Some(&in_ms(&left)), Some(&in_ms(&right))),
    );
    let error = failure(&["analyze", p(&ms)], 1);
    assert!(
        error.starts_with(&format!(
            "both legs ({}): the time stamps give 0.050 Hz",
            ms.display()
        )),
        "{error}"
    );
    assert!(error.contains("name it time_ms or time_us"), "{error}");
}

#[test]
fn bad_cells_name_file_line_and_column() {
    let dir = Scratch::new("cells");
    let (walk, _) = simulate(&dir, "walk.csv", &["--strides", "5"]);
    let text = read(&walk);
    for (k, (value, what)) in [
        ("abc", "'abc' is not a number".to_string()),
        ("NaN", "'NaN' is not a finite number".to_string()),
        ("inf", "'inf' is not a finite number".to_string()),
        (
            "1e300",
            "1e300 m/s² is beyond what any shank IMU measures (±2000 m/s²): a corrupted cell, \
             or the wrong unit?"
                .to_string(),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let bad = dir.write(
            &format!("bad{k}.csv"),
            &with_cell(&text, 17, "left_acc_y_mps2", value),
        );
        assert_eq!(
            failure(&["analyze", p(&bad)], 1),
            format!("{}: line 17, column left_acc_y_mps2: {what}", bad.display())
        );
    }
    // A row out of time order is left out, and said on stderr per leg.
    let backwards = dir.write("back.csv", &with_cell(&text, 30, "time_s", "0"));
    let out = shankgait(&["analyze", p(&backwards)]);
    assert_eq!(out.status, Some(0), "{}", out.stderr);
    let notice = format!(
        "shankgait: notice: left leg: 1 row(s) out of time order were left out; the first: \
         {}: line 30: time goes back from ",
        backwards.display()
    );
    assert!(out.stderr.starts_with(&notice), "{}", out.stderr);
    assert_eq!(out.stderr.lines().count(), 2, "{}", out.stderr);
    // A one-leg file given per leg names its own columns.
    let (left, _) = legs_of(&walk);
    let one = dir.write(
        "left.csv",
        &with_cell(&write_canonical_csv(Some(&left), None), 5, "gyr_z_dps", "x"),
    );
    assert_eq!(
        failure(&["analyze", "--left", p(&one)], 1),
        format!(
            "{}: line 5, column gyr_z_dps: 'x' is not a number",
            one.display()
        )
    );
}

#[test]
fn empty_header_only_missing_channel_and_files_that_are_not_there() {
    let dir = Scratch::new("files");
    let empty = dir.write("empty.csv", "");
    assert_eq!(
        failure(&["analyze", p(&empty)], 1),
        format!("{}: the file is empty", empty.display())
    );
    assert_eq!(
        failure(&["inspect", p(&empty)], 1),
        format!("{}: the file is empty", empty.display())
    );
    let (walk, _) = simulate(&dir, "walk.csv", &["--strides", "5"]);
    let layout = json(&success(&["inspect", p(&walk)]));
    assert_eq!(
        number(&layout["row_count"], "row_count"),
        read(&walk).lines().count() as f64 - 1.0
    );
    let text = read(&walk);
    let header_line = text.lines().next().unwrap_or_default().to_string();
    let header = dir.write("header.csv", &(header_line.clone() + "\n"));
    assert_eq!(
        failure(&["analyze", p(&header)], 1),
        format!(
            "{}: the file has a header but no data rows",
            header.display()
        )
    );
    // Without right_gyr_z_dps (the last column).
    let cut: String = text
        .lines()
        .map(|row| {
            row.rsplit_once(',')
                .map_or(row, |(head, _)| head)
                .to_string()
                + "\n"
        })
        .collect();
    let missing = dir.write("missing.csv", &cut);
    assert_eq!(
        failure(&["analyze", p(&missing)], 1),
        format!(
            "{0}: the right leg cannot be read (sensor 'right' has no gyroscope z column); to \
             analyse the left leg alone, give the file as --left {0}",
            missing.display()
        )
    );
    // …which then works.
    let out = success(&["analyze", "--left", p(&missing)]);
    assert!(out.contains("left leg"), "{out}");
    let nowhere = dir.path("no-such-walk.csv");
    let error = failure(&["analyze", p(&nowhere)], 1);
    assert!(
        error.starts_with(&format!("{}: ", nowhere.display())),
        "{error}"
    );
    // Whether a file is gzip is told from its content, not its name: a
    // plain CSV named .gz reads, a damaged gzip file is said to be one.
    let plain = dir.write("plain.csv.gz", &text);
    assert!(success(&["analyze", p(&plain)]).contains("left leg"));
    let mut damaged = vec![0x1f, 0x8b, 0x08, 0x00];
    damaged.extend_from_slice(text.as_bytes());
    let fake = dir.path("walk.csv.gz");
    std::fs::write(&fake, damaged).unwrap_or_else(|e| panic!("{e}"));
    let error = failure(&["analyze", p(&fake)], 1);
    assert!(
        error.starts_with(&format!("{}: not a readable gzip file", fake.display())),
        "{error}"
    );
    let one_leg_text = write_canonical_csv(Some(&legs_of(&walk).0), None);
    let one_leg = dir.write("one.csv", &one_leg_text);
    assert_eq!(
        failure(&["analyze", p(&one_leg)], 1),
        format!(
            "{}: this is a one-leg file (no left_/right_ columns); give it as --left or --right",
            one_leg.display()
        )
    );
}

#[test]
fn bad_options_are_one_line() {
    let dir = Scratch::new("options");
    let (walk, _) = simulate(&dir, "walk.csv", &["--strides", "5"]);
    let error = failure(&["analyze", "--model", "bogus", p(&walk)], 2);
    assert!(error.contains("unknown error model 'bogus'"), "{error}");
    assert!(error.contains("zero-velocity"), "{error}");
    assert_eq!(
        failure(&["analyze", "--sensor-to-ankle", "-0.2", p(&walk)], 1),
        "invalid option: left sensor-to-ankle distance must be between 0 and 1 m, got -0.2"
    );
    assert_eq!(
        failure(&["analyze", "--sensor-to-ankle-right", "1e9", p(&walk)], 1),
        "invalid option: right sensor-to-ankle distance must be between 0 and 1 m, got 1000000000"
    );
    assert_eq!(
        failure(&["analyze", p(&walk), "--left", p(&walk)], 1),
        "invalid option: the left leg was given twice"
    );
    let error = failure(&["analyze", "--right", p(&walk), "--right", p(&walk)], 2);
    assert!(
        error.contains("'--right <RIGHT>' cannot be used multiple times"),
        "{error}"
    );
    assert_eq!(
        failure(&["analyze"], 1),
        "invalid option: no input file given: give a two-leg FILE, or --left FILE and/or --right FILE"
    );
    assert_eq!(
        failure(&[], 2),
        "no command given: use analyze, batch, simulate or inspect (see shankgait --help)"
    );
    assert!(success(&["--help"]).contains("analyze"));
}

#[test]
fn no_walking_one_stride_and_a_dead_sensor() {
    let dir = Scratch::new("walking");
    let (walk, _) = simulate(&dir, "walk.csv", &["--strides", "20"]);
    let (left, right) = legs_of(&walk);
    let no_walking = "no walking found: the gyro exceeds 40 deg/s for only 0.00 s (needs 1 s; its \
                      largest rate is 0 deg/s). Is the sensor on the shank, and is its gyro scale \
                      right?";
    let constant = dir.write(
        "constant.csv",
        &write_canonical_csv(Some(&dead_like(&left)), Some(&dead_like(&right))),
    );
    assert_eq!(
        failure(&["analyze", p(&constant)], 1),
        format!("both legs ({}): {no_walking}", constant.display())
    );
    // The first 2.5 s: standing before the first step.
    let standing = |r: &ImuRecording| {
        let mut out = ImuRecording::default();
        for k in (0..r.len()).filter(|&k| r.time_s[k] < 2.5) {
            out.push(r.time_s[k], r.acc_mps2[k], r.gyr_dps[k]);
        }
        out
    };
    let stand = dir.write(
        "stand.csv",
        &write_canonical_csv(Some(&standing(&left)), Some(&standing(&right))),
    );
    let error = failure(&["analyze", p(&stand)], 1);
    assert!(
        error.contains(&format!("({})", stand.display()))
            && (error.contains("no walking found") || error.contains("too short")),
        "{error}"
    );
    // One dead sensor: the report keeps the good leg and says which sensor
    // to check, on stdout and in one stderr line.
    let dead = dir.write(
        "dead.csv",
        &write_canonical_csv(Some(&left), Some(&dead_like(&right))),
    );
    for format in ["text", "json", "csv"] {
        let out = shankgait(&["analyze", "--format", format, p(&dead)]);
        assert_eq!(out.status, Some(0), "{}", out.stderr);
        assert_eq!(
            out.stderr,
            format!(
                "shankgait: warning: right leg ({}) not analysed: {no_walking}\n",
                dead.display()
            )
        );
        match format {
            "json" => {
                let result = json(&out.stdout);
                assert_eq!(
                    number(&result["legs"]["left"]["summary"]["stride_count"], "n"),
                    20.0
                );
                assert!(result["legs"].get("right").is_none());
                assert_eq!(result["failed_legs"][0]["leg"], "right");
                assert_eq!(result["failed_legs"][0]["message"], no_walking);
            }
            "text" => assert!(
                out.stdout
                    .contains(&format!("right leg ({}) not analysed", dead.display())),
                "{}",
                out.stdout
            ),
            _ => assert!(out
                .stdout
                .lines()
                .skip(1)
                .all(|row| row.starts_with("left,"))),
        }
    }
    let (one, truth) = simulate(&dir, "one.csv", &["--strides", "1"]);
    let result = json(&success(&["analyze", "--format", "json", p(&one)]));
    let truth_speed = number(&truth["trial"]["speed_mps"], "truth speed");
    for leg in ["left", "right"] {
        let summary = &result["legs"][leg]["summary"];
        assert_eq!(number(&summary["stride_count"], "count"), 1.0, "{leg}");
        let speed = number(&summary["speed_mps"], "speed");
        assert!(
            (speed - truth_speed).abs() < 0.1,
            "{leg}: {speed} vs {truth_speed}"
        );
    }
}

#[test]
fn batch_analyses_a_folder_and_keeps_going_past_a_bad_file() {
    let dir = Scratch::new("batch");
    let (walk, truth) = simulate(&dir, "a_walk.csv", &["--seed", "5"]);
    let (left, right) = legs_of(&walk);
    dir.write("b_left.csv", &write_canonical_csv(Some(&left), None));
    dir.write("c_right.csv", &write_canonical_csv(None, Some(&right)));
    dir.write("d_broken.csv", "time_s,acc_x_mps2\n0.0,abc\n");
    let table = success(&["batch", p(&dir.0)]);
    let rows: Vec<&str> = table.lines().collect();
    assert!(
        rows[0].starts_with("file,leg,valid_strides,"),
        "{}",
        rows[0]
    );
    // Two-leg file: both legs; one-leg files: the leg their name says; the
    // broken file: one row with its error.
    assert_eq!(rows.len(), 1 + 2 + 1 + 1 + 1, "{table}");
    let true_speed = number(&truth["trial"]["speed_mps"], "truth speed");
    for row in &rows[1..5] {
        let fields: Vec<&str> = row.split(',').collect();
        let speed: f64 = fields[4].parse().unwrap_or_else(|e| panic!("{row}: {e}"));
        assert!((speed - true_speed).abs() < 0.05, "{row}");
        assert_eq!(*fields.last().unwrap(), "", "{row}");
    }
    assert!(
        rows[2].contains(",right,") && rows[3].contains(",left,") && rows[4].contains(",right,"),
        "{table}"
    );
    assert!(
        rows[5].contains("d_broken.csv") && rows[5].contains("no accelerometer"),
        "{}",
        rows[5]
    );
}

/// `--strides-3d` integrates every stride in 3-D: the strides' numbers
/// change (and stay near the truth), each leg's JSON says which way they
/// were integrated (`three_d_strides`, false without the flag), the text
/// report names it, `batch` takes it too, and a model without a 3-D form
/// is an option error.
#[test]
fn strides_3d_changes_the_strides_and_is_reported() {
    let dir = Scratch::new("strides-3d");
    let (walk, truth) = simulate(&dir, "walk.csv", &["--seed", "4"]);
    let true_speed = number(&truth["trial"]["speed_mps"], "truth speed");
    let sagittal = json(&success(&["analyze", "--format", "json", p(&walk)]));
    let three_d = json(&success(&[
        "analyze",
        "--format",
        "json",
        "--strides-3d",
        p(&walk),
    ]));
    let speeds = |result: &Value, leg: &str| -> Vec<f64> {
        result["legs"][leg]["strides"]
            .as_array()
            .unwrap_or_else(|| panic!("{leg} strides is not a list"))
            .iter()
            .filter_map(|stride| stride["speed_mps"].as_f64())
            .collect()
    };
    for leg in ["left", "right"] {
        assert_eq!(sagittal["legs"][leg]["three_d_strides"], false, "{leg}");
        assert_eq!(three_d["legs"][leg]["three_d_strides"], true, "{leg}");
        let (flat, full) = (speeds(&sagittal, leg), speeds(&three_d, leg));
        assert!(!full.is_empty(), "{leg}: no 3-D stride");
        assert_ne!(flat, full, "{leg}: the flag changed nothing");
        let mean = number(&three_d["legs"][leg]["summary"]["speed_mps"], "speed");
        assert!(
            (mean - true_speed).abs() < 0.05,
            "{leg}: {mean} vs {true_speed}"
        );
    }
    let text = success(&["analyze", "--strides-3d", p(&walk)]);
    assert!(
        text.contains("model cabscs-sm-numeric, 3-D strides)"),
        "{text}"
    );
    assert!(!success(&["analyze", p(&walk)]).contains("3-D"));
    assert_ne!(
        success(&["batch", p(&dir.0)]),
        success(&["batch", "--strides-3d", p(&dir.0)]),
        "batch --strides-3d changed nothing"
    );
    let error = failure(
        &[
            "analyze",
            "--strides-3d",
            "--model",
            "zero-velocity",
            p(&walk),
        ],
        1,
    );
    assert!(
        error.contains("3-D strides have no form of zero-velocity"),
        "{error}"
    );
}

/// Without `--features parquet`, `batch --parquet` says how to get it
/// (the Parquet output itself is compared with the Python package's in
/// python/tests/test_cohort.py).
#[cfg(not(feature = "parquet"))]
#[test]
fn batch_parquet_needs_the_feature() {
    let dir = Scratch::new("batch-parquet");
    simulate(&dir, "walk.csv", &["--seed", "5"]);
    let out = dir.0.join("out");
    let message = failure(&["batch", p(&dir.0), "--parquet", p(&out)], 1);
    assert!(
        message.contains("built without Parquet support") && message.contains("--features parquet"),
        "{message}"
    );
}

#[test]
fn simulate_free_living_streams_a_recording_and_its_truth() {
    let dir = Scratch::new("free-living");
    let start = ["--start", "2026-03-02T08:00", "--seed", "4"];
    let mut args = vec!["--free-living", "--hours", "0.2"];
    args.extend_from_slice(&start);
    let (csv, truth) = simulate(&dir, "day.csv.gz", &args);
    let bytes = shankgait::io::read_file(&csv).unwrap_or_else(|e| panic!("{e}"));
    let legs = read_recordings("day.csv", &bytes, None).unwrap_or_else(|e| panic!("{e}"));
    let (left, right) = (legs.left.unwrap(), legs.right.unwrap());
    // Every nominal instant is a sample or counted as dropped.
    for (leg, recording) in [("left", &left), ("right", &right)] {
        let dropped = number(&truth[leg]["dropped_samples"], "dropped_samples");
        assert_eq!(recording.len() as f64 + dropped, 72_000.0, "{leg}");
        assert!(dropped > 0.0);
    }
    // The file holds exactly the library's samples.
    let config = shankgait::simulator::FreeLivingConfig {
        seed: 4,
        start_unix_s: Some(1_772_438_400.0),
        ..shankgait::simulator::FreeLivingConfig::hours(0.2)
    };
    let sim = shankgait::simulator::plan_free_living(&config).unwrap();
    let first = sim.chunks(60.0).unwrap().next().unwrap().unwrap();
    assert_eq!(left.time_s[..first.left.len()], first.left.time_s[..]);
    assert_eq!(right.gyr_dps[..first.right.len()], first.right.gyr_dps[..]);
    // The truth: its clock, episodes, strides with their activity and
    // outcomes per calendar day.
    assert_eq!(number(&truth["start_unix_s"], "start"), 1_772_438_400.0);
    assert_eq!(
        truth["left"]["real_world"]["per_day"][0]["day"],
        "2026-03-02"
    );
    assert!(truth["episodes"].as_array().is_some_and(|e| e.len() > 3));
    let stride = &truth["right"]["strides"][0];
    for key in [
        "start_s",
        "speed_mps",
        "activity",
        "bout",
        "turning",
        "counted",
    ] {
        assert!(stride.get(key).is_some(), "no {key} in {stride}");
    }

    // An absolute clock instead of time_s.
    let absolute = dir.path("abs.csv");
    let mut args = vec![
        "simulate",
        "--free-living",
        "--hours",
        "0.02",
        "--absolute-time",
    ];
    args.extend_from_slice(&start);
    args.extend_from_slice(&["--out", p(&absolute)]);
    success(&args);
    let text = read(&absolute);
    let mut lines = text.lines();
    assert!(lines
        .next()
        .is_some_and(|h| h.starts_with("time_unix_s,left_acc_x_mps2,")));
    let first_time: f64 = lines
        .next()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((first_time - 1_772_438_400.0).abs() < 0.01, "{first_time}");

    // Options that do not fit say so.
    let out = p(&absolute);
    for (args, message) in [
        (
            vec!["simulate", "--free-living", "--out", out],
            "--free-living needs --hours or --days",
        ),
        (
            vec!["simulate", "--hours", "2", "--out", out],
            "need --free-living",
        ),
        (
            vec![
                "simulate",
                "--free-living",
                "--hours",
                "1",
                "--absolute-time",
                "--out",
                out,
            ],
            "--absolute-time needs --start",
        ),
        (
            vec!["simulate", "--free-living", "--days", "8", "--out", out],
            "7 days",
        ),
        (
            vec![
                "simulate",
                "--free-living",
                "--hours",
                "1",
                "--start",
                "2026-02-30T08:00",
                "--out",
                out,
            ],
            "2026-02-30T08:00",
        ),
        (
            vec![
                "simulate",
                "--free-living",
                "--hours",
                "1",
                "--strides",
                "9",
                "--out",
                out,
            ],
            "one walk",
        ),
    ] {
        let line = failure(&args, 1);
        assert!(line.contains(message), "{args:?}: {line}");
    }
}
