//! `tbus influence`: the paper's last paragraph of section 4 recomputed.
//!
//! Each class of nonlinearity of the multibody model is made linear on its own
//! (`trolleybus::Variant::{LinearDampers, LinearAirSprings, LinearTyreStiffness,
//! NoLiftOff}`) and the run is compared with the fully nonlinear one. The effect of a
//! class on a quantity is `|variant − nonlinear| / |nonlinear|`: how much that
//! quantity moves toward (or past) the linear model when only this class is made
//! linear. Quantities: the extreme `max|x|` and the envelope decay rate σ of the
//! sprung mass (z) and of the unsprung masses (the mean over z1, z2, z3). The classes
//! are ranked per quantity and the top one set beside the paper's statement.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use crate::cli::{Common, InfluenceArgs};
use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use study::{Scenario, axle_events};

/// The element classes, with their variant.
pub const CLASSES: [(&str, trolleybus::Variant); 4] = [
    ("dampers", trolleybus::Variant::LinearDampers),
    ("air springs", trolleybus::Variant::LinearAirSprings),
    ("tyre stiffness", trolleybus::Variant::LinearTyreStiffness),
    ("tyre lift-off", trolleybus::Variant::NoLiftOff),
];

/// The quantities, the paper's most influential classes for each, and its wording.
pub const PAPER: [(&str, &[&str], &str); 4] = [
    (
        "sprung extreme",
        &["dampers"],
        "the linear force-velocity characteristics of the shock absorbers have the greatest influence on the extreme values of the vertical displacement of the sprung mass",
    ),
    (
        "unsprung extreme",
        &["tyre stiffness"],
        "the linear radial stiffness of the tyres has the greatest influence on the extreme values of the displacements of the unsprung masses",
    ),
    (
        "sprung decay",
        &["air springs", "tyre lift-off"],
        "the linear air springs and (at 40 km/h) neglecting the tyre lift-off have the greatest influence on the decay of the response of the trolleybus body",
    ),
    (
        "unsprung decay",
        &["tyre stiffness"],
        "the linear radial stiffness of the tyres has the greatest influence on the decay of the responses of the unsprung masses",
    ),
];

/// The four quantities of one run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Quantities {
    /// max|z| (m).
    pub sprung_extreme: f64,
    /// mean of max|z1|, max|z2|, max|z3| (m).
    pub unsprung_extreme: f64,
    /// σ of z (1/s).
    pub sprung_decay: f64,
    /// mean σ of z1, z2, z3 (1/s).
    pub unsprung_decay: f64,
}

impl Quantities {
    fn get(&self, k: usize) -> f64 {
        [
            self.sprung_extreme,
            self.unsprung_extreme,
            self.sprung_decay,
            self.unsprung_decay,
        ][k]
    }
}

/// One ranked quantity.
#[derive(Debug, Clone, Serialize)]
pub struct Ranking {
    /// Quantity.
    pub quantity: String,
    /// Classes by decreasing effect, with the effect (relative change).
    pub ranked: Vec<(String, f64)>,
    /// The paper's most influential class(es).
    pub paper: Vec<String>,
    /// The paper's statement.
    pub statement: String,
    /// Our top class is one of the paper's.
    pub agrees: bool,
}

/// The whole result.
#[derive(Debug, Clone, Serialize)]
pub struct Influence {
    /// Quantities of the fully nonlinear run.
    pub nonlinear: Quantities,
    /// Quantities of the fully linear multibody run.
    pub linear: Quantities,
    /// Per class.
    pub variants: BTreeMap<String, Quantities>,
    /// Per quantity.
    pub rankings: Vec<Ranking>,
}

fn quantities(h: &History, sc: &Scenario, events: &[study::AxleEvent]) -> Result<Quantities> {
    // The study's metric definitions, one history at a time (O(N); no comparison
    // of the run with itself).
    let mut metrics = BTreeMap::new();
    for c in ["z", "z1", "z2", "z3"] {
        let v = h.column(c).ok_or_else(|| CliError::Model {
            context: "influence".into(),
            reason: format!("no column `{c}` in the history"),
        })?;
        metrics.insert(
            c,
            study::coord_metrics(&h.t, v, events, c, "multibody", sc.t_end)?,
        );
    }
    let m = |c: &str| &metrics[c];
    let rate = |c: &str| m(c).decay.envelope_rate.unwrap_or(f64::NAN);
    Ok(Quantities {
        sprung_extreme: m("z").max_abs,
        unsprung_extreme: (m("z1").max_abs + m("z2").max_abs + m("z3").max_abs) / 3.0,
        sprung_decay: rate("z"),
        unsprung_decay: (rate("z1") + rate("z2") + rate("z3")) / 3.0,
    })
}

/// Runs the six multibody variants and ranks the classes.
pub fn compute(sc: &Scenario, c: &Common) -> Result<Influence> {
    // The variants run side by side, one per worker thread.
    crate::checks::memory(
        sc,
        crate::checks::RUN_BYTES_PER_SAMPLE * rayon::current_num_threads() as f64,
        "the influence runs",
    )?;
    let data = models::vehicle(c)?;
    let params = models::derive_params(&data)?;
    let events = axle_events(&sc.passage(params.tyres())?, sc.t_end);
    let mut runs: Vec<(String, trolleybus::Variant)> = vec![
        ("nonlinear".into(), trolleybus::Variant::Nonlinear),
        ("linear".into(), trolleybus::Variant::Linear),
    ];
    runs.extend(CLASSES.iter().map(|(n, v)| (n.to_string(), *v)));
    let pb = crate::progress::bar(runs.len() as u64, "influence");
    let results: Vec<Result<(String, Quantities)>> = runs
        .par_iter()
        .map(|(name, v)| {
            let h = models::trolleybus_history(&models::trolleybus_model(&data, *v)?, sc)?;
            let q = quantities(&h, sc, &events)?;
            pb.inc(1);
            Ok((name.clone(), q))
        })
        .collect();
    pb.finish_and_clear();
    let mut all = BTreeMap::new();
    for r in results {
        let (n, q) = r?;
        all.insert(n, q);
    }
    let missing = |n: &str| CliError::Model {
        context: "influence".into(),
        reason: format!("no `{n}` run"),
    };
    let non = *all.get("nonlinear").ok_or_else(|| missing("nonlinear"))?;
    let lin = *all.get("linear").ok_or_else(|| missing("linear"))?;
    let mut rankings = Vec::new();
    for (k, (quantity, paper, statement)) in PAPER.iter().enumerate() {
        let mut ranked: Vec<(String, f64)> = CLASSES
            .iter()
            .filter_map(|(n, _)| {
                all.get(*n)
                    .map(|q| (n.to_string(), ((q.get(k) - non.get(k)) / non.get(k)).abs()))
            })
            .collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        let agrees = ranked
            .first()
            .is_some_and(|(n, _)| paper.contains(&n.as_str()));
        rankings.push(Ranking {
            quantity: quantity.to_string(),
            ranked,
            paper: paper.iter().map(|s| s.to_string()).collect(),
            statement: statement.to_string(),
            agrees,
        });
    }
    let variants = CLASSES
        .iter()
        .filter_map(|(n, _)| all.get(*n).map(|q| (n.to_string(), *q)))
        .collect();
    Ok(Influence {
        nonlinear: non,
        linear: lin,
        variants,
        rankings,
    })
}

/// Runs the command; returns the text for stdout.
pub fn run(sc: &Scenario, c: &Common, a: &InfluenceArgs) -> Result<String> {
    let inf = compute(sc, c)?;
    let json = serde_json::to_string_pretty(&inf).map_err(CliError::model("JSON"))? + "\n";
    if let Some(p) = &a.out {
        crate::output::write_atomic(p, json.as_bytes())?;
    }
    if a.json {
        return Ok(json);
    }
    let mut s = String::from(
        "effect of making one element class linear (|variant − nonlinear| / |nonlinear|), ranked\n",
    );
    for r in &inf.rankings {
        s += &format!(
            "{:<17} {}  | paper: {} [{}]\n",
            r.quantity,
            r.ranked
                .iter()
                .map(|(n, e)| format!("{n} {:.3}", e))
                .collect::<Vec<_>>()
                .join(" > "),
            r.paper.join(" + "),
            if r.agrees { "agrees" } else { "differs" }
        );
    }
    if let Some(p) = &a.out {
        s += &format!("wrote {}\n", p.display());
    }
    Ok(s)
}
