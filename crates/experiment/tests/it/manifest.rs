//! The manifest: round trip, defaults, class order, errors.

use std::path::PathBuf;

use motordiag_experiment::Manifest;

#[test]
fn round_trip_and_defaults() {
    let text = "path,label,supply_hz\nlogs/a.mcap,healthy,50\nb.mcap,mu5,\n";
    let m = Manifest::parse(text, PathBuf::from("/data")).unwrap();
    assert_eq!(m.entries.len(), 2);
    assert_eq!(m.entries[0].group, "logs/a.mcap");
    assert_eq!(m.entries[0].get("supply_hz"), Some("50"));
    assert_eq!(m.entries[1].get("supply_hz"), None);
    assert_eq!(m.resolve(&m.entries[0]), PathBuf::from("/data/logs/a.mcap"));
    let again = Manifest::parse(&m.to_csv().unwrap(), PathBuf::from("/data")).unwrap();
    assert_eq!(again, m);
}

#[test]
fn class_order_is_healthy_then_severity() {
    let text = "path,label\na,mu10\nb,healthy\nc,mu0.5\nd,mu5\ne,mu5\n";
    let m = Manifest::parse(text, PathBuf::new()).unwrap();
    assert_eq!(m.class_names(), ["healthy", "mu0.5", "mu5", "mu10"]);
}

#[test]
fn missing_columns_are_clear_errors() {
    let err = Manifest::parse("file,label\na,b\n", PathBuf::new()).unwrap_err();
    assert!(format!("{err:#}").contains("no `path` column"));
    let err = Manifest::parse("path,label\n", PathBuf::new()).unwrap_err();
    assert!(format!("{err:#}").contains("no logs"));
}
