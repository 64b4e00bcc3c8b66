//! Sampled time histories and their CSV text.
//!
//! A [`History`] is a time column `t` (s) and named value columns of equal length.
//! The study's model histories have the columns [`STUDY_COLUMNS`]
//! (`phi, theta, z, z1, z2, z3, phi3`: rad, rad, m, m, m, m, rad — roll and pitch
//! of the body, vertical displacement of the body, left and right front half axle
//! and rear axle, roll of the rear axle; displacements from static equilibrium,
//! positive up; φ left side up, θ nose down positive).
//!
//! CSV: optional comment lines starting with `#` (the `tbus` program writes its
//! provenance there), a header line `t,name1,name2,…`, then one line per sample,
//! values printed with Rust's shortest round-trip representation (so reading a file
//! back gives the same numbers bit for bit). The reader skips lines that start with
//! `#` and blank lines.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, StudyError};

/// The CSV header line `t,<names>` (with its newline).
pub fn csv_header<S: AsRef<str>>(names: &[S]) -> String {
    let mut s = String::from("t");
    for n in names {
        s.push(',');
        s.push_str(n.as_ref());
    }
    s.push('\n');
    s
}

/// Appends one CSV line `t,<row>`, each value by [`push_f64`].
pub fn push_csv_row(s: &mut String, t: f64, row: &[f64]) {
    push_f64(s, t);
    for x in row {
        s.push(',');
        push_f64(s, *x);
    }
    s.push('\n');
}

/// Appends `x` in the shortest form that reads back to the same bits: positional
/// (`0.0123`) for 0 and 1e-5 ≤ |x| < 1e16, scientific (`8.24e-79`) otherwise.
/// Rust's positional form never switches to an exponent, so a decayed motion of
/// 1e-78 m would take 95 characters (a 200 s linear run's CSV was 84 MB against
/// 3.6 MB for 20 s); `NaN` and `inf` as `Display` writes them.
pub fn push_f64(s: &mut String, x: f64) {
    let a = x.abs();
    let _ = if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
        write!(s, "{x}")
    } else {
        write!(s, "{x:e}")
    };
}

/// The value columns of a model history, in CSV order after `t`.
pub const STUDY_COLUMNS: [&str; 7] = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"];

/// A sampled history with named columns.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Column names (without `t`).
    pub names: Vec<String>,
    /// `columns[j][i]` is column `j` at time `t[i]`.
    pub columns: Vec<Vec<f64>>,
}

impl History {
    /// An empty history with the given column names.
    pub fn new(names: &[&str]) -> Self {
        Self {
            t: Vec::new(),
            names: names.iter().map(|s| s.to_string()).collect(),
            columns: vec![Vec::new(); names.len()],
        }
    }

    /// Appends one sample; `row` holds one value per column.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.t.push(t);
        for (c, &x) in self.columns.iter_mut().zip(row) {
            c.push(x);
        }
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|j| self.columns[j].as_slice())
    }

    /// The columns `names` that this history has, with the same times, in that
    /// order.
    pub fn select(&self, names: &[&str]) -> History {
        let names: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| self.column(n).is_some())
            .collect();
        let mut h = History::new(&names);
        h.t = self.t.clone();
        for (j, n) in names.iter().enumerate() {
            h.columns[j] = self.column(n).map(<[f64]>::to_vec).unwrap_or_default();
        }
        h
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The CSV text: header `t,<names>` and one line per sample (no comment
    /// line; a caller with one puts it in front).
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.len() * (1 + self.names.len()) * 12);
        s.push_str(&csv_header(&self.names));
        let mut row = Vec::with_capacity(self.columns.len());
        for i in 0..self.len() {
            row.clear();
            row.extend(self.columns.iter().map(|c| c[i]));
            push_csv_row(&mut s, self.t[i], &row);
        }
        s
    }

    /// Writes the CSV form of the columns `names` (in that order; unknown names
    /// are left out) to `w` row by row, as [`Self::to_csv`] would print them,
    /// without building the text in memory (no comment line either).
    pub fn write_csv(&self, names: &[&str], w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let cols: Vec<(&str, &[f64])> = names
            .iter()
            .filter_map(|n| self.column(n).map(|c| (*n, c)))
            .collect();
        let head: Vec<&str> = cols.iter().map(|c| c.0).collect();
        w.write_all(csv_header(&head).as_bytes())?;
        let mut line = String::new();
        let mut row = Vec::with_capacity(cols.len());
        for i in 0..self.len() {
            row.clear();
            row.extend(cols.iter().map(|c| c.1[i]));
            line.clear();
            push_csv_row(&mut line, self.t[i], &row);
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    }

    /// Parses CSV text (first column must be `t`; at least two samples, times
    /// strictly increasing, every value finite); `path` names the file in the
    /// errors ([`StudyError::Csv`], with the line of the file).
    pub fn from_csv(text: &str, path: &Path) -> Result<Self> {
        let bad = |line: usize, reason: String| StudyError::Csv {
            path: path.to_path_buf(),
            line,
            reason,
        };
        // The dialect the writer produces, read with the `csv` crate: `,` only, no
        // quoting (a `"` is part of a field, as before), `\n`-terminated records
        // (a `\r` before it is whitespace of the last field), lines starting with
        // `#` skipped, blank lines skipped, fields trimmed with `str::trim`, rows
        // of any width (a short or long row is reported below, not by the parser).
        // Comments are recognised here rather than by the parser's `comment`
        // option, and line numbers come from the record's byte offset: the
        // parser's own `Position::line` leaves out comment and empty lines, and
        // the errors must name the line of the file. (The offset is advanced
        // incrementally, so counting stays linear in the file size.)
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .delimiter(b',')
            .quoting(false)
            .terminator(csv::Terminator::Any(b'\n'))
            .flexible(true)
            .from_reader(text.as_bytes());
        let bytes = text.as_bytes();
        let (mut seen, mut line) = (0usize, 1usize);
        let mut line_at = move |pos: Option<&csv::Position>| {
            let at = pos.map_or(seen, |p| usize::try_from(p.byte()).unwrap_or(usize::MAX));
            let at = at.clamp(seen, bytes.len());
            line += bytes[seen..at].iter().filter(|&&b| b == b'\n').count();
            // Empty lines the parser skipped before the record.
            let skipped = bytes[at..].iter().take_while(|&&b| b == b'\n').count();
            line += skipped;
            seen = at + skipped;
            line
        };
        let mut records = reader.records().filter_map(|r| match r {
            Ok(rec) => {
                let n = line_at(rec.position());
                if rec[0].starts_with('#') || (rec.len() == 1 && rec[0].trim().is_empty()) {
                    None
                } else {
                    Some(Ok((n, rec)))
                }
            }
            Err(e) => Some(Err(bad(line_at(e.position()), e.to_string()))),
        });
        let Some(first) = records.next() else {
            return Err(bad(1, "empty file, expected a header `t,...`".into()));
        };
        let (h_line, header) = first?;
        let names: Vec<&str> = header.iter().map(str::trim).collect();
        if names.first() != Some(&"t") {
            return Err(bad(
                h_line,
                format!("the first column must be `t`, found `{}`", names[0]),
            ));
        }
        if names.len() < 2 {
            return Err(bad(1, "no value columns after `t`".into()));
        }
        // A repeated name would make a column lookup by name silently pick the first.
        for (k, n) in names.iter().enumerate() {
            if names[..k].contains(n) {
                return Err(bad(
                    h_line,
                    format!(
                        "column `{n}` appears twice in the header (columns are looked up by name)"
                    ),
                ));
            }
        }
        let mut h = History::new(&names[1..]);
        let mut row = vec![0.0; names.len() - 1];
        for r in records {
            let (n, rec) = r?;
            let mut fields = rec.iter();
            let parse = |f: Option<&str>, col: &str| -> Result<f64> {
                let f = f.ok_or_else(|| bad(n, format!("missing column `{col}`")))?;
                let x: f64 = f.trim().parse().map_err(|_| {
                    bad(
                        n,
                        format!("`{}` in column `{col}` is not a number", f.trim()),
                    )
                })?;
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(bad(n, format!("non-finite value in column `{col}`")))
                }
            };
            let t = parse(fields.next(), "t")?;
            for (j, r) in row.iter_mut().enumerate() {
                *r = parse(fields.next(), names[j + 1])?;
            }
            if fields.next().is_some() {
                return Err(bad(
                    n,
                    format!("more than the {} columns of the header", names.len()),
                ));
            }
            if let Some(&last) = h.t.last()
                && t <= last
            {
                return Err(bad(
                    n,
                    format!("time {t} s does not increase (previous {last} s)"),
                ));
            }
            h.push(t, &row);
        }
        if h.len() < 2 {
            return Err(bad(1, format!("{} samples, at least 2 needed", h.len())));
        }
        Ok(h)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn values_read_back_to_the_same_bits_in_few_characters() {
        let mut vals = vec![
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-5,
            9.99e-6,
            1e16,
            9.99e15,
            0.1 + 0.2,
        ];
        let mut x = 1.2345678901234567e-300;
        while x < 1e300 {
            vals.extend([x, -x, x * 0.7]);
            x *= 13.7;
        }
        for v in vals {
            let mut s = String::new();
            push_f64(&mut s, v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} written as {s}");
            // 17 significant digits, a sign, a point and an exponent at most.
            assert!(s.len() <= 24, "{v} written as {s} ({} chars)", s.len());
        }
        let mut s = String::new();
        push_f64(&mut s, f64::NAN);
        assert_eq!(s, "NaN");
    }

    use super::*;

    #[test]
    fn csv_round_trips_bit_for_bit() {
        let mut h = History::new(&STUDY_COLUMNS);
        for i in 0..5 {
            let t = i as f64 * 0.001;
            let row: Vec<f64> = (0..7).map(|j| (t + j as f64).sin() * 1e-3 / 3.0).collect();
            h.push(t, &row);
        }
        let text = h.to_csv();
        assert!(text.starts_with("t,phi,theta,z,z1,z2,z3,phi3\n"));
        let back = History::from_csv(&text, Path::new("x.csv")).unwrap();
        assert_eq!(back, h);
    }

    #[test]
    fn comment_lines_are_skipped_and_line_numbers_stay_true() {
        let p = Path::new("c.csv");
        let h = History::from_csv("# provenance: {}\nt,z\n# note\n0,1\n0.1,2\n", p).unwrap();
        let e = History::from_csv("t,z,z\n0,1,2\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`z` appears twice"), "{e}");
        assert_eq!(h.t.len(), 2);
        assert_eq!(h.names, vec!["z"]);
        let e = History::from_csv("# x\nt,z\n0,1\n0.1,no\n", p)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "c.csv:4: `no` in column `z` is not a number");
    }

    #[test]
    fn malformed_csv_names_line_and_column() {
        let p = Path::new("bad.csv");
        let e = History::from_csv("t,z\n0,1\n0.1,abc\n", p)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "bad.csv:3: `abc` in column `z` is not a number");
        let e = History::from_csv("x,z\n0,1\n", p).unwrap_err().to_string();
        assert!(e.contains("first column must be `t`"), "{e}");
        let e = History::from_csv("t,z\n0,1\n0,2\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not increase"), "{e}");
        let e = History::from_csv("t,z\n0,1\n1\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing column `z`"), "{e}");
    }
}
