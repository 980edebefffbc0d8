//! Integration tests of motordiag-diagnose: the streaming diagnoser against the whole-log
//! diagnosis, the verdict rules, model loading checks, and what an embedder gets (the
//! refusals, the checked config, a file's verdict).

mod common;

mod channels;
mod diagnoser;
mod embed;
mod model;
mod voltage;
