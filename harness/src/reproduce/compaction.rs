//! Section 4.7 through the Compaction FMU (co-simulated by the harness) and the section 5.3 sweeps.
use super::report::Statement;
use super::tables::Inputs;
use super::Options;
use std::path::{Path, PathBuf};

pub struct Compaction {
    pub statements: Vec<Statement>,
    pub figures: Vec<PathBuf>,
    pub markdown: String,
}

pub fn run(_inp: &Inputs, _repo: &Path, _opts: &Options) -> Result<Compaction, String> {
    Ok(Compaction { statements: vec![], figures: vec![], markdown: String::new() })
}
