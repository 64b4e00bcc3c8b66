//! The files a run reads: `--vehicle`, `--track` and the CSV tables it names,
//! `--params`, `--model`, and `compare`'s two histories. Used to refuse an `--out`
//! that would overwrite one of them and to record them (with their SHA-256) in the
//! provenance of every result.

use std::path::{Path, PathBuf};

use crate::cli::{Cli, Command};

/// The CSV tables a track file names (`csv = "…"` of tabulated obstacles, at any
/// depth), resolved against the track file's directory as `road::Track::from_file`
/// does. A file that cannot be read or parsed names none (its loader reports why).
pub fn track_tables(track: &Path) -> Vec<PathBuf> {
    fn walk(v: &toml::Value, base: &Path, out: &mut Vec<PathBuf>) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t {
                    match (k.as_str(), x) {
                        ("csv", toml::Value::String(s)) => out.push(base.join(s)),
                        _ => walk(x, base, out),
                    }
                }
            }
            toml::Value::Array(a) => a.iter().for_each(|x| walk(x, base, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(text) = std::fs::read_to_string(track)
        && let Ok(v) = text.parse::<toml::Table>()
    {
        let base = track.parent().unwrap_or(Path::new(""));
        walk(&toml::Value::Table(v), base, &mut out);
    }
    out
}

/// The embedded data sets a run uses instead of a file (for the provenance).
pub fn embedded(cli: &Cli) -> Vec<String> {
    let mut v = Vec::new();
    let needs_vehicle = match &cli.command {
        Some(Command::Compare(_)) => false,
        Some(Command::Linear(a)) => a.params.is_none(),
        Some(Command::Mbs(a)) => a.model.is_none(),
        _ => true,
    };
    if needs_vehicle && cli.common.vehicle.is_none() {
        v.push("vehicle: the embedded ŠKODA 21 Tr data set".to_string());
    }
    let needs_track = !matches!(
        &cli.command,
        Some(Command::Compare(_)) | Some(Command::Modes(_))
    );
    if needs_track && cli.common.track.is_none() {
        v.push("track: the embedded ŠKODA VÝZKUM test track".to_string());
    }
    v
}

/// Every input file of the command line, in a fixed order, without repeats.
pub fn files(cli: &Cli) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = Vec::new();
    v.extend(cli.common.vehicle.iter().cloned());
    if let Some(t) = &cli.common.track {
        v.push(t.clone());
        v.extend(track_tables(t));
    }
    match &cli.command {
        Some(Command::Linear(a)) => v.extend(a.params.iter().cloned()),
        Some(Command::Mbs(a)) => v.extend(a.model.iter().cloned()),
        Some(Command::Compare(a)) => {
            v.push(a.a.clone());
            v.push(a.b.clone());
        }
        Some(Command::Psd(a)) => v.push(a.file.clone()),
        Some(Command::Sweep(crate::cli::SweepArgs {
            action: Some(crate::cli::SweepAction::Merge(m)),
            ..
        })) => v.extend(m.parts.iter().cloned()),
        _ => {}
    }
    let mut seen = Vec::new();
    v.retain(|p| {
        let fresh = !seen.contains(p);
        seen.push(p.clone());
        fresh
    });
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_track_names_its_csv_beside_itself() {
        let track =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tracks/all-shapes.toml");
        let t = track_tables(&track);
        assert_eq!(t.len(), 1, "{t:?}");
        assert!(t[0].ends_with("fixtures/tracks/ramp-profile.csv"), "{t:?}");
        assert!(t[0].is_file());
    }
}
