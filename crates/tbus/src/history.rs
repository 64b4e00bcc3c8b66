//! History files: [`study::History`] read from a file and written with this run's
//! provenance comment.
//!
//! CSV: a comment line `# provenance: {…}` (what was run, see
//! [`crate::provenance`]), then the text of [`study::History::to_csv`] (header
//! `t,name1,name2,…` and one line per sample, shortest round-trip representation).

use std::path::Path;

use crate::error::Result;

pub use study::history::{History, STUDY_COLUMNS, csv_header, push_csv_row};

/// Reads and parses a CSV file.
pub fn read(path: &Path) -> Result<History> {
    Ok(History::from_csv(&crate::output::read_text(path)?, path)?)
}

/// The CSV text of `h`: this run's provenance comment (none before
/// [`crate::provenance::init`]), header `t,<names>` and one line per sample.
pub fn to_csv(h: &History) -> String {
    crate::provenance::csv_comment() + &h.to_csv()
}

/// Writes the columns `names` of `h` (in that order; unknown names are left
/// out) to `w` row by row, after this run's provenance comment, as [`to_csv`]
/// would print them, without building the text in memory.
pub fn write_csv(h: &History, names: &[&str], w: &mut dyn std::io::Write) -> std::io::Result<()> {
    w.write_all(crate::provenance::csv_comment().as_bytes())?;
    h.write_csv(names, w)
}
