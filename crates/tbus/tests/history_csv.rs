//! `History::from_csv` reads through the `csv` crate; this checks that it accepts
//! and rejects exactly what the former hand-written reader did, with the same
//! one-line errors (line number and column), over an enumerated family of small
//! inputs built from the dialect's awkward pieces (comments, blank and CR lines,
//! quotes, short and long rows, non-numbers, repeated or missing `t`).

use std::path::Path;

use tbus::history::History;

/// Column names, times and value columns.
type Samples = (Vec<String>, Vec<f64>, Vec<Vec<f64>>);

/// The former hand-written reader (before the `csv` crate), kept as the
/// reference: it returns the samples or the error text `path:line: reason`.
fn reference(text: &str) -> Result<Samples, String> {
    let bad = |line: usize, reason: String| format!("f.csv:{line}: {reason}");
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let Some((h0, header)) = lines.next() else {
        return Err(bad(1, "empty file, expected a header `t,...`".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names.first() != Some(&"t") {
        return Err(bad(
            h0 + 1,
            format!("the first column must be `t`, found `{}`", names[0]),
        ));
    }
    if names.len() < 2 {
        return Err(bad(1, "no value columns after `t`".into()));
    }
    for (k, n) in names.iter().enumerate() {
        if names[..k].contains(n) {
            return Err(bad(
                h0 + 1,
                format!("column `{n}` appears twice in the header (columns are looked up by name)"),
            ));
        }
    }
    let mut ts: Vec<f64> = Vec::new();
    let mut cols = vec![Vec::new(); names.len() - 1];
    for (i, line) in lines {
        let mut fields = line.split(',');
        let n = i + 1;
        let parse = |f: Option<&str>, col: &str| -> Result<f64, String> {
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
        let mut row = Vec::new();
        for name in &names[1..] {
            row.push(parse(fields.next(), name)?);
        }
        if fields.next().is_some() {
            return Err(bad(
                n,
                format!("more than the {} columns of the header", names.len()),
            ));
        }
        if let Some(&last) = ts.last()
            && t <= last
        {
            return Err(bad(
                n,
                format!("time {t} s does not increase (previous {last} s)"),
            ));
        }
        ts.push(t);
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
    }
    if ts.len() < 2 {
        return Err(bad(1, format!("{} samples, at least 2 needed", ts.len())));
    }
    Ok((names[1..].iter().map(|s| s.to_string()).collect(), ts, cols))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn csv_crate_reader_agrees_with_the_former_reader_on_every_enumerated_input() {
    let headers = ["t,z", "t, z ,y", "x,z", "t", "t,z,z", "\"t\",z", " t ,z\r"];
    let pieces = [
        "0,1",
        "0.1,2",
        "0.2, 3 ",
        "0.2,3,4",
        "1",
        "0.1,abc",
        "0,inf",
        "\"0.3\",1",
        "# c",
        " # c",
        "",
        "   ",
        "\r",
        "0.5,1\r",
        "0.05,1,",
        ",",
        "0.4,NaN",
        "1e-3,2e3",
    ];
    let mut checked = 0;
    for h in headers {
        for lead in ["", "# provenance: {}\n", "\n"] {
            for a in pieces {
                for b in pieces {
                    for c in pieces {
                        let text = format!("{lead}{h}\n{a}\n{b}\n{c}\n");
                        let got = History::from_csv(&text, Path::new("f.csv"));
                        let want = reference(&text);
                        match (got, want) {
                            (Ok(g), Ok((names, t, cols))) => {
                                assert_eq!(g.names, names, "{text:?}");
                                // The same text parsed by `str::parse`: the same bits.
                                assert_eq!(bits(&g.t), bits(&t), "{text:?}");
                                for (k, name) in names.iter().enumerate() {
                                    let col = g.column(name).map(bits);
                                    assert_eq!(col, Some(bits(&cols[k])), "{text:?}");
                                }
                            }
                            (Err(g), Err(w)) => assert_eq!(g.to_string(), w, "{text:?}"),
                            (g, w) => panic!("{text:?}: csv reader {g:?}, former {w:?}"),
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 7 * 3 * 18 * 18 * 18);
}

#[test]
fn empty_and_comment_only_files_are_one_line_errors() {
    for text in ["", "# only\n", "\n\n  \n"] {
        let e = History::from_csv(text, Path::new("f.csv"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e, "f.csv:1: empty file, expected a header `t,...`",
            "{text:?}"
        );
    }
}
