//! The end stops of one suspension corner (docs/model.md, "End stops"): a bump stop at the
//! compression `+bump` and a rebound limit at `−rebound`, each a one-sided elastomer with the
//! progressive law `F = F_s·(e^(d/d_s) − 1)` of its penetration d, nothing in the free travel.

/// The law's force scale and length: a fit (within 5 % from 10 to 50 mm) of a heavy truck's
/// bump-stop table, 1.0/2.5/4.5/7.5/12.5 kN at 10/20/30/40/50 mm.
pub const FORCE_SCALE: f64 = 1930.0;
pub const LENGTH: f64 = 0.0249;

/// The deepest penetration a state may have: 10·d_s = 0.25 m, a force of 42 MN (some 400
/// times the truck's weight), far past any elastomer's travel. Beyond it the law is no stop's,
/// and soon not even finite, so such a state is refused.
pub const MAX_PENETRATION: f64 = 10.0 * LENGTH;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStop {
    /// Free travel in compression and in extension from the reference, m.
    pub bump: f64,
    pub rebound: f64,
}

impl EndStop {
    /// The penetration at compression h: positive into the bump stop, negative into the
    /// rebound limit, zero in the free travel.
    pub fn penetration(&self, h: f64) -> f64 {
        if h > self.bump {
            h - self.bump
        } else if h < -self.rebound {
            h + self.rebound
        } else {
            0.0
        }
    }

    /// The stop's force on the suspension, positive in compression (against the motion).
    pub fn force(&self, h: f64) -> f64 {
        let d = self.penetration(h);
        d.signum() * FORCE_SCALE * (d.abs() / LENGTH).exp_m1()
    }

    /// ∂F/∂h (zero in the free travel; F_s/d_s on entering either stop).
    pub fn stiffness(&self, h: f64) -> f64 {
        match self.penetration(h) {
            0.0 => 0.0,
            d => FORCE_SCALE / LENGTH * (d.abs() / LENGTH).exp(),
        }
    }

    /// The event functions (bump stop, rebound limit): the remaining free travel over the
    /// clearance, 1 at the reference and zero where the stop is reached.
    pub fn events(&self, h: f64) -> [f64; 2] {
        [(self.bump - h) / self.bump, (h + self.rebound) / self.rebound]
    }

    /// Refuses a penetration past [`MAX_PENETRATION`].
    pub fn check(&self, h: f64) -> Result<(), String> {
        let d = self.penetration(h);
        match d.abs() <= MAX_PENETRATION {
            true => Ok(()),
            false => Err(format!(
                "an end stop is penetrated {:.3} m at h = {h:.4} m, beyond {MAX_PENETRATION} m (its force would be {:.1e} N): no elastomer's law holds there",
                d.abs(),
                self.force(h).abs()
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STOP: EndStop = EndStop { bump: 0.07, rebound: 0.08 };

    /// The law at given penetrations: the table it was fitted to (within 5 % from 10 to 50 mm)
    /// at the bump stop, the same law opposite at the rebound limit, nothing in between.
    #[test]
    fn the_force_law_at_given_penetrations() {
        for (d, table) in [(0.01, 1.0e3), (0.02, 2.5e3), (0.03, 4.5e3), (0.04, 7.5e3), (0.05, 12.5e3)] {
            let bump = STOP.force(STOP.bump + d);
            assert!((bump / table - 1.0).abs() < 0.05, "{d} m: {bump} N against {table} N");
            let exact = FORCE_SCALE * ((d / LENGTH).exp() - 1.0);
            assert!((bump / exact - 1.0).abs() < 1e-14, "{bump} vs {exact}");
            assert!((STOP.force(-STOP.rebound - d) / bump + 1.0).abs() < 1e-12);
        }
        for h in [-0.08, -0.03, 0.0, 0.05, 0.07] {
            assert_eq!((STOP.force(h), STOP.stiffness(h)), (0.0, 0.0), "{h}");
        }
        // The stiffness is the force's derivative.
        for h in [0.09, -0.11] {
            let step = 1e-7;
            let difference = (STOP.force(h + step) - STOP.force(h - step)) / (2.0 * step);
            assert!((STOP.stiffness(h) / difference - 1.0).abs() < 1e-7, "{h}");
        }
    }

    #[test]
    fn events_mark_the_clearances() {
        assert_eq!(STOP.events(0.0), [1.0, 1.0]);
        assert_eq!(STOP.events(0.07)[0], 0.0);
        assert_eq!(STOP.events(-0.08)[1], 0.0);
        assert!(STOP.events(0.1)[0] < 0.0 && STOP.events(-0.1)[1] < 0.0);
    }

    #[test]
    fn a_crushed_stop_is_refused_with_the_reason() {
        STOP.check(STOP.bump + MAX_PENETRATION).unwrap();
        let e = STOP.check(-STOP.rebound - 0.3).unwrap_err();
        assert!(e.contains("end stop is penetrated 0.300 m"), "{e}");
        assert!(STOP.check(1e6).is_err());
    }
}
