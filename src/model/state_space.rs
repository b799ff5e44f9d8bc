//! The linear state-space model ẋ = A·x + Bq·q + Bq̇·q̇ of docs/model.md.
//!
//! x = [Z (14), Ż (14), with air springs p1_rl, p2_rl, p1_rr, p2_rr, then the 8 states of the
//! ISO 2631-1 Wk weighting of the seat acceleration]. The pressures are held in MPa, not Pa:
//! that balances A (displacements are millimetres, pressures kilopascals), which keeps the
//! matrix exponential accurate; the weighting's states are accelerations in m/s². Nothing of
//! the truck depends on the weighting's states (its columns are zero in the truck's rows).

use super::air_spring::AirSpring;
use super::dof::{self, N};
use super::elements::{self, Matrix14, Vector14};
use super::kernels::{self, dispatch};
use super::params::{Params, Suspension};
use super::weighting::Wk;
use nalgebra::{DMatrix, DVector, RowSVector, SVector};

/// Pascal per unit of a pressure state.
pub const PRESSURE_UNIT: f64 = 1e6;

/// Suspensions (q1–q4 order) carried by air springs when the rear is pneumatic.
const AIR_CORNERS: [usize; 2] = [2, 3];

/// Four road inputs, in q1–q4 order.
pub type Inputs = SVector<f64, 4>;

/// Openings of the rear-left and rear-right orifices, 0 (closed) … 1 (open): the orifice flow of
/// a side is valve·(p1 − p2)/RF.
pub type Valves = [f64; 2];

/// Both orifices open: the paper's model.
pub const OPEN: Valves = [1.0, 1.0];

/// States of the Wk weighting.
pub const WEIGHTING_STATES: usize = 8;

/// The weighting's states are held in units of 64 m/s²: its coupling from the seat's
/// acceleration (up to 3e4 s⁻² with m/s²) then stays below the truck's own entries, so that it
/// does not raise the norm the matrix exponential scales by (a power of two: exact).
pub(crate) const WEIGHTING_SCALE: f64 = 1.0 / 64.0;

#[derive(Clone, Debug)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    /// Response to the road elevations q.
    pub bq: DMatrix<f64>,
    /// Response to the road velocities q̇ (non-zero only with tyre damping).
    pub bqd: DMatrix<f64>,
    pub geometry: [Vector14; 4],
    pub air: Option<AirSpring>,
    /// Leaf spring stiffness of each corner (the front ones always, the rear with leaf springs).
    leaf: [f64; 4],
    k_static: Matrix14,
    tyres: [(f64, f64); 4],
    tyre_stiffness: Inputs,
    /// Index of the first state of the Wk weighting, its input column (per m/s² of the seat's
    /// acceleration) and its output row.
    weighting: usize,
    wk_input: SVector<f64, WEIGHTING_STATES>,
    wk_output: RowSVector<f64, WEIGHTING_STATES>,
    /// The rows of [A Bq Bq̇] that give the sprung accelerations, without their zero columns.
    sprung: SprungRows,
}

/// The sprung rows of [A Bq Bq̇] in two blocks, each stored by the columns where it is not
/// zero: the seat and body, which everything touches, and the cargo layers, which only touch
/// the body and each other (half of the columns). Each block's sums stay in registers.
#[derive(Clone, Debug)]
struct SprungRows {
    body: RowBlock<{ dof::CARGO1_Z - dof::SEAT }>,
    cargo: RowBlock<{ N - dof::CARGO1_Z }>,
}

impl SprungRows {
    fn new(parts: [&DMatrix<f64>; 3]) -> Self {
        SprungRows { body: RowBlock::new(parts, N + dof::SEAT), cargo: RowBlock::new(parts, N + dof::CARGO1_Z) }
    }

    fn times(&self, vectors: [&[f64]; 3]) -> [f64; SPRUNG] {
        sprung_product(kernels::current(), self, vectors)
    }
}

dispatch! {
    /// Every output read after a step needs these ten rows: their blocks at the vector width
    /// of the step's own product (each sum still in column order, so every path gives the
    /// same bits).
    fn sprung_product(rows: &SprungRows, vectors: [&[f64]; 3]) -> [f64; SPRUNG] {
        baseline: both_blocks,
        avx2: both_blocks,
        avx512: both_blocks,
    }
}

#[inline(always)]
fn both_blocks(rows: &SprungRows, vectors: [&[f64]; 3]) -> [f64; SPRUNG] {
    let (body, cargo) = (rows.body.times(vectors), rows.cargo.times(vectors));
    let mut out = [0.0; SPRUNG];
    let (top, bottom) = out.split_at_mut(body.len());
    top.copy_from_slice(&body);
    bottom.copy_from_slice(&cargo);
    out
}

/// Rows `first..first + R` of [A Bq Bq̇]: the columns that are not zero in all of them, with
/// their R values, in column order; `ends` closes the columns of A, Bq and Bq̇ in turn.
#[derive(Clone, Debug)]
struct RowBlock<const R: usize> {
    columns: Box<[u16]>,
    values: Box<[[f64; R]]>,
    ends: [usize; 3],
}

impl<const R: usize> RowBlock<R> {
    fn new(parts: [&DMatrix<f64>; 3], first: usize) -> Self {
        let (mut columns, mut values) = (Vec::new(), Vec::new());
        let ends = parts.map(|m| {
            for (c, column) in m.column_iter().enumerate() {
                let block: [f64; R] = std::array::from_fn(|r| column[first + r]);
                if block.iter().any(|&v| v != 0.0) {
                    columns.push(u16::try_from(c).expect("fewer than 65536 states"));
                    values.push(block);
                }
            }
            columns.len()
        });
        RowBlock { columns: columns.into(), values: values.into(), ends }
    }

    /// The rows times [x; q; q̇], every row summed in column order like a dense product: the
    /// skipped columns add only zeros, and −0 is the neutral start (−0 + t = t for every t).
    #[inline(always)]
    fn times(&self, vectors: [&[f64]; 3]) -> [f64; R] {
        let mut sums = [-0.0; R];
        let mut start = 0;
        for (vector, &end) in vectors.into_iter().zip(&self.ends) {
            for (&column, block) in self.columns[start..end].iter().zip(&self.values[start..end]) {
                let v = vector[column as usize];
                for (sum, a) in sums.iter_mut().zip(block) {
                    *sum += a * v;
                }
            }
            start = end;
        }
        sums
    }
}

/// The degrees of freedom from the seat on (seat, body, cargo layers): the ones whose
/// accelerations are observed. Index `dof − dof::SEAT` in [`StateSpace::sprung_accelerations`].
pub const SPRUNG: usize = N - dof::SEAT;

/// The dynamic force of a tyre (stiffness, damping) on a wheel at z moving at v, from a road at
/// q moving at q_rate: positive = more load.
pub fn tyre_force((kt, ct): (f64, f64), q: f64, q_rate: f64, z: f64, v: f64) -> f64 {
    kt * (q - z) + ct * (q_rate - v)
}

/// The displacements and the velocities of a state (the first 2N values: it has more).
pub fn mechanical(x: &[f64]) -> (&[f64; N], &[f64; N]) {
    let (z, rest) = x.split_first_chunk().expect("a state holds the displacements");
    (z, rest.first_chunk().expect("and the velocities"))
}

/// Index of the main-chamber state of air corner j (0 = rear-left, 1 = rear-right); p2 follows it.
pub fn pressure_state(j: usize) -> usize {
    2 * N + 2 * j
}

impl StateSpace {
    /// Assembles the model for a validated parameter set and the orifices' openings.
    pub fn new(p: &Params, valves: Valves) -> Self {
        let (k, c) = elements::assemble(&elements::elements(p));
        let m = elements::masses(p);
        let geometry = elements::suspension_geometry(p);
        let air = (p.rear_suspension == Suspension::Air).then(|| AirSpring::new(p));
        let weighting = 2 * N + if air.is_some() { 4 } else { 0 };
        let n = weighting + WEIGHTING_STATES;

        // Suspension springs: the stiffness each presents to the coordinates, at high
        // frequency (in A; the air spring's pneumatic part is in its states) and statically.
        let leaf = [p.kfl, p.kfr, p.krl, p.krr];
        let mut k_dyn = k;
        let mut k_static = k;
        for (i, g) in geometry.iter().enumerate() {
            let outer = g * g.transpose();
            let (dynamic, fixed) = match air {
                Some(a) if AIR_CORNERS.contains(&i) => (2.0 * a.ka, 2.0 * a.static_stiffness()),
                _ => (leaf[i], leaf[i]),
            };
            k_dyn += dynamic * outer;
            k_static += fixed * outer;
        }

        let minv = m.map(|x| 1.0 / x);
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, N), (N, N)).fill_with_identity();
        a.view_mut((N, 0), (N, N)).copy_from(&(-Matrix14::from_diagonal(&minv) * k_dyn));
        a.view_mut((N, N), (N, N)).copy_from(&(-Matrix14::from_diagonal(&minv) * c));
        if let Some(air) = air {
            for (j, &i) in AIR_CORNERS.iter().enumerate() {
                let p1 = pressure_state(j);
                let g = &geometry[i];
                // Two springs per side push the corner up and the wheel down: −g·2·A0·p1.
                for r in 0..N {
                    a[(N + r, p1)] = -minv[r] * g[r] * 2.0 * air.a0 * PRESSURE_UNIT;
                    a[(p1, N + r)] = air.c_h / PRESSURE_UNIT * g[r];
                }
                set_orifice(&mut a, &air, j, valves[j]);
            }
        }
        // The weighting, driven by the seat's acceleration: a row of A with no term in q or q̇
        // (the road acts only on the wheels).
        let wk = Wk::wk();
        let seat = N + dof::SEAT;
        for i in 0..WEIGHTING_STATES {
            for col in 0..weighting {
                a[(weighting + i, col)] = WEIGHTING_SCALE * wk.b[i] * a[(seat, col)];
            }
            for j in 0..WEIGHTING_STATES {
                a[(weighting + i, weighting + j)] = wk.a[(i, j)];
            }
        }

        let tyres = elements::tyres(p);
        let tyre_stiffness = Inputs::from_fn(|w, _| tyres[w].0);
        let mut bq = DMatrix::zeros(n, 4);
        let mut bqd = DMatrix::zeros(n, 4);
        for (w, &i) in dof::WHEELS.iter().enumerate() {
            bq[(N + i, w)] = tyres[w].0 * minv[i];
            bqd[(N + i, w)] = tyres[w].1 * minv[i];
        }
        let sprung = SprungRows::new([&a, &bq, &bqd]);
        let leaf = [p.kfl, p.kfr, p.krl, p.krr];
        let (wk_input, wk_output) = (wk.b * WEIGHTING_SCALE, wk.c / WEIGHTING_SCALE);
        StateSpace {
            a,
            bq,
            bqd,
            geometry,
            air,
            leaf,
            k_static,
            tyres,
            tyre_stiffness,
            weighting,
            wk_input,
            wk_output,
            sprung,
        }
    }

    /// This model with the orifice resistance of `p` and the openings `valves`, the rest of `p`
    /// being this model's: a copy with the orifice terms of the pneumatic rows changed, the only
    /// entries RF and the valves enter (the bits [`StateSpace::new`] gives).
    pub fn with_orifices(&self, p: &Params, valves: Valves) -> StateSpace {
        let mut ss = self.clone();
        if let Some(air) = self.air.map(|_| AirSpring::new(p)) {
            for (j, &opening) in valves.iter().enumerate() {
                set_orifice(&mut ss.a, &air, j, opening);
            }
            ss.air = Some(air);
        }
        ss
    }

    /// K_static: the coordinates' stiffness with the suspension springs at their static rates
    /// (the air springs' KV12 + KA), which the equilibrium solves with.
    pub fn static_stiffness(&self) -> &Matrix14 {
        &self.k_static
    }

    /// The index of the first Wk state: the truck's states come before it.
    pub fn weighting(&self) -> usize {
        self.weighting
    }

    /// The seat's acceleration in state x (no road term: the road acts on the wheels only).
    pub fn seat_acceleration(&self, x: &DVector<f64>) -> f64 {
        // Index dof − dof::SEAT of the sprung rows: the seat is the first.
        self.sprung.times([x.as_slice(), &[0.0; 4], &[0.0; 4]])[0]
    }

    /// The weighting alone over a step of dt with the seat's acceleration linear over it:
    /// w ← Φ·w + Γ0·a0 + Γ1·(a1 − a0)/dt (what RK4 uses: the weighting's 100 Hz low-pass would
    /// bound RK4's step to 4.3 ms).
    pub fn weighting_step(&self, dt: f64) -> WeightingStep {
        const N: usize = WEIGHTING_STATES;
        let mut aug = nalgebra::SMatrix::<f64, { N + 2 }, { N + 2 }>::zeros();
        let w = self.weighting;
        for i in 0..N {
            for j in 0..N {
                aug[(i, j)] = self.a[(w + i, w + j)];
            }
            aug[(i, N)] = self.wk_input[i];
        }
        aug[(N, N + 1)] = 1.0;
        let e = (aug * dt).exp();
        WeightingStep {
            phi: e.fixed_view::<N, N>(0, 0).into_owned(),
            gamma0: e.fixed_view::<N, 1>(0, N).into_owned(),
            gamma1: e.fixed_view::<N, 1>(0, N + 1).into_owned(),
        }
    }

    /// The seat acceleration weighted by ISO 2631-1 Wk (its filter's output; D = 0).
    pub fn weighted_seat_acceleration(&self, x: &DVector<f64>) -> f64 {
        let w = x.fixed_rows::<WEIGHTING_STATES>(self.weighting);
        self.wk_output.iter().zip(w.iter()).map(|(c, w)| c * w).sum()
    }

    /// Rates of compression ḣ (q1–q4 order) in state x.
    pub fn compression_rates(&self, x: &DVector<f64>) -> Inputs {
        let v = x.fixed_rows::<N>(N);
        Inputs::from_fn(|i, _| self.geometry[i].dot(&v))
    }

    /// Dynamic force of each suspension's spring(s), positive in compression: K·h for a leaf,
    /// 2·(A0·p1 + KA·h) for the two air springs of a rear side (p1 the deviation in Pa).
    pub fn spring_forces(&self, x: &DVector<f64>) -> Inputs {
        let h = self.compressions(x);
        Inputs::from_fn(|i, _| match (self.air, AIR_CORNERS.iter().position(|&c| c == i)) {
            (Some(air), Some(j)) => 2.0 * (air.a0 * x[pressure_state(j)] * PRESSURE_UNIT + air.ka * h[i]),
            _ => self.leaf[i] * h[i],
        })
    }

    /// Dynamic tyre forces Kt·(q − Z) + Ct·(q̇ − Ż), positive = more load.
    pub fn wheel_loads(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> Inputs {
        Inputs::from_fn(|w, _| {
            let i = dof::WHEELS[w];
            tyre_force(self.tyres[w], q[w], q_rate[w], x[i], x[N + i])
        })
    }

    /// Each tyre's (stiffness, damping), q1–q4 order.
    pub fn tyres(&self) -> [(f64, f64); 4] {
        self.tyres
    }

    /// The static tyre forces under gravity g: the statics K_static·Z = −g·(the masses of the
    /// vertical coordinates), each wheel's load −Kt·Z (every centre of mass is its coordinate's
    /// origin, so gravity exerts no moment on a pitch or roll coordinate).
    pub fn static_wheel_loads(&self, masses: &Vector14, g: f64) -> Option<Inputs> {
        let weight = Vector14::from_fn(|i, _| if dof::VERTICAL.contains(&i) { -g * masses[i] } else { 0.0 });
        let z = self.k_static.cholesky()?.solve(&weight);
        Some(Inputs::from_fn(|w, _| -self.tyre_stiffness[w] * z[dof::WHEELS[w]]))
    }

    /// The road elevations that act on the wheels as the road velocities `v` do through the
    /// tyre damping: Bq̇·v = Bq·(Ct/Kt·v) (both act on the wheel rows alone), so a velocity held
    /// over a step is exactly an elevation offset for the exact and the RK4 step alike.
    pub fn elevation_equivalent(&self, v: &Inputs) -> Inputs {
        Inputs::from_fn(|w, _| self.tyres[w].1 / self.tyres[w].0 * v[w])
    }

    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// ẋ for inputs q and their rates.
    pub fn derivative(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> DVector<f64> {
        let mut out = DVector::zeros(self.states());
        self.derivative_into(x, q, q_rate, &mut out);
        out
    }

    /// ẋ written into `out` (no allocation, for the stepping path).
    pub fn derivative_into(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, out: &mut DVector<f64>) {
        let parts = [
            (self.a.as_slice(), x.as_slice()),
            (self.bq.as_slice(), q.as_slice()),
            (self.bqd.as_slice(), q_rate.as_slice()),
        ];
        // Without input rates (the usual case) their terms are zeros: skip them.
        let used = if is_zero(q_rate) { 2 } else { 3 };
        matvec::truck_first(kernels::current(), out.as_mut_slice(), &parts[..used], self.weighting);
    }

    /// Z̈ of the sprung degrees of freedom (seat, body, cargo: index `dof − dof::SEAT`), the
    /// only accelerations the FMU reports: ten rows of ẋ instead of all of them, and of those
    /// only the terms that are not zero.
    pub fn sprung_accelerations(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs) -> [f64; SPRUNG] {
        self.sprung.times([x.as_slice(), q.as_slice(), q_rate.as_slice()])
    }

    /// Static equilibrium for constant road elevations q: the suspensions carry the load with
    /// balanced chambers, everything at rest.
    /// None when the static stiffness is not positive definite (no equilibrium exists).
    pub fn equilibrium(&self, q: &Inputs) -> Option<DVector<f64>> {
        let mut force = Vector14::zeros();
        for (w, &i) in dof::WHEELS.iter().enumerate() {
            force[i] = self.tyre_stiffness[w] * q[w];
        }
        let z = self.k_static.cholesky()?.solve(&force);
        let mut x = DVector::zeros(self.states());
        x.rows_mut(0, N).copy_from(&z);
        if let Some(air) = self.air {
            for (j, &i) in AIR_CORNERS.iter().enumerate() {
                let p = air.balanced_pressure(self.geometry[i].dot(&z)) / PRESSURE_UNIT;
                x[pressure_state(j)] = p;
                x[pressure_state(j) + 1] = p;
            }
        }
        Some(x)
    }

    /// Suspension compressions h (q1–q4 order) in state x.
    pub fn compressions(&self, x: &DVector<f64>) -> Inputs {
        let z = x.fixed_rows::<N>(0);
        Inputs::from_fn(|i, _| self.geometry[i].dot(&z))
    }

    /// Chamber pressure deviations [Pa] (p1, p2) of the rear-left and rear-right springs; zero
    /// with leaf springs.
    pub fn pressure_deviations(&self, x: &DVector<f64>) -> [(f64, f64); 2] {
        std::array::from_fn(|j| match self.air {
            Some(_) => (x[pressure_state(j)] * PRESSURE_UNIT, x[pressure_state(j) + 1] * PRESSURE_UNIT),
            None => (0.0, 0.0),
        })
    }
}

/// The exact discretization of the weighting alone for one step (see
/// [`StateSpace::weighting_step`]).
#[derive(Clone, Debug)]
pub struct WeightingStep {
    phi: nalgebra::SMatrix<f64, WEIGHTING_STATES, WEIGHTING_STATES>,
    gamma0: SVector<f64, WEIGHTING_STATES>,
    gamma1: SVector<f64, WEIGHTING_STATES>,
}

impl WeightingStep {
    /// Advances the weighting's states `w` over the step from seat acceleration `a0` to `a1`.
    pub fn advance(&self, w: &mut [f64], a0: f64, a1: f64, dt: f64) {
        let old = SVector::<f64, WEIGHTING_STATES>::from_column_slice(w);
        let new = self.phi * old + self.gamma0 * a0 + self.gamma1 * ((a1 - a0) / dt);
        w.copy_from_slice(new.as_slice());
    }
}

/// The orifice terms of air side j (0 rear-left, 1 rear-right) at an opening: the flow
/// opening·(p1 − p2)/RF leaves the main chamber and fills the auxiliary one.
fn set_orifice(a: &mut DMatrix<f64>, air: &AirSpring, j: usize, opening: f64) {
    let (p1, p2) = (pressure_state(j), pressure_state(j) + 1);
    let (c_1, c_2) = (opening * air.c_1, opening * air.c_2);
    a[(p1, p1)] = -c_1;
    a[(p1, p2)] = c_1;
    a[(p2, p1)] = c_2;
    a[(p2, p2)] = -c_2;
}

/// Whether every input (or rate) is zero, so that its column terms can be skipped.
pub fn is_zero(v: &Inputs) -> bool {
    v.iter().all(|&x| x == 0.0)
}

/// Column-major matrix–vector products in one summation order (matvec.rs says why).
pub(crate) mod matvec;

#[cfg(test)]
mod tests;
