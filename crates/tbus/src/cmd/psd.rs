//! `tbus psd FILE.csv`: Welch power spectral densities of columns of a history.

use std::fmt::Write as _;

use crate::cli::PsdArgs;
use crate::error::{CliError, Result};

/// The default segment: the largest power of two that fits four times in the
/// record (≥ 7 averages at 50 % overlap), at least 2 samples.
fn default_segment(len: usize) -> usize {
    let mut l = 2;
    while l * 2 * 4 <= len {
        l *= 2;
    }
    l
}

/// `tbus psd FILE [--columns a,b] [--segment N] [--out FILE]`.
pub fn run(a: &PsdArgs) -> Result<String> {
    let h = crate::history::read(&a.file)?;
    let file = a.file.display().to_string();
    let fs = ride::rate_from_times(&h.t).map_err(CliError::model(format!("{file}: column t")))?;
    let names: Vec<String> = if a.columns.is_empty() {
        h.names.clone()
    } else {
        for c in &a.columns {
            if h.column(c).is_none() {
                return Err(CliError::Option {
                    name: "columns",
                    reason: format!("no column `{c}` in {file}; it has: {}", h.names.join(", ")),
                });
            }
        }
        a.columns.clone()
    };
    let segment = a.segment.unwrap_or_else(|| default_segment(h.len()));
    if segment > h.len() {
        return Err(CliError::Option {
            name: "segment",
            reason: format!(
                "{segment} samples is longer than the record ({} samples, {} s at {fs} Hz)",
                h.len(),
                h.len() as f64 / fs
            ),
        });
    }
    let opts = ride::WelchOptions::new(segment);
    let mut psds = Vec::with_capacity(names.len());
    for n in &names {
        let x = h.column(n).unwrap_or(&[]);
        psds.push(
            ride::welch(x, fs, &opts).map_err(CliError::model(format!("{file}: column {n}")))?,
        );
    }
    let Some(p0) = psds.first() else {
        return Err(CliError::Option {
            name: "columns",
            reason: format!("{file} has no value columns"),
        });
    };
    let mut s = crate::provenance::csv_comment();
    let _ = writeln!(
        s,
        "# welch PSD of {file}: {} window, segment {} samples ({} s), overlap {} % (step {}), {} averages, mean removed per segment; sampling {fs} Hz, resolution {} Hz, ENBW {} Hz; one-sided, (column unit)^2/Hz",
        p0.window,
        p0.segment_len,
        p0.segment_len as f64 / fs,
        opts.overlap * 100.0,
        p0.step,
        p0.averages,
        p0.resolution,
        p0.enbw
    );
    s.push('f');
    for n in &names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (k, f) in p0.frequency.iter().enumerate() {
        let _ = write!(s, "{f}");
        for p in &psds {
            let _ = write!(s, ",{}", p.density[k]);
        }
        s.push('\n');
    }
    crate::output::write_atomic(&a.out, s.as_bytes())?;
    Ok(format!(
        "psd: {} column(s) of {file} ({} samples at {fs} Hz): {} window, segment {} samples, {} averages, resolution {} Hz: wrote {}",
        names.len(),
        h.len(),
        p0.window,
        p0.segment_len,
        p0.averages,
        p0.resolution,
        a.out.display()
    ))
}
