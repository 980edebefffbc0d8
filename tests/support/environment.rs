//! Tests whose environment is missing (a folder, a program, root for `mknod`): skipped with
//! a note outside CI, a failure under it. Shared by the test crates through `#[path]`.

/// A test whose environment is missing (a folder, a program, root for `mknod`): under CI
/// (`CI` set, and not `false` or `0`) that fails the test, since CI provides everything;
/// elsewhere the test notes what it skips and returns.
pub fn missing_environment(what: &str) {
    skip_unless_ci(std::env::var("CI").ok().as_deref(), what);
}

/// [`missing_environment`] with the value of `CI` given.
pub fn skip_unless_ci(ci: Option<&str>, what: &str) {
    let ci = ci.is_some_and(|v| !v.is_empty() && v != "false" && v != "0");
    assert!(
        !ci,
        "{what}, and CI is set: CI must provide it (see .ci/run)"
    );
    eprintln!("skipping: {what}");
}

#[test]
#[should_panic(expected = "CI must provide it")]
fn a_missing_environment_fails_the_test_under_ci() {
    skip_unless_ci(Some("true"), "no MCAP conformance folder");
}

#[test]
fn a_missing_environment_is_skipped_outside_ci() {
    for ci in [None, Some(""), Some("false"), Some("0")] {
        skip_unless_ci(ci, "no MCAP conformance folder");
    }
}
