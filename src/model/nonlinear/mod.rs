//! Large motion (docs/model.md): the air springs' gas laws with chambers that exchange heat,
//! tyres and cushions that push only, end stops at every corner, gravity explicit. The state
//! has the linear model's layout (Z and Ż from the reference configuration, the pressures as
//! deviations from P10 in MPa, the Wk weighting) and after it, with air springs, the chambers'
//! temperatures as deviations from T0 in K, so every output that is a linear map of the state
//! (compressions, margins, pressures, the weighted seat acceleration) reads it as it reads the
//! linear model's.
//!
//! The reference (Z = 0) is the static equilibrium of the linear model's statics made
//! determinate: each rear side carries half the rear static load (what P10_static is matched
//! to), the front springs carry the rest, split so that the seat's lateral offset is balanced;
//! every tyre carries its spring's load and its wheel; each cushion carries the layers above it
//! evenly. With P10 = P10_static and a level road that is an equilibrium of the nonlinear
//! model (h = 0, p = P10); with another P10 the rear sags or rises until the gas carries it.

mod cushion;
pub mod footprint;
pub mod pneumatics;
pub mod stops;

use super::dof::{self, N};
use super::elements::{self, Matrix14, Vector14};
use super::params::{ParamError, Params, Suspension};
use super::refusal::Refusal;
use super::sensors::static_cushion_compressions;
use super::state_space::{pressure_state, Inputs, Valves, PRESSURE_UNIT, WEIGHTING_SCALE, WEIGHTING_STATES};
use super::weighting::Wk;
use cushion::Cushion;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use pneumatics::{Gas, Pneumatics};
use stops::EndStop;

/// Suspensions (q1–q4 order) carried by air springs when the rear is pneumatic.
const AIR_CORNERS: [usize; 2] = [2, 3];

/// The corners' names in the interface, q1–q4 order.
const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Event functions: four tyres, the four corners of each cushion, then the bump stops and the
/// rebound limits of the four corners (q1–q4 order).
pub const EVENTS: usize = 20;

/// Index of the temperature state of chamber 1 of air corner j (0 = rear-left, 1 = rear-right),
/// after the weighting; chamber 2's follows it.
pub fn temperature_state(j: usize) -> usize {
    pressure_state(0) + 4 + WEIGHTING_STATES + 2 * j
}

fn unit(i: usize) -> Vector14 {
    Vector14::from_fn(|r, _| if r == i { 1.0 } else { 0.0 })
}

#[derive(Clone, Copy, Debug)]
struct Tyre {
    kt: f64,
    ct: f64,
    /// Static load (N) at the reference.
    load: f64,
}

/// The nonlinear truck of one parameter set.
#[derive(Clone, Debug)]
pub struct Nonlinear {
    states: usize,
    minv: Vector14,
    /// m·g on the vertical coordinates.
    weight: Vector14,
    /// The elements that stay linear (seat, dampers, leaf springs) and their static preloads'
    /// generalized forces.
    k_lin: Matrix14,
    c_lin: Matrix14,
    preload: Vector14,
    geometry: [Vector14; 4],
    leaf: [(f64, f64); 4],
    tyres: [Tyre; 4],
    cushions: [Cushion; 2],
    stops: [EndStop; 4],
    air: Option<Pneumatics>,
    /// Static force of the springs of one rear side (both), N.
    rear_side_load: f64,
    wk_a: SMatrix<f64, WEIGHTING_STATES, WEIGHTING_STATES>,
    wk_b: SVector<f64, WEIGHTING_STATES>,
}

impl Nonlinear {
    /// The model of a validated parameter set; refused when the reference would need a spring
    /// to pull (every contact must push at rest for the reference to be one).
    pub fn new(p: &Params) -> Result<Self, ParamError> {
        let g = Params::G;
        let geometry = elements::suspension_geometry(p);
        let rear_side_load = p.rear_static_load() / 2.0;
        let front = g * (p.mb + p.ms + p.mc) - 2.0 * rear_side_load;
        let roll = p.ms * g * p.l5 / p.l3;
        let spring_loads = [(front + roll) / 2.0, (front - roll) / 2.0, rear_side_load, rear_side_load];
        let (name, value) = if front <= 0.0 || rear_side_load <= 0.0 { ("l9", p.l9) } else { ("l5", p.l5) };
        if spring_loads.iter().any(|&load| load <= 0.0) {
            let reason = format!(
                "leaves a suspension corner of the nonlinear model without static load (corner loads {spring_loads:.0?} N): its wheel would hang from the body"
            );
            return Err(ParamError { name, value, reason });
        }
        let air = (p.rear_suspension == Suspension::Air).then(|| Pneumatics::new(p));
        let m = elements::masses(p);
        let leaf_k = [p.kfl, p.kfr, p.krl, p.krr];
        let leaf: [(f64, f64); 4] = std::array::from_fn(|i| match air {
            Some(_) if AIR_CORNERS.contains(&i) => (0.0, 0.0),
            _ => (leaf_k[i], spring_loads[i]),
        });

        // Linear elements: seat and dampers (not the tyres and cushions), and the leaf springs.
        let linear: Vec<_> =
            elements::elements(p).into_iter().filter(|e| e.name == "seat" || e.name == "suspension damper").collect();
        let (mut k_lin, c_lin) = elements::assemble(&linear);
        let seat = unit(dof::SEAT) - elements::body_point(p.l6, p.l5);
        let mut preload = seat * (p.ms * g);
        for (i, gi) in geometry.iter().enumerate() {
            let (k, load) = leaf[i];
            k_lin += k * gi * gi.transpose();
            preload -= gi * load;
        }
        let weight = Vector14::from_fn(|i, _| if dof::VERTICAL.contains(&i) { g * m[i] } else { 0.0 });
        let kinds = elements::tyres(p);
        let tyres = std::array::from_fn(|w| Tyre {
            kt: kinds[w].0,
            ct: kinds[w].1,
            load: spring_loads[w] + g * m[dof::WHEELS[w]],
        });
        let statics = static_cushion_compressions(p);
        let (a, b) = (p.cargo_length / 2.0, p.cargo_width / 2.0);
        let cushion = |k: usize, plane| Cushion { a, b, kc: p.kc, cc: p.cc, compression: statics[k], plane };
        let lower = [
            unit(dof::BODY_Z) + p.l9 * unit(dof::BODY_PITCH) - unit(dof::CARGO1_Z),
            unit(dof::CARGO1_PITCH) - unit(dof::BODY_PITCH),
            unit(dof::BODY_ROLL) - unit(dof::CARGO1_ROLL),
        ];
        let upper = [
            unit(dof::CARGO1_Z) - unit(dof::CARGO2_Z),
            unit(dof::CARGO2_PITCH) - unit(dof::CARGO1_PITCH),
            unit(dof::CARGO1_ROLL) - unit(dof::CARGO2_ROLL),
        ];
        let wk = Wk::wk();
        let front_stop = EndStop { bump: p.bump_clearance_front, rebound: p.rebound_clearance_front };
        let rear_stop = EndStop { bump: p.bump_clearance_rear, rebound: p.rebound_clearance_rear };
        Ok(Nonlinear {
            states: 2 * N + if air.is_some() { 8 } else { 0 } + WEIGHTING_STATES,
            minv: m.map(|x| 1.0 / x),
            weight,
            k_lin,
            c_lin,
            preload,
            geometry,
            leaf,
            tyres,
            cushions: [cushion(0, lower), cushion(1, upper)],
            stops: [front_stop, front_stop, rear_stop, rear_stop],
            air,
            rear_side_load,
            wk_a: wk.a,
            wk_b: wk.b * WEIGHTING_SCALE,
        })
    }

    pub fn states(&self) -> usize {
        self.states
    }

    /// The index of the first Wk state (the temperatures follow them).
    pub fn weighting(&self) -> usize {
        2 * N + if self.air.is_some() { 4 } else { 0 }
    }

    fn split(x: &DVector<f64>) -> (Vector14, Vector14) {
        (x.fixed_rows::<N>(0).into_owned(), x.fixed_rows::<N>(N).into_owned())
    }

    /// Absolute pressures and temperatures (p1, p2, T1, T2) of side j.
    fn gas(&self, air: &Pneumatics, x: &DVector<f64>, j: usize) -> Gas {
        let (s, t) = (pressure_state(j), temperature_state(j));
        [air.p10 + x[s] * PRESSURE_UNIT, air.p10 + x[s + 1] * PRESSURE_UNIT, air.t0 + x[t], air.t0 + x[t + 1]]
    }

    /// The chambers' temperatures (T1, T2) of each rear side, K; None with leaf springs.
    pub fn temperatures(&self, x: &DVector<f64>) -> Option<[(f64, f64); 2]> {
        let air = self.air.as_ref()?;
        Some(std::array::from_fn(|j| {
            let gas = self.gas(air, x, j);
            (gas[2], gas[3])
        }))
    }

    /// The gas masses (m1, m2) of each rear side, kg; None with leaf springs.
    pub fn gas_masses(&self, x: &DVector<f64>) -> Option<[[f64; 2]; 2]> {
        let air = self.air.as_ref()?;
        let z = x.fixed_rows::<N>(0);
        Some(std::array::from_fn(|j| air.masses(self.geometry[AIR_CORNERS[j]].dot(&z), &self.gas(air, x, j))))
    }

    /// The total load of each tyre (≥ 0: it pushes only) for road q moving at q_rate.
    pub fn tyre_loads(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> Inputs {
        Inputs::from_fn(|w, _| self.tyre_load_unclipped(x, q, q_rate, w).max(0.0))
    }

    fn tyre_load_unclipped(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, w: usize) -> f64 {
        let (t, i) = (self.tyres[w], dof::WHEELS[w]);
        t.load + t.kt * (q[w] - x[i]) + t.ct * (q_rate[w] - x[N + i])
    }

    /// The static tyre loads of the reference.
    pub fn static_tyre_loads(&self) -> Inputs {
        Inputs::from_fn(|w, _| self.tyres[w].load)
    }

    /// The generalized forces on the 14 coordinates, gravity included.
    fn forces(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> Vector14 {
        let (z, v) = Self::split(x);
        let mut f = self.preload - self.weight - self.k_lin * z - self.c_lin * v;
        let loads = self.tyre_loads(x, q, q_rate);
        for (w, &i) in dof::WHEELS.iter().enumerate() {
            f[i] += loads[w];
        }
        for c in &self.cushions {
            c.apply(&z, &v, &mut f);
        }
        for (g, stop) in self.geometry.iter().zip(&self.stops) {
            let force = stop.force(g.dot(&z));
            if force != 0.0 {
                f.axpy(-force, g, 1.0);
            }
        }
        if let Some(air) = &self.air {
            for (j, &i) in AIR_CORNERS.iter().enumerate() {
                let g = &self.geometry[i];
                f.axpy(-air.force(g.dot(&z), self.gas(air, x, j)[0]), g, 1.0);
            }
        }
        f
    }

    /// Z̈ of every coordinate (absolute accelerations: at rest under gravity they are zero).
    pub fn accelerations(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> Vector14 {
        self.forces(x, q, q_rate).component_mul(&self.minv)
    }

    /// ẋ written into `out` (no allocation).
    pub fn derivative_into(
        &self,
        x: &DVector<f64>,
        q: &Inputs,
        q_rate: &Inputs,
        valves: Valves,
        out: &mut DVector<f64>,
    ) {
        let zdd = self.accelerations(x, q, q_rate);
        out.rows_mut(0, N).copy_from(&x.rows(N, N));
        out.rows_mut(N, N).copy_from(&zdd);
        if let Some(air) = &self.air {
            let (z, v) = Self::split(x);
            for (j, &i) in AIR_CORNERS.iter().enumerate() {
                let g = &self.geometry[i];
                let [r1, r2, rt1, rt2] = air.rates(g.dot(&z), g.dot(&v), &self.gas(air, x, j), valves[j]);
                out[pressure_state(j)] = r1 / PRESSURE_UNIT;
                out[pressure_state(j) + 1] = r2 / PRESSURE_UNIT;
                out[temperature_state(j)] = rt1;
                out[temperature_state(j) + 1] = rt2;
            }
        }
        let w = self.weighting();
        let rates = self.wk_a * x.fixed_rows::<WEIGHTING_STATES>(w) + self.wk_b * zdd[dof::SEAT];
        out.fixed_rows_mut::<WEIGHTING_STATES>(w).copy_from(&rates);
    }

    /// The seat's acceleration: only linear elements act on the seat.
    pub fn seat_acceleration(&self, x: &DVector<f64>) -> f64 {
        let (z, v) = Self::split(x);
        let s = dof::SEAT;
        let f = self.preload[s]
            - self.weight[s]
            - self.k_lin.row(s).dot(&z.transpose())
            - self.c_lin.row(s).dot(&v.transpose());
        f * self.minv[s]
    }

    /// Force of each suspension spring as a deviation from its static load at the reference,
    /// positive in compression.
    pub fn spring_forces(&self, x: &DVector<f64>) -> Inputs {
        let z = x.fixed_rows::<N>(0);
        Inputs::from_fn(|i, _| {
            let h = self.geometry[i].dot(&z);
            match (&self.air, AIR_CORNERS.iter().position(|&c| c == i)) {
                (Some(air), Some(j)) => air.force(h, self.gas(air, x, j)[0]) - self.rear_side_load,
                _ => self.leaf[i].0 * h,
            }
        })
    }

    /// Their time derivatives for the state moving at ẋ.
    pub fn spring_force_rates(&self, x: &DVector<f64>, xdot: &DVector<f64>) -> Inputs {
        let (z, zdot) = (x.fixed_rows::<N>(0), xdot.fixed_rows::<N>(0));
        Inputs::from_fn(|i, _| {
            let (h, h_rate) = (self.geometry[i].dot(&z), self.geometry[i].dot(&zdot));
            match (&self.air, AIR_CORNERS.iter().position(|&c| c == i)) {
                (Some(air), Some(j)) => {
                    let (dh, dp) = air.force_gradient(h, self.gas(air, x, j)[0]);
                    dh * h_rate + dp * xdot[pressure_state(j)] * PRESSURE_UNIT
                }
                _ => self.leaf[i].0 * h_rate,
            }
        })
    }

    /// The end stops' forces (q1–q4 order), positive at the bump stop, negative at the rebound
    /// limit, zero in the free travel.
    pub fn stop_forces(&self, x: &DVector<f64>) -> Inputs {
        let z = x.fixed_rows::<N>(0);
        Inputs::from_fn(|i, _| self.stops[i].force(self.geometry[i].dot(&z)))
    }

    /// Their time derivatives for the state moving at ẋ.
    pub fn stop_force_rates(&self, x: &DVector<f64>, xdot: &DVector<f64>) -> Inputs {
        let (z, zdot) = (x.fixed_rows::<N>(0), xdot.fixed_rows::<N>(0));
        Inputs::from_fn(|i, _| self.stops[i].stiffness(self.geometry[i].dot(&z)) * self.geometry[i].dot(&zdot))
    }

    /// The event functions, each of order 1 near its change: the tyres' total loads over their
    /// static loads, the cushions' total compressions at the footprint corners over their static
    /// compressions, the free travel left to each bump stop, then to each rebound limit, over
    /// its clearance.
    pub fn events(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, out: &mut [f64]) {
        for (w, value) in out[..4].iter_mut().enumerate() {
            *value = self.tyre_load_unclipped(x, q, q_rate, w) / self.tyres[w].load;
        }
        let z = x.fixed_rows::<N>(0).into_owned();
        for (k, c) in self.cushions.iter().enumerate() {
            for (e, corner) in c.corners(&z).into_iter().enumerate() {
                out[4 + 4 * k + e] = corner / c.compression;
            }
        }
        for (i, (g, stop)) in self.geometry.iter().zip(&self.stops).enumerate() {
            [out[12 + i], out[16 + i]] = stop.events(g.dot(&z));
        }
    }

    /// Refuses a state outside the gas laws' validity or with an end stop crushed past its law
    /// (outside the domain), naming the corner, why, and the states that put it there.
    pub fn check(&self, x: &DVector<f64>) -> Result<(), Refusal> {
        let z = x.fixed_rows::<N>(0);
        for (i, (g, stop)) in self.geometry.iter().zip(&self.stops).enumerate() {
            let reason = stop.check(g.dot(&z)).map_err(|e| format!("{} (corner {})", e, CORNERS[i]));
            reason.map_err(|e| Refusal::compression(g.as_slice(), e))?;
        }
        let Some(air) = &self.air else { return Ok(()) };
        for (j, &i) in AIR_CORNERS.iter().enumerate() {
            let (g, gas, (s, t)) = (&self.geometry[i], self.gas(air, x, j), (pressure_state(j), temperature_state(j)));
            if let Err(e) = air.check(g.dot(&z), &gas) {
                let reason = format!("{e} (corner {})", CORNERS[i]);
                // A chamber's own state when its pressure or temperature fails, else the stroke's.
                let own = [s, s + 1, t, t + 1].into_iter().zip(gas).filter(|&(_, v)| v.is_nan() || v <= 0.0);
                let states: Vec<usize> = own.map(|(k, _)| k).collect();
                let geometric = air.volume(g.dot(&z)) <= 0.0 || air.area(g.dot(&z)) <= 0.0 || states.is_empty();
                return Err(match geometric {
                    true => Refusal::compression(g.as_slice(), reason),
                    false => Refusal::OutsideDomain { states, reason },
                });
            }
        }
        Ok(())
    }

    /// ∂ẋ/∂x at x for inputs q moving at q_rate and the given openings: the current
    /// linearization.
    pub fn jacobian(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, valves: Valves) -> DMatrix<f64> {
        let n = self.states;
        let (z, v) = Self::split(x);
        let mut jz = -self.k_lin;
        let mut jv = -self.c_lin;
        for (w, &i) in dof::WHEELS.iter().enumerate() {
            if self.tyre_load_unclipped(x, q, q_rate, w) > 0.0 {
                jz[(i, i)] -= self.tyres[w].kt;
                jv[(i, i)] -= self.tyres[w].ct;
            }
        }
        for c in &self.cushions {
            let (cz, cv) = c.jacobian(&z, &v);
            jz += cz;
            jv += cv;
        }
        for (g, stop) in self.geometry.iter().zip(&self.stops) {
            let k = stop.stiffness(g.dot(&z));
            if k != 0.0 {
                jz -= k * g * g.transpose();
            }
        }
        let mut j = DMatrix::zeros(n, n);
        j.view_mut((0, N), (N, N)).fill_with_identity();
        if let Some(air) = &self.air {
            for (side, &i) in AIR_CORNERS.iter().enumerate() {
                let g = &self.geometry[i];
                let (h, h_rate) = (g.dot(&z), g.dot(&v));
                let gas = self.gas(air, x, side);
                let (dh, dp) = air.force_gradient(h, gas[0]);
                jz -= dh * g * g.transpose();
                let (s, t) = (pressure_state(side), temperature_state(side));
                for r in 0..N {
                    j[(N + r, s)] = -g[r] * dp * PRESSURE_UNIT * self.minv[r];
                }
                // Rows and columns p1, p2 (in MPa), T1, T2 (in K).
                let (rows, units) = ([s, s + 1, t, t + 1], [PRESSURE_UNIT, PRESSURE_UNIT, 1.0, 1.0]);
                let rates = air.rate_gradient(h, h_rate, &gas, valves[side]);
                for (row, gradient) in rates.iter().enumerate() {
                    let unit = units[row];
                    for c in 0..N {
                        j[(rows[row], c)] = gradient[0] * g[c] / unit;
                        j[(rows[row], N + c)] = gradient[1] * g[c] / unit;
                    }
                    for (col, d) in gradient[2..].iter().enumerate() {
                        j[(rows[row], rows[col])] = d * units[col] / unit;
                    }
                }
            }
        }
        for r in 0..N {
            for c in 0..N {
                j[(N + r, c)] = self.minv[r] * jz[(r, c)];
                j[(N + r, N + c)] = self.minv[r] * jv[(r, c)];
            }
        }
        let w = self.weighting();
        let seat = N + dof::SEAT;
        for i in 0..WEIGHTING_STATES {
            for c in 0..w {
                j[(w + i, c)] = self.wk_b[i] * j[(seat, c)];
            }
            for k in 0..WEIGHTING_STATES {
                j[(w + i, w + k)] = self.wk_a[(i, k)];
            }
        }
        j
    }

    /// The static equilibrium under gravity for constant road elevations q: chambers balanced
    /// on the adiabat through (h = 0, P10), everything at rest. Newton's method on the 14
    /// coordinates from `start` (the linear model's equilibrium for q: every contact closed),
    /// each step halved until the residual falls (a contact may open on the way); refused,
    /// with why, when it does not converge or ends outside the gas laws' validity.
    pub fn equilibrium(&self, q: &Inputs, start: &Vector14) -> Result<DVector<f64>, String> {
        let mut x = DVector::zeros(self.states);
        let residual = |x: &mut DVector<f64>, z: &Vector14| -> Vector14 {
            x.rows_mut(0, N).copy_from(z);
            if let Some(air) = &self.air {
                for (j, &i) in AIR_CORNERS.iter().enumerate() {
                    let p = (air.balanced_pressure(self.geometry[i].dot(z)) - air.p10) / PRESSURE_UNIT;
                    x[pressure_state(j)] = p;
                    x[pressure_state(j) + 1] = p;
                }
            }
            self.forces(x, q, &Inputs::zeros())
        };
        let scale = self.weight.amax();
        let mut z = *start;
        let mut r = residual(&mut x, &z);
        for _ in 0..100 {
            if r.amax() <= 1e-12 * scale {
                residual(&mut x, &z);
                return self.check(&x).map(|_| x).map_err(String::from);
            }
            let mut jac = Matrix14::zeros();
            for c in 0..N {
                let step = 1e-7;
                let (mut up, mut down) = (z, z);
                up[c] += step;
                down[c] -= step;
                jac.set_column(c, &((residual(&mut x, &up) - residual(&mut x, &down)) / (2.0 * step)));
            }
            let delta = jac.lu().solve(&r).ok_or("the equilibrium's Newton iteration met a singular Jacobian")?;
            let mut length = 1.0;
            loop {
                let moved = z - delta * length;
                let r_moved = residual(&mut x, &moved);
                if r_moved.amax() < r.amax() {
                    (z, r) = (moved, r_moved);
                    break;
                }
                length *= 0.5;
                if length < 1e-9 {
                    return Err(stalled(r.amax() / scale));
                }
            }
        }
        Err(stalled(r.amax() / scale))
    }
}

/// Newton's iteration stopped short of an equilibrium: the best residual reached, relative to
/// the weight.
fn stalled(residual: f64) -> String {
    format!("the forces could not be balanced (the equilibrium's residual stalled at {residual:.1e} of the weight)")
}

#[cfg(test)]
mod tests;
