//! Metrics and the detection rate against hand-computed values.

use crate::*;
use motordiag_classify::*;

/// truth  = [0,0,0,0,1,1,1,2,2,2], pred = [0,0,1,2,1,1,0,2,2,2]
/// class 0: TP 2, FP 1 (a 1 called 0), FN 2 → P 2/3, R 1/2, F1 4/7
/// class 1: TP 2, FP 1, FN 1 → P 2/3, R 2/3, F1 2/3
/// class 2: TP 3, FP 1, FN 0 → P 3/4, R 1,   F1 6/7
#[test]
fn metrics_equal_hand_computed_values() {
    let truth = [0, 0, 0, 0, 1, 1, 1, 2, 2, 2];
    let pred = [0, 0, 1, 2, 1, 1, 0, 2, 2, 2];
    let cm = ConfusionMatrix::new(&names("c", 3), &truth, &pred).expect("cm");
    assert_eq!(cm.counts, vec![vec![2, 1, 1], vec![1, 2, 0], vec![0, 0, 3]]);
    let m = Metrics::from_confusion(&cm);
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    close(m.accuracy, 0.7);
    close(m.precision, (2.0 / 3.0 + 2.0 / 3.0 + 0.75) / 3.0);
    close(m.recall, (0.5 + 2.0 / 3.0 + 1.0) / 3.0);
    close(m.balanced_accuracy, (0.5 + 2.0 / 3.0 + 1.0) / 3.0);
    close(m.f1, (4.0 / 7.0 + 2.0 / 3.0 + 6.0 / 7.0) / 3.0);
    close(m.per_class[2].precision, 0.75);
    assert_eq!(m.per_class[0].support, 4);
}

#[test]
fn absent_class_is_left_out_of_macro_averages() {
    // Class 2 neither occurs nor is predicted: averages run over classes 0 and 1.
    let cm = ConfusionMatrix::new(&names("c", 3), &[0, 0, 1, 1], &[0, 1, 1, 1]).expect("cm");
    let m = Metrics::from_confusion(&cm);
    assert!((m.recall - (0.5 + 1.0) / 2.0).abs() < 1e-12);
    assert!((m.precision - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
}

#[test]
fn detection_threshold_is_set_on_healthy_scores() {
    // 10 healthy scores 0.0..0.9; at 10 % false alarms one may lie above the threshold,
    // so the threshold is the second largest, 0.8.
    let healthy: Vec<f64> = (0..10).map(|i| i as f64 / 10.0).collect();
    let faulty = [0.85, 0.95, 0.8, 0.5];
    let d = detection_at_false_alarm(&healthy, &faulty, 0.1).expect("det");
    assert_eq!(d.threshold, 0.8);
    assert!((d.false_alarm_rate - 0.1).abs() < 1e-12);
    assert!((d.detection_rate - 0.5).abs() < 1e-12); // 0.85 and 0.95; a tie at 0.8 is missed
                                                     // At 0 % no healthy sample may alarm: threshold is the maximum.
    let d0 = detection_at_false_alarm(&healthy, &faulty, 0.0).expect("det");
    assert_eq!(d0.threshold, 0.9);
    assert_eq!(d0.false_alarm_rate, 0.0);
    assert!((d0.detection_rate - 0.25).abs() < 1e-12);
    assert!(matches!(
        detection_at_false_alarm(&[], &faulty, 0.01),
        Err(ClassifyError::DetectionNeedsBoth { .. })
    ));
    assert!(detection_at_false_alarm(&healthy, &faulty, 1.0).is_err());
}
