//! The exponential of the exact step's augmented matrix, using its structure.
//!
//! With its indices ordered (T: the truck's states, U: the inputs q and their slopes, W: the
//! weighting's states), h·[[A, Bq, Bq̇], [0, 0, I], [0, 0, 0]] has zero blocks (T, W), (U, T) and
//! (U, W): nothing feeds the truck but the truck and the road, and the weighting feeds nothing.
//! Sums, products and inverses of such matrices keep those zeros, so every product of the
//! algorithm skips them (about half of a dense 48×48 product's work) and its solve runs block by
//! block. The algorithm is the one of nalgebra's `exp` (Al-Mohy & Higham 2009: the [m/m] Padé
//! approximant of the least degree m ∈ {3, 5, 7, 9, 13} whose θₘ bounds ηₘ, from the norms
//! ‖Aᵏ‖^(1/k), scaling and squaring beyond θ₁₃), with the norms of A⁸ and A¹⁰ bounded by those
//! of A⁴ and A⁶ instead of computed (which can only choose a higher degree or scale more), and
//! without calls to libm (powers of the norms are compared as products), so that the result is
//! the same on every platform and kernel path. nalgebra's further correction `ell` (27 products
//! of |A| with a vector, a fifth of the cost here) is left out: it only guards the rounding of
//! far non-normal matrices, and against the dense exponential the result holds to 1e-12 from
//! 0.1 ms to 1 s (every degree) for both suspensions, RF, closed valves and tyre damping
//! (exact/tests.rs). At the paper's parameters a 2.5 ms step takes the [9/9] approximant: five
//! products and a solve.

use super::dense::{gemm, lu, lu_solve, Block};
use super::kernels::{dispatch, Kernel};

/// Rows and columns of the inputs' block (q, then its slope).
const U: usize = 8;
/// Rows and columns of the weighting's block.
const W: usize = super::state_space::WEIGHTING_STATES;

/// The [13/13] Padé coefficients.
const PADE_13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];
/// The largest scaled η for which the [13/13] approximant is accurate to the unit roundoff.
const THETA_13: f64 = 4.25;

/// The lower degrees: m, the largest η for which [m/m] is accurate to the unit roundoff
/// (Higham 2005, table 2.3), its Padé coefficients.
const LOWER: [(usize, f64, &[f64]); 4] = [
    (3, 1.495585217958292e-2, &[120.0, 60.0, 12.0, 1.0]),
    (5, 2.53939833006323e-1, &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0]),
    (7, 9.504178996162932e-1, &[17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0]),
    (
        9,
        2.097847961257068,
        &[17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0, 110880.0, 3960.0, 90.0, 1.0],
    ),
];

/// The approximant to use: a lower degree (an index into [`LOWER`]) unscaled, or [13/13] after
/// s halvings.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Degree {
    Lower(usize),
    Thirteen(u32),
}

/// The structure's block sizes: `t` truck states, matrices `d = t + U + W` square.
#[derive(Clone, Copy)]
struct Shape {
    t: usize,
    d: usize,
}

impl Shape {
    fn new(t: usize) -> Shape {
        Shape { t, d: t + U + W }
    }

    /// The index ranges (start, length) of T, U, W and of T and U together.
    fn ranges(self) -> [(usize, usize); 4] {
        [(0, self.t), (self.t, U), (self.t + U, W), (0, self.t + U)]
    }

    fn block(self, rows: (usize, usize), cols: (usize, usize)) -> Block {
        Block::of(self.d, rows, cols)
    }
}

/// The exponential's nine matrices, in one zeroed allocation made per call (products write
/// only the blocks that may be nonzero). Not kept per thread: that would need a thread-local
/// destructor, and glibc keeps a library that registered one loaded after dlclose
/// (xtask/tests/hardening/cycles.rs). One allocation, not nine: nine of 18 KiB freed together
/// left glibc's heap top past its trim threshold, so the heap was handed back and faulted in
/// again at every new setting (86 against 68 µs in a C host); one of 136–162 KiB is above the
/// mmap threshold, and freeing it raises both thresholds, so the next ones stay in the heap.
const MATRICES: usize = 9;

/// exp(m) for a matrix `m` of `t` truck states (column-major, (T, U, W) order, zero in the
/// blocks the structure has zero); None when a solve meets a singular block or the scaling
/// would not end.
pub fn exponential(kernel: Kernel, m: &[f64], t: usize) -> Option<Vec<f64>> {
    assert_eq!(m.len(), Shape::new(t).d.pow(2), "a square matrix of the structure");
    exponential_for(kernel, m, t, &mut vec![0.0; MATRICES * m.len()])
}

dispatch! {
    fn exponential_for(m: &[f64], t: usize, work: &mut [f64]) -> Option<Vec<f64>> {
        baseline: exponential_in::<4, 4>,
        avx2: exponential_in::<8, 4>,
        avx512: exponential_in::<8, 4>,
    }
}

#[inline(always)]
fn exponential_in<const R: usize, const C: usize>(a: &[f64], t: usize, work: &mut [f64]) -> Option<Vec<f64>> {
    let shape = Shape::new(t);
    let mut matrices = work.chunks_exact_mut(a.len());
    let [mb, a2, a4, a6, w, product, inner, u, v] = [(); MATRICES].map(|_| matrices.next().expect("nine matrices"));
    // (No closures in the arithmetic: a closure is a function of its own, compiled without the
    // wrapper's target features unless the compiler chooses to inline it.)
    product_into::<R, C>(shape, a2, a, a);
    product_into::<R, C>(shape, a4, a2, a2);
    product_into::<R, C>(shape, a6, a4, a2);
    let s = match degree(one_norm(shape, a4), one_norm(shape, a6))? {
        Degree::Lower(i) => {
            let (m, _, b) = LOWER[i];
            let a8 = product;
            if m == 9 {
                product_into::<R, C>(shape, a8, a4, a4);
            }
            let (u, v) = (&mut *u, &mut *v);
            match m {
                3 => lower::<R, C, 1>(shape, a, [a2], b, (u, v, w)),
                5 => lower::<R, C, 2>(shape, a, [a2, a4], b, (u, v, w)),
                7 => lower::<R, C, 3>(shape, a, [a2, a4, a6], b, (u, v, w)),
                _ => lower::<R, C, 4>(shape, a, [a2, a4, a6, a8], b, (u, v, w)),
            }
            return finish::<R, C>(shape, (u, v), (inner, w, mb), 0);
        }
        Degree::Thirteen(s) => s,
    };
    let f = (0..s).fold(1.0, |f, _| f * 0.5);
    mb.copy_from_slice(a);
    let f2 = f * f;
    // 2⁻ˢ·A, 2⁻²ˢ·A², …: powers of two, exact.
    for (m, factor) in [(&mut *mb, f), (&mut *a2, f2), (&mut *a4, f2 * f2), (&mut *a6, f2 * f2 * f2)] {
        for x in m.iter_mut() {
            *x *= factor;
        }
    }
    let b = PADE_13;
    combination(w, [(b[13], a6), (b[11], a4), (b[9], a2)], 0.0, shape);
    product_into::<R, C>(shape, product, a6, w);
    combination(inner, [(1.0, product), (b[7], a6), (b[5], a4), (b[3], a2)], b[1], shape);
    product_into::<R, C>(shape, u, mb, inner);
    combination(w, [(b[12], a6), (b[10], a4), (b[8], a2)], 0.0, shape);
    product_into::<R, C>(shape, product, a6, w);
    combination(v, [(1.0, product), (b[6], a6), (b[4], a4), (b[2], a2)], b[0], shape);
    finish::<R, C>(shape, (u, v), (inner, w, product), s)
}

/// The [m/m] approximant's U = A·Σ b₂ₖ₊₁·A²ᵏ and V = Σ b₂ₖ·A²ᵏ (k ≤ K = m/2, the powers
/// A², A⁴, … given), each sum from the highest power down as [13/13]'s are; `w` is scratch.
#[inline(always)]
fn lower<const R: usize, const C: usize, const K: usize>(
    shape: Shape,
    a: &[f64],
    powers: [&[f64]; K],
    b: &[f64],
    (u, v, w): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let odd: [(f64, &[f64]); K] = std::array::from_fn(|j| (b[2 * (K - j) + 1], powers[K - 1 - j]));
    combination(w, odd, b[1], shape);
    product_into::<R, C>(shape, u, a, w);
    let even: [(f64, &[f64]); K] = std::array::from_fn(|j| (b[2 * (K - j)], powers[K - 1 - j]));
    combination(v, even, b[0], shape);
}

/// (V − U)⁻¹·(U + V), squared s times: P = U + V into `p`, Q = V − U into `q`, P ← Q⁻¹·P.
#[inline(always)]
fn finish<const R: usize, const C: usize>(
    shape: Shape,
    (u, v): (&[f64], &[f64]),
    (mut p, q, mut product): (&mut [f64], &mut [f64], &mut [f64]),
    s: u32,
) -> Option<Vec<f64>> {
    combination(p, [(1.0, u), (1.0, v)], 0.0, shape);
    combination(q, [(1.0, v), (-1.0, u)], 0.0, shape);
    solve::<R, C>(shape, q, p)?;
    for _ in 0..s {
        product_into::<R, C>(shape, product, p, p);
        std::mem::swap(&mut product, &mut p);
    }
    Some(p.to_vec())
}

/// x·y for two matrices of the structure, its zero blocks skipped: only the blocks that may be
/// nonzero are written, so `out`'s zero blocks must be zero already (every buffer starts so and
/// only ever holds matrices of the structure).
#[inline(always)]
fn product_into<const R: usize, const C: usize>(shape: Shape, out: &mut [f64], x: &[f64], y: &[f64]) {
    let [t, u, w, tu] = shape.ranges();
    let b = |rows, cols| shape.block(rows, cols);
    // The truck's rows: X_TT·Y_T,TU, then X_TU·Y_UU into the inputs' columns.
    gemm::<R, C>(out, b(t, tu), (x, b(t, t)), (y, b(t, tu)), false);
    gemm::<R, C>(out, b(t, u), (x, b(t, u)), (y, b(u, u)), true);
    gemm::<R, C>(out, b(u, u), (x, b(u, u)), (y, b(u, u)), false);
    // The weighting's rows: X_W,TU·Y_TU,TU + X_WW·Y_W,TU, and X_WW·Y_WW.
    gemm::<R, C>(out, b(w, tu), (x, b(w, tu)), (y, b(tu, tu)), false);
    gemm::<R, C>(out, b(w, tu), (x, b(w, w)), (y, b(w, tu)), true);
    gemm::<R, C>(out, b(w, w), (x, b(w, w)), (y, b(w, w)), false);
}

/// Q⁻¹·P for two matrices of the structure, block by block: the inputs' rows, the truck's,
/// then the weighting's (each a solve with its diagonal block of Q); zero blocks stay zero.
#[inline(always)]
fn solve<const R: usize, const C: usize>(shape: Shape, q: &[f64], p: &mut [f64]) -> Option<()> {
    let [t, u, w, tu] = shape.ranges();
    let b = |rows, cols| shape.block(rows, cols);
    solve_rows(q, p, shape.d, u, &[u])?;
    subtract_product::<R, C>(p, b(t, u), (q, b(t, u)), b(u, u));
    solve_rows(q, p, shape.d, t, &[tu])?;
    subtract_product::<R, C>(p, b(w, tu), (q, b(w, tu)), b(tu, tu));
    solve_rows(q, p, shape.d, w, &[tu, w])
}

/// Solves the diagonal block `rows` of `q` against the given column ranges of those rows of `p`.
#[inline(always)]
fn solve_rows(q: &[f64], p: &mut [f64], d: usize, rows: (usize, usize), cols: &[(usize, usize)]) -> Option<()> {
    let n = rows.1;
    let mut factors = vec![0.0; n * n];
    for (j, column) in factors.chunks_exact_mut(n).enumerate() {
        column.copy_from_slice(&q[rows.0 + (rows.0 + j) * d..][..n]);
    }
    let mut pivots = vec![0; n];
    if !lu(&mut factors, n, &mut pivots) {
        return None;
    }
    let blocks: Vec<Block> = cols.iter().map(|&c| Block::of(d, rows, c)).collect();
    lu_solve(&factors, n, &pivots, p, &blocks);
    Some(())
}

/// p[target] −= q[qb]·p[xb] (the part of P already solved, times Q's block off the diagonal).
#[inline(always)]
fn subtract_product<const R: usize, const C: usize>(p: &mut [f64], target: Block, (q, qb): (&[f64], Block), xb: Block) {
    let mut product = vec![0.0; target.rows * target.cols];
    let whole = Block::of(target.rows, (0, target.rows), (0, target.cols));
    gemm::<R, C>(&mut product, whole, (q, qb), (p, xb), false);
    for (j, column) in product.chunks_exact(target.rows).enumerate() {
        let start = target.offset + j * target.stride;
        for (v, pv) in p[start..start + target.rows].iter_mut().zip(column) {
            *v -= pv;
        }
    }
}

/// out = Σ cₖ·mₖ (in the listed order) + `identity`·I, in one pass.
#[inline(always)]
fn combination<const K: usize>(out: &mut [f64], terms: [(f64, &[f64]); K], identity: f64, shape: Shape) {
    let n = out.len();
    let (factors, matrices) = (terms.map(|(c, _)| c), terms.map(|(_, m)| &m[..n]));
    for (i, o) in out.iter_mut().enumerate() {
        let mut sum = -0.0;
        for (c, m) in factors.iter().zip(&matrices) {
            sum += c * m[i];
        }
        *o = sum;
    }
    for i in 0..shape.d {
        out[i * (shape.d + 1)] += identity;
    }
}

/// The largest column sum of magnitudes, each summed down its column.
#[inline(always)]
fn one_norm(shape: Shape, m: &[f64]) -> f64 {
    m.chunks_exact(shape.d).map(|c| c.iter().fold(0.0, |s, v| s + v.abs())).fold(0.0, f64::max)
}

/// The least degree whose θ bounds η (dₖ = ‖Aᵏ‖^(1/k); d₈ ≤ d₄): [3/3] and [5/5] for
/// max(d₄, d₆), [7/7] and [9/9] for max(d₆, d₈), else [13/13] with [`scaling`]. Each
/// comparison dₖ ≤ θ is made as ‖Aᵏ‖ ≤ θᵏ.
fn degree(n4: f64, n6: f64) -> Option<Degree> {
    let within = |theta: f64| {
        let t2 = theta * theta;
        n4 <= t2 * t2 && n6 <= t2 * t2 * t2
    };
    match LOWER.iter().position(|&(_, theta, _)| within(theta)) {
        Some(i) => Some(Degree::Lower(i)),
        None => scaling(n4, n6).map(Degree::Thirteen),
    }
}

/// The least s ≥ 0 with η₅ = min(max(d₆, d₈), max(d₈, d₁₀)) ≤ θ₁₃·2ˢ, dₖ = ‖Aᵏ‖^(1/k), with
/// d₈ ≤ d₄ and d₁₀ ≤ (‖A⁴‖·‖A⁶‖)^(1/10): each comparison dₖ ≤ θ raised to the k-th power.
/// None when no s reaches it (norms not finite).
fn scaling(n4: f64, n6: f64) -> Option<u32> {
    (0..1100).find(|&s| {
        let theta = (0..s).fold(THETA_13, |t, _| t * 2.0);
        let t2 = theta * theta;
        let (t4, t6) = (t2 * t2, t2 * t2 * t2);
        n4 <= t4 && (n6 <= t6 || n4 * n6 <= t6 * t4)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each degree is taken up to its θ (both norms at θᵏ) and not a rounding beyond; past θ₉
    /// the [13/13] approximant, scaled once past θ₁₃.
    #[test]
    fn the_least_degree_whose_theta_bounds_the_norms_is_chosen() {
        let at = |theta: f64| (theta.powi(4), theta.powi(6));
        let above = |theta: f64| at(theta * (1.0 + 1e-12));
        for (i, &(_, theta, b)) in LOWER.iter().enumerate() {
            assert_eq!(b.len(), LOWER[i].0 + 1, "coefficients b0..bm");
            let (n4, n6) = at(theta * (1.0 - 1e-12));
            assert_eq!(degree(n4, n6), Some(Degree::Lower(i)), "at θ of degree {}", LOWER[i].0);
            let (n4, n6) = above(theta);
            let next = if i + 1 < LOWER.len() { Degree::Lower(i + 1) } else { Degree::Thirteen(0) };
            assert_eq!(degree(n4, n6), Some(next), "past θ of degree {}", LOWER[i].0);
        }
        // One norm alone past θ is enough to move on.
        let (n4, n6) = at(LOWER[0].1);
        assert_eq!(degree(n4 * 1.5, n6 * 1e-9), Some(Degree::Lower(1)));
        let (n4, n6) = above(THETA_13);
        assert_eq!(degree(n4, n6), Some(Degree::Thirteen(1)));
        assert_eq!(degree(f64::NAN, 1.0), None);
    }
}
