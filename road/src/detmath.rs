//! exp, ln and cos from IEEE basic arithmetic only. The platform's libm may differ in the last
//! bit between Linux and Windows; these do not, so a road is bit-identical everywhere.

/// ln 2 split as in fdlibm: the high part has trailing zero bits, so k·LN2_HI is exact.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// 2^k for k in the normal range.
fn pow2(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// e^x for |x| < 700.
pub fn exp(x: f64) -> f64 {
    assert!(x.abs() < 700.0, "exp({x}) out of range");
    let k = (x / (LN2_HI + LN2_LO)).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Taylor series of e^r for |r| ≤ 0.35: the 18th term is below 1e-20.
    let mut term = 1.0;
    let mut sum = 1.0;
    for i in 1..18 {
        term *= r / i as f64;
        sum += term;
    }
    sum * pow2(k as i64)
}

/// ln x for finite x > 0.
pub fn ln(x: f64) -> f64 {
    assert!(x > 0.0 && x.is_finite(), "ln({x})");
    let (mut m, mut e) = (x, 0i64);
    if m < f64::MIN_POSITIVE {
        m *= pow2(60);
        e -= 60;
    }
    let bits = m.to_bits();
    e += ((bits >> 52) & 0x7ff) as i64 - 1023;
    m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m > std::f64::consts::SQRT_2 {
        m /= 2.0;
        e += 1;
    }
    // ln m = 2·atanh(s), s = (m − 1)/(m + 1), |s| ≤ 0.172: odd powers up to s^31.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut power = s;
    let mut sum = 0.0;
    for k in 0..16 {
        sum += power / (2 * k + 1) as f64;
        power *= s2;
    }
    e as f64 * LN2_HI + (e as f64 * LN2_LO + 2.0 * sum)
}

/// cos x, accurate to 1e-15 for |x| ≤ 9 (events need [0, 2π]); the reduction by an
/// inexact 2π loses accuracy in proportion to |x| beyond.
pub fn cos(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Reduce to [−π, π], then to [−π/2, π/2] with cos(x) = −cos(x ∓ π).
    let mut r = x - TAU * (x / TAU).round();
    let mut sign = 1.0;
    if r > PI / 2.0 {
        r -= PI;
        sign = -1.0;
    } else if r < -PI / 2.0 {
        r += PI;
        sign = -1.0;
    }
    let r2 = r * r;
    let mut term = 1.0;
    let mut sum = 1.0;
    for i in 1..12 {
        term *= -r2 / ((2 * i - 1) * (2 * i)) as f64;
        sum += term;
    }
    sign * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_libm_to_a_few_ulps() {
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300);
        for i in -2000..2000 {
            let x = i as f64 * 0.173_21;
            assert!(close(exp(x / 10.0), (x / 10.0).exp()), "exp {x}");
            let y = (i as f64 * 0.37).abs() + 1e-3;
            assert!(close(ln(y), y.ln()) || (ln(y) - y.ln()).abs() < 1e-15, "ln {y}: {} vs {}", ln(y), y.ln());
            let z = x / 40.0;
            assert!((cos(z) - z.cos()).abs() < 1e-15, "cos {z}: {} vs {}", cos(z), z.cos());
        }
        assert_eq!(ln(1.0), 0.0);
        assert!(close(ln(1e-310), 1e-310f64.ln()));
    }
}
