//! One operating condition of the twin: what `simulate`, `dataset` and `report` run, and what
//! travels with a log as MCAP Metadata so that labels stay with the data.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::error::Result;
use crate::ExperimentError;
use motordiag_diagnose::{ClassLabel, Phase};
use motordiag_log::{Layout, MetadataRecord};
use motordiag_twin::{
    Fault, Harmonic, Load, MotorParams, SensorModel, SimConfig, SimOutput, Supply,
};

/// Voltage sensor noise (% of the phase voltage peak) of `--with-voltages` when
/// `--voltage-noise-pct` is not given: that of the current sensors' usual 0.5 %.
pub const DEFAULT_VOLTAGE_NOISE_PCT: f64 = 0.5;

/// The voltage noise of `--with-voltages [--voltage-noise-pct P]` (a
/// [`Condition::voltage_noise_pct`]): `None` without voltages, else `P` or
/// [`DEFAULT_VOLTAGE_NOISE_PCT`].
pub fn voltage_noise_pct(with_voltages: bool, pct: Option<f64>) -> Option<f64> {
    with_voltages.then(|| pct.unwrap_or(DEFAULT_VOLTAGE_NOISE_PCT))
}

/// Name of the Metadata record holding the simulated condition.
pub const CONDITION_RECORD: &str = "condition";
/// Name of the Metadata record holding the motor parameters.
pub const MOTOR_RECORD: &str = "motor";
/// Name of the Metadata record naming the software that wrote the file.
pub const SOFTWARE_RECORD: &str = "software";

/// A motor: a preset name or a parameter file, or a calibrated motor as installed.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorSpec {
    /// What the user wrote (`paper-500w`, `abb-2k2`, or a path).
    pub name: String,
    /// The parameters.
    pub params: MotorParams,
    /// A calibrated motor's sensors and supply (a profile from `motordiag calibrate`);
    /// `None`: ideal sensors and a sinusoidal supply.
    pub installation: Option<Installation>,
}

/// What a calibrated motor's recordings show beyond its circuit, as the twin reproduces it:
/// its current sensors and the harmonics of its supply (`docs/design.md` §10).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Installation {
    /// Gains of the current sensors of phases a, b, c, the current scale included: the
    /// twin's currents come out in the recordings' units.
    pub sensor_gain: [f64; 3],
    /// Offsets of the current sensors (recording units).
    pub sensor_offset: [f64; 3],
    /// Supply voltage harmonics.
    pub harmonics: Vec<Harmonic>,
    /// What is added to the twin's currents beyond the twin (the motor's recorded
    /// interference, replayed), in words for the log's metadata; `None`: nothing.
    pub added: Option<String>,
}

impl Installation {
    /// The mean sensor gain: recording units per ampere.
    pub fn scale(&self) -> f64 {
        self.sensor_gain.iter().sum::<f64>() / 3.0
    }
}

impl MotorSpec {
    /// The preset names.
    pub const PRESETS: [&'static str; 2] = ["paper-500w", "abb-2k2"];

    /// Resolves a preset name or reads a `.toml` / `.json` parameter file.
    pub fn resolve(spec: &str) -> Result<Self> {
        let params = match spec {
            "paper-500w" | "paper" | "default" => MotorParams::paper_500w(),
            "abb-2k2" | "abb" => MotorParams::abb_2k2(),
            path => {
                let p = Path::new(path);
                // A parameter file is a few kB: refuse a device, a FIFO or a huge file.
                match std::fs::metadata(p) {
                    Ok(m) if !m.is_file() || m.len() > 1 << 20 => {
                        return Err(ExperimentError::NotMotorFile { path: path.into() })
                    }
                    _ => {}
                }
                let text =
                    std::fs::read_to_string(p).map_err(|source| ExperimentError::ReadMotor {
                        path: path.into(),
                        source,
                    })?;
                let parsed = match p.extension().and_then(|e| e.to_str()) {
                    Some("json") => MotorParams::from_json_str(&text),
                    _ => MotorParams::from_toml_str(&text),
                };
                parsed.map_err(|source| ExperimentError::ParseMotor {
                    path: path.into(),
                    source,
                })?
            }
        };
        Ok(Self {
            name: spec.to_string(),
            params,
            installation: None,
        })
    }

    /// The default load of this motor: the paper's fan for the 500 W twin, a fan through the
    /// rated point for the ABB motor, and the paper's fan scaled by rated power otherwise.
    pub fn default_load(&self) -> Load {
        if self.params == MotorParams::abb_2k2() {
            Load::abb_2k2_rated_fan()
        } else {
            Load::default()
        }
    }
}

/// A load as written on the command line: `fan` (the motor's default fan), `fan:K`
/// (T_L = K·ω_m, N·m·s/rad) or `const:T` (T_L = T N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadSpec {
    /// The motor's default fan load.
    DefaultFan,
    /// A given load.
    Given(Load),
}

impl FromStr for LoadSpec {
    type Err = ExperimentError;
    fn from_str(s: &str) -> Result<Self> {
        let s = s.trim();
        if s == "fan" || s == "preset" || s.is_empty() {
            return Ok(Self::DefaultFan);
        }
        let given = || s.to_string();
        let (kind, value) = s
            .split_once(':')
            .ok_or_else(|| ExperimentError::LoadSyntax { given: given() })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|source| ExperimentError::LoadNumber {
                given: given(),
                value: value.to_string(),
                source,
            })?;
        if !(v.is_finite() && v >= 0.0) {
            return Err(ExperimentError::LoadValue { given: given() });
        }
        match kind.trim() {
            "fan" => Ok(Self::Given(Load::Fan {
                coefficient_nm_s_per_rad: v,
            })),
            "const" | "constant" => Ok(Self::Given(Load::Constant { torque_nm: v })),
            other => Err(ExperimentError::LoadKind {
                given: given(),
                kind: other.to_string(),
            }),
        }
    }
}

impl fmt::Display for LoadSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DefaultFan => f.write_str("fan"),
            Self::Given(Load::Fan {
                coefficient_nm_s_per_rad,
            }) => write!(f, "fan:{coefficient_nm_s_per_rad}"),
            Self::Given(Load::Constant { torque_nm }) => write!(f, "const:{torque_nm}"),
        }
    }
}

impl LoadSpec {
    /// The load for `motor`.
    pub fn resolve(&self, motor: &MotorSpec) -> Load {
        match self {
            Self::DefaultFan => motor.default_load(),
            Self::Given(load) => *load,
        }
    }
}

/// Sensor noise: absolute (A) or relative to the healthy motor's peak phase current (%).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// Standard deviation in amperes.
    Amperes(f64),
    /// Standard deviation as a percentage of the healthy peak current at the same supply and
    /// load (equivalent circuit).
    PercentOfPeak(f64),
}

/// One twin run.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// The motor.
    pub motor: MotorSpec,
    /// Supply frequency (Hz), V/f.
    pub supply_hz: f64,
    /// The load.
    pub load: LoadSpec,
    /// Fault fraction μ in [0, 1].
    pub fault_fraction: f64,
    /// Fault resistance r_f (Ω).
    pub fault_resistance_ohm: f64,
    /// The faulted phase; `None`: phase a, unnamed in the label (`mu5`, not `a:mu5`).
    pub fault_phase: Option<Phase>,
    /// When the fault switches in (s from the first sample); `None`: from the start.
    pub fault_onset_s: Option<f64>,
    /// Sensor noise.
    pub noise: Noise,
    /// Supply voltage unbalance |V₋|/|V₊| (%).
    pub unbalance_pct: f64,
    /// Angle of the negative-sequence voltage relative to the positive sequence (degrees).
    pub unbalance_angle_deg: f64,
    /// ADC step of the current sensor (A); 0 = no quantisation.
    pub adc_lsb_a: f64,
    /// Record the terminal phase voltages too, with this noise standard deviation in % of the
    /// phase voltage peak at this supply frequency (V/f); `None`: currents only.
    pub voltage_noise_pct: Option<f64>,
    /// Recorded duration (s).
    pub duration_s: f64,
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Condition {
    /// A healthy run of `motor`, with the defaults of `motordiag simulate`: 1 s at 10 kHz on a
    /// 50 Hz balanced V/f supply, the motor's default load, noise-free currents only (no
    /// voltages, no ADC step), seed 0; a fault set later has r_f = 0.2 Ω on phase a (unnamed)
    /// from the start. Change what a run needs with struct update syntax:
    ///
    /// ```
    /// use motordiag_experiment::{Condition, MotorSpec, Noise};
    ///
    /// let c = Condition {
    ///     fault_fraction: 0.05,
    ///     noise: Noise::PercentOfPeak(0.5),
    ///     ..Condition::new(MotorSpec::resolve("paper-500w")?)
    /// };
    /// assert_eq!((c.label(), c.supply_hz), ("mu5".to_string(), 50.0));
    /// # Ok::<(), motordiag_experiment::ExperimentError>(())
    /// ```
    pub fn new(motor: MotorSpec) -> Self {
        Self {
            motor,
            supply_hz: 50.0,
            load: LoadSpec::DefaultFan,
            fault_fraction: 0.0,
            fault_resistance_ohm: 0.2,
            fault_phase: None,
            fault_onset_s: None,
            noise: Noise::Amperes(0.0),
            unbalance_pct: 0.0,
            unbalance_angle_deg: 0.0,
            adc_lsb_a: 0.0,
            voltage_noise_pct: None,
            duration_s: 1.0,
            sample_rate_hz: 10_000.0,
            seed: 0,
        }
    }

    /// The healthy motor's peak phase current at this supply and load (A), from the
    /// equivalent circuit.
    pub fn healthy_peak_current_a(&self) -> Result<f64> {
        let motor = self
            .motor
            .params
            .check()
            .map_err(ExperimentError::MotorCheck)?;
        let p = &self.motor.params;
        let v = p.rated_voltage_peak_v * self.supply_hz / p.rated_frequency_hz;
        let op = motordiag_twin::operating_point(
            &motor,
            v,
            self.supply_hz,
            &self.load.resolve(&self.motor),
        )
        .map_err(|source| ExperimentError::OperatingPoint {
            supply_hz: self.supply_hz,
            source,
        })?;
        Ok(op.stator_current.norm())
    }

    /// The noise standard deviation in amperes (in the recordings' units for a calibrated
    /// motor: a percentage is of the peak its sensors record, the circuit's times their mean
    /// gain).
    pub fn noise_std_a(&self) -> Result<f64> {
        let scale = self
            .motor
            .installation
            .as_ref()
            .map_or(1.0, Installation::scale);
        match self.noise {
            Noise::PercentOfPeak(pct) if !(0.0..=100.0).contains(&pct) => {
                Err(ExperimentError::NoisePct { pct })
            }
            Noise::PercentOfPeak(pct) => Ok(pct / 100.0 * scale * self.healthy_peak_current_a()?),
            Noise::Amperes(a) if !(a.is_finite() && a >= 0.0) => {
                Err(ExperimentError::NoiseStd { std_a: a })
            }
            Noise::Amperes(a) => Ok(a),
        }
    }

    /// The phase voltage peak of the V/f supply at this frequency (V).
    pub fn voltage_peak_v(&self) -> f64 {
        let p = &self.motor.params;
        p.rated_voltage_peak_v * self.supply_hz / p.rated_frequency_hz
    }

    /// The voltage noise standard deviation in volts (0 without voltages).
    pub fn voltage_noise_std_v(&self) -> Result<f64> {
        match self.voltage_noise_pct {
            None => Ok(0.0),
            Some(pct) if !(0.0..=100.0).contains(&pct) => {
                Err(ExperimentError::VoltageNoisePct { pct })
            }
            Some(pct) => Ok(pct / 100.0 * self.voltage_peak_v()),
        }
    }

    /// Refuses to write a run that records voltages in a layout that holds currents only
    /// (only [`Layout::Cdr`] carries them), before anything is simulated.
    pub fn check_layout(&self, layout: Layout) -> Result<()> {
        if self.voltage_noise_pct.is_some() && layout != Layout::Cdr {
            return Err(ExperimentError::VoltagesNeedCdr { layout });
        }
        Ok(())
    }

    /// The twin's configuration for this run (a calibrated motor's sensors and supply
    /// harmonics included).
    pub fn sim_config(&self) -> Result<SimConfig> {
        motordiag_diagnose::check_analysis_rate("--sample-rate-hz", self.sample_rate_hz)?;
        let mut cfg = self.plain_sim_config()?;
        if let Some(inst) = &self.motor.installation {
            cfg.sensor.gain = inst.sensor_gain;
            cfg.sensor.offset_a = inst.sensor_offset;
            cfg.supply.harmonics = inst.harmonics.clone();
        }
        Ok(cfg)
    }

    fn plain_sim_config(&self) -> Result<SimConfig> {
        Ok(SimConfig {
            motor: self.motor.params.clone(),
            supply: Supply {
                frequency_hz: self.supply_hz,
                negative_sequence_fraction: self.unbalance_pct / 100.0,
                negative_sequence_angle_rad: self.unbalance_angle_deg.to_radians(),
                ..Supply::default()
            },
            load: self.load.resolve(&self.motor),
            fault: Fault {
                fraction: self.fault_fraction,
                resistance_ohm: self.fault_resistance_ohm,
                phase: self.fault_phase.unwrap_or_default(),
                onset_s: self.fault_onset_s,
            },
            sensor: SensorModel {
                noise_std_a: self.noise_std_a()?,
                adc_lsb_a: self.adc_lsb_a,
                seed: self.seed,
                voltage_noise_std_v: self.voltage_noise_std_v()?,
                ..SensorModel::default()
            },
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz,
            record_voltages: self.voltage_noise_pct.is_some(),
            ..SimConfig::default()
        })
    }

    /// The class label of this condition: `healthy`, or `mu<percent>` (e.g. `mu5`).
    pub fn label(&self) -> String {
        ClassLabel::from_fraction(self.fault_fraction, self.fault_phase).to_string()
    }

    /// The Metadata records that describe this run (condition, motor, software).
    pub fn metadata(&self) -> Result<Vec<MetadataRecord>> {
        let noise_std_a = self.noise_std_a()?;
        let mut condition = BTreeMap::new();
        let mut put = |k: &str, v: String| {
            condition.insert(k.to_string(), v);
        };
        put("label", self.label());
        put("motor", self.motor.name.clone());
        put("supply_hz", self.supply_hz.to_string());
        put("load", self.load.to_string());
        put("fault_fraction", self.fault_fraction.to_string());
        put(
            "fault_resistance_ohm",
            self.fault_resistance_ohm.to_string(),
        );
        if let Some(ph) = self.fault_phase {
            put("fault_phase", ph.to_string());
        }
        if let Some(t) = self.fault_onset_s {
            put("fault_onset_s", t.to_string());
        }
        put("noise_std_a", noise_std_a.to_string());
        if let Noise::PercentOfPeak(pct) = self.noise {
            put("noise_pct", pct.to_string());
        }
        put("unbalance_pct", self.unbalance_pct.to_string());
        put("unbalance_angle_deg", self.unbalance_angle_deg.to_string());
        put("adc_lsb_a", self.adc_lsb_a.to_string());
        if let Some(pct) = self.voltage_noise_pct {
            put("voltage_noise_pct", pct.to_string());
            put(
                "voltage_noise_std_v",
                self.voltage_noise_std_v()?.to_string(),
            );
        }
        put("duration_s", self.duration_s.to_string());
        put("sample_rate_hz", self.sample_rate_hz.to_string());
        put("seed", self.seed.to_string());
        if let Some(inst) = &self.motor.installation {
            put("sensor_gain", serde_json::to_string(&inst.sensor_gain)?);
            put("sensor_offset", serde_json::to_string(&inst.sensor_offset)?);
            put("supply_harmonics", serde_json::to_string(&inst.harmonics)?);
            if let Some(added) = &inst.added {
                put("added", added.clone());
            }
        }
        let motor_json = serde_json::to_value(&self.motor.params)?;
        let motor = motor_json
            .as_object()
            .map(|m| {
                m.iter()
                    .map(|(k, v)| (k.clone(), v.to_string()))
                    .collect::<BTreeMap<_, _>>()
            })
            .unwrap_or_default();
        Ok(vec![
            MetadataRecord {
                name: CONDITION_RECORD.into(),
                entries: condition,
            },
            MetadataRecord {
                name: MOTOR_RECORD.into(),
                entries: motor,
            },
            software_record(),
        ])
    }
}

/// The `software` Metadata record: `motordiag` and the version of this workspace.
pub fn software_record() -> MetadataRecord {
    MetadataRecord {
        name: SOFTWARE_RECORD.into(),
        entries: BTreeMap::from([
            ("name".to_string(), "motordiag".to_string()),
            ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]),
    }
}

/// Renders the samples as CSV (header plus one row per sample; `{}` of an f64 is the
/// shortest text that parses back to the same bits): `t_s,ia,ib,ic,speed_rad_s,torque_nm,
/// fault_current_a`, and `va,vb,vc` (V) after them when the run recorded the terminal
/// voltages ([`SimConfig::record_voltages`]).
pub fn write_sim_csv(out: &SimOutput, w: &mut impl std::io::Write) -> std::io::Result<()> {
    write_sim_csv_header(!out.va.is_empty(), w)?;
    write_sim_csv_rows(out, |k| out.time_s(k), w)
}

/// The header line of [`write_sim_csv`].
pub(crate) fn write_sim_csv_header(
    voltages: bool,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let extra = if voltages { ",va,vb,vc" } else { "" };
    writeln!(
        w,
        "t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a{extra}"
    )
}

/// The rows of [`write_sim_csv`], sample `k` of `out` at time `time_s(k)`.
pub(crate) fn write_sim_csv_rows(
    out: &SimOutput,
    time_s: impl Fn(usize) -> f64,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let voltages = !out.va.is_empty();
    for k in 0..out.len() {
        write!(
            w,
            "{},{},{},{},{},{},{}",
            time_s(k),
            out.ia[k],
            out.ib[k],
            out.ic[k],
            out.speed_rad_s[k],
            out.torque_nm[k],
            out.fault_current_a[k]
        )?;
        if voltages {
            write!(w, ",{},{},{}", out.va[k], out.vb[k], out.vc[k])?;
        }
        writeln!(w)?;
    }
    Ok(())
}
