//! The CLI's glue: progress bars, argument types and the model a command runs with.

use std::path::Path;
use std::sync::{Arc, LazyLock};

use anyhow::Result;
use clap::builder::PossibleValue;
use indicatif::{ProgressBar, ProgressStyle};
use motordiag_classify::ClassifierKind;
use motordiag_diagnose::DiagnosisModel;
use motordiag_experiment::{feature_set_name, Progress, Split, FEATURE_SETS};
use motordiag_features::FeatureSet;

/// Parses `--supply-range-hz LO:HI` (Hz): both finite, 0 < LO < HI.
pub fn parse_supply_range(text: &str) -> std::result::Result<(f64, f64), String> {
    let (lo, hi) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?} is not LO:HI in Hz (e.g. 5:120)"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s:?} in {text:?} is not a finite number of Hz"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo > 0.0 && lo < hi) {
        return Err(format!("{text:?}: the range needs 0 < LO < HI"));
    }
    Ok((lo, hi))
}

/// Parses `a,b,c` into field names.
pub fn parse_fields(s: &str) -> anyhow::Result<motordiag_log::FieldNames> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [a, b, c] => Ok(motordiag_log::FieldNames {
            ia: (*a).to_owned(),
            ib: (*b).to_owned(),
            ic: (*c).to_owned(),
        }),
        _ => anyhow::bail!("expected three comma-separated names (phases a,b,c), got `{s}`"),
    }
}

/// A model file given, or the built-in model; searching the supply over `search` if given.
pub fn load_model(path: Option<&Path>, search: Option<(f64, f64)>) -> Result<Arc<DiagnosisModel>> {
    let model = match path {
        Some(p) => Arc::new(DiagnosisModel::from_path(p)?),
        None => DiagnosisModel::builtin(),
    };
    Ok(match search {
        Some(range) => Arc::new(Arc::unwrap_or_clone(model).with_supply_search(range)?),
        None => model,
    })
}

/// Largest motor profile read (a profile with three logs' recorded interference is a few MB).
const MAX_PROFILE_BYTES: u64 = 64 << 20;

/// Reads and checks a motor profile from `motordiag calibrate` (`--motor PROFILE` of
/// `train`, `simulate` and `report`); every error is one line naming the file.
pub fn read_profile(path: &Path) -> Result<motordiag_calibrate::MotorProfile> {
    use anyhow::Context as _;
    let what = || format!("reading the motor profile {}", path.display());
    let meta = std::fs::metadata(path).with_context(what)?;
    if !meta.is_file() {
        anyhow::bail!(
            "{}: not a file; give the TOML file that `motordiag calibrate -o` wrote",
            what()
        );
    }
    if meta.len() > MAX_PROFILE_BYTES {
        anyhow::bail!(
            "{}: {} bytes, more than a motor profile holds ({MAX_PROFILE_BYTES})",
            what(),
            meta.len()
        );
    }
    let text = std::fs::read_to_string(path).with_context(what)?;
    motordiag_calibrate::MotorProfile::from_toml_str(&text).map_err(|e| match e {
        // The TOML parser's message spans lines (a source excerpt with a caret): its first
        // line and its message, on one.
        motordiag_calibrate::CalibrateError::Parse(toml) => {
            let at = toml
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!(" (line {line})")
                })
                .unwrap_or_default();
            anyhow::anyhow!(
                "{}: not a motor profile (the TOML that `motordiag calibrate` writes): {}{at}",
                what(),
                toml.message().trim().replace('\n', " ")
            )
        }
        other => anyhow::Error::new(other).context(what()),
    })
}

/// A progress bar on standard error; hidden when `quiet` or when stderr is not a terminal.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar, shown unless `quiet`.
    pub fn new(quiet: bool) -> Self {
        if quiet {
            return Self(ProgressBar::hidden());
        }
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} ({eta})")
                .expect("a valid progress template")
                .progress_chars("=> "),
        );
        Self(bar)
    }
}

impl Progress for Bar {
    fn start(&self, what: &str, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_message(what.to_string());
    }
    fn inc(&self) {
        self.0.inc(1);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// A `--features` value: a feature set by the library's name (`ami`, `ami+ripple`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureArg(pub FeatureSet);

impl clap::ValueEnum for FeatureArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: LazyLock<Vec<FeatureArg>> =
            LazyLock::new(|| FEATURE_SETS.iter().map(|&(s, _)| FeatureArg(s)).collect());
        &ALL
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        let value = PossibleValue::new(feature_set_name(self.0));
        Some(match self.0 {
            FeatureSet::AmiRipple => value.alias("ami-ripple"),
            _ => value,
        })
    }
}

/// A `--classifier(s)` value: every [`ClassifierKind::ALL`] by its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClassifierArg(pub ClassifierKind);

impl clap::ValueEnum for ClassifierArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: LazyLock<Vec<ClassifierArg>> =
            LazyLock::new(|| ClassifierKind::ALL.map(ClassifierArg).to_vec());
        &ALL
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
}

/// A `--splits` value: a [`Split`] by its name (`test` is chosen by `--test`, not named).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitArg(pub Split);

impl clap::ValueEnum for SplitArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: LazyLock<Vec<SplitArg>> = LazyLock::new(|| {
            Split::ALL
                .into_iter()
                .filter(|&s| s != Split::Test)
                .map(SplitArg)
                .collect()
        });
        &ALL
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
}
