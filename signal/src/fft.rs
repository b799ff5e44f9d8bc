//! An in-place radix-2 FFT: Welch's segments and the road crate's isotropic filters are powers
//! of two, so nothing more is needed. The twiddles are the caller's: Welch takes them from the
//! platform's sin and cos ([`twiddles`]), the road from its own deterministic cosine, so that a
//! road is the same bits on every platform.

use std::f64::consts::PI;

/// e^(−2πik/n) for k < n/2, from the platform's sin and cos.
pub fn twiddles(n: usize) -> Vec<(f64, f64)> {
    (0..n / 2)
        .map(|k| {
            let (sin, cos) = (-2.0 * PI * k as f64 / n as f64).sin_cos();
            (cos, sin)
        })
        .collect()
}

/// Transforms (re, im) in place, of length 2·`twiddles.len()` (a power of two): forward
/// (e^{−iωt}), or `inverse` (e^{+iωt} and the 1/N).
pub fn transform(re: &mut [f64], im: &mut [f64], twiddles: &[(f64, f64)], inverse: bool) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n, "FFT length {n} is not a power of two");
    assert_eq!(n, 2 * twiddles.len(), "an FFT of {n} points with the twiddles of {}", 2 * twiddles.len());
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits().checked_shr(usize::BITS - bits).unwrap_or(0);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { -1.0 } else { 1.0 };
    // A stage's twiddles side by side (every stride-th of the table, sin signed), and each
    // block's halves as slices of the same length: the butterflies, most of a Welch PSD's time,
    // check no index and read nothing strided (half the instructions of indexing the table; the
    // same arithmetic, so the same bits).
    let (mut cos, mut sin) = (vec![0.0; n / 2], vec![0.0; n / 2]);
    let mut len = 2;
    while len <= n {
        let (half, stride) = (len / 2, n / len);
        for (k, &(c, s)) in twiddles.iter().step_by(stride).enumerate() {
            (cos[k], sin[k]) = (c, sign * s);
        }
        let (cos, sin) = (&cos[..half], &sin[..half]);
        for (re, im) in re.chunks_exact_mut(len).zip(im.chunks_exact_mut(len)) {
            let ((re_a, re_b), (im_a, im_b)) = (re.split_at_mut(half), im.split_at_mut(half));
            let (re_b, im_a, im_b) = (&mut re_b[..half], &mut im_a[..half], &mut im_b[..half]);
            for k in 0..half {
                let (tr, ti) = (re_b[k] * cos[k] - im_b[k] * sin[k], re_b[k] * sin[k] + im_b[k] * cos[k]);
                re_b[k] = re_a[k] - tr;
                im_b[k] = im_a[k] - ti;
                re_a[k] += tr;
                im_a[k] += ti;
            }
        }
        len *= 2;
    }
    if inverse {
        let scale = 1.0 / n as f64;
        re.iter_mut().chain(im.iter_mut()).for_each(|v| *v *= scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_the_discrete_fourier_transform() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|i| ((i * 7 % 13) as f64 - 6.0) * 0.3 + (i as f64).sin()).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        transform(&mut re, &mut im, &twiddles(n), false);
        for k in 0..n {
            let (mut dr, mut di) = (0.0, 0.0);
            for (t, v) in x.iter().enumerate() {
                let a = -2.0 * PI * (k * t) as f64 / n as f64;
                dr += v * a.cos();
                di += v * a.sin();
            }
            assert!((re[k] - dr).abs() < 1e-9 && (im[k] - di).abs() < 1e-9, "bin {k}");
        }
        transform(&mut re, &mut im, &twiddles(n), true);
        for (t, v) in x.iter().enumerate() {
            assert!((re[t] - v).abs() < 1e-12 && im[t].abs() < 1e-12, "sample {t} back");
        }
    }
}
