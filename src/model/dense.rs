//! Dense column-major kernels for the matrix exponential: block products and LU solves. Every
//! element's sum runs over its terms in one order (ascending k, from −0, no fused
//! multiply–add), whatever the tile, so every kernel path ([`super::kernels`]) gives the same
//! bits. All is `inline(always)`, so that a path's `target_feature` wrapper compiles it for
//! its vector width.

/// A block of a column-major matrix: element (i, j) at `data[offset + i + j·stride]`.
#[derive(Clone, Copy)]
pub struct Block {
    pub offset: usize,
    pub stride: usize,
    pub rows: usize,
    pub cols: usize,
}

impl Block {
    /// Rows `r0..r0 + rows` and columns `c0..c0 + cols` of a `stride`-row matrix.
    pub fn of(stride: usize, (r0, rows): (usize, usize), (c0, cols): (usize, usize)) -> Block {
        Block { offset: r0 + c0 * stride, stride, rows, cols }
    }

    fn at(&self, i: usize, j: usize) -> usize {
        self.offset + i + j * self.stride
    }
}

/// `out[o] = a[ab]·b[bb]`, or `out[o] += a[ab]·b[bb]` when `accumulate`, in tiles of R rows by
/// C columns (the path's register budget), then of 4 rows and of 1.
#[inline(always)]
pub fn gemm<const R: usize, const C: usize>(
    out: &mut [f64],
    o: Block,
    (a, ab): (&[f64], Block),
    (b, bb): (&[f64], Block),
    accumulate: bool,
) {
    debug_assert!(ab.cols == bb.rows && o.rows == ab.rows && o.cols == bb.cols);
    let mut j = 0;
    while j + C <= o.cols {
        panel::<R, C>(out, o, (a, ab), (b, bb), j, accumulate);
        j += C;
    }
    while j < o.cols {
        panel::<R, 1>(out, o, (a, ab), (b, bb), j, accumulate);
        j += 1;
    }
}

#[inline(always)]
fn panel<const R: usize, const C: usize>(
    out: &mut [f64],
    o: Block,
    a: (&[f64], Block),
    b: (&[f64], Block),
    j: usize,
    accumulate: bool,
) {
    let mut i = 0;
    while i + R <= o.rows {
        tile::<R, C>(out, o, a, b, (i, j), accumulate);
        i += R;
    }
    while i + 4 <= o.rows {
        tile::<4, C>(out, o, a, b, (i, j), accumulate);
        i += 4;
    }
    while i < o.rows {
        tile::<1, C>(out, o, a, b, (i, j), accumulate);
        i += 1;
    }
}

/// One R×C tile of the product, its sums in registers: a column of A at a time, scaled by the
/// tile's C entries of that row of B.
#[inline(always)]
fn tile<const R: usize, const C: usize>(
    out: &mut [f64],
    o: Block,
    (a, ab): (&[f64], Block),
    (b, bb): (&[f64], Block),
    (i, j): (usize, usize),
    accumulate: bool,
) {
    // −0 is the neutral start: −0 + t = t for every t, so the first term is taken as it is.
    let mut sums = [[-0.0f64; R]; C];
    if accumulate {
        for (c, sum) in sums.iter_mut().enumerate() {
            sum.copy_from_slice(&out[o.at(i, j + c)..][..R]);
        }
    }
    // B's C columns cut to their k terms once, so that the loop over k checks no bounds but
    // that of A's column.
    let terms = ab.cols;
    let mut b_columns = [&b[..0]; C];
    for (c, column) in b_columns.iter_mut().enumerate() {
        *column = &b[bb.at(0, j + c)..][..terms];
    }
    let a_tile = &a[ab.at(i, 0)..];
    for k in 0..terms {
        let column: &[f64; R] = a_tile[k * ab.stride..][..R].try_into().expect("R rows");
        for (sum, b_column) in sums.iter_mut().zip(&b_columns) {
            let bk = b_column[k];
            for (s, a) in sum.iter_mut().zip(column) {
                *s += a * bk;
            }
        }
    }
    for (c, sum) in sums.iter().enumerate() {
        out[o.at(i, j + c)..][..R].copy_from_slice(sum);
    }
}

/// An LU factorization with partial pivoting of a square block, in place (L's unit diagonal
/// implied); the row swaps are in `pivots`. False when a pivot is zero (or not finite).
#[inline(always)]
pub fn lu(m: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    for k in 0..n {
        let column = &m[k * n..(k + 1) * n];
        let p = (k..n).fold(k, |p, i| if column[i].abs() > column[p].abs() { i } else { p });
        pivots[k] = p;
        let pivot = column[p];
        if !(pivot.is_finite() && pivot != 0.0) {
            return false;
        }
        if p != k {
            for j in 0..n {
                m.swap(j * n + k, j * n + p);
            }
        }
        for v in &mut m[k * n + k + 1..(k + 1) * n] {
            *v /= pivot;
        }
        let (left, right) = m.split_at_mut((k + 1) * n);
        let multipliers = &left[k * n + k + 1..(k + 1) * n];
        for column in right.chunks_exact_mut(n) {
            let ukj = column[k];
            for (v, l) in column[k + 1..].iter_mut().zip(multipliers) {
                *v -= l * ukj;
            }
        }
    }
    true
}

/// Solves L·U·X = B in place for the blocks `xs` of `rhs` (the same rows, the columns of all
/// of them together), with the factors of [`lu`]. The right-hand sides are gathered by rows,
/// so that each substitution step updates a whole row at once; every element is updated in
/// ascending (forward) and descending (back) order of the factors' columns.
#[inline(always)]
pub fn lu_solve(factors: &[f64], n: usize, pivots: &[usize], rhs: &mut [f64], xs: &[Block]) {
    let m: usize = xs.iter().map(|x| x.cols).sum();
    let mut rows = vec![0.0; n * m];
    let columns = || xs.iter().flat_map(|x| (0..x.cols).map(move |j| x.at(0, j)));
    for (j, start) in columns().enumerate() {
        for (i, &v) in rhs[start..start + n].iter().enumerate() {
            rows[i * m + j] = v;
        }
    }
    for (k, &p) in pivots.iter().enumerate() {
        if p != k {
            for j in 0..m {
                rows.swap(k * m + j, p * m + j);
            }
        }
    }
    for k in 0..n {
        let (done, rest) = rows.split_at_mut((k + 1) * m);
        let row_k = &done[k * m..];
        for (row, &l) in rest.chunks_exact_mut(m).zip(&factors[k * n + k + 1..(k + 1) * n]) {
            for (v, x) in row.iter_mut().zip(row_k) {
                *v -= l * x;
            }
        }
    }
    for k in (0..n).rev() {
        let (before, from_k) = rows.split_at_mut(k * m);
        let row_k = &mut from_k[..m];
        let pivot = factors[k * n + k];
        for v in row_k.iter_mut() {
            *v /= pivot;
        }
        for (row, &u) in before.chunks_exact_mut(m).zip(&factors[k * n..k * n + k]) {
            for (v, x) in row.iter_mut().zip(row_k.iter()) {
                *v -= u * x;
            }
        }
    }
    for (j, start) in columns().enumerate() {
        for (i, v) in rhs[start..start + n].iter_mut().enumerate() {
            *v = rows[i * m + j];
        }
    }
}
