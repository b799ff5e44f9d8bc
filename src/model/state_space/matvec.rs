//! Products of column-major matrices (contiguous columns, as nalgebra stores them) with vectors,
//! summed in the order of nalgebra's `gemv`: the first column's product, then one column after
//! the other added to it. So every path here gives the same bits as every other, and as gemv.
//! With the row count a compile-time constant the sums stay in registers and the loops unroll.

use crate::model::kernels::{dispatch, Kernel};

/// Rows `first..first + R` of `m` (columns `stride` long) times `s`, added column after
/// column to `acc`, or starting from the first product when `acc` is `None`.
#[inline(always)]
fn rows<const R: usize>(acc: Option<[f64; R]>, m: &[f64], stride: usize, first: usize, s: &[f64]) -> [f64; R] {
    let mut columns = m.chunks_exact(stride).zip(s).map(|(column, &sj)| {
        let column: &[f64; R] = column[first..first + R].try_into().expect("R rows");
        (column, sj)
    });
    let mut y = match acc {
        Some(y) => y,
        None => match columns.next() {
            Some((column, sj)) => column.map(|a| a * sj),
            None => [0.0; R],
        },
    };
    for (column, sj) in columns {
        for (yi, a) in y.iter_mut().zip(column) {
            *yi += a * sj;
        }
    }
    y
}

/// `out = Σ mₖ·sₖ` over the parts (matrix, vector), every matrix with `out.len()` rows.
pub fn product(out: &mut [f64], parts: &[(&[f64], &[f64])]) {
    match out.len() {
        32 => fixed::<16>(out, parts),
        28 => fixed::<14>(out, parts),
        _ => dynamic(out, parts),
    }
}

/// The product in two halves of `H` rows, each with its sums in registers (16 of them for
/// the 32 states would spill: SSE2 has 16 registers of two).
#[inline(always)]
fn fixed<const H: usize>(out: &mut [f64], parts: &[(&[f64], &[f64])]) {
    let stride = 2 * H;
    for (half, first) in out.chunks_exact_mut(H).zip([0, H]) {
        let mut acc = None;
        for &(m, s) in parts {
            acc = Some(rows::<H>(acc, m, stride, first, s));
        }
        half.copy_from_slice(&acc.unwrap_or([0.0; H]));
    }
}

/// [`product`] for a matrix [[T, 0], [W, V]] whose first `truck` rows have zeros in the
/// last columns (the truck's rows, which no weighting state feeds): those rows over the
/// truck's columns only, then the weighting's rows over every column. The same sums as the
/// dense product (the skipped terms are zeros), less a fifth of the work; `parts[0]` is the
/// state matrix, the others the inputs'. The truck's rows go in two passes of half of them on
/// the baseline (SSE2 has 16 registers of two doubles), in one on the wider paths.
pub fn truck_first(kernel: Kernel, out: &mut [f64], parts: &[(&[f64], &[f64])], truck: usize) {
    assert_eq!(out.len(), truck + super::WEIGHTING_STATES, "a truck model with its weighting");
    truck_first_on(kernel, out, parts, truck)
}

dispatch! {
    fn truck_first_on(out: &mut [f64], parts: &[(&[f64], &[f64])], truck: usize) {
        baseline: in_halves,
        avx2: whole,
        avx512: whole,
    }
}

#[inline(always)]
fn in_halves(out: &mut [f64], parts: &[(&[f64], &[f64])], truck: usize) {
    match truck {
        // The air (32 states) and leaf (28) models.
        32 => triangular::<16>(out, parts),
        28 => triangular::<14>(out, parts),
        _ => product(out, parts),
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn whole(out: &mut [f64], parts: &[(&[f64], &[f64])], truck: usize) {
    match truck {
        32 => triangular::<32>(out, parts),
        28 => triangular::<28>(out, parts),
        _ => product(out, parts),
    }
}

#[inline(always)]
fn triangular<const H: usize>(out: &mut [f64], parts: &[(&[f64], &[f64])]) {
    let stride = out.len();
    let truck = stride - super::WEIGHTING_STATES;
    let (top, weighting) = out.split_at_mut(truck);
    for (k, half) in top.chunks_exact_mut(H).enumerate() {
        let first = k * H;
        let mut acc = None;
        for (k, &(m, s)) in parts.iter().enumerate() {
            let s = if k == 0 { &s[..truck] } else { s };
            acc = Some(rows::<H>(acc, m, stride, first, s));
        }
        half.copy_from_slice(&acc.unwrap_or([0.0; H]));
    }
    let mut acc = None;
    for &(m, s) in parts {
        acc = Some(rows::<{ super::WEIGHTING_STATES }>(acc, m, stride, truck, s));
    }
    weighting.copy_from_slice(&acc.unwrap_or([0.0; super::WEIGHTING_STATES]));
}

fn dynamic(out: &mut [f64], parts: &[(&[f64], &[f64])]) {
    let mut started = false;
    for &(m, s) in parts {
        for (column, &sj) in m.chunks_exact(out.len()).zip(s) {
            for (yi, a) in out.iter_mut().zip(column) {
                *yi = if started { *yi + a * sj } else { a * sj };
            }
            started = true;
        }
    }
    if !started {
        out.fill(0.0);
    }
}
