//! A grid of labelled twin runs written as MCAP logs plus `manifest.csv`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use motordiag_features::trim_float;
use motordiag_log::Layout;
use rayon::prelude::*;

use crate::condition::{Condition, LoadSpec, MotorSpec, Noise};
use crate::error::Result;
use crate::manifest::{Entry, Manifest, CONDITION_COLUMNS};
use crate::{ExperimentError, Progress};
use motordiag_diagnose::Phase;

/// The grid of a dataset. [`Default`] is the paper's grid at 0.5 % noise.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetConfig {
    /// Output folder (created if missing).
    pub output: PathBuf,
    /// Motor preset (paper-500w, abb-2k2) or a .toml/.json parameter file.
    pub motor: String,
    /// Supply frequencies (Hz), V/f.
    pub supply_hz: Vec<f64>,
    /// Fault fractions μ (0 = healthy).
    pub fault_fractions: Vec<f64>,
    /// Fault resistances r_f (Ω).
    pub fault_resistances_ohm: Vec<f64>,
    /// Faulted phases; empty: phase a, unnamed in the labels (`mu5`). Given, every fault
    /// runs on each of them and the labels carry the phase (`b:mu5`).
    pub fault_phases: Vec<Phase>,
    /// Loads: fan (the motor's default), fan:K or const:T.
    pub loads: Vec<String>,
    /// Sensor noise levels, % of the healthy peak current.
    pub noise_pct: Vec<f64>,
    /// Supply voltage unbalance levels |V-|/|V+| (%).
    pub unbalance_pct: Vec<f64>,
    /// Number of noise seeds per condition (seeds 0..N, offset by `seed_offset`).
    pub seeds: u64,
    /// First seed.
    pub seed_offset: u64,
    /// Duration of each run (s).
    pub duration_s: f64,
    /// Output sample rates (Hz), one grid axis like the supply frequencies.
    pub sample_rate_hz: Vec<f64>,
    /// Message layout of the logs.
    pub encoding: Layout,
    /// Record the twin's terminal phase voltages too, with this sensor noise in % of the
    /// phase voltage peak (see [`Condition::voltage_noise_pct`]); `None`: currents only.
    /// Voltages need [`Layout::Cdr`].
    pub voltage_noise_pct: Option<f64>,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        Self {
            output: PathBuf::from("dataset"),
            motor: "paper-500w".into(),
            supply_hz: vec![20.0, 30.0, 40.0, 50.0],
            fault_fractions: vec![0.0, 0.005, 0.05, 0.1],
            fault_resistances_ohm: vec![0.2, 1.0, 5.0],
            fault_phases: Vec::new(),
            loads: vec!["fan".into()],
            noise_pct: vec![0.5],
            unbalance_pct: vec![0.0],
            seeds: 3,
            seed_offset: 0,
            duration_s: 2.0,
            sample_rate_hz: vec![DEFAULT_SAMPLE_RATE_HZ],
            encoding: Layout::Block,
            voltage_noise_pct: None,
        }
    }
}

impl DatasetConfig {
    /// The layout of `--encoding` when not given: block (the most compact and fastest),
    /// cdr with voltages (the only layout that holds them).
    pub fn default_layout(voltages: bool) -> Layout {
        if voltages {
            Layout::Cdr
        } else {
            Layout::Block
        }
    }
}

/// The manifest column of a dataset with voltages: their sensor noise, % of the phase
/// voltage peak (absent from a current-only dataset's manifest).
pub const VOLTAGE_COLUMN: &str = "voltage_noise_pct";

/// The sample rate of a dataset when none is given (Hz); the file names of its logs leave
/// it out, logs at another rate carry theirs (`_fs1000`).
pub const DEFAULT_SAMPLE_RATE_HZ: f64 = 10_000.0;

/// Most seeds per condition a dataset takes.
pub const MAX_SEEDS: u64 = 10_000;

/// One planned run: its condition and file name.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The condition.
    pub condition: Condition,
    /// File name within the output folder.
    pub file: String,
    /// Condition columns for the manifest.
    pub columns: BTreeMap<String, String>,
}

/// The runs of the grid, in a stable order: the grid checked (`check_grid`), its points in
/// axis order (`grid_points`), each point run once per seed (`planned_run`).
pub fn plan(args: &DatasetConfig) -> Result<Vec<Planned>> {
    let (motor, loads) = check_grid(args)?;
    let mut runs = Vec::new();
    for (combo, point) in grid_points(args, &loads).into_iter().enumerate() {
        for s in 0..args.seeds {
            // Every run gets its own noise stream.
            let seed = args.seed_offset + combo as u64 * args.seeds + s;
            runs.push(planned_run(args, &motor, &point, seed)?);
        }
    }
    Ok(runs)
}

/// The checks of a grid before any run is planned: the motor, the seed count, the supply
/// frequencies, the axes that may not be empty, the sample rates, the loads, and a seed
/// offset that leaves every seed of the grid a `u64`. Returns the motor and the loads.
fn check_grid(args: &DatasetConfig) -> Result<(MotorSpec, Vec<LoadSpec>)> {
    let motor = MotorSpec::resolve(&args.motor)?;
    if args.seeds == 0 || args.seeds > MAX_SEEDS {
        return Err(ExperimentError::Seeds { seeds: args.seeds });
    }
    if let Some(f) = args
        .supply_hz
        .iter()
        .find(|f| !(f.is_finite() && **f > 0.0 && **f <= 1000.0))
    {
        return Err(ExperimentError::SupplyHz { hz: *f });
    }
    if args.supply_hz.is_empty() || args.fault_fractions.is_empty() {
        return Err(ExperimentError::EmptyGrid);
    }
    if args.sample_rate_hz.is_empty() {
        return Err(ExperimentError::NoSampleRate);
    }
    for &fs in &args.sample_rate_hz {
        motordiag_diagnose::check_analysis_rate("--sample-rate-hz", fs)?;
    }
    if args.loads.is_empty() {
        return Err(ExperimentError::NoLoads);
    }
    let loads: Vec<LoadSpec> = args
        .loads
        .iter()
        .map(|l| {
            if l.trim().is_empty() {
                return Err(ExperimentError::EmptyLoad { given: l.clone() });
            }
            l.parse()
        })
        .collect::<Result<_>>()?;
    let runs_per_seed = (args.sample_rate_hz.len() * args.supply_hz.len() * loads.len())
        .saturating_mul(args.noise_pct.len() * args.unbalance_pct.len())
        .saturating_mul(args.fault_fractions.len() * args.fault_resistances_ohm.len())
        .saturating_mul(args.fault_phases.len().max(1)) as u64;
    // The seeds run from seed_offset to seed_offset + runs · seeds - 1: all of them must be
    // u64 values (no wrap to seed 0).
    if runs_per_seed
        .checked_mul(args.seeds)
        .and_then(|n| args.seed_offset.checked_add(n.saturating_sub(1)))
        .is_none()
    {
        return Err(ExperimentError::SeedOffset {
            offset: args.seed_offset,
        });
    }
    Ok((motor, loads))
}

/// One point of the grid: a value on each axis.
struct GridPoint {
    sample_rate_hz: f64,
    supply_hz: f64,
    load: LoadSpec,
    noise_pct: f64,
    unbalance_pct: f64,
    fault_fraction: f64,
    fault_resistance_ohm: f64,
    fault_phase: Option<Phase>,
}

/// The points of the grid in axis order, the sample rate outermost: a grid of one rate
/// plans the runs and seeds it planned before the rate was an axis (and, at the default
/// rate, the same file names). A healthy point, or a grid without fault phases, has no
/// phase.
fn grid_points(args: &DatasetConfig, loads: &[LoadSpec]) -> Vec<GridPoint> {
    let mut points = Vec::new();
    let rate_supply = args
        .sample_rate_hz
        .iter()
        .flat_map(|&fs| args.supply_hz.iter().map(move |&f| (fs, f)));
    for (fs, f) in rate_supply {
        for load in loads {
            for &noise in &args.noise_pct {
                for &unb in &args.unbalance_pct {
                    for &mu in &args.fault_fractions {
                        let phases: Vec<Option<Phase>> =
                            if args.fault_phases.is_empty() || mu == 0.0 {
                                vec![None]
                            } else {
                                args.fault_phases.iter().copied().map(Some).collect()
                            };
                        for &rf in &args.fault_resistances_ohm {
                            points.extend(phases.iter().map(|&phase| GridPoint {
                                sample_rate_hz: fs,
                                supply_hz: f,
                                load: *load,
                                noise_pct: noise,
                                unbalance_pct: unb,
                                fault_fraction: mu,
                                fault_resistance_ohm: rf,
                                fault_phase: phase,
                            }));
                        }
                    }
                }
            }
        }
    }
    points
}

/// The run of one grid point at one seed: its condition (checked against the layout and
/// the voltage noise), its file name and its manifest columns.
fn planned_run(
    args: &DatasetConfig,
    motor: &MotorSpec,
    p: &GridPoint,
    seed: u64,
) -> Result<Planned> {
    let condition = Condition {
        supply_hz: p.supply_hz,
        load: p.load,
        fault_fraction: p.fault_fraction,
        fault_resistance_ohm: p.fault_resistance_ohm,
        fault_phase: p.fault_phase,
        // A dataset's label holds for the whole log, so its faults run from the start
        // (`simulate --fault-onset-s` makes logs that turn faulty).
        fault_onset_s: None,
        noise: Noise::PercentOfPeak(p.noise_pct),
        unbalance_pct: p.unbalance_pct,
        unbalance_angle_deg: unbalance_angle_deg(seed, p.unbalance_pct),
        voltage_noise_pct: args.voltage_noise_pct,
        duration_s: args.duration_s,
        sample_rate_hz: p.sample_rate_hz,
        seed,
        ..Condition::new(motor.clone())
    };
    condition.check_layout(args.encoding)?;
    condition.voltage_noise_std_v()?;
    let file = run_file_name(args, p, &condition.label(), seed);
    let columns = manifest_columns(args, p, seed);
    Ok(Planned {
        condition,
        file,
        columns,
    })
}

/// The file name of a run: label, supply, fault resistance, load, noise, unbalance and
/// seed, the rate when not the default, the voltage noise when recorded.
fn run_file_name(args: &DatasetConfig, p: &GridPoint, label: &str, seed: u64) -> String {
    let healthy = p.fault_fraction == 0.0;
    format!(
        "{}_f{}_rf{}_{}_n{}_u{}_s{seed}{}{}.mcap",
        label.replace(':', "-"),
        trim_float(p.supply_hz),
        if healthy {
            "-".into()
        } else {
            trim_float(p.fault_resistance_ohm)
        },
        p.load.to_string().replace(':', "-"),
        trim_float(p.noise_pct),
        trim_float(p.unbalance_pct),
        if p.sample_rate_hz == DEFAULT_SAMPLE_RATE_HZ {
            String::new()
        } else {
            format!("_fs{}", trim_float(p.sample_rate_hz))
        },
        // Logs with voltages never pass for current-only ones (or for another voltage
        // noise) on a resumed run.
        args.voltage_noise_pct
            .map(|v| format!("_v{}", trim_float(v)))
            .unwrap_or_default(),
    )
}

/// The manifest's condition columns of a run ([`CONDITION_COLUMNS`], and
/// [`VOLTAGE_COLUMN`] when the grid records voltages).
fn manifest_columns(args: &DatasetConfig, p: &GridPoint, seed: u64) -> BTreeMap<String, String> {
    let healthy = p.fault_fraction == 0.0;
    let mut columns = BTreeMap::from([
        ("supply_hz".into(), trim_float(p.supply_hz)),
        ("sample_rate_hz".into(), trim_float(p.sample_rate_hz)),
        ("load".into(), p.load.to_string()),
        ("fault_fraction".into(), trim_float(p.fault_fraction)),
        (
            "fault_resistance_ohm".into(),
            if healthy {
                String::new()
            } else {
                trim_float(p.fault_resistance_ohm)
            },
        ),
        ("noise_pct".into(), trim_float(p.noise_pct)),
        ("unbalance_pct".into(), trim_float(p.unbalance_pct)),
        (
            "unbalance_angle_deg".into(),
            trim_float(unbalance_angle_deg(seed, p.unbalance_pct)),
        ),
        ("seed".into(), seed.to_string()),
    ]);
    if let Some(pct) = args.voltage_noise_pct {
        columns.insert(VOLTAGE_COLUMN.into(), trim_float(pct));
    }
    columns
}

/// The angle of a run's supply unbalance: spread over the circle by the golden ratio of its
/// seed, so that no classifier can learn a fixed unbalance direction (a real supply's
/// negative sequence can point anywhere). 0 for a balanced supply.
pub fn unbalance_angle_deg(seed: u64, unbalance_pct: f64) -> f64 {
    if unbalance_pct == 0.0 {
        return 0.0;
    }
    let golden = 0.618_033_988_749_894_9_f64;
    ((seed as f64 * golden).fract() * 360.0 * 1e6).round() / 1e6
}

/// Simulates one condition and writes its log atomically to `path`, piece by piece as the
/// twin makes them (see [`simulate_to_files`](crate::simulate_to_files): the bytes of
/// [`Condition::write_mcap`] for the whole run).
pub fn write_run(condition: &Condition, path: &Path, layout: Layout) -> Result<()> {
    let target = crate::McapTarget {
        path,
        layout,
        compression: motordiag_log::Compression::Zstd,
    };
    crate::simulate_to_files(condition, Some(target), None).map(|_| ())
}

/// What a dataset run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Summary {
    /// Logs simulated now (new ones and redone ones).
    pub written: usize,
    /// Logs found complete from an earlier run, of the requested condition, and kept.
    pub kept: usize,
    /// Of [`Summary::written`], the logs that were there but unreadable or of another
    /// condition (another duration, rate, motor, ...), simulated again.
    pub redone: usize,
}

/// Whether the log at `path` is a whole, readable log of `condition`: the reader accepts
/// it, it holds the condition's number of samples at its rate, and its `condition` and
/// `motor` Metadata records are those `condition` writes. `Err` says why not.
pub fn check_kept_log(condition: &Condition, path: &Path) -> Result<()> {
    let want = condition.metadata()?;
    let cfg = motordiag_log::ReadConfig::default().check()?;
    let read = motordiag_log::read_currents_file(path, &cfg)?;
    for name in [crate::CONDITION_RECORD, crate::MOTOR_RECORD] {
        let expected = want.iter().find(|r| r.name == name);
        if read.log.metadata_record(name) != expected {
            return Err(ExperimentError::KeptRecord { record: name });
        }
    }
    let samples = (condition.duration_s * condition.sample_rate_hz).round();
    if read.log.sample_rate_hz != condition.sample_rate_hz || read.log.len() as f64 != samples {
        return Err(ExperimentError::KeptLength {
            samples: read.log.len(),
            rate_hz: read.log.sample_rate_hz,
            want_samples: samples,
            want_rate_hz: condition.sample_rate_hz,
        });
    }
    Ok(())
}

/// How one planned log came about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    New,
    Kept,
    Redone,
}

/// Writes the dataset; returns the manifest path and what was done. `progress` hears of
/// each run as it completes.
///
/// A log already in the folder under its planned name is kept only when
/// [`check_kept_log`] accepts it, and simulated again otherwise. A folder this call created
/// is removed again when the call fails and leaves it empty.
pub fn generate(args: &DatasetConfig, progress: &dyn Progress) -> Result<(PathBuf, Summary)> {
    let runs = plan(args)?;
    // The folders this call creates, innermost first.
    let created: Vec<&Path> = args
        .output
        .ancestors()
        .take_while(|p| !p.as_os_str().is_empty() && !p.exists())
        .collect();
    std::fs::create_dir_all(&args.output).map_err(|source| ExperimentError::CreateFolder {
        path: args.output.clone(),
        source,
    })?;
    let result = write_all(args, &runs, progress);
    if result.is_err() {
        // Only empty folders go: remove_dir refuses one that holds anything.
        for dir in created {
            if std::fs::remove_dir(dir).is_err() {
                break;
            }
        }
    }
    result
}

fn write_all(
    args: &DatasetConfig,
    runs: &[Planned],
    progress: &dyn Progress,
) -> Result<(PathBuf, Summary)> {
    progress.start("simulate", runs.len() as u64);
    let outcomes: Vec<Outcome> = runs
        .par_iter()
        .map(|r| -> Result<Outcome> {
            let path = args.output.join(&r.file);
            let outcome = if !path.exists() {
                Outcome::New
            } else if check_kept_log(&r.condition, &path).is_ok() {
                Outcome::Kept
            } else {
                Outcome::Redone
            };
            if outcome != Outcome::Kept {
                write_run(&r.condition, &path, args.encoding)?;
            }
            progress.inc();
            Ok(outcome)
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let manifest = Manifest {
        base: args.output.clone(),
        columns: CONDITION_COLUMNS
            .iter()
            .chain(args.voltage_noise_pct.map(|_| &VOLTAGE_COLUMN))
            .map(|c| c.to_string())
            .collect(),
        entries: runs
            .iter()
            .map(|r| Entry {
                path: r.file.clone(),
                label: r.condition.label(),
                group: r.file.trim_end_matches(".mcap").to_string(),
                extra: r.columns.clone(),
            })
            .collect(),
    };
    let manifest_path = args.output.join("manifest.csv");
    motordiag_output::write_atomic(&manifest_path, manifest.to_csv()?.as_bytes())?;
    let count = |o: Outcome| outcomes.iter().filter(|&&x| x == o).count();
    let redone = count(Outcome::Redone);
    Ok((
        manifest_path,
        Summary {
            written: count(Outcome::New) + redone,
            kept: count(Outcome::Kept),
            redone,
        },
    ))
}
