//! Integration tests of motordiag-diagnose: the streaming diagnoser against the whole-log
//! diagnosis, the verdict rules, and model loading checks.

mod common;

mod channels;
mod diagnoser;
mod model;
mod voltage;
