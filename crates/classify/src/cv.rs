//! Splits that keep groups together: grouped k-fold, leave-one-group-out, and held-out values
//! of an arbitrary per-sample key.

use std::collections::BTreeMap;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// One train/test split: sample indices into the dataset, each side sorted ascending.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fold {
    /// A human-readable name of what is held out (for example `"group-fold 2"` or `"30"`).
    pub name: String,
    /// Indices of the training samples.
    pub train: Vec<usize>,
    /// Indices of the test samples.
    pub test: Vec<usize>,
}

/// Distinct keys in sorted order with the sample indices of each.
fn by_key(keys: &[String]) -> BTreeMap<&str, Vec<usize>> {
    let mut map: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, k) in keys.iter().enumerate() {
        map.entry(k.as_str()).or_default().push(i);
    }
    map
}

fn complement(n: usize, test: &[usize]) -> Vec<usize> {
    let mut in_test = vec![false; n];
    for &i in test {
        in_test[i] = true;
    }
    (0..n).filter(|&i| !in_test[i]).collect()
}

fn check_sides(folds: &[Fold]) -> Result<()> {
    for (fold, f) in folds.iter().enumerate() {
        if f.train.is_empty() {
            return Err(ClassifyError::EmptySplitSide {
                fold,
                side: "train",
            });
        }
        if f.test.is_empty() {
            return Err(ClassifyError::EmptySplitSide { fold, side: "test" });
        }
    }
    Ok(())
}

/// Grouped, class-stratified k-fold: every group lands in exactly one test fold.
///
/// Groups are shuffled under `seed`, ordered by their majority class, and each is dealt to
/// the fold that so far holds the fewest samples of that class (ties: fewest samples, then
/// lowest fold index). With one class per group (one log, one condition) every fold thus
/// sees every class. `labels` and `groups` have one entry per sample.
pub fn group_k_fold(labels: &[usize], groups: &[String], k: usize, seed: u64) -> Result<Vec<Fold>> {
    if labels.len() != groups.len() {
        return Err(ClassifyError::LengthMismatch {
            what: "groups",
            expected: labels.len(),
            found: groups.len(),
        });
    }
    if k < 2 {
        return Err(ClassifyError::InvalidParameter {
            name: "cv.folds",
            value: k.to_string(),
            reason: "cross-validation needs at least 2 folds",
        });
    }
    let map = by_key(groups);
    if map.len() < k {
        return Err(ClassifyError::TooFewGroups {
            groups: map.len(),
            folds: k,
        });
    }
    let n_classes = labels.iter().copied().max().map_or(0, |m| m + 1);
    let mut entries: Vec<(&str, Vec<usize>)> = map.into_iter().collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    entries.shuffle(&mut rng);
    let majority = |idx: &[usize]| {
        let mut c = vec![0usize; n_classes];
        for &i in idx {
            c[labels[i]] += 1;
        }
        // Largest count, lowest class index on ties.
        (0..n_classes)
            .max_by_key(|&j| (c[j], std::cmp::Reverse(j)))
            .unwrap_or(0)
    };
    // Stable sort keeps the shuffled order within a class.
    entries.sort_by_key(|(_, idx)| majority(idx));
    let mut per_class = vec![vec![0usize; n_classes]; k];
    let mut total = vec![0usize; k];
    let mut tests: Vec<Vec<usize>> = vec![Vec::new(); k];
    for (_, idx) in &entries {
        let c = majority(idx);
        let f = (0..k)
            .min_by_key(|&f| (per_class[f][c], total[f], f))
            .unwrap_or(0);
        per_class[f][c] += idx.len();
        total[f] += idx.len();
        tests[f].extend_from_slice(idx);
    }
    let folds: Vec<Fold> = tests
        .into_iter()
        .enumerate()
        .map(|(f, mut test)| {
            test.sort_unstable();
            Fold {
                name: format!("group-fold {}", f + 1),
                train: complement(labels.len(), &test),
                test,
            }
        })
        .collect();
    check_sides(&folds)?;
    Ok(folds)
}

/// One fold per distinct value of `keys` (sorted): that value's samples are the test side.
///
/// `keys` is any per-sample key: the log (leave-one-group-out), the supply frequency
/// (leave-one-frequency-out), the fault resistance, the noise level.
pub fn leave_one_key_out(keys: &[String]) -> Result<Vec<Fold>> {
    let map = by_key(keys);
    if map.len() < 2 {
        return Err(ClassifyError::TooFewGroups {
            groups: map.len(),
            folds: 2,
        });
    }
    let folds: Vec<Fold> = map
        .into_iter()
        .map(|(name, test)| Fold {
            name: name.to_string(),
            train: complement(keys.len(), &test),
            test,
        })
        .collect();
    check_sides(&folds)?;
    Ok(folds)
}

/// A single split: samples whose key is one of `test_values` are tested, the rest trained on.
pub fn hold_out_keys(keys: &[String], test_values: &[String]) -> Result<Fold> {
    let test: Vec<usize> = keys
        .iter()
        .enumerate()
        .filter(|(_, k)| test_values.contains(k))
        .map(|(i, _)| i)
        .collect();
    let fold = Fold {
        name: test_values.join("+"),
        train: complement(keys.len(), &test),
        test,
    };
    check_sides(std::slice::from_ref(&fold))?;
    Ok(fold)
}
