//! `shankgait`: the command line over the core (conventions §3).
//!
//! ```text
//! shankgait analyze [--left FILE] [--right FILE] [FILE] [options]
//! shankgait simulate --out walk.csv [--truth truth.json] [options]
//! shankgait simulate --free-living --hours H | --days D --out day.csv.gz [options]
//! shankgait inspect FILE
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::{Args, Parser, Subcommand, ValueEnum};

use shankgait::error_models::{BiasHypothesis, ErrorModel};
use shankgait::pipeline::{self, AnalysisOptions, LegPair};
use shankgait::result::AnalysisResult;
use shankgait::simulator::{self, FreeLivingConfig, SimulationConfig};
use shankgait::stride::PendulumReference;
use shankgait::{io, Leg};

#[derive(Parser)]
#[command(
    name = "shankgait",
    version,
    about = "Walking speed, stride length, inclination and gait asymmetry from shank-mounted IMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Analyse a trial: one two-leg file, or --left/--right files.
    Analyze(AnalyzeArgs),
    /// Write a simulated walk, or with --free-living hours to days of free
    /// living (canonical two-leg CSV), with its ground truth.
    Simulate(SimulateArgs),
    /// Analyse every recording in a folder: one CSV row per file and leg.
    Batch(BatchArgs),
    /// Show the layout, units and sampling rate detected in a file.
    Inspect { file: PathBuf },
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
    Csv,
}

#[derive(Args)]
struct AnalyzeArgs {
    /// A two-leg file (left_/right_ columns on one time axis).
    file: Option<PathBuf>,
    #[arg(long)]
    left: Option<PathBuf>,
    #[arg(long)]
    right: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    #[command(flatten)]
    choices: Choices,
}

/// What the analysis may be told, shared by `analyze` and `batch`.
#[derive(Args)]
struct Choices {
    /// Sensor-to-ankle distance for both legs, m (default 0.25).
    // Negative numbers are taken as values so that the range check can say
    // what is wrong with them, instead of clap reading "-0.2" as a flag.
    #[arg(long, allow_negative_numbers = true)]
    sensor_to_ankle: Option<f64>,
    /// Sensor-to-ankle distance of the left leg, m (overrides --sensor-to-ankle).
    #[arg(long, allow_negative_numbers = true)]
    sensor_to_ankle_left: Option<f64>,
    /// Sensor-to-ankle distance of the right leg, m (overrides --sensor-to-ankle).
    #[arg(long, allow_negative_numbers = true)]
    sensor_to_ankle_right: Option<f64>,
    /// Use the sensor's position relative to the ankle fitted to the
    /// recording (reported in the JSON as `ankle`) for the legs whose
    /// distance is not given; falls back to the distance with a notice.
    #[arg(long)]
    ankle_from_data: bool,
    /// Where the pendulum boundary conditions are taken: "centred" averages
    /// over the foot flat centred on each shank-vertical instant (at most
    /// 0.1 s), "after-before" after the opening and before the closing
    /// instant, "instant" takes the instant alone (the thesis),
    /// "before-corrected" the foot flat before both instants, carried to
    /// them with the stride's own fitted correction (docs/accuracy.md §8).
    #[arg(long, default_value_t = PendulumReference::default())]
    pendulum_reference: PendulumReference,
    /// Sensor-error model.
    #[arg(long, default_value_t = ErrorModel::default())]
    model: ErrorModel,
    /// Bias direction assumed by the cabscs-sm models.
    #[arg(long, default_value_t = BiasHypothesis::default())]
    bias: BiasHypothesis,
    /// Integrate each stride in 3-D (the gyro's full orientation, 3-D
    /// pendulum references) instead of in the sagittal plane. Off by
    /// default: on simulated free living it brings turning strides from
    /// 2.5-6.7 % to 0.9-1.7 % speed error, but its references are at the
    /// instants (not --pendulum-reference), so real treadmill strides read
    /// as with the instant (bias +0.06 m/s against +0.03), and 4 of 10
    /// trials' SLR leave 1 ± 0.03 (docs/accuracy.md §2). Needs --model
    /// cabgcs, cabscs or cabscs-sm-numeric with --bias shank-axis.
    #[arg(long)]
    strides_3d: bool,
    /// The paretic side: makes SLR paretic / non-paretic.
    #[arg(long)]
    paretic: Option<Leg>,
    /// Column mapping (JSON, as `shankgait inspect` prints under "mapping").
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// Manual mounting of the left sensor, e.g. "sagittal=-z,up=+x".
    #[arg(long)]
    mounting_left: Option<String>,
    /// Manual mounting of the right sensor.
    #[arg(long)]
    mounting_right: Option<String>,
}

impl Choices {
    fn options(&self) -> Result<AnalysisOptions, String> {
        let mapping = match &self.mapping {
            Some(path) => {
                let bytes = read_file(path)?;
                Some(
                    serde_json::from_slice(&bytes)
                        .map_err(|e| format!("{}: {e}", path.display()))?,
                )
            }
            None => None,
        };
        let mut options = AnalysisOptions {
            pendulum_reference: self.pendulum_reference,
            model: self.model,
            bias: self.bias,
            three_d_strides: self.strides_3d,
            paretic: self.paretic,
            mounting: LegPair {
                left: self.mounting_left.clone(),
                right: self.mounting_right.clone(),
            },
            mapping,
            ..AnalysisOptions::default()
        };
        options.choose_sensor_to_ankle(
            self.sensor_to_ankle,
            LegPair {
                left: self.sensor_to_ankle_left,
                right: self.sensor_to_ankle_right,
            },
            self.ankle_from_data,
        );
        Ok(options)
    }
}

#[derive(Args)]
struct BatchArgs {
    /// A folder of recordings (*.csv, *.csv.gz, *.cwa): two-leg files, or one-leg
    /// files whose names say "left" or "right".
    folder: PathBuf,
    /// Also write the results to this folder as a Parquet dataset (strides,
    /// summary, errors), as the Python package's shankgait.cohort does
    /// (needs a build with --features parquet).
    #[arg(long)]
    parquet: Option<PathBuf>,
    #[command(flatten)]
    choices: Choices,
}

#[derive(Args)]
struct SimulateArgs {
    /// Where to write the canonical two-leg CSV.
    #[arg(long)]
    out: PathBuf,
    /// Where to write the ground truth (JSON).
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Walking speed, m/s.
    #[arg(long)]
    speed: Option<f64>,
    /// Incline, % grade (negative downhill).
    #[arg(long, allow_negative_numbers = true)]
    incline: Option<f64>,
    /// Steady strides per leg.
    #[arg(long)]
    strides: Option<usize>,
    /// Sampling rate, Hz.
    #[arg(long)]
    rate: Option<f64>,
    #[arg(long)]
    seed: Option<u64>,
    /// Turn every sensor error off (an ideal sensor).
    #[arg(long)]
    ideal: bool,
    /// Simulate free living (days of mostly rest with walking bouts, stairs,
    /// turns, cycling, …) instead of one walk; the CSV is streamed.
    #[arg(long)]
    free_living: bool,
    /// Free living: hours to record (or --days).
    #[arg(long, conflicts_with = "days")]
    hours: Option<f64>,
    /// Free living: days to record, up to 7.
    #[arg(long)]
    days: Option<f64>,
    /// Free living: the recording's clock at its first sample,
    /// e.g. 2026-03-02T08:00 (sets the time of day and the truth's dates).
    #[arg(long)]
    start: Option<String>,
    /// Free living: write `time_unix_s` (seconds since 1970 on the clock of
    /// --start) instead of `time_s`.
    #[arg(long)]
    absolute_time: bool,
    /// Free living: take the sensors off at night (non-wear) instead of
    /// lying in bed with them on.
    #[arg(long)]
    non_wear_nights: bool,
    /// Free living: start from this configuration (JSON, the fields of
    /// `FreeLivingConfig`); the other options override it.
    #[arg(long)]
    config: Option<PathBuf>,
}

fn read_file(path: &Path) -> Result<Vec<u8>, String> {
    io::read_file(path).map_err(|e| e.to_string())
}

/// What a command prints: the report on stdout, and warnings (one line
/// each) on stderr about what the report cannot show, e.g. a leg that was
/// not analysed in a CSV of strides.
struct Output {
    report: String,
    warnings: Vec<String>,
}

impl From<String> for Output {
    fn from(report: String) -> Self {
        Output {
            report,
            warnings: Vec::new(),
        }
    }
}

/// The files of an analysis as sources read from disk as the analysis
/// goes, so a recording of any size is analysed in bounded memory.
fn sources<'a>(
    files: &[(Option<Leg>, &'a Option<PathBuf>)],
) -> Result<Vec<pipeline::InputSource<'a>>, String> {
    files
        .iter()
        .filter_map(|(leg, path)| path.as_ref().map(|path| (*leg, path)))
        .map(|(leg, path)| {
            let name = path.display().to_string();
            let file = std::fs::File::open(path).map_err(|e| format!("{name}: {e}"))?;
            let size = file.metadata().ok().map(|m| m.len());
            Ok(pipeline::InputSource {
                name,
                leg,
                bytes: Box::new(std::io::BufReader::new(file)),
                size,
            })
        })
        .collect()
}

/// Most notices printed per leg; the JSON result holds them all.
const NOTICES_SHOWN: usize = 10;

/// One line per leg not analysed and per notice (the first few of each
/// leg), for stderr.
fn warnings(result: &AnalysisResult) -> Vec<String> {
    let mut out: Vec<String> = result
        .failed_legs
        .iter()
        .map(|failure| format!("warning: {failure}"))
        .collect();
    for (leg, r) in result.legs.iter() {
        for notice in r.notices.iter().take(NOTICES_SHOWN) {
            out.push(format!("notice: {leg} leg: {}", notice.message));
        }
        if r.notices.len() > NOTICES_SHOWN {
            out.push(format!(
                "notice: {leg} leg: {} more notices in the JSON result",
                r.notices.len() - NOTICES_SHOWN
            ));
        }
    }
    out
}

fn analyze(args: &AnalyzeArgs) -> Result<Output, String> {
    let options = args.choices.options()?;
    let sources = sources(&[
        (None, &args.file),
        (Some(Leg::Left), &args.left),
        (Some(Leg::Right), &args.right),
    ])?;
    let analysis =
        pipeline::analyze_sources(sources, &options, &mut |_| {}).map_err(|e| e.to_string())?;
    let report = match args.format {
        Format::Json => {
            serde_json::to_string_pretty(&analysis.result).map_err(|e| e.to_string())? + "\n"
        }
        Format::Csv => strides_csv(&analysis.result),
        Format::Text => text_report(&analysis.result),
    };
    Ok(Output {
        report,
        warnings: warnings(&analysis.result),
    })
}

fn fmt_opt(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "–".to_string(), |v| format!("{v:.decimals$}"))
}

fn text_report(result: &AnalysisResult) -> String {
    let mut out = String::new();
    for (leg, r) in result.legs.iter() {
        let s = &r.summary;
        let rejected = r.strides.iter().filter(|st| !st.valid).count();
        out += &format!(
            "{leg} leg ({}; {} Hz; L = {} m; model {}{})\n",
            r.source,
            r.sample_rate_hz,
            r.sensor_to_ankle_m,
            r.model,
            if r.three_d_strides {
                ", 3-D strides"
            } else {
                ""
            }
        );
        out += &format!("  mounting        {}\n", r.mounting.description);
        out += &format!(
            "  strides         {} valid, {} rejected\n",
            s.stride_count, rejected
        );
        out += &format!(
            "  walking speed   {} ± {} m/s{}\n",
            fmt_opt(s.speed_mps, 2),
            fmt_opt(s.speed_sd_mps, 2),
            s.ambulation
                .map_or(String::new(), |a| format!("  ({})", a.label()))
        );
        out += &format!("  stride length   {} m\n", fmt_opt(s.stride_length_m, 2));
        out += &format!(
            "  cadence         {} steps/min\n",
            fmt_opt(s.cadence_steps_per_min, 1)
        );
        out += &format!("  inclination     {} % grade\n", fmt_opt(s.incline_pct, 1));
        out += &format!(
            "  stance / swing  {} % / {} %  (SSR {})\n",
            fmt_opt(s.stance_pct, 1),
            fmt_opt(s.swing_pct, 1),
            fmt_opt(s.ssr, 2)
        );
        out += &match (r.walk.distance_m, &r.walk.unavailable_reason) {
            (Some(d), _) => format!("  distance walked {d:.2} m (standing to standing)\n"),
            (None, Some(why)) => format!("  distance walked –  ({why})\n"),
            (None, None) => "  distance walked –\n".to_string(),
        };
        out += &real_world_lines(r);
        // Reasons differ in their numbers (times, durations): counted by
        // their words, the first one shown.
        let mut reasons: Vec<(String, &str, usize)> = Vec::new();
        for st in r.strides.iter().filter(|st| !st.valid) {
            let reason = st.reject_reason.as_deref().unwrap_or("rejected");
            let kind = without_numbers(reason);
            match reasons.iter_mut().find(|(k, _, _)| *k == kind) {
                Some((_, _, n)) => *n += 1,
                None => reasons.push((kind, reason, 1)),
            }
        }
        for (_, reason, n) in reasons {
            let example = if n > 1 { " (the first)" } else { "" };
            out += &format!("  rejected ×{n}: {reason}{example}\n");
        }
        out += "\n";
    }
    for failure in &result.failed_legs {
        out += &format!("{failure}\n\n");
    }
    let sym = &result.symmetry;
    let slr_name = match sym.paretic {
        Some(p) => format!("SLR (paretic {p} / non-paretic)"),
        None => "SLR (left / right)".to_string(),
    };
    out += &format!("{slr_name}  {}\n", fmt_opt(sym.slr, 3));
    out
}

/// `text` with every run of digits (and decimal points between them) as
/// one `#`, so that reasons differing only in their numbers compare equal.
fn without_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_number = false;
    for c in text.chars() {
        let digit = c.is_ascii_digit() || (in_number && c == '.');
        if digit && !in_number {
            out.push('#');
        } else if !digit {
            out.push(c);
        }
        in_number = digit;
    }
    out
}

/// A duration as hours and minutes (or minutes and seconds).
fn hours_minutes(seconds: f64) -> String {
    let minutes = (seconds / 60.0).round() as u64;
    if minutes >= 60 {
        format!("{} h {:02} min", minutes / 60, minutes % 60)
    } else {
        format!(
            "{:.0} min {:02.0} s",
            (seconds / 60.0).floor(),
            seconds % 60.0
        )
    }
}

/// The real-world outcomes of a leg, for recordings of more than one bout
/// or day (a walk test has one bout: its summary says it all).
fn real_world_lines(r: &shankgait::result::LegResult) -> String {
    let rw = &r.real_world;
    if rw.all.bout_count <= 1 && rw.per_day.len() <= 1 && r.bridged_gaps.is_none() {
        return String::new();
    }
    let outcomes = |o: &shankgait::result::Outcomes| {
        format!(
            "{} strides in {} bouts, {} walking, {:.0} m; SV95C {} m/s, median {} m/s; \
             stride length p95 {} m, median {} m; wear {}",
            o.stride_count,
            o.bout_count,
            hours_minutes(o.walking_time_s),
            o.distance_m,
            fmt_opt(o.stride_velocity_p95_mps, 2),
            fmt_opt(o.stride_velocity_median_mps, 2),
            fmt_opt(o.stride_length_p95_m, 2),
            fmt_opt(o.stride_length_median_m, 2),
            hours_minutes(o.wear_time_s),
        )
    };
    let mut out = format!(
        "  real world      {} (bouts of {}+ strides)\n",
        outcomes(&rw.all),
        rw.min_bout_strides
    );
    for day in &rw.per_day {
        out += &format!("    {:<13} {}\n", day.day, outcomes(&day.outcomes));
    }
    let non_wear_s: f64 = r.non_wear.iter().map(|s| s.end_s - s.start_s).sum();
    if non_wear_s > 0.0 {
        out += &format!(
            "  not worn        {} in {} stretch(es)\n",
            hours_minutes(non_wear_s),
            r.non_wear.len()
        );
    }
    out
}

fn strides_csv(result: &AnalysisResult) -> String {
    let mut out = String::from(
        "leg,start_s,end_s,duration_s,speed_mps,stride_length_m,incline_pct,toe_off_s,heel_strike_s,stance_s,swing_s,stance_pct,swing_pct,ssr,valid,reject_reason\n",
    );
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
    for (leg, r) in result.legs.iter() {
        for s in &r.strides {
            let reason = s
                .reject_reason
                .as_deref()
                .unwrap_or("")
                .replace('"', "\"\"");
            out += &format!(
                "{leg},{:.4},{:.4},{:.4},{},{},{},{},{},{},{},{},{},{},{},\"{reason}\"\n",
                s.start_s,
                s.end_s,
                s.duration_s,
                num(s.speed_mps),
                num(s.stride_length_m),
                num(s.incline_pct),
                num(s.toe_off_s),
                num(s.heel_strike_s),
                num(s.stance_s),
                num(s.swing_s),
                num(s.stance_pct),
                num(s.swing_pct),
                num(s.ssr),
                s.valid
            );
        }
    }
    out
}

/// The recordings of `folder` a batch analyses, sorted by name.
fn recordings_in(folder: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| {
            let name = path.to_string_lossy().to_ascii_lowercase();
            name.ends_with(".csv") || name.ends_with(".csv.gz") || name.ends_with(".cwa")
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!(
            "{}: no .csv, .csv.gz or .cwa recordings in this folder",
            folder.display()
        ));
    }
    Ok(files)
}

/// The leg a one-leg file is of, from its name.
fn leg_from_name(path: &Path) -> Option<Leg> {
    let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
    match (name.contains("left"), name.contains("right")) {
        (true, false) => Some(Leg::Left),
        (false, true) => Some(Leg::Right),
        _ => None,
    }
}

/// Whether the file at `path` holds one sensor only (under the options'
/// mapping when given): its first rows tell (a device file always does).
fn is_one_leg_file(path: &Path, options: &AnalysisOptions) -> Result<bool, shankgait::Error> {
    use std::io::Read;
    let name = path.display().to_string();
    let unreadable = |e: std::io::Error| shankgait::Error::Input {
        file: name.clone(),
        message: e.to_string(),
    };
    let mut file = std::fs::File::open(path).map_err(unreadable)?;
    let mut reader = io::RecordingReader::new(&name, options.mapping.as_ref(), usize::MAX);
    let mut chunk = vec![0u8; 1 << 20];
    loop {
        if let Some(roles) = reader.roles() {
            return Ok(roles.contains(&io::SensorRole::Single));
        }
        let read = file.read(&mut chunk).map_err(unreadable)?;
        if read == 0 {
            reader.finish()?;
            let roles = reader.roles().unwrap_or_default();
            return Ok(roles.contains(&io::SensorRole::Single));
        }
        reader.push(&chunk[..read])?;
    }
}

/// Why a batch's file has no result: the class the Python package raises
/// for it (`shankgait.ParseError`, `InputError`, …) and the message.
struct Failure {
    // Only the Parquet errors table shows the class.
    #[cfg_attr(not(feature = "parquet"), allow(dead_code))]
    kind: &'static str,
    message: String,
}

impl Failure {
    fn of(error: &shankgait::Error) -> Failure {
        let kind = match error {
            shankgait::Error::Parse { .. } => "ParseError",
            shankgait::Error::Input { .. } => "InputError",
            shankgait::Error::Analysis { .. } => "AnalysisError",
            shankgait::Error::Option(_) => "OptionError",
        };
        Failure {
            kind,
            message: error.to_string(),
        }
    }

    /// A file that cannot be opened or read (the CLI's own messages).
    fn input(message: String) -> Failure {
        Failure {
            kind: "InputError",
            message,
        }
    }
}

#[cfg(feature = "parquet")]
#[path = "shankgait/parquet.rs"]
mod parquet_out;

/// One folder, one table: every file analysed with the same choices; a
/// file that fails gets its error in the last column and the batch goes on.
/// Files are analysed in parallel, one per core (each in bounded memory,
/// as `analyze` reads it), and their rows printed in the files' order.
fn batch(args: &BatchArgs) -> Result<Output, String> {
    let options = args.choices.options()?;
    let files = recordings_in(&args.folder)?;
    let parquet = args.parquet.as_deref();
    if let Some(dir) = parquet {
        prepare_parquet(dir)?;
    }
    let mut report = String::from(
        "file,leg,valid_strides,rejected_strides,speed_mps,speed_sd_mps,stride_length_m,cadence_steps_per_min,incline_pct,stance_pct,swing_pct,ssr,distance_m,slr,error\n",
    );
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let rows: Vec<std::sync::Mutex<Option<Result<String, String>>>> =
        files.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(path) = files.get(i) else { break };
                let name = path.display().to_string();
                let outcome = batch_file_guarded(path, &options);
                let text = match parquet {
                    Some(dir) => write_parquet(dir, i, &name, &outcome),
                    None => Ok(()),
                }
                .map(|()| batch_rows(&name, &outcome));
                *rows[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(text);
            });
        }
    });
    for row in rows {
        let row = row.into_inner().unwrap_or_else(|e| e.into_inner());
        report += &row.unwrap_or_else(|| Ok(String::new()))?;
    }
    Ok(Output {
        report,
        warnings: Vec::new(),
    })
}

#[cfg(feature = "parquet")]
fn prepare_parquet(dir: &Path) -> Result<(), String> {
    parquet_out::prepare(dir)
}

#[cfg(not(feature = "parquet"))]
fn prepare_parquet(_dir: &Path) -> Result<(), String> {
    Err(
        "--parquet: this shankgait was built without Parquet support \
         (cargo build --release --features parquet)"
            .into(),
    )
}

#[cfg(feature = "parquet")]
fn write_parquet(
    dir: &Path,
    index: usize,
    name: &str,
    outcome: &Result<AnalysisResult, Failure>,
) -> Result<(), String> {
    parquet_out::write_parts(dir, index, name, outcome)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(
    _dir: &Path,
    _index: usize,
    _name: &str,
    _outcome: &Result<AnalysisResult, Failure>,
) -> Result<(), String> {
    Ok(())
}

/// [`batch_file`], with a panic in the core turned into that file's error
/// row (kind "PanicException", as the Python cohort names it): the core
/// promises not to panic on any input, and if it ever does, one file must
/// not end the folder's run.
fn batch_file_guarded(path: &Path, options: &AnalysisOptions) -> Result<AnalysisResult, Failure> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| batch_file(path, options)))
        .unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(Failure {
                kind: "PanicException",
                message: format!("{}: internal error: {what}", path.display()),
            })
        })
}

/// One file of a batch analysed: a two-leg file as such, a one-leg file
/// as the leg its name says.
fn batch_file(path: &Path, options: &AnalysisOptions) -> Result<AnalysisResult, Failure> {
    let name = path.display().to_string();
    let one_leg = is_one_leg_file(path, options).map_err(|e| Failure::of(&e))?;
    let leg = if one_leg {
        match leg_from_name(path) {
            Some(leg) => Some(leg),
            None => {
                return Err(Failure::input(format!(
                    "{name}: a one-leg file whose name says neither left nor right"
                )))
            }
        }
    } else {
        None
    };
    let path = Some(path.to_path_buf());
    let sources = sources(&[(leg, &path)]).map_err(Failure::input)?;
    pipeline::analyze_sources(sources, options, &mut |_| {})
        .map(|analysis| analysis.result)
        .map_err(|e| Failure::of(&e))
}

/// The batch table's rows of one file: one per leg analysed and per leg
/// not analysed, or one with the file's error.
fn batch_rows(name: &str, outcome: &Result<AnalysisResult, Failure>) -> String {
    let csv_field = |text: &str| format!("\"{}\"", text.replace('"', "\"\""));
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.4}"));
    let mut report = String::new();
    match outcome {
        Ok(result) => {
            for (leg, r) in result.legs.iter() {
                let s = &r.summary;
                report += &format!(
                    "{},{leg},{},{},{},{},{},{},{},{},{},{},{},{},\n",
                    csv_field(name),
                    s.stride_count,
                    r.strides.len() - s.stride_count,
                    num(s.speed_mps),
                    num(s.speed_sd_mps),
                    num(s.stride_length_m),
                    num(s.cadence_steps_per_min),
                    num(s.incline_pct),
                    num(s.stance_pct),
                    num(s.swing_pct),
                    num(s.ssr),
                    num(r.walk.distance_m),
                    num(result.symmetry.slr),
                );
            }
            for failure in &result.failed_legs {
                report += &format!(
                    "{},{},,,,,,,,,,,,,{}\n",
                    csv_field(name),
                    failure.leg,
                    csv_field(&failure.message)
                );
            }
        }
        Err(failure) => {
            report += &format!(
                "{},,,,,,,,,,,,,,{}\n",
                csv_field(name),
                csv_field(&failure.message)
            )
        }
    }
    report
}

fn simulate(args: &SimulateArgs) -> Result<String, String> {
    let free_living_only = args.hours.is_some()
        || args.days.is_some()
        || args.start.is_some()
        || args.absolute_time
        || args.non_wear_nights
        || args.config.is_some();
    if args.free_living {
        return simulate_free_living(args);
    }
    if free_living_only {
        return Err(
            "--hours, --days, --start, --absolute-time, --non-wear-nights and --config \
             need --free-living"
                .into(),
        );
    }
    let mut config = SimulationConfig::example();
    if let Some(v) = args.speed {
        config.speed_mps = v;
    }
    if let Some(v) = args.incline {
        config.incline_pct = v;
    }
    if let Some(v) = args.strides {
        config.steady_strides = v;
    }
    if let Some(v) = args.rate {
        config.sample_rate_hz = v;
    }
    if let Some(v) = args.seed {
        config.seed = v;
    }
    if args.ideal {
        config.errors = simulator::SensorErrors::none();
    }
    let sim = simulator::simulate(&config).map_err(|e| e.to_string())?;
    let csv = io::write_canonical_csv(Some(&sim.left), Some(&sim.right));
    std::fs::write(&args.out, csv).map_err(|e| format!("{}: {e}", args.out.display()))?;
    if let Some(path) = &args.truth {
        let json = serde_json::to_string_pretty(&sim.truth).map_err(|e| e.to_string())?;
        std::fs::write(path, json + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(format!(
        "wrote {} ({} samples per leg at {} Hz, {} m/s, {} % grade)\n",
        args.out.display(),
        sim.left.len(),
        config.sample_rate_hz,
        config.speed_mps,
        config.incline_pct
    ))
}

/// `simulate --free-living`: plans the recording, streams its CSV chunk by
/// chunk (a minute at a time) and writes the truth once every sample is
/// out, with the dropped samples counted.
fn simulate_free_living(args: &SimulateArgs) -> Result<String, String> {
    if args.incline.is_some() || args.strides.is_some() {
        return Err("--incline and --strides describe one walk, not free living".into());
    }
    let mut config = match &args.config {
        Some(path) => serde_json::from_slice(&read_file(path)?)
            .map_err(|e| format!("{}: {e}", path.display()))?,
        None => FreeLivingConfig::hours(24.0),
    };
    match (args.hours, args.days) {
        (Some(hours), None) => config.duration_s = hours * 3600.0,
        (None, Some(days)) => config.duration_s = days * 86_400.0,
        _ if args.config.is_some() => {}
        _ => return Err("--free-living needs --hours or --days".into()),
    }
    if let Some(text) = &args.start {
        config.start_unix_s = Some(simulator::parse_clock_time(text).map_err(|e| e.to_string())?);
    }
    if let Some(v) = args.speed {
        config.speeds.usual_mps = v;
    }
    if let Some(v) = args.rate {
        config.sample_rate_hz = v;
    }
    if let Some(v) = args.seed {
        config.seed = v;
    }
    if args.ideal {
        config.errors = simulator::SensorErrors::none();
    }
    if args.non_wear_nights {
        config.activities.night = simulator::Night::SensorRemoved;
    }
    let time = match (args.absolute_time, config.start_unix_s) {
        (false, _) => io::TimeColumn::Relative,
        (true, Some(start_unix_s)) => io::TimeColumn::Unix { start_unix_s },
        (true, None) => return Err("--absolute-time needs --start".into()),
    };
    let sim = simulator::plan_free_living(&config).map_err(|e| e.to_string())?;
    let truth = sim.write_csv(&args.out, time).map_err(|e| e.to_string())?;
    if let Some(path) = &args.truth {
        let failed = |e: String| format!("{}: {e}", path.display());
        let file = std::fs::File::create(path).map_err(|e| failed(e.to_string()))?;
        let mut out = std::io::BufWriter::new(file);
        serde_json::to_writer_pretty(&mut out, &truth).map_err(|e| failed(e.to_string()))?;
        std::io::Write::write_all(&mut out, b"\n")
            .and_then(|_| std::io::Write::flush(&mut out))
            .map_err(|e| failed(e.to_string()))?;
    }
    let outcomes = &truth.left.real_world.all;
    Ok(format!(
        "wrote {} ({} sample instants per leg at {} Hz over {} h: {} walking bouts, \
         {} counted strides per leg, {:.0} min walking)\n",
        args.out.display(),
        sim.sample_count(),
        config.sample_rate_hz,
        config.duration_s / 3600.0,
        outcomes.bout_count,
        outcomes.stride_count,
        outcomes.walking_time_s / 60.0,
    ))
}

/// What `inspect` prints: a delimited text file's layout (with its exact
/// row count), or a device file's header.
fn inspect(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let name = path.display().to_string();
    let mut file = std::fs::File::open(path).map_err(|e| format!("{name}: {e}"))?;
    let mut reader = io::RecordingReader::new(&name, None, usize::MAX);
    let mut chunk = vec![0u8; 1 << 20];
    loop {
        let read = file.read(&mut chunk).map_err(|e| format!("{name}: {e}"))?;
        if read == 0 {
            break;
        }
        reader.push(&chunk[..read]).map_err(|e| e.to_string())?;
        reader.take();
        if reader.device_header().is_some() {
            break;
        }
    }
    if let Some(header) = reader.device_header() {
        let json = serde_json::json!({ "device": header });
        return Ok(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n");
    }
    reader.finish().map_err(|e| e.to_string())?;
    let layout = reader
        .layout()
        .ok_or_else(|| format!("{name}: no rows to inspect"))?;
    Ok(serde_json::to_string_pretty(layout).map_err(|e| e.to_string())? + "\n")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout as clap prints them; a usage error
        // is one line on stderr like every other error (conventions §3),
        // with clap's own status 2 so scripts can tell it from bad data.
        Err(e) if !e.use_stderr() => {
            print!("{}", e.render());
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprintln!("shankgait: no command given: use analyze, batch, simulate or inspect (see shankgait --help)");
            return ExitCode::from(2);
        }
        Err(e) => {
            let rendered = e.render().to_string();
            let first_line = rendered.lines().next().unwrap_or_default();
            eprintln!(
                "shankgait: {} (see shankgait --help)",
                first_line.trim_start_matches("error: ")
            );
            return ExitCode::from(2);
        }
    };
    let outcome = match &cli.command {
        Command::Analyze(args) => analyze(args),
        Command::Batch(args) => batch(args),
        Command::Simulate(args) => simulate(args).map(Output::from),
        Command::Inspect { file } => inspect(file).map(Output::from),
    };
    match outcome {
        Ok(output) => {
            print!("{}", output.report);
            for warning in output.warnings {
                eprintln!("shankgait: {warning}");
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("shankgait: {message}");
            ExitCode::FAILURE
        }
    }
}
