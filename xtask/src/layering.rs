//! The layering check: which workspace crate may depend on which.
//!
//! The rules are the invariants of `docs/ARCHITECTURE.md`, section "Layering":
//! `road` depends on no workspace crate; `linear7` and `mbs` only on `road`;
//! `compare`, `ride` and `sensitivity` on none; `trolleybus` on `road`, `mbs` and `linear7` but
//! never on the command-line crate; `study` (the study's scenario, metrics and verdicts) on
//! `road`, `mbs`, `trolleybus`, `compare` and `ride`, never on the command-line crate.
//! Every dependency kind counts (normal, build and dev): a
//! cross-validation test that needs two crates lives in the top-level `tests/`.
//!
//! Within a crate, [`MODULE_RULES`] keep layers of modules apart: the force
//! elements of `mbs` (`crates/mbs/src/elements/`) never reach into its solvers
//! (`crate::solve` or the compatibility paths and re-exports that lead there),
//! however the path is written: `crate::solve::…`, a grouped import
//! `use crate::{solve, …}`, or `super::super::solve` from an element file.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Workspace crates each layered crate may depend on. A workspace crate not listed
/// here (the command-line crate `tbus`) may depend on anything.
pub const RULES: &[(&str, &[&str])] = &[
    ("road", &[]),
    ("linear7", &["road"]),
    ("mbs", &["road"]),
    ("compare", &[]),
    ("ride", &[]),
    ("sensitivity", &[]),
    ("trolleybus", &["road", "mbs", "linear7"]),
    ("study", &["road", "mbs", "trolleybus", "compare", "ride"]),
    ("xtask", &[]),
];

/// Module layering inside crates: files under the folder (relative to the
/// workspace root) must not name any of the paths, outside comments.
pub const MODULE_RULES: &[(&str, &[&str])] = &[(
    "crates/mbs/src/elements",
    &[
        "crate::solve",
        "crate::system",
        "crate::simulate",
        "crate::jacobian",
        "crate::analysis",
        "crate::System",
        "crate::Evaluation",
        "crate::JacobianKind",
        "crate::Run",
        "crate::Sample",
        "crate::Equilibrium",
        "crate::EquilibriumOptions",
        "crate::static_equilibrium",
        "crate::Linearization",
        "crate::StateLinearization",
        "crate::linearize",
        "crate::linearize_states",
        "crate::linearize_road",
        "crate::RoadLinearization",
        "crate::Mode",
        "crate::modal_analysis",
    ],
)];

/// Checks [`MODULE_RULES`] on the sources under `root`, naming every
/// offending file, line and path.
pub fn check_modules(root: &Path) -> Result<usize, String> {
    let mut bad = Vec::new();
    let mut files = 0;
    for (dir, forbidden) in MODULE_RULES {
        let mut stack = vec![root.join(dir)];
        while let Some(d) = stack.pop() {
            let entries = std::fs::read_dir(&d)
                .map_err(|e| format!("layering: cannot read {}: {e}", d.display()))?;
            for entry in entries {
                let path = entry
                    .map_err(|e| format!("layering: cannot read {}: {e}", d.display()))?
                    .path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                if path.extension().and_then(|e| e.to_str()) != Some("rs") {
                    continue;
                }
                files += 1;
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("layering: cannot read {}: {e}", path.display()))?;
                // How many `super::` lead from this file to the crate root:
                // one per folder below `dir` plus the folder `dir` itself,
                // one fewer for a `mod.rs`.
                let rel = path.strip_prefix(root.join(dir)).unwrap_or(&path);
                let mut depth = rel.components().count() + 1;
                if path.file_name().and_then(|f| f.to_str()) == Some("mod.rs") {
                    depth -= 1;
                }
                bad.extend(
                    module_violations_at(&text, forbidden, depth)
                        .into_iter()
                        .map(|(line, p)| {
                            format!(
                                "{}:{line}: `{p}` — files under {dir} must not reach into the \
                             solvers (docs/ARCHITECTURE.md, Layering)",
                                path.strip_prefix(root).unwrap_or(&path).display()
                            )
                        }),
                );
            }
        }
    }
    if bad.is_empty() {
        Ok(files)
    } else {
        Err(format!("module layering violated:\n  {}", bad.join("\n  ")))
    }
}

/// The (1-based line, path) of every forbidden path in `text` outside `//`
/// comments (doc comments included: a doc link is not a dependency), for a
/// file `depth` modules below the crate root, where `super::` repeated
/// `depth` times is `crate::` (0: no `super::` path is rewritten). Grouped imports
/// (`use crate::{error::Result, solve::System};`, over several lines too)
/// count as their members; a violation in a group is reported at the line
/// of its `crate::{`.
pub fn module_violations_at<'a>(
    text: &str,
    forbidden: &[&'a str],
    depth: usize,
) -> Vec<(usize, &'a str)> {
    // The code without `//` comments, with the relative root written `crate::`.
    let root = "super::".repeat(depth);
    let code: Vec<String> = text
        .lines()
        .map(|line| {
            let c = line.split("//").next().unwrap_or("");
            if depth > 0 {
                c.replace(&root, "crate::")
            } else {
                c.to_string()
            }
        })
        .collect();
    let mut out = Vec::new();
    for (i, line) in code.iter().enumerate() {
        for p in forbidden {
            if names_path(line, p) {
                out.push((i + 1, *p));
            }
        }
    }
    // Grouped imports: the members of each `crate::{…}`, spelled out.
    let joined = code.join("\n");
    for (at, _) in joined.match_indices("crate::{") {
        let line = joined[..at].matches('\n').count() + 1;
        let body = &joined[at + "crate::".len()..];
        for member in top_level_members(body) {
            let spelled = format!("crate::{member}");
            for p in forbidden {
                if names_path(&spelled, p) && !out.contains(&(line, *p)) {
                    out.push((line, *p));
                }
            }
        }
    }
    out.sort();
    out
}

/// Whether `code` names `path` as a whole path segment: `crate::solve` but
/// not `crate::solvent`.
fn names_path(code: &str, path: &str) -> bool {
    code.match_indices(path).any(|(at, _)| {
        !code[at + path.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// The members of the brace group that `body` starts with (`{a::b, c}` →
/// `a::b`, `c`), runs of white space as one blank; nested groups stay whole.
fn top_level_members(body: &str) -> Vec<String> {
    let mut members = Vec::new();
    let mut level = 0usize;
    let mut cur = String::new();
    for ch in body.chars() {
        match ch {
            '{' => {
                level += 1;
                if level == 1 {
                    continue;
                }
            }
            '}' => {
                level -= 1;
                if level == 0 {
                    break;
                }
            }
            ',' if level == 1 => {
                members.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        if ch.is_whitespace() {
            // One blank for any run: `System as S` keeps its word boundary.
            if !cur.is_empty() && !cur.ends_with(' ') {
                cur.push(' ');
            }
        } else {
            cur.push(ch);
        }
    }
    members.push(cur);
    members
        .into_iter()
        .map(|m| m.trim().to_string())
        .filter(|m| !m.is_empty())
        .collect()
}

/// One dependency edge between two workspace crates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    /// The depending crate.
    pub from: String,
    /// The crate depended on.
    pub to: String,
    /// `normal`, `dev` or `build`.
    pub kind: String,
}

/// Reads the workspace's dependency edges from `cargo metadata` and checks them.
pub fn check_workspace(root: &Path) -> Result<(), String> {
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(root)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .map_err(|e| format!("layering: could not run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "layering: cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("layering: cargo metadata printed invalid JSON: {e}"))?;
    let edges = workspace_edges(&meta)?;
    check_edges(&edges)?;
    let files = check_modules(root)?;
    println!(
        "xtask: layering holds ({} workspace dependency edges, {files} files under module rules checked)",
        edges.len()
    );
    Ok(())
}

/// The dependency edges between workspace members in `cargo metadata` output.
pub fn workspace_edges(meta: &Value) -> Result<Vec<Edge>, String> {
    let packages = meta["packages"]
        .as_array()
        .ok_or("layering: cargo metadata has no `packages` array")?;
    let members: Vec<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    let mut edges = Vec::new();
    for p in packages {
        let from = p["name"].as_str().unwrap_or_default();
        for d in p["dependencies"].as_array().into_iter().flatten() {
            let to = d["name"].as_str().unwrap_or_default();
            if members.contains(&to) {
                edges.push(Edge {
                    from: from.to_string(),
                    to: to.to_string(),
                    kind: d["kind"].as_str().unwrap_or("normal").to_string(),
                });
            }
        }
    }
    Ok(edges)
}

/// Fails when any edge is forbidden, naming every such edge and its rule.
pub fn check_edges(edges: &[Edge]) -> Result<(), String> {
    let mut bad = Vec::new();
    for e in edges {
        if let Some((_, allowed)) = RULES.iter().find(|(c, _)| *c == e.from)
            && !allowed.contains(&e.to.as_str())
        {
            let rule = if allowed.is_empty() {
                "no workspace crate".to_string()
            } else {
                allowed.join(", ")
            };
            bad.push(format!(
                "forbidden dependency `{}` -> `{}` ({} dependency): `{}` may depend on {} \
                 (docs/ARCHITECTURE.md, Layering)",
                e.from, e.to, e.kind, e.from, rule
            ));
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("layering violated:\n  {}", bad.join("\n  ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A crate name and its dependencies (name, kind; `None` is a normal dependency).
    type Crate<'a> = (&'a str, &'a [(&'a str, Option<&'a str>)]);

    fn meta(deps: &[Crate]) -> Value {
        let packages: Vec<Value> = deps
            .iter()
            .map(|(name, ds)| {
                let ds: Vec<Value> = ds
                    .iter()
                    .map(|(n, kind)| serde_json::json!({"name": n, "kind": kind}))
                    .collect();
                serde_json::json!({"name": name, "dependencies": ds})
            })
            .collect();
        serde_json::json!({ "packages": packages })
    }

    #[test]
    fn the_intended_graph_passes() {
        let m = meta(&[
            ("road", &[("serde", None)]),
            ("linear7", &[("road", None)]),
            ("mbs", &[("road", None)]),
            ("compare", &[]),
            (
                "trolleybus",
                &[("mbs", None), ("road", None), ("linear7", None)],
            ),
            ("tbus", &[("trolleybus", None), ("compare", None)]),
        ]);
        let edges = workspace_edges(&m).unwrap();
        assert_eq!(edges.len(), 7, "serde is not a workspace crate");
        check_edges(&edges).unwrap();
    }

    #[test]
    fn a_forbidden_edge_fails_and_is_named() {
        let m = meta(&[("road", &[("mbs", None)]), ("mbs", &[("road", None)])]);
        let err = check_edges(&workspace_edges(&m).unwrap()).unwrap_err();
        assert!(err.contains("`road` -> `mbs`"), "{err}");
        assert!(err.contains("no workspace crate"), "{err}");
    }

    #[test]
    fn a_dev_dependency_upward_also_fails() {
        let m = meta(&[
            ("linear7", &[("road", None)]),
            ("mbs", &[("road", None), ("linear7", Some("dev"))]),
        ]);
        let err = check_edges(&workspace_edges(&m).unwrap()).unwrap_err();
        assert!(err.contains("`mbs` -> `linear7` (dev dependency)"), "{err}");
    }

    #[test]
    fn trolleybus_on_the_command_line_crate_fails() {
        let m = meta(&[("trolleybus", &[("tbus", None)]), ("tbus", &[])]);
        let err = check_edges(&workspace_edges(&m).unwrap()).unwrap_err();
        assert!(err.contains("`trolleybus` -> `tbus`"), "{err}");
    }

    #[test]
    fn study_on_the_command_line_crate_fails() {
        let m = meta(&[
            (
                "study",
                &[("road", None), ("compare", None), ("tbus", Some("dev"))],
            ),
            ("tbus", &[("study", None)]),
        ]);
        let err = check_edges(&workspace_edges(&m).unwrap()).unwrap_err();
        assert!(err.contains("`study` -> `tbus` (dev dependency)"), "{err}");
        assert!(!err.contains("`study` -> `road`"), "{err}");
    }

    #[test]
    fn ride_on_any_workspace_crate_fails() {
        let m = meta(&[("ride", &[("compare", Some("dev"))]), ("compare", &[])]);
        let err = check_edges(&workspace_edges(&m).unwrap()).unwrap_err();
        assert!(
            err.contains("`ride` -> `compare` (dev dependency)"),
            "{err}"
        );
        assert!(err.contains("no workspace crate"), "{err}");
    }

    #[test]
    fn an_element_reaching_into_the_solvers_fails() {
        let forbidden = MODULE_RULES[0].1;
        let text = "//! Uses [`crate::solve::System`] in its docs only.\n\
                    use crate::dynamics::Workspace;\n\
                    use crate::solve::system::Evaluation;\n\
                    fn f(s: &mut crate::System) {} // crate::solve in a comment\n\
                    use crate::solvent;\n";
        let v = module_violations_at(text, forbidden, 0);
        assert_eq!(v, vec![(3, "crate::solve"), (4, "crate::System")], "{v:?}");
    }

    #[test]
    fn grouped_imports_and_super_paths_are_caught_too() {
        let forbidden = MODULE_RULES[0].1;
        let text = "use crate::{\n    dynamics::Workspace,\n    solve::system::Evaluation,\n};\n\
                    use crate::{error::Result, System as S};\n\
                    use crate::{model::{Attach, NONE}, table::Law};\n\
                    fn f() { super::super::solve::statics::fd_step(1.0); }\n\
                    use super::line;\n";
        // An element file (depth 2: `super::super::` is the crate root).
        let v = module_violations_at(text, forbidden, 2);
        assert_eq!(
            v,
            vec![
                (1, "crate::solve"),
                (5, "crate::System"),
                (7, "crate::solve")
            ],
            "{v:?}"
        );
        // In `elements/mod.rs` (depth 1) `super::` alone is the root.
        let v = module_violations_at("use super::solve::System;\n", forbidden, 1);
        assert_eq!(v, vec![(1, "crate::solve")], "{v:?}");
        // Re-exports of the solvers at the crate root are caught by name.
        let v = module_violations_at("fn g(e: crate::Evaluation) {}\n", forbidden, 0);
        assert_eq!(v, vec![(1, "crate::Evaluation")], "{v:?}");
    }

    #[test]
    fn the_real_workspace_passes() {
        check_workspace(&crate::project_root()).unwrap();
    }
}
