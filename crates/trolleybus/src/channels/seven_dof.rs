//! The 7-DOF model's channels ([`seven()`], [`seven_rows`]): `linear7`'s exact
//! q, q̇, q̈ and its own linear elements, plus the lumped vehicle's static loads.

use super::{Channel, Layout, Quantity, select};
use crate::error::TrolleybusError;
use crate::model::{Histories, PAPER_OUTPUTS, PAPER_UNITS};

/// The 7-DOF model's response over a passage with the paper's columns
/// ([`PAPER_OUTPUTS`]) followed by the channels `names` (any of
/// [`Layout::seven_channels`], or `all`), from rest at static equilibrium at
/// t = 0. `layout` gives the points and static loads (e.g.
/// [`Trolleybus::layout`](crate::Trolleybus::layout) or [`Layout::new`] of the data the model was derived
/// from); `stats` and `events` of the result are empty.
///
/// # Errors
/// [`TrolleybusError::UnknownChannel`] for a name the 7-DOF model does not
/// compute (the message lists the valid ones); [`TrolleybusError::MissingItem`]
/// if the model lacks an element of the layout; `linear7` errors (passage
/// tyres that are not the model's, bad times).
pub fn seven(
    model: &linear7::Model,
    layout: &Layout,
    passage: &road::Passage,
    times: &[f64],
    names: &[&str],
) -> Result<Histories, TrolleybusError> {
    let (cols, units) = seven_columns(layout, names)?;
    crate::run::collect_rows(cols, units, times.len(), |sink| {
        seven_rows(model, layout, passage, times, names, sink)?;
        Ok(crate::RunSummary::default())
    })
}

/// The 7-DOF model's channels `names` of a layout (those a 29-body model
/// computes only are refused).
fn seven_selection(
    layout: &Layout,
    names: &[&str],
) -> Result<Vec<(Channel, Quantity)>, TrolleybusError> {
    let entries: Vec<_> = layout
        .entries()
        .into_iter()
        .filter(|(c, _)| c.models.linear())
        .collect();
    select(entries, names, "7-DOF model")
}

/// Names and units of the columns of [`seven()`] and [`seven_rows`] for the
/// channels `names`.
///
/// # Errors
/// [`TrolleybusError::UnknownChannel`] as [`seven()`].
pub fn seven_columns(
    layout: &Layout,
    names: &[&str],
) -> Result<(Vec<String>, Vec<String>), TrolleybusError> {
    let sel = seven_selection(layout, names)?;
    let mut cols: Vec<String> = PAPER_OUTPUTS.iter().map(|s| s.to_string()).collect();
    let mut units: Vec<String> = PAPER_UNITS.iter().map(|s| s.to_string()).collect();
    cols.extend(sel.iter().map(|(c, _)| c.name.clone()));
    units.extend(sel.iter().map(|(c, _)| c.unit.to_string()));
    Ok((cols, units))
}

/// As [`seven()`], each sample handed to `sink` as it is computed (time, row of
/// the columns [`seven_columns`]) instead of collected: memory is bounded by
/// the 7-DOF response's block, not by `times`. The first error of `sink` ends
/// the run and is returned.
///
/// # Errors
/// As [`seven()`], and `sink`'s.
pub fn seven_rows<'t, E: From<TrolleybusError>>(
    model: &linear7::Model,
    layout: &Layout,
    passage: &road::Passage,
    times: impl Into<road::Times<'t>>,
    names: &[&str],
    mut sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    let sel = seven_selection(layout, names).map_err(E::from)?;
    let element = |name: &str| -> Result<&linear7::assemble::Element, TrolleybusError> {
        model
            .element_index(name)
            .and_then(|i| model.matrices.elements.get(i))
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: "7-DOF model".to_string(),
                name: format!("element `{name}`"),
            })
    };
    // Resolve every element before the (costly) response.
    let mut elements = Vec::with_capacity(sel.len());
    for (_, q) in &sel {
        elements.push(match *q {
            Quantity::TyreForce(i) => Some(element(&layout.tyres[i].linear7).map_err(E::from)?),
            Quantity::SpringTravel(i) | Quantity::SpringForce(i) => {
                Some(element(&layout.springs[i].linear7).map_err(E::from)?)
            }
            Quantity::DamperRate(i) | Quantity::DamperForce(i) => {
                Some(element(&layout.dampers[i].linear7).map_err(E::from)?)
            }
            _ => None,
        });
    }
    let need_rates = sel.iter().any(|(_, q)| {
        !matches!(
            q,
            Quantity::SpringTravel(_) | Quantity::SpringForce(_) | Quantity::TyreContact(_)
        )
    });
    let dot = |c: &[f64; 7], q: &[f64; 7]| c.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
    let (cx, cy) = (model.params.cog_x, model.params.cog_y);
    let mut row = Vec::with_capacity(7 + sel.len());
    let mut failed: Option<E> = None;
    let blocks = model.response_blocks(passage, times, need_rates, 4096, &mut |first, resp| {
        for l in 0..resp.t.len() {
            let k = first + l;
            let (qk, qdk, qddk) = (
                &resp.q[l],
                resp.qd.get(l).copied().unwrap_or([0.0; 7]),
                resp.qdd.get(l).copied().unwrap_or([0.0; 7]),
            );
            row.clear();
            row.extend_from_slice(qk);
            for ((_, q), el) in sel.iter().zip(&elements) {
                row.push(match (*q, el) {
                    (Quantity::PointAz(i), _) => {
                        let p = layout.points[i].position;
                        // w = z − x θ + y φ about the sprung CoG.
                        qddk[2] - (p[0] - cx) * qddk[1] + (p[1] - cy) * qddk[0]
                    }
                    (Quantity::RollAcc, _) => qddk[0],
                    (Quantity::PitchAcc, _) => qddk[1],
                    (Quantity::TyreContact(_), _) => 1.0,
                    (Quantity::TyreForce(i), Some(e)) => {
                        let (h, hd) = e.tyre.map_or((0.0, 0.0), |w| resp.road(w, k));
                        // Δ = a·q − h (extension); the road pushes up by −(kΔ + bΔ̇).
                        let d = dot(&e.c, qk) - h;
                        let dd = dot(&e.c, &qdk) - hd;
                        layout.tyres[i].static_force - e.k * d - e.b * dd
                    }
                    (Quantity::SpringTravel(_), Some(e)) => -dot(&e.c, qk),
                    (Quantity::SpringForce(i), Some(e)) => {
                        layout.springs[i].static_force - e.k * dot(&e.c, qk)
                    }
                    (Quantity::DamperRate(_), Some(e)) => -dot(&e.c, &qdk),
                    (Quantity::DamperForce(_), Some(e)) => -e.b * dot(&e.c, &qdk),
                    // Stops are 29-body only (filtered above); an element-less
                    // element quantity cannot be selected.
                    _ => f64::NAN,
                });
            }
            if let Err(e) = sink(resp.t[l], &row) {
                failed = Some(e);
                return std::ops::ControlFlow::Break(());
            }
        }
        std::ops::ControlFlow::Continue(())
    });
    if let Some(e) = failed {
        return Err(e);
    }
    blocks.map_err(|e| E::from(TrolleybusError::from(e)))
}
