//! The hybrid state of the tyres: deflections, event functions and the
//! contact flags they switch.

use crate::elements::ElementKind;
use crate::solve::system::System;

impl System {
    /// Tyre deflections δ (m, compression positive) at (t, y) into `g` (event order).
    pub fn tyre_deflections(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        let n = self.dof();
        if y.len() != self.dim() {
            return;
        }
        let zero = &y[n..2 * n];
        self.ws.kinematics(&self.model, &y[..n], zero);
        for (slot, &e) in self.model.tyres.iter().enumerate() {
            if let ElementKind::Tyre(tyre) = &self.model.elements[e].kind {
                let (h, _) = self.road_height(slot, t);
                if slot < g.len() {
                    g[slot] = tyre.deflection(&self.ws, h);
                }
            }
        }
    }

    /// Event functions of the tyres: the deflection δ of tyres that may lift
    /// off, a constant 1 for bilateral ones (which never switch).
    ///
    /// A deflection of exactly zero carries no sign, and an integrator looking for
    /// a sign change would never see the tyre leave it. It is reported on the side
    /// of the tyre's contact flag instead (±`f64::MIN_POSITIVE`): a tyre in contact
    /// at δ = 0 fires its lift-off as soon as δ turns negative, a tyre in the air at
    /// δ = 0 its touchdown as soon as δ turns positive.
    pub fn tyre_events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.tyre_deflections(t, y, g);
        for ((gi, lifts), contact) in g.iter_mut().zip(&self.lifts).zip(&self.contact) {
            if !lifts {
                *gi = 1.0;
            } else if *gi == 0.0 {
                *gi = if *contact {
                    f64::MIN_POSITIVE
                } else {
                    -f64::MIN_POSITIVE
                };
            }
        }
    }

    /// Sets every tyre's contact flag from the sign of its deflection at (t, y).
    ///
    /// Convention: a tyre touches the road when its deflection is **≥ 0**; a
    /// tyre released exactly at zero deflection starts in contact (with zero
    /// force unless it is moving into the road), so it cannot fall through.
    pub fn init_contact(&mut self, t: f64, y: &[f64]) {
        let mut g = vec![0.0; self.model.tyres.len()];
        self.tyre_deflections(t, y, &mut g);
        for (c, d) in self.contact.iter_mut().zip(&g) {
            *c = *d >= 0.0;
        }
    }

    /// Contact flags that [`crate::ContactMode::State`] implies at (t, y): δ > 0, and
    /// always true for tyres that cannot lift off.
    pub fn state_contact(&mut self, t: f64, y: &[f64]) -> Vec<bool> {
        let mut g = vec![0.0; self.model.tyres.len()];
        self.tyre_deflections(t, y, &mut g);
        g.iter()
            .zip(&self.lifts)
            .map(|(d, lifts)| !lifts || *d > 0.0)
            .collect()
    }

    /// Mode switch at a located tyre event: `direction` +1 = touchdown, −1 = lift-off.
    pub fn on_tyre_event(&mut self, tyre: usize, direction: i8) {
        if let Some(c) = self.contact.get_mut(tyre) {
            *c = direction > 0;
        }
    }
}
