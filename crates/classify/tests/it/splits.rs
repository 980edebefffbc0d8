//! Grouped and keyed splits: no group leaks, deterministic deals.

use crate::*;
use motordiag_classify::*;

#[test]
fn group_k_fold_never_leaks_a_group_and_is_deterministic() {
    for seed in 0..20 {
        let (labels, groups) = random_groups(300, 17, seed);
        let folds = group_k_fold(&labels, &groups, 5, seed).expect("folds");
        assert_eq!(folds.len(), 5);
        let mut tested = vec![0usize; labels.len()];
        for f in &folds {
            let train_groups: std::collections::HashSet<&String> =
                f.train.iter().map(|&i| &groups[i]).collect();
            for &i in &f.test {
                tested[i] += 1;
                assert!(
                    !train_groups.contains(&groups[i]),
                    "group {} leaks",
                    groups[i]
                );
            }
            assert_eq!(f.train.len() + f.test.len(), labels.len());
        }
        assert!(tested.iter().all(|&t| t == 1), "every sample tested once");
        assert_eq!(
            folds,
            group_k_fold(&labels, &groups, 5, seed).expect("again")
        );
    }
    let (labels, groups) = random_groups(300, 17, 1);
    assert_ne!(
        group_k_fold(&labels, &groups, 5, 1).expect("a"),
        group_k_fold(&labels, &groups, 5, 2).expect("b"),
        "the seed should change the deal"
    );
    assert!(matches!(
        group_k_fold(&labels, &groups, 40, 0),
        Err(ClassifyError::TooFewGroups { folds: 40, .. })
    ));
}

#[test]
fn leave_one_key_out_and_hold_out_keys_split_by_key() {
    let keys: Vec<String> = ["20", "30", "20", "50", "30", "40"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let folds = leave_one_key_out(&keys).expect("folds");
    assert_eq!(
        folds.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
        ["20", "30", "40", "50"]
    );
    for f in &folds {
        assert!(f.test.iter().all(|&i| keys[i] == f.name));
        assert!(f.train.iter().all(|&i| keys[i] != f.name));
    }
    let h = hold_out_keys(&keys, &["30".into(), "40".into()]).expect("split");
    assert_eq!(h.test, vec![1, 4, 5]);
    assert_eq!(h.train, vec![0, 2, 3]);
    assert!(matches!(
        hold_out_keys(&keys, &["60".into()]),
        Err(ClassifyError::EmptySplitSide { side: "test", .. })
    ));
}
