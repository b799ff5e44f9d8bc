//! The in-process references a C-ABI step is measured against: the floor (the bare arithmetic of
//! an exact step, x ← Φ·x + Γ·q, in two plain-Rust forms, the faster also compiled for the
//! vectors of the FMU's path), the FMU's own product alone (with the native form, the native
//! floor) and the model's own Rust step. The
//! floor has the model's shape: the truck's 32 states, which nothing else feeds, then the 8 of
//! its seat's Wk weighting, which read every state; so the least work is the truck's rows over
//! the truck's columns and the weighting's rows over all of them.

use std::hint::black_box;

use super::sampling::Batch;
use super::STEP;
use crate::Result;

/// The state size of the floor: the model's, with air springs and the weighting.
const N: usize = 40;
/// The truck's states: their rows have zeros in the weighting's columns.
const TRUCK: usize = 32;

/// The floor's matrices: a contraction (every row sums to at most 0.9 in magnitude), so that
/// the state neither grows nor decays into subnormal numbers while the road drives it. On a
/// cache line, as the FMU's matrix is (each column of 40 then starts one): the floor does not
/// depend on where the allocator put it.
#[repr(align(64))]
pub(super) struct FloorModel {
    /// Φ by columns and by rows, and the input matrix likewise.
    phi_columns: [[f64; N]; N],
    gamma_columns: [[f64; N]; 4],
    phi_rows: [[f64; N]; N],
    gamma_rows: [[f64; 4]; N],
}

impl FloorModel {
    fn new() -> Box<FloorModel> {
        let phi = |i: usize, j: usize| 0.9 / N as f64 * (((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0);
        let gamma = |i: usize, k: usize| 0.1 * (((i + 3 * k) % 5) as f64 - 2.0);
        Box::new(FloorModel {
            phi_columns: std::array::from_fn(|j| std::array::from_fn(|i| phi(i, j))),
            gamma_columns: std::array::from_fn(|k| std::array::from_fn(|i| gamma(i, k))),
            phi_rows: std::array::from_fn(|i| std::array::from_fn(|j| phi(i, j))),
            gamma_rows: std::array::from_fn(|i| std::array::from_fn(|k| gamma(i, k))),
        })
    }
}

/// x ← Φ·x + Γ·q as a sum of columns scaled by the state (vectorises without reassociation),
/// in two blocks as the FMU's kernel goes: the truck's rows over the truck's columns, then the
/// weighting's rows over all of them, each block's sums in registers. (The truck's columns over
/// all 40 rows at once let the compiler shuffle the weighting's sums between registers, and
/// the "floor" cost 2.5× the arithmetic.)
#[inline(always)]
fn by_columns(m: &FloorModel, x: &[f64; N], q: &[f64; 4]) -> [f64; N] {
    let mut y = [0.0; N];
    let (truck, weighting) = y.split_at_mut(TRUCK);
    rows::<TRUCK>(truck.try_into().expect("the truck's rows"), m, 0, x, q);
    rows::<{ N - TRUCK }>(weighting.try_into().expect("the weighting's rows"), m, TRUCK, x, q);
    y
}

/// Rows `first..first + R` of Φ·x + Γ·q added into `y`, column after column: Φ's columns of
/// the states that feed these rows (the truck's alone for the truck's rows), then Γ's.
#[inline(always)]
fn rows<const R: usize>(y: &mut [f64; R], m: &FloorModel, first: usize, x: &[f64; N], q: &[f64; 4]) {
    let feeding = if first < TRUCK { TRUCK } else { N };
    let columns = m.phi_columns[..feeding].iter().zip(&x[..feeding]).chain(m.gamma_columns.iter().zip(q));
    for (column, &s) in columns {
        let column: &[f64; R] = column[first..first + R].try_into().expect("R rows");
        for (yi, a) in y.iter_mut().zip(column) {
            *yi += a * s;
        }
    }
}

/// `n` steps of a form of the floor from the road's entry `k`, the state kept in place. The loop
/// is compiled with the form, so what is timed is the arithmetic (and the road's read), not a
/// call and a 320-byte value through memory at every step (which made the floor cost more than
/// the model's own step); the road's index wraps without a division.
#[inline(always)]
fn steps(form: Form, m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
    let mut state = *x;
    let mut at = k % road.len();
    for _ in 0..n {
        state = form(m, &state, &road[at]);
        at += 1;
        if at == road.len() {
            at = 0;
        }
    }
    *x = state;
}

/// One step of a form of the floor.
type Form = fn(&FloorModel, &[f64; N], &[f64; 4]) -> [f64; N];

/// The floor by columns compiled for baseline x86-64 (as the FMU's baseline path is).
#[inline(never)]
pub(super) fn floor_by_columns(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
    steps(by_columns, m, x, road, k, n)
}

/// The floor by columns compiled for the vectors of the FMU's own path
/// ([`kernels::current`](vehicle_cargo::model::kernels::current): AVX-512 or AVX2, the widest
/// this CPU has unless `VEHICLECARGO_KERNEL` narrows it, so an AVX-512 machine also measures the
/// step against an AVX2 one's floor; no fused multiply–add, as in the FMU's kernels): its name
/// and function, None on the baseline path.
pub(super) fn native_floor() -> Option<(&'static str, Kernel)> {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
            steps(by_columns, m, x, road, k, n)
        }
        #[target_feature(enable = "avx512f")]
        fn avx512(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
            steps(by_columns, m, x, road, k, n)
        }
        // SAFETY (both): handed out only for the FMU's path, which is one this CPU has.
        fn on_avx2(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
            unsafe { avx2(m, x, road, k, n) }
        }
        fn on_avx512(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
            unsafe { avx512(m, x, road, k, n) }
        }
        match vehicle_cargo::model::kernels::current().name() {
            "avx512" => return Some(("avx512", on_avx512)),
            "avx2" => return Some(("avx2", on_avx2)),
            _ => {}
        }
    }
    None
}

/// The floor by rows, compiled for baseline x86-64.
#[inline(never)]
pub(super) fn floor_by_rows(m: &FloorModel, x: &mut [f64; N], road: &[[f64; 4]], k: usize, n: usize) {
    steps(by_rows, m, x, road, k, n)
}

/// x ← Φ·x + Γ·q as one dot product per row: the truck's rows over the truck's columns.
#[inline(always)]
fn by_rows(m: &FloorModel, x: &[f64; N], q: &[f64; 4]) -> [f64; N] {
    std::array::from_fn(|i| {
        let mut sum = 0.0;
        if i < TRUCK {
            let row: &[f64; TRUCK] = m.phi_rows[i][..TRUCK].try_into().expect("the truck's columns");
            let state: &[f64; TRUCK] = x[..TRUCK].try_into().expect("the truck's states");
            for (a, xj) in row.iter().zip(state) {
                sum += a * xj;
            }
        } else {
            for (a, xj) in m.phi_rows[i].iter().zip(x) {
                sum += a * xj;
            }
        }
        for (g, qk) in m.gamma_rows[i].iter().zip(q) {
            sum += g * qk;
        }
        sum
    })
}

/// One form of the floor, `n` steps of it from the road's entry `k`.
pub(super) type Kernel = fn(&FloorModel, &mut [f64; N], &[[f64; 4]], usize, usize);

pub(super) fn floor(road: &[[f64; 4]], kernel: Kernel) -> Batch<'_> {
    let model = FloorModel::new();
    let mut x = [0.0; N];
    let mut k = 0usize;
    Box::new(move |n| {
        let n = usize::try_from(n)?;
        kernel(black_box(&model), &mut x, black_box(road), k, n);
        black_box(&x);
        k = (k + n) % road.len();
        Ok(())
    })
}

/// The FMU's own product alone: [`ExactStep::advance`](vehicle_cargo::model::exact::ExactStep)
/// of the model's matrices on the FMU's kernel path, the state in place (what of a step is
/// the floor's arithmetic, with the FMU's code and data).
pub(super) fn exact_product(road: &[[f64; 4]]) -> Result<Batch<'_>> {
    use vehicle_cargo::model::exact::ExactStep;
    use vehicle_cargo::model::state_space::StateSpace;
    use vehicle_cargo::model::{Inputs, Params, OPEN};
    let ss = StateSpace::new(&Params::default(), OPEN);
    let step = ExactStep::new(&ss, STEP).ok_or("the exact discretization of the default model")?;
    let (mut x, mut scratch) = (nalgebra::DVector::zeros(ss.states()), nalgebra::DVector::zeros(ss.states()));
    let mut k = 0usize;
    Ok(Box::new(move |n| {
        for _ in 0..n {
            step.advance(&mut x, &mut scratch, &Inputs::from(road[k]), &Inputs::zeros());
            k = if k + 1 == road.len() { 0 } else { k + 1 };
        }
        black_box(&x);
        Ok(())
    }))
}

/// The model's own step in process, without the C ABI and the FMI layer: Simulation::step and
/// the accelerations the outputs are made of.
pub(super) fn model_step(road: &[[f64; 4]]) -> Result<Batch<'_>> {
    use vehicle_cargo::model::{Inputs, Params, Simulation};
    let mut sim = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).map_err(|e| e.to_string())?;
    let mut k = 0usize;
    Ok(Box::new(move |n| {
        for _ in 0..n {
            let q = Inputs::from(road[k % road.len()]);
            sim.step(STEP, &q, &Inputs::zeros())?;
            black_box(sim.sprung_accelerations(&q, &Inputs::zeros()));
            k += 1;
        }
        Ok(())
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_of_the_floor_takes_the_same_steps() {
        let road: Vec<[f64; 4]> = (0..50).map(|k| [k as f64 * 1e-3, 0.0, -1e-3, 2e-3]).collect();
        let model = FloorModel::new();
        let run = |kernel: Kernel| {
            let mut x = [0.0; N];
            kernel(&model, &mut x, &road, 3, 200);
            x
        };
        let columns = run(floor_by_columns);
        assert!(columns.iter().all(|v| v.is_finite()) && columns.iter().any(|&v| v != 0.0), "{columns:?}");
        for (i, (a, b)) in columns.iter().zip(run(floor_by_rows)).enumerate() {
            assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "state {i}: by columns {a}, by rows {b}");
        }
        // The native form sums in the same order without fused multiply–adds: the same bits.
        if let Some((width, native)) = native_floor() {
            assert_eq!(run(native), columns, "{width}");
        }
    }
}
