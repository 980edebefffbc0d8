//! End-to-end tests: the real `motordiag` binary, run in temporary folders on files the
//! tests make (one test binary, one module per area).

mod calibration;
mod common;
mod hostile;
mod import_csv;
#[cfg(unix)]
mod leftovers;
mod log;
mod monitor;
#[cfg(unix)]
mod outputs;
mod pipeline;
mod real_motor;
mod report;
mod scripting;
#[cfg(unix)]
mod stdout;
mod voltages;
mod watch;
mod wiring;
