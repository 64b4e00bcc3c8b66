//! Optional: the geometric envelope of a rigid wheel rolling over a profile.
//!
//! The paper (and every [`crate::Passage`] by default) uses *point contact*: the tyre
//! follows h(x) under its centre. A rigid wheel of radius r instead carries its centre
//! at height
//!
//! ```text
//! z(x) = max over |ξ − x| ≤ r of [ h(ξ) + √(r² − (ξ − x)²) ],
//! ```
//!
//! and the *effective profile* is h_e(x) = z(x) − r: what the wheel centre sees. It
//! starts before the obstacle (the wheel touches its flank early), is longer and
//! gentler, and bridges holes narrower than the wheel. This is what point contact
//! misses.
//!
//! * For a **circular segment** (h, R) the envelope is exact and closed form: the
//!   wheel centre runs on the circle of radius R + r about the segment's centre, so
//!   h_e is the circular segment (h, R + r). (Proof: the foot of the normal from the
//!   wheel centre to the arc lies on the arc wherever that circle is above r, since
//!   h(2(R + r) − h) ≤ h(2R − h)(R + r)²/R² for R > h; the segment's edges are concave
//!   corners that the wheel cannot touch.)
//! * For every other bounded shape it is computed numerically on a grid over
//!   [u₀ − r, u₁ + r] (maximum over a ξ grid plus the shape's breakpoints, refined by a
//!   golden-section search) and returned as a PCHIP [`crate::Tabulated`] profile whose
//!   derivatives are exact for that interpolant; its error against the true envelope
//!   is O(Δx·|jump of h_e'|) at kinks and O(Δx³) elsewhere.
//! * Steps (unbounded support) are not supported: a typed error.

use crate::error::{RoadError, positive};
use crate::profile::{Profile, Shape};
use crate::tabulated::{Interpolation, Tabulated};
use crate::track::{Placed, Track};

/// Default number of grid nodes of a numerical envelope.
pub const DEFAULT_NODES: usize = 2001;

/// The envelope of a rigid wheel of radius `radius` (m, > 0) over `shape` as a new
/// profile in the same local coordinate: closed form for circular segments, numerical
/// ([`DEFAULT_NODES`] nodes) otherwise.
pub fn wheel_envelope(shape: &Shape, radius: f64) -> Result<Shape, RoadError> {
    positive("", "wheel_radius", radius, "m")?;
    match *shape {
        Shape::CircularSegment { height, radius: r0 } => Ok(Shape::CircularSegment {
            height,
            radius: r0 + radius,
        }),
        _ => numeric_wheel_envelope(shape, radius, DEFAULT_NODES).map(Shape::Tabulated),
    }
}

/// The envelope computed numerically on `nodes` (≥ 3) equally spaced points over
/// [u₀ − r, u₁ + r], as a PCHIP table (also usable on circular segments, to check the
/// closed form).
pub fn numeric_wheel_envelope(
    shape: &Shape,
    radius: f64,
    nodes: usize,
) -> Result<Tabulated, RoadError> {
    positive("", "wheel_radius", radius, "m")?;
    shape.validate("")?;
    let (u0, u1) = shape.support();
    if !u1.is_finite() {
        return Err(RoadError::invalid(
            "type",
            format!(
                "the wheel envelope of a \"{}\" (unbounded support) is not implemented",
                shape.type_name()
            ),
        ));
    }
    if nodes < 3 {
        return Err(RoadError::invalid(
            "nodes",
            format!("{nodes}: need at least 3"),
        ));
    }
    let r = radius;
    let (x0, x1) = (u0 - r, u1 + r);
    let dx = (x1 - x0) / (nodes - 1) as f64;
    // ξ grid on the support at the node spacing, plus the breakpoints (corners).
    let m = (((u1 - u0) / dx).ceil() as usize).max(2) + 1;
    let mut xi: Vec<f64> = (0..m)
        .map(|k| u0 + (u1 - u0) * k as f64 / (m - 1) as f64)
        .collect();
    xi.extend(shape.breakpoints());
    xi.sort_by(f64::total_cmp);
    xi.dedup();
    let hs: Vec<f64> = xi.iter().map(|&s| shape.sample(s).h).collect();
    let lift = |s: f64, x: f64| {
        let d = s - x;
        shape.sample(s).h + (r * r - d * d).max(0.0).sqrt()
    };
    let mut xs = Vec::with_capacity(nodes);
    let mut he = Vec::with_capacity(nodes);
    for j in 0..nodes {
        let x = if j == nodes - 1 {
            x1
        } else {
            x0 + j as f64 * dx
        };
        // The flat road on either side of the support (left limit h = 0 at u₀).
        let mut best = if x < u0 || x >= u1 {
            r
        } else {
            let d = (x - u0).min(u1 - x);
            if d <= r {
                (r * r - d * d).sqrt()
            } else {
                f64::NEG_INFINITY
            }
        };
        let lo = xi.partition_point(|&s| s < x - r);
        let hi = xi.partition_point(|&s| s <= x + r);
        let mut arg = None;
        for k in lo..hi {
            let d = xi[k] - x;
            let g = hs[k] + (r * r - d * d).max(0.0).sqrt();
            if g > best {
                best = g;
                arg = Some(k);
            }
        }
        if let Some(k) = arg {
            // Golden-section refinement between the neighbours of the best grid point.
            let (mut a, mut b) = (
                xi[k.saturating_sub(1).max(lo)].max(x - r),
                xi[(k + 1).min(hi.saturating_sub(1))].min(x + r),
            );
            let g = 0.618_033_988_749_894_9;
            for _ in 0..40 {
                let (c, d) = (b - g * (b - a), a + g * (b - a));
                if lift(c, x) > lift(d, x) {
                    b = d;
                } else {
                    a = c;
                }
            }
            best = best.max(lift(0.5 * (a + b), x));
        }
        xs.push(x);
        he.push(best - r);
    }
    Tabulated::new(xs, he, Interpolation::Pchip)
}

impl Track {
    /// A copy of the track in which every profile is replaced by the envelope of a rigid
    /// wheel of radius `radius` (m): drive it with point contact to get rigid-wheel
    /// contact. Off unless called; errors name the obstacle.
    pub fn with_wheel_envelope(&self, radius: f64) -> Result<Track, RoadError> {
        let obstacles = self
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let shape = wheel_envelope(&p.shape, radius).map_err(|e| match e {
                    RoadError::InvalidParameter { path, reason } => RoadError::InvalidParameter {
                        path: format!("obstacles[{i}].{path}"),
                        reason,
                    },
                    other => other,
                })?;
                Ok(Placed {
                    x: p.x,
                    lateral: p.lateral,
                    shape,
                })
            })
            .collect::<Result<Vec<_>, RoadError>>()?;
        Ok(Track {
            name: format!("{} (rigid wheel r = {radius} m)", self.name),
            obstacles,
        })
    }
}
