//! Passages: a track driven with a longitudinal motion by a set of tyres, and the
//! kinematic excitation h_w(t), ḣ_w(t), ḧ_w(t) under each tyre (the paper's eq. 20).
//!
//! The front axle moves as x_f(t) = x0 + v0·t + a·t²/2. A tyre `offset` m behind the
//! front axle is at x_w(t) = x_f(t) − offset on the road, so by the chain rule
//!
//! ```text
//! h_w = h(x_w),   ḣ_w = ẋ·h'(x_w),   ḧ_w = ẋ²·h''(x_w) + ẍ·h'(x_w).
//! ```
//!
//! **Braking to a stop.** With a < 0 the vehicle stops at t_s = −v0/a. It does not
//! reverse: for t ≥ t_s it stands at x_f(t_s) with ẋ = ẍ = 0 (the motion is clamped,
//! not an error). Symmetrically, with a > 0 the vehicle stood at rest at the parabola's
//! vertex for t < −v0/a. Times where the tyre is on a non-flat road and ẍ jumps
//! (start, stop) are breakpoints too.
//!
//! **Lookup.** For each tyre, [`Passage::new`] keeps only the profiles covering the
//! tyre's y, cuts the road at every support end into elementary intervals and stores
//! for each interval the profiles active on it (compressed rows), plus a uniform
//! bucket grid (four buckets per interval end) whose entries say where to search and
//! whether the road is flat all over the bucket. An evaluation reads one bucket entry
//! (and stops there on flat road), searches the few interval ends inside the bucket
//! and sums the active profiles: O(1 + k) expected for evenly spread obstacles,
//! O(log n + k) in the worst case, for n profiles of which k overlap at that point. Memory is
//! O(Σ intervals × overlap): linear for the usual sparse obstacles, quadratic only if
//! very many long profiles all overlap each other.

use crate::error::{RoadError, finite, non_negative};
use crate::profile::{Profile, ProfileSample};
use crate::track::Track;

/// Longitudinal motion of the front axle: x_front(t) = x0 + v0·t + a·t²/2
/// (m, m/s, m/s²), v0 > 0; see the module docs for braking to a stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Front-axle road position at t = 0 (m).
    pub x0: f64,
    /// Speed at t = 0 (m/s), > 0.
    pub v0: f64,
    /// Constant acceleration (m/s²), any finite value; < 0 brakes to a stop.
    pub accel: f64,
}

impl Motion {
    /// Constant speed `v` (m/s, > 0) from x0 = 0.
    pub fn constant(v: f64) -> Result<Motion, RoadError> {
        Motion::new(0.0, v, 0.0)
    }

    /// Constant speed `v_kmh` (km/h, > 0) from x0 = 0.
    pub fn constant_kmh(v_kmh: f64) -> Result<Motion, RoadError> {
        Motion::new(0.0, v_kmh / 3.6, 0.0)
    }

    /// General motion, checked: x0 and accel finite, v0 finite and > 0.
    pub fn new(x0: f64, v0: f64, accel: f64) -> Result<Motion, RoadError> {
        let m = Motion { x0, v0, accel };
        m.validate()?;
        Ok(m)
    }

    /// Check the fields (paths `motion.x0`, `motion.v0`, `motion.accel`).
    pub fn validate(&self) -> Result<(), RoadError> {
        finite("motion", "x0", self.x0)?;
        finite("motion", "accel", self.accel)?;
        finite("motion", "v0", self.v0)?;
        if self.v0 <= 0.0 {
            return Err(RoadError::invalid(
                "motion.v0",
                format!(
                    "{} m/s: the speed must be positive (the vehicle drives forward)",
                    self.v0
                ),
            ));
        }
        Ok(())
    }

    /// Time interval [t_lo, t_hi) during which the vehicle moves (ẋ > 0):
    /// (−∞, ∞) for a = 0, (−∞, −v0/a) when braking, [−v0/a, ∞) when accelerating.
    #[must_use]
    pub fn moving_interval(&self) -> (f64, f64) {
        let a = self.accel;
        if a > 0.0 {
            (-self.v0 / a, f64::INFINITY)
        } else if a < 0.0 {
            (f64::NEG_INFINITY, -self.v0 / a)
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        }
    }

    /// Front-axle position (m), speed (m/s) and acceleration (m/s²) at time t (s),
    /// clamped to rest outside the moving interval (right-continuous at its ends).
    #[inline]
    #[must_use]
    pub fn state(&self, t: f64) -> (f64, f64, f64) {
        if self.accel == 0.0 {
            return (self.x0 + self.v0 * t, self.v0, 0.0);
        }
        let (lo, hi) = self.moving_interval();
        if t >= lo && t < hi {
            (
                self.x0 + t * (self.v0 + 0.5 * self.accel * t),
                self.v0 + self.accel * t,
                self.accel,
            )
        } else {
            let tc = t.clamp(lo, hi);
            (self.x0 + tc * (self.v0 + 0.5 * self.accel * tc), 0.0, 0.0)
        }
    }

    /// The time (s) at which the front axle is at road position `x` (m): −∞ if it
    /// has always been beyond x (accelerating from rest beyond it), +∞ if it never gets
    /// there (stops before it).
    #[must_use]
    pub fn time_at(&self, x: f64) -> f64 {
        let d = x - self.x0;
        let a = self.accel;
        if a == 0.0 {
            return d / self.v0;
        }
        let disc = self.v0 * self.v0 + 2.0 * a * d;
        if disc < 0.0 {
            // Out of reach: behind the start (a > 0) or beyond the stop (a < 0).
            return if a > 0.0 {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
        }
        // Root of a/2·τ² + v0·τ − d = 0 on the forward branch, in the form that does
        // not cancel for small a.
        2.0 * d / (self.v0 + disc.sqrt())
    }
}

/// A tyre: `offset` m behind the front axle (≥ 0; front tyres 0, rear 5.70),
/// lateral position y (m, +left).
#[derive(Debug, Clone, PartialEq)]
pub struct Tyre {
    /// A name for reports (the trolleybus uses "1", "2", "31", "32", "41", "42").
    pub name: String,
    /// Distance behind the front axle (m), ≥ 0.
    pub offset: f64,
    /// Lateral position (m, +left).
    pub y: f64,
}

impl Tyre {
    /// A tyre named `name`, `offset` m behind the front axle, at lateral position `y` m.
    #[must_use]
    pub fn new(name: impl Into<String>, offset: f64, y: f64) -> Tyre {
        Tyre {
            name: name.into(),
            offset,
            y,
        }
    }
}

/// Kinematic excitation of one tyre: h (m), hd = ḣ (m/s), hdd = ḧ (m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Excitation {
    /// Road height under the tyre (m, positive up).
    pub h: f64,
    /// Its time derivative (m/s).
    pub hd: f64,
    /// Its second time derivative (m/s²).
    pub hdd: f64,
}

/// Per-tyre lookup structure (see the module docs).
#[derive(Debug, Clone)]
struct TyreIndex {
    /// Sorted finite support ends of the covering profiles (road x, m).
    /// Sorted finite support ends e_k of the covering profiles (road x, m), each with
    /// `start`: `active[cells[k].start..cells[k + 1].start]` are the profiles active on
    /// [e_k, e_{k+1}) (the last interval runs to +∞). One sentinel cell at the end.
    /// Edge and start share a cell so that a lookup touches one cache line, not two.
    cells: Vec<Cell>,
    active: Vec<u32>,
    /// Uniform bucket grid over `[edges[0], edges[m − 1]]`: `bucket[b]` is the number of
    /// edges ≤ the lower end of bucket b, so the search for x only looks inside its
    /// bucket (± one, against rounding). Expected O(1) for evenly spread obstacles,
    /// O(log n) in the worst case.
    bucket: Vec<u32>,
    bucket_lo: f64,
    bucket_inv_width: f64,
    breakpoints: Vec<f64>,
    support_times: Vec<(f64, f64)>,
    /// Indices of the profiles covering the tyre's y, in track order: with the offset,
    /// all that the rest of the index is built from.
    covering: Vec<u32>,
}

#[derive(Debug, Clone, Copy)]
struct Cell {
    edge: f64,
    start: u32,
}

/// A track driven with a motion by a set of tyres.
#[derive(Debug, Clone)]
pub struct Passage {
    track: Track,
    motion: Motion,
    tyres: Vec<Tyre>,
    index: Vec<TyreIndex>,
}

/// Breakpoint times closer than this (s) are merged.
const TIME_DEDUP: f64 = 1e-12;

impl Passage {
    /// Check track, motion and tyres and build each tyre's lookup structure.
    pub fn new(track: Track, motion: Motion, tyres: Vec<Tyre>) -> Result<Passage, RoadError> {
        track.validate()?;
        motion.validate()?;
        if track.obstacles.len() >= 1 << 29 {
            return Err(RoadError::invalid("obstacles", "2²⁹ or more obstacles"));
        }
        for (i, t) in tyres.iter().enumerate() {
            let p = format!("tyres[{i}]");
            non_negative(&p, "offset", t.offset, "m")?;
            finite(&p, "y", t.y)?;
        }
        let index: Vec<TyreIndex> = tyres
            .iter()
            .map(|t| build_index(&track, &motion, t))
            .collect();
        // Build the fast tables of the random roads some tyre drives over now, so the
        // first excitation does not pay for them.
        let mut used = vec![false; track.obstacles.len()];
        for ix in &index {
            for &j in &ix.covering {
                used[j as usize] = true;
            }
        }
        for (p, _) in track.obstacles.iter().zip(&used).filter(|(_, u)| **u) {
            p.shape.prepare();
        }
        Ok(Passage {
            track,
            motion,
            tyres,
            index,
        })
    }

    /// Profiles that no tyre crosses between times `t0` and `t1` (s) of the motion
    /// (see [`Track::unreached`]; the front axle's range is x(t0) … x(t1)).
    #[must_use]
    pub fn unreached(&self, t0: f64, t1: f64) -> Vec<(usize, crate::coverage::Unreached)> {
        let (x0, x1) = (self.motion.state(t0).0, self.motion.state(t1).0);
        self.track.unreached(&self.tyres, x0.min(x1), x0.max(x1))
    }

    /// The tyres, in the order given to [`Passage::new`].
    #[must_use]
    pub fn tyres(&self) -> &[Tyre] {
        &self.tyres
    }

    /// Index of the tyre called `name`.
    #[must_use]
    pub fn tyre_index(&self, name: &str) -> Option<usize> {
        self.tyres.iter().position(|t| t.name == name)
    }

    /// The track.
    #[must_use]
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The motion.
    #[must_use]
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Road height and x-derivatives under tyre `i` at road position `x` (m).
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[inline]
    #[must_use]
    pub fn profile_at(&self, i: usize, x: f64) -> ProfileSample {
        let ix = &self.index[i];
        let (a, b) = ix.active_range(x);
        let mut s = ProfileSample::FLAT;
        for &j in &ix.active[a..b] {
            let p = &self.track.obstacles[j as usize];
            s += p.shape.sample(x - p.x);
        }
        s
    }

    /// h, ḣ = ẋ·h', ḧ = ẋ²·h'' + ẍ·h' of tyre `i` at time t (s). O(log n) in the
    /// number of profiles (expected O(1) for evenly spread obstacles). Right-continuous
    /// in the road position x(t); exactly at a breakpoint time the rounding of x(t) can
    /// fall on either side of the jump — use [`Passage::excitation_after`] /
    /// [`Passage::excitation_before`] for the one-sided limits there.
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[inline]
    #[must_use]
    pub fn excitation(&self, i: usize, t: f64) -> Excitation {
        let (xf, v, a) = self.motion.state(t);
        let s = self.profile_at(i, xf - self.tyres[i].offset);
        Excitation {
            h: s.h,
            hd: v * s.dh,
            hdd: v * v * s.ddh + a * s.dh,
        }
    }

    /// The one-sided limit of [`Passage::excitation`] for τ → t⁺ (s): at a breakpoint
    /// time t_b from [`Passage::breakpoints`], x(t_b) may round to either side of the
    /// profile's jump, so this evaluates the road a few ulps (8ε·max(|x|, 1 m)) ahead
    /// of x(t) — the value *after* the jump; the shift changes h by ~1e-13·|h'| m.
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[must_use]
    pub fn excitation_after(&self, i: usize, t: f64) -> Excitation {
        self.excitation_shifted(i, t, 1.0)
    }

    /// The one-sided limit for τ → t⁻ (s), the value *before* a jump at t (see
    /// [`Passage::excitation_after`]).
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[must_use]
    pub fn excitation_before(&self, i: usize, t: f64) -> Excitation {
        self.excitation_shifted(i, t, -1.0)
    }

    fn excitation_shifted(&self, i: usize, t: f64, dir: f64) -> Excitation {
        let (xf, v, a) = self.motion.state(t);
        let x = xf - self.tyres[i].offset;
        let s = self.profile_at(i, x + dir * 8.0 * f64::EPSILON * x.abs().max(1.0));
        Excitation {
            h: s.h,
            hd: v * s.dh,
            hdd: v * v * s.ddh + a * s.dh,
        }
    }

    /// The excitation of every tyre at time t (s), written into `out` (its length must
    /// be at least the number of tyres; extra entries are left alone).
    pub fn excitations_into(&self, t: f64, out: &mut [Excitation]) {
        for (i, o) in out.iter_mut().enumerate().take(self.tyres.len()) {
            *o = self.excitation(i, t);
        }
    }

    /// Sorted, de-duplicated times (s) where h, ḣ or ḧ of tyre i jumps (finite only;
    /// a profile placed behind the starting position gives negative times).
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[must_use]
    pub fn breakpoints(&self, i: usize) -> &[f64] {
        &self.index[i].breakpoints
    }

    /// Breakpoints of all tyres merged, sorted, de-duplicated (within 1e-12 s).
    #[must_use]
    pub fn all_breakpoints(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self
            .index
            .iter()
            .flat_map(|ix| ix.breakpoints.iter().copied())
            .collect();
        sort_dedup(&mut v);
        v
    }

    /// Disjoint sorted time intervals [t0, t1] (s) during which tyre i is on a
    /// non-flat part of the road; outside them its h = ḣ = ḧ = 0 exactly. Bounds may be
    /// ±∞ (a step stays non-flat for ever; a vehicle that stops on a bump stays there).
    ///
    /// # Panics
    /// If `i >= self.tyres().len()`.
    #[must_use]
    pub fn support_times(&self, i: usize) -> &[(f64, f64)] {
        &self.index[i].support_times
    }

    /// Whether tyres `i` and `j` see the same excitation at every time: the same offset
    /// and the same covering profiles (e.g. both tyres of a rear twin when every
    /// profile spans the twin), so that [`Passage::excitation`], the breakpoints and the
    /// support times of both are identical, bit for bit. A sufficient test, not a
    /// necessary one: two tyres that happen to meet equal profiles placed differently
    /// are reported different.
    ///
    /// # Panics
    /// If `i` or `j` is `>= self.tyres().len()`.
    #[must_use]
    pub fn same_excitation(&self, i: usize, j: usize) -> bool {
        self.tyres[i].offset.to_bits() == self.tyres[j].offset.to_bits()
            && self.index[i].covering == self.index[j].covering
    }
}

/// Top bit of a bucket entry: the road is flat all over this bucket and its two
/// neighbours, so a lookup there can stop after one read.
const FLAT_BUCKET: u32 = 1 << 31;

impl TyreIndex {
    /// Bounds of the active-profile list at road position x (empty on flat road).
    #[inline]
    fn active_range(&self, x: f64) -> (usize, usize) {
        let m = self.cells.len() - 1;
        if m >= 2 && x >= self.cells[0].edge && x < self.cells[m - 1].edge {
            let nb = self.bucket.len() - 1;
            let b = (((x - self.bucket_lo) * self.bucket_inv_width) as usize).min(nb - 1);
            if self.bucket[b] & FLAT_BUCKET != 0 {
                return (0, 0);
            }
        }
        let k = self.locate(x);
        if k == 0 {
            return (0, 0);
        }
        (
            self.cells[k - 1].start as usize,
            self.cells[k].start as usize,
        )
    }

    /// Number of edges ≤ x (0 for NaN), i.e. a binary search for x in the edges.
    #[inline]
    fn locate(&self, x: f64) -> usize {
        let m = self.cells.len() - 1;
        if m == 0 || x.is_nan() || x < self.cells[0].edge {
            return 0;
        }
        if x >= self.cells[m - 1].edge {
            return m;
        }
        let nb = self.bucket.len() - 1;
        // In range: 0 ≤ (x − lo)·inv < nb up to rounding, hence the ± 1 bucket below.
        let b = (((x - self.bucket_lo) * self.bucket_inv_width) as usize).min(nb - 1);
        let lo = (self.bucket[b.saturating_sub(1)] & !FLAT_BUCKET) as usize;
        let hi = (self.bucket[(b + 2).min(nb)] & !FLAT_BUCKET) as usize;
        lo + self.cells[lo..hi].partition_point(|c| c.edge <= x)
    }
}

fn sort_dedup(v: &mut Vec<f64>) {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|b, a| (*b - *a).abs() <= TIME_DEDUP);
}

fn build_index(track: &Track, motion: &Motion, tyre: &Tyre) -> TyreIndex {
    let covering: Vec<(u32, f64, f64)> = track
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, p)| p.lateral.covers(tyre.y))
        .map(|(j, p)| {
            let (s, e) = p.road_support();
            (j as u32, s, e)
        })
        .collect();

    // Elementary intervals between all finite support ends.
    let mut edges: Vec<f64> = covering
        .iter()
        .flat_map(|&(_, s, e)| [s, e])
        .filter(|x| x.is_finite())
        .collect();
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let m = edges.len();
    let pos = |x: f64| {
        if x.is_finite() {
            edges.partition_point(|&e| e < x)
        } else if x < 0.0 {
            0
        } else {
            m
        }
    };
    // Count, then fill (compressed rows).
    let mut count = vec![0u32; m + 1];
    for &(_, s, e) in &covering {
        for k in pos(s)..pos(e) {
            count[k] += 1;
        }
    }
    let mut start = vec![0u32; m + 1];
    for k in 0..m {
        start[k + 1] = start[k] + count[k];
    }
    let mut fill = start.clone();
    let mut active = vec![0u32; start[m] as usize];
    for &(j, s, e) in &covering {
        for k in pos(s)..pos(e) {
            active[fill[k] as usize] = j;
            fill[k] += 1;
        }
    }

    // Breakpoint times: every profile breakpoint, plus the motion's start/stop when the
    // tyre stands on a slope then (ẍ·h' jumps).
    let mut breakpoints = Vec::new();
    for &(j, _, _) in &covering {
        let p = &track.obstacles[j as usize];
        for u in p.shape.breakpoints() {
            let t = motion.time_at(p.x + u + tyre.offset);
            if t.is_finite() {
                breakpoints.push(t);
            }
        }
    }
    let (lo, hi) = motion.moving_interval();
    for t in [lo, hi] {
        if t.is_finite() {
            let x = motion.state(t).0 - tyre.offset;
            if covering.iter().any(|&(_, s, e)| s <= x && x < e) {
                breakpoints.push(t);
            }
        }
    }
    sort_dedup(&mut breakpoints);

    // Support intervals in time, merged.
    let mut iv: Vec<(f64, f64)> = covering
        .iter()
        .map(|&(_, s, e)| {
            (
                motion.time_at(s + tyre.offset),
                if e.is_finite() {
                    motion.time_at(e + tyre.offset)
                } else {
                    f64::INFINITY
                },
            )
        })
        .filter(|&(a, b)| a < b)
        .collect();
    iv.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut support_times: Vec<(f64, f64)> = Vec::with_capacity(iv.len());
    for (a, b) in iv {
        match support_times.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => support_times.push((a, b)),
        }
    }

    // Bucket grid with four buckets per edge; a bucket is flagged flat when no interval
    // with active profiles meets it or its neighbours (± 1 bucket covers the rounding
    // of the bucket index), so most flat-road lookups read one entry.
    let (bucket_lo, bucket_inv_width, bucket) = if m >= 2 {
        let (lo, hi) = (edges[0], edges[m - 1]);
        let nb = 4 * m;
        let width = (hi - lo) / nb as f64;
        // nonempty[k]: intervals 0..k with active profiles (prefix count).
        let mut nonempty = vec![0u32; m + 1];
        for k in 0..m {
            nonempty[k + 1] = nonempty[k] + u32::from(start[k + 1] > start[k]);
        }
        let mut bucket: Vec<u32> = (0..nb)
            .map(|b| {
                let count = edges.partition_point(|&e| e <= lo + b as f64 * width);
                let a = lo + (b as f64 - 1.0) * width;
                let z = lo + (b as f64 + 2.0) * width;
                // Intervals meeting [a, z): from the one containing a to the one just
                // below z (interval k is [e_k, e_{k+1}); before e_0 is flat).
                let first = edges.partition_point(|&e| e <= a).saturating_sub(1);
                let last = edges.partition_point(|&e| e < z);
                let busy = last > first && nonempty[last.min(m)] > nonempty[first];
                count as u32 | if busy { 0 } else { FLAT_BUCKET }
            })
            .collect();
        bucket.push(m as u32);
        (lo, 1.0 / width, bucket)
    } else {
        (0.0, 0.0, vec![0, m as u32])
    };

    let mut cells: Vec<Cell> = edges
        .iter()
        .zip(&start)
        .map(|(&edge, &start)| Cell { edge, start })
        .collect();
    cells.push(Cell {
        edge: f64::INFINITY,
        start: start[m],
    });

    TyreIndex {
        cells,
        active,
        bucket,
        bucket_lo,
        bucket_inv_width,
        breakpoints,
        support_times,
        covering: covering.iter().map(|&(j, _, _)| j).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Shape;
    use crate::track::{Lateral, Placed};

    #[test]
    fn twin_tyres_share_their_excitation_and_nothing_else_does() {
        let p = crate::samples::skoda_passage_40kmh();
        let n = p.tyres().len();
        // Tyres 1, 2, 31, 32, 41, 42: only the rear twins (2, 3) and (4, 5) pair up.
        for i in 0..n {
            for j in 0..n {
                let expect = i == j || (i / 2 == j / 2 && i >= 2);
                assert_eq!(p.same_excitation(i, j), expect, "tyres {i}, {j}");
                if expect {
                    assert_eq!(p.breakpoints(i), p.breakpoints(j));
                    assert_eq!(p.support_times(i), p.support_times(j));
                    for k in 0..2000 {
                        let t = k as f64 * 3e-3;
                        assert_eq!(p.excitation(i, t), p.excitation(j, t), "t = {t}");
                    }
                }
            }
        }
        // An obstacle that covers only one tyre of a twin separates them.
        let mut track = Track::skoda_vyzkum();
        track.obstacles.push(Placed {
            x: 70.0,
            lateral: Lateral::Interval {
                y_min: 0.9,
                y_max: 1.2,
            },
            shape: Shape::obstacle_ii(),
        });
        let q = Passage::new(
            track,
            Motion::constant(10.0).unwrap(),
            crate::samples::trolleybus_tyres(),
        )
        .unwrap();
        assert!(!q.same_excitation(2, 3));
        assert!(q.same_excitation(4, 5));
    }

    #[test]
    fn bucket_lookup_equals_binary_search_on_clustered_edges() {
        // 500 small bumps in 5 m, one far away, one with a step (unbounded support):
        // the bucket grid is very uneven, the answer must still be the binary search's.
        let mut obstacles: Vec<Placed> = (0..500)
            .map(|k| Placed {
                x: k as f64 * 0.01,
                lateral: Lateral::Both,
                shape: Shape::haversine(0.01, 0.013 + 0.001 * (k % 7) as f64).unwrap(),
            })
            .collect();
        obstacles.push(Placed {
            x: 1.0e5,
            lateral: Lateral::Both,
            shape: Shape::obstacle_ii(),
        });
        obstacles.push(Placed {
            x: 3.0,
            lateral: Lateral::Both,
            shape: Shape::step(0.05, 0.1).unwrap(),
        });
        let track = Track {
            name: "clustered".into(),
            obstacles,
        };
        let p = Passage::new(
            track,
            Motion::constant(1.0).unwrap(),
            vec![Tyre::new("a", 0.0, 0.0)],
        )
        .unwrap();
        let ix = &p.index[0];
        let edges: Vec<f64> = ix.cells[..ix.cells.len() - 1]
            .iter()
            .map(|c| c.edge)
            .collect();
        let mut xs: Vec<f64> = edges.clone();
        xs.extend(edges.iter().map(|e| e + 1e-13));
        xs.extend(edges.iter().map(|e| e - 1e-13));
        xs.extend((0..10_000).map(|k| -1.0 + k as f64 * 1.1e1));
        xs.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 2e5]);
        for x in xs {
            let expect = if x.is_nan() {
                0
            } else {
                edges.partition_point(|&e| e <= x)
            };
            assert_eq!(ix.locate(x), expect, "x = {x}");
            // The flat-bucket shortcut never hides an active profile.
            let (a, b) = ix.active_range(x);
            let (ra, rb) = if expect == 0 {
                (0, 0)
            } else {
                (
                    ix.cells[expect - 1].start as usize,
                    ix.cells[expect].start as usize,
                )
            };
            assert_eq!(&ix.active[a..b], &ix.active[ra..rb], "x = {x}");
        }
    }
}
#[cfg(test)]
mod layout {
    /// The lookup reads one `Placed` per active profile: keep it within about one
    /// cache line (big shape data is boxed).
    #[test]
    fn placed_profiles_stay_small() {
        assert!(std::mem::size_of::<crate::Shape>() <= 48);
        assert!(std::mem::size_of::<crate::Placed>() <= 80);
    }
}
