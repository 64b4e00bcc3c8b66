//! Force laws of the suspension elements and the model variants.
//!
//! - Air spring: force F(x) (N, pushing the ends apart) of the compression x
//!   from design height (m), from its table, plus the bump stop
//!   `k1·u + k2·u²` (u = x − bump_at > 0) and the rebound stop `k·u`
//!   (u = −x − rebound_at > 0), which pulls the ends together.
//! - Damper: force (N, resisting) of the extension rate v (m/s) from its table;
//!   the linear equivalent is the sheet's rule
//!   `b = (|F(+v_ref)| + |F(−v_ref)|) / 2 / v_ref`, v_ref = 0.3 m/s.
//! - Tyre: radial force `k1·δ + k2·δ² + c·δ̇` for deflection δ > 0, never
//!   negative; zero after lift-off.
//!
//! Linear equivalents of springs and tyres are tangents at static equilibrium:
//! `F_lin(x) = F(x_eq) + F'(x_eq)·(x − x_eq)`, so the linear model has the same
//! equilibrium as the nonlinear one.

use std::fmt;
use std::str::FromStr;

use crate::data::{StopsData, TableData, TyreModelData};
use crate::error::TrolleybusError;
use crate::table::Characteristic;

/// Reference rate of the sheet's linear damper rule (m/s).
pub const DAMPER_REFERENCE_RATE: f64 = 0.3;

/// A model variant: which element classes keep their nonlinear law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Variant {
    /// Tables, stops, tyre lift-off (the paper's multibody model).
    Nonlinear,
    /// Every characteristic linear as the sheet defines it, bilateral tyres, no stops.
    Linear,
    /// Nonlinear except the dampers (linear, sheet's rule).
    LinearDampers,
    /// Nonlinear except the air springs (tangent at equilibrium, no stops).
    LinearAirSprings,
    /// Nonlinear except the tyre radial stiffness (tangent at equilibrium; lift-off kept).
    LinearTyreStiffness,
    /// Nonlinear except that the tyres never leave the road (bilateral).
    NoLiftOff,
}

/// Which element classes are linearised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Linearity {
    /// Dampers linear.
    pub dampers: bool,
    /// Air springs linear, stops removed.
    pub air_springs: bool,
    /// Tyre stiffness linear.
    pub tyre_stiffness: bool,
    /// Tyres bilateral (no lift-off).
    pub bilateral_tyres: bool,
}

impl Variant {
    /// All variants, nonlinear first.
    pub const ALL: [Variant; 6] = [
        Variant::Nonlinear,
        Variant::Linear,
        Variant::LinearDampers,
        Variant::LinearAirSprings,
        Variant::LinearTyreStiffness,
        Variant::NoLiftOff,
    ];

    /// What is linear in this variant.
    #[must_use]
    pub fn linearity(self) -> Linearity {
        let mut l = Linearity::default();
        match self {
            Variant::Nonlinear => {}
            Variant::Linear => {
                l = Linearity {
                    dampers: true,
                    air_springs: true,
                    tyre_stiffness: true,
                    bilateral_tyres: true,
                }
            }
            Variant::LinearDampers => l.dampers = true,
            Variant::LinearAirSprings => l.air_springs = true,
            Variant::LinearTyreStiffness => l.tyre_stiffness = true,
            Variant::NoLiftOff => l.bilateral_tyres = true,
        }
        l
    }

    /// Kebab-case name (`nonlinear`, `linear`, `linear-dampers`, …).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Variant::Nonlinear => "nonlinear",
            Variant::Linear => "linear",
            Variant::LinearDampers => "linear-dampers",
            Variant::LinearAirSprings => "linear-air-springs",
            Variant::LinearTyreStiffness => "linear-tyre-stiffness",
            Variant::NoLiftOff => "no-lift-off",
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Variant {
    type Err = TrolleybusError;
    fn from_str(s: &str) -> Result<Variant, TrolleybusError> {
        Variant::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: "variant".to_string(),
                name: format!(
                    "{s} (known: {})",
                    Variant::ALL.map(Variant::name).join(", ")
                ),
            })
    }
}

/// Nonlinear air spring with stops.
#[derive(Debug, Clone, PartialEq)]
pub struct AirSpringLaw {
    table: Characteristic,
    stops: StopsData,
}

impl AirSpringLaw {
    /// From its table and the shared stops.
    #[must_use]
    pub fn new(table: &TableData, stops: &StopsData) -> AirSpringLaw {
        AirSpringLaw {
            table: Characteristic::new(table),
            stops: stops.clone(),
        }
    }

    /// Force (N, pushing apart) and stiffness dF/dx (N/m) at compression x (m).
    #[must_use]
    pub fn force(&self, x: f64) -> (f64, f64) {
        let (mut f, mut k) = self.table.eval(x);
        let s = &self.stops;
        let u = x - s.bump_at;
        if u > 0.0 {
            f += s.bump_k1 * u + s.bump_k2 * u * u;
            k += s.bump_k1 + 2.0 * s.bump_k2 * u;
        }
        let r = -x - s.rebound_at;
        if r > 0.0 {
            f -= s.rebound_k * r;
            k += s.rebound_k;
        }
        (f, k)
    }

    /// Table force only (no stops) and its slope.
    #[must_use]
    pub fn table_force(&self, x: f64) -> (f64, f64) {
        self.table.eval(x)
    }
}

/// Damper law from its table.
#[derive(Debug, Clone, PartialEq)]
pub struct DamperLaw {
    table: Characteristic,
}

impl DamperLaw {
    /// From its table (x = extension rate, m/s).
    #[must_use]
    pub fn new(table: &TableData) -> DamperLaw {
        DamperLaw {
            table: Characteristic::new(table),
        }
    }

    /// Resisting force (N) at extension rate v (m/s).
    #[must_use]
    pub fn force(&self, v: f64) -> f64 {
        self.table.eval(v).0
    }

    /// The sheet's linear equivalent (N·s/m): mean of |F(+v_ref)| and |F(−v_ref)|, over v_ref.
    #[must_use]
    pub fn linear_coefficient(&self) -> f64 {
        let v = DAMPER_REFERENCE_RATE;
        (self.force(v).abs() + self.force(-v).abs()) / 2.0 / v
    }
}

/// Radial tyre law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreLaw {
    /// Linear coefficient (N/m).
    pub k1: f64,
    /// Quadratic coefficient (N/m²).
    pub k2: f64,
    /// Damping (N·s/m).
    pub damping: f64,
}

impl TyreLaw {
    /// From the data.
    #[must_use]
    pub fn new(m: &TyreModelData) -> TyreLaw {
        TyreLaw {
            k1: m.k1,
            k2: m.k2,
            damping: m.damping,
        }
    }

    /// Elastic force (N) and stiffness (N/m) at deflection δ (m); zero when δ ≤ 0.
    #[must_use]
    pub fn elastic(&self, delta: f64) -> (f64, f64) {
        if delta <= 0.0 {
            (0.0, 0.0)
        } else {
            (
                self.k1 * delta + self.k2 * delta * delta,
                self.k1 + 2.0 * self.k2 * delta,
            )
        }
    }

    /// Deflection (m) carrying the load `f` (N ≥ 0): the positive root of k2 δ² + k1 δ = f.
    #[must_use]
    pub fn deflection_for(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        if self.k2 == 0.0 {
            return f / self.k1;
        }
        // Cancellation-free form of (−k1 + √(k1² + 4 k2 f)) / (2 k2).
        2.0 * f / (self.k1 + (self.k1 * self.k1 + 4.0 * self.k2 * f).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::VehicleData;

    fn data() -> VehicleData {
        VehicleData::skoda_21tr().expect("reference data")
    }

    #[test]
    fn damper_rule_gives_the_sheets_linear_coefficients() {
        let d = data();
        let front = DamperLaw::new(&d.tables["damper_front"]).linear_coefficient();
        let rear = DamperLaw::new(&d.tables["damper_rear"]).linear_coefficient();
        // Independent arithmetic on the sheet's numbers: (3.0 + 1.2)/2/0.3 kN·s/m and
        // (2.4 + 0.95)/2/0.3; 1e-9 relative is round-off.
        assert!((front - 4200.0 / 2.0 / 0.3).abs() < 1e-9 * front);
        assert!((rear - 3350.0 / 2.0 / 0.3).abs() < 1e-9 * rear);
    }

    #[test]
    fn air_spring_tangent_matches_the_polytropic_law_at_design_height() {
        let d = data();
        let law = AirSpringLaw::new(&d.tables["air_spring_front"], &d.air_spring_stops);
        // Polytropic bellows F = F0 (V0/(V0 − A x))^n, A = 0.040 m², n = 1.3, with V0
        // fitted to the table point at x = +20 mm: V0 = A x / (1 − (F0/F)^(1/n)).
        let (a, n, f0) = (0.040_f64, 1.3_f64, 15_900.0_f64);
        let v0 = a * 0.020 / (1.0 - (f0 / 17_656.0_f64).powf(1.0 / n));
        let k_poly = f0 * n * a / v0;
        let (_, k) = law.force(0.0);
        // The interpolant's slope at a node is a harmonic mean of the secants
        // (Fritsch–Carlson), not the exact derivative: 1 % covers that on a
        // 10 mm grid of a curve whose slope changes ~7 % per 10 mm.
        assert!((k - k_poly).abs() < 0.01 * k_poly, "{k} vs {k_poly}");
    }

    #[test]
    fn stops_engage_beyond_their_travel_only() {
        let d = data();
        let law = AirSpringLaw::new(&d.tables["air_spring_rear"], &d.air_spring_stops);
        let (f_in, _) = law.force(0.069);
        let (t_in, _) = law.table_force(0.069);
        assert!((f_in - t_in).abs() < 1e-9);
        let (f, _) = law.force(0.080);
        let (t, _) = law.table_force(0.080);
        // 10 mm into the bump stop: 1e6·0.01 + 5e7·1e-4 = 15 kN extra.
        assert!((f - t - 15_000.0).abs() < 1e-6);
        let (f, _) = law.force(-0.090);
        let (t, _) = law.table_force(-0.090);
        assert!((f - t + 30_000.0).abs() < 1e-6);
    }

    #[test]
    fn tyre_deflection_inverts_the_force_law() {
        let d = data();
        let law = TyreLaw::new(&d.tyre_models["front"]);
        for f in [0.0, 1.0, 19_620.0, 1e5] {
            let delta = law.deflection_for(f);
            // Quadratic solved in closed form; 1e-9 relative is round-off.
            assert!((law.elastic(delta).0 - f).abs() <= 1e-9 * f.max(1.0));
        }
        // The sheet's static deflection: a 2 000 kg axle half → ≈ 22.1 mm.
        assert!((law.deflection_for(2000.0 * 9.81) - 0.0221).abs() < 1e-4);
    }

    #[test]
    fn variant_names_round_trip() {
        for v in Variant::ALL {
            assert_eq!(v.name().parse::<Variant>().ok(), Some(v));
        }
        assert!("quadratic".parse::<Variant>().is_err());
    }
}
