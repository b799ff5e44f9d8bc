//! The fuzzed values the targets share: value references, numbers over the whole f64 range,
//! times, and the experiment's tolerance with the check that a bad one is refused.

use fmi2::types::Status;

/// A value reference: mostly one of the model's, sometimes anything.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    Known(u8),
    Any(u32),
}

impl Vr {
    /// The value reference, with `n` the number of the model's variables.
    pub fn get(self, n: usize) -> u32 {
        match self {
            Vr::Known(i) => i as u32 % n as u32,
            Vr::Any(v) => v,
        }
    }
}

/// A fuzzed tolerance of fmi2SetupExperiment or fmi3EnterInitializationMode: whether it is
/// defined, and its value (any number, NaN, −1 and ±inf included).
pub fn tolerance(tolerance: Option<Num>) -> (bool, f64) {
    (tolerance.is_some(), tolerance.map_or(0.0, Num::value))
}

/// A defined tolerance that is no positive finite number is refused, in any state (it was
/// taken silently); `status` is the call's.
#[track_caller]
pub fn assert_tolerance_checked((defined, tolerance): (bool, f64), status: Status, what: &str) {
    if defined && !(tolerance.is_finite() && tolerance > 0.0) {
        assert_eq!(status, Status::Error, "{what} took the tolerance {tolerance}");
    }
}

/// A time for a call that takes one: the FMU's own, an offset from it, or anything.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum When {
    Now,
    NowPlus(Num),
    Absolute(Num),
}

impl When {
    pub fn at(self, now: f64) -> f64 {
        match self {
            When::Now => now,
            When::NowPlus(d) => now + d.value(),
            When::Absolute(t) => t.value(),
        }
    }
}

/// A fuzzed number: raw bits, the specials, or a value spread over many decades.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum Num {
    Bits(u64),
    Nan,
    Inf,
    NegInf,
    Zero,
    NegZero,
    /// sign · mantissa/65535 · 10^exponent, exponent in −12..=12 (and rarely beyond).
    Decades(bool, u16, i8),
}

impl Num {
    pub fn value(self) -> f64 {
        match self {
            Num::Bits(b) => f64::from_bits(b),
            Num::Nan => f64::NAN,
            Num::Inf => f64::INFINITY,
            Num::NegInf => f64::NEG_INFINITY,
            Num::Zero => 0.0,
            Num::NegZero => -0.0,
            Num::Decades(negative, mantissa, exponent) => {
                let exponent = if exponent.unsigned_abs() > 100 { exponent as i32 * 3 } else { exponent as i32 % 13 };
                let v = (mantissa as f64 / 65535.0) * 10f64.powi(exponent);
                if negative {
                    -v
                } else {
                    v
                }
            }
        }
    }
}
