//! `tbus compare A.csv B.csv`: metrics of two histories, column by column.

use serde::Serialize;

use crate::cli::CompareArgs;
use crate::error::{CliError, Result};
use crate::history::History;

/// Metrics of one column shared by the two files.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnComparison {
    /// Column name.
    pub column: String,
    /// Extremes of A.
    pub a: compare::Extremes,
    /// Extremes of B.
    pub b: compare::Extremes,
    /// RMS of A and of B (unit of the column).
    pub rms: [f64; 2],
    /// B − A.
    pub difference: compare::Difference,
    /// Time shift of B against A, when A is uniformly sampled and non-zero.
    pub shift: Option<compare::TimeShift>,
}

/// Compares two in-memory histories on the named columns (all shared ones if empty).
pub fn compare_histories(
    a: &History,
    b: &History,
    columns: &[String],
    max_lag: f64,
) -> Result<Vec<ColumnComparison>> {
    let cols: Vec<String> = if columns.is_empty() {
        a.names
            .iter()
            .filter(|n| b.column(n).is_some())
            .cloned()
            .collect()
    } else {
        columns.to_vec()
    };
    if cols.is_empty() {
        return Err(CliError::Option {
            name: "columns",
            reason: format!(
                "the two files share no column (A has {}, B has {})",
                a.names.join(","),
                b.names.join(",")
            ),
        });
    }
    let mut out = Vec::new();
    for c in cols {
        let missing = |which: &str| CliError::Option {
            name: "columns",
            reason: format!("column `{c}` is not in {which}"),
        };
        let va = a.column(&c).ok_or_else(|| missing("A"))?;
        let vb = b.column(&c).ok_or_else(|| missing("B"))?;
        let ctx = format!("column `{c}`");
        out.push(ColumnComparison {
            a: compare::extremes(&a.t, va).map_err(CliError::compare(&ctx))?,
            b: compare::extremes(&b.t, vb).map_err(CliError::compare(&ctx))?,
            rms: [
                compare::rms(&a.t, va).map_err(CliError::compare(&ctx))?,
                compare::rms(&b.t, vb).map_err(CliError::compare(&ctx))?,
            ],
            difference: compare::difference(&a.t, va, &b.t, vb).map_err(CliError::compare(&ctx))?,
            shift: compare::time_shift(&a.t, va, &b.t, vb, max_lag).ok(),
            column: c,
        });
    }
    Ok(out)
}

/// Runs the command; returns the text for stdout.
pub fn run(args: &CompareArgs) -> Result<String> {
    if !(args.max_lag >= 0.0 && args.max_lag.is_finite()) {
        return Err(CliError::Option {
            name: "max-lag",
            reason: format!("{} s is not a non-negative duration", args.max_lag),
        });
    }
    let a = crate::history::read(&args.a)?;
    let b = crate::history::read(&args.b)?;
    let rows = compare_histories(&a, &b, &args.columns, args.max_lag)?;
    if args.json {
        return serde_json::to_string_pretty(&serde_json::json!({
            "a": args.a.display().to_string(),
            "b": args.b.display().to_string(),
            "columns": rows,
        }))
        .map_err(|e| CliError::Model {
            context: "JSON".into(),
            reason: e.to_string(),
        });
    }
    let mut s = format!(
        "A = {}, B = {} (B interpolated onto A's times; units of the columns, times in s)\n",
        args.a.display(),
        args.b.display()
    );
    s += &format!(
        "{:<8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>8} {:>10}\n",
        "column", "max A", "max B", "min A", "min B", "max|B−A|", "rms(B−A)", "corr", "shift"
    );
    for r in &rows {
        s += &format!(
            "{:<8} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>8} {:>10}\n",
            r.column,
            r.a.max,
            r.b.max,
            r.a.min,
            r.b.min,
            r.difference.max_abs_diff,
            r.difference.rms_diff,
            r.difference
                .correlation
                .map_or("–".into(), |c| format!("{c:.4}")),
            r.shift.map_or("–".into(), |x| format!("{:.4}", x.shift)),
        );
    }
    Ok(s)
}
