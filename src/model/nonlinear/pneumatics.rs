//! The air spring's gas laws for large strokes (docs/model.md, "Large motion"): one rear side,
//! two identical springs, absolute pressures, each chamber's gas at its own temperature.
//!
//! ```text
//! V1(h) = V10 − ν·h,   A_e(h) = A0 − α·h,   G = valve·(p1 − p2)/RF   (from 1 to 2)
//! ṗ1 = (γ/V1)·(p1·ν·ḣ − R·T_G·G) + ((γ − 1)/V1)·hA1·(T0 − T1)
//! ṗ2 = (γ/V20)·R·T_G·G           + ((γ − 1)/V20)·hA2·(T0 − T2)
//! Ṫi = Ti·(ṗi/pi + V̇i/Vi − ṁi/mi),   ṁ1 = −G = −ṁ2,   mi = pi·Vi/(R·Ti)
//! F  = 2·(p1 − PA)·A_e(h)                                  (both springs of the side)
//! ```
//!
//! The orifice carries the enthalpy of the chamber the gas leaves (T_G = T1 for G ≥ 0, else
//! T2: a throttle is isenthalpic for an ideal gas); each wall, held at T0, takes heat through
//! its conductance hA. What the equations conserve: the gas mass m1 + m2, and the first law
//! for both chambers, d/dt Σ pi·Vi/(γ − 1) = −p1·V̇1 + Σ hAi·(T0 − Ti). With hA = 0 and the
//! valve closed each chamber keeps its own gas on its adiabat: p1·V1^γ constant.

use crate::model::params::Params;

/// (p1, p2, T1, T2) of one side: absolute pressures (Pa) and temperatures (K).
pub type Gas = [f64; 4];

#[derive(Clone, Copy, Debug)]
pub struct Pneumatics {
    pub gamma: f64,
    pub nu: f64,
    pub alpha: f64,
    pub a0: f64,
    pub v10: f64,
    pub v20: f64,
    /// Gas constant, J/(kg·K), and the walls' temperature, K.
    pub r: f64,
    pub t0: f64,
    pub rf: f64,
    pub pa: f64,
    pub p10: f64,
    /// The walls' heat conductances of the main and the auxiliary chamber, W/K.
    pub ha: [f64; 2],
}

impl Pneumatics {
    pub fn new(p: &Params) -> Self {
        Pneumatics {
            gamma: p.gamma,
            nu: p.nu,
            alpha: p.alpha,
            a0: p.a0,
            v10: p.v10,
            v20: p.v20,
            r: p.r,
            t0: p.t0,
            rf: p.rf,
            pa: p.pa,
            p10: p.p10_used(),
            ha: [p.ha1, p.ha2],
        }
    }

    /// Main-chamber volume at compression h.
    pub fn volume(&self, h: f64) -> f64 {
        self.v10 - self.nu * h
    }

    /// Effective area of one spring at compression h.
    pub fn area(&self, h: f64) -> f64 {
        self.a0 - self.alpha * h
    }

    /// Force of both springs, positive in compression.
    pub fn force(&self, h: f64, p1: f64) -> f64 {
        2.0 * (p1 - self.pa) * self.area(h)
    }

    /// (∂F/∂h, ∂F/∂p1).
    pub fn force_gradient(&self, h: f64, p1: f64) -> (f64, f64) {
        (-2.0 * (p1 - self.pa) * self.alpha, 2.0 * self.area(h))
    }

    /// The gas masses (m1, m2) of the chambers at compression h, kg.
    pub fn masses(&self, h: f64, gas: &Gas) -> [f64; 2] {
        let [p1, p2, t1, t2] = *gas;
        [p1 * self.volume(h) / (self.r * t1), p2 * self.v20 / (self.r * t2)]
    }

    /// The orifice's flow G = c·(p1 − p2), its coefficient c and the upwind temperature T_G
    /// with its side (1 when T_G = T1).
    fn flow(&self, gas: &Gas, valve: f64) -> (f64, f64, f64, f64) {
        let c = valve / self.rf;
        let g = c * (gas[0] - gas[1]);
        let upwind = if g >= 0.0 { 1.0 } else { 0.0 };
        (g, c, if g >= 0.0 { gas[2] } else { gas[3] }, upwind)
    }

    /// (ṗ1, ṗ2, Ṫ1, Ṫ2).
    pub fn rates(&self, h: f64, h_rate: f64, gas: &Gas, valve: f64) -> Gas {
        let [p1, p2, t1, t2] = *gas;
        let (v1, k) = (self.volume(h), self.gamma - 1.0);
        let (g, _, tg, _) = self.flow(gas, valve);
        let q = self.r * tg * g;
        let r1 = (self.gamma * (p1 * self.nu * h_rate - q) + k * self.ha[0] * (self.t0 - t1)) / v1;
        let r2 = (self.gamma * q + k * self.ha[1] * (self.t0 - t2)) / self.v20;
        let rt1 = t1 * (r1 / p1 - self.nu * h_rate / v1 + self.r * g * t1 / (p1 * v1));
        let rt2 = t2 * (r2 / p2 - self.r * g * t2 / (p2 * self.v20));
        [r1, r2, rt1, rt2]
    }

    /// ∂(ṗ1, ṗ2, Ṫ1, Ṫ2)/∂(h, ḣ, p1, p2, T1, T2): one row per rate (one-sided where the flow
    /// changes direction, like the contacts).
    pub fn rate_gradient(&self, h: f64, h_rate: f64, gas: &Gas, valve: f64) -> [[f64; 6]; 4] {
        let [p1, p2, t1, t2] = *gas;
        let (gamma, nu, r, k) = (self.gamma, self.nu, self.r, self.gamma - 1.0);
        let (w1, w2) = (1.0 / self.volume(h), 1.0 / self.v20);
        let (g, c, tg, u) = self.flow(gas, valve);
        let [a1, a2, _, _] = self.rates(h, h_rate, gas, valve);
        // Q = R·T_G·G over (h, ḣ, p1, p2, T1, T2).
        let dq = [0.0, 0.0, r * tg * c, -r * tg * c, r * g * u, r * g * (1.0 - u)];
        let mut da1 = dq.map(|d| -gamma * w1 * d);
        da1[0] = a1 * nu * w1;
        da1[1] = gamma * p1 * nu * w1;
        da1[2] += gamma * w1 * nu * h_rate;
        da1[4] -= k * self.ha[0] * w1;
        let mut da2 = dq.map(|d| gamma * w2 * d);
        da2[5] -= k * self.ha[1] * w2;
        // Ṫ1 = T1·a1/p1 − T1·ν·ḣ·w1 + R·G·T1²·w1/p1.
        let mut dt1 = da1.map(|d| t1 / p1 * d);
        dt1[0] += -nu * t1 * h_rate * nu * w1 * w1 + r * g * t1 * t1 * nu * w1 * w1 / p1;
        dt1[1] -= nu * t1 * w1;
        dt1[2] += -a1 * t1 / (p1 * p1) + r * t1 * t1 * w1 * (c / p1 - g / (p1 * p1));
        dt1[3] -= r * t1 * t1 * w1 * c / p1;
        dt1[4] += a1 / p1 - nu * h_rate * w1 + 2.0 * r * g * t1 * w1 / p1;
        // Ṫ2 = T2·a2/p2 − R·G·T2²·w2/p2.
        let mut dt2 = da2.map(|d| t2 / p2 * d);
        dt2[2] -= r * t2 * t2 * w2 * c / p2;
        dt2[3] += -a2 * t2 / (p2 * p2) + r * t2 * t2 * w2 * (c / p2 + g / (p2 * p2));
        dt2[5] += a2 / p2 - 2.0 * r * g * t2 * w2 / p2;
        [da1, da2, dt1, dt2]
    }

    /// Slow compression, chambers balanced, adiabatic: p·(V1 + V20)^γ stays that of (h = 0, P10).
    pub fn balanced_pressure(&self, h: f64) -> f64 {
        let total = self.v10 + self.v20;
        self.p10 * (total / (total - self.nu * h)).powf(self.gamma)
    }

    /// Slow compression with the valve closed from h = 0, adiabatic: p1·V1^γ constant.
    pub fn closed_pressure(&self, h: f64) -> f64 {
        self.p10 * (self.v10 / self.volume(h)).powf(self.gamma)
    }

    /// Refuses a state the gas laws do not describe (the main chamber squeezed to nothing, the
    /// spring extended beyond zero area, a pressure or a temperature not positive).
    pub fn check(&self, h: f64, gas: &Gas) -> Result<(), String> {
        let [p1, p2, t1, t2] = *gas;
        if self.volume(h) <= 0.0 {
            return Err(format!("the air spring's main chamber is compressed to zero volume (h = {h:.4} m ≥ V10/nu)"));
        }
        if self.area(h) <= 0.0 {
            return Err(format!("the air spring is extended beyond zero effective area (h = {h:.4} m ≤ A0/alpha)"));
        }
        if !(p1 > 0.0 && p2 > 0.0) {
            return Err(format!("an air-spring pressure is not positive (p1 = {p1} Pa, p2 = {p2} Pa)"));
        }
        if !(t1 > 0.0 && t2 > 0.0) {
            return Err(format!("an air-spring gas temperature is not positive (T1 = {t1} K, T2 = {t2} K)"));
        }
        Ok(())
    }
}
