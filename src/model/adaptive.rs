//! The error-controlled integrator: Dormand–Prince 5(4) (Hairer's DOPRI5), local
//! extrapolation, FSAL, its fourth-order continuous extension for locating contact changes.
//!
//! Why an explicit pair: at the paper's orifice resistances (RF ≥ 1e5 Pa·s/kg) the fastest
//! mode of the truck is the chamber exchange, 1/τ ≲ 500 s⁻¹, and the weighting's 100 Hz
//! low-pass, 628 s⁻¹; DOPRI5 is stable up to |λ·dt| ≈ 3.3, i.e. steps of 5 ms, while a
//! tolerance of 1e-6 on a road asks for about 1 ms: accuracy, not stability, sets the step.
//! A linearly-implicit (Rosenbrock) pair would need the Jacobian of the opening contacts and an
//! LU of 40×40 every step (about three times the cost of DOPRI5's six evaluations) for a
//! third-order method. Below RF ≈ 2e4 (τ < 0.4 ms) the pneumatics become stiff and the step is
//! bounded by stability (dt ≈ 3.3·τ): the cost grows like 1/RF and is capped by [`MAX_STEPS`].
//!
//! Contact changes (a tyre or a cushion corner losing or regaining contact, an end stop reached
//! or left) are kinks of the right-hand side. Inside a step they cost the pair its order, so an
//! accepted step that changes the sign of an event function is cut back to the earliest root,
//! located on the continuous extension, and re-taken from its start to land there.

use nalgebra::DVector;

use super::state_space::{StateSpace, OPEN};
use super::{rk4, Params};

/// At most this many event functions.
pub const MAX_EVENTS: usize = 24;

/// The most steps one call may take before it is refused (a stiff setting, not a hang).
pub const MAX_STEPS: usize = 1_000_000;

/// A step (relative to the time, at least 1 s) the error control may not cut below: the
/// solution is not smooth there.
const UNDERFLOW: f64 = 1e-14;

/// Steps after which the pace of a call is extrapolated against [`MAX_STEPS`].
const PACE_STEPS: usize = 1000;

/// A system ẋ = f(t, x) with event functions whose sign changes mark kinks of f.
pub trait Ode {
    fn rate(&self, t: f64, x: &DVector<f64>, out: &mut DVector<f64>);
    /// How many event functions [`Ode::events`] writes.
    fn event_count(&self) -> usize {
        0
    }
    fn events(&self, _t: f64, _x: &DVector<f64>, _out: &mut [f64]) {}
    /// The size below which component i counts as absolute error (its tolerance is
    /// rtol·(scale + |x_i|)).
    fn scale(&self, i: usize) -> f64;
}

// Dormand–Prince 5(4) coefficients.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// Fifth- minus fourth-order weights (the error estimate).
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
/// The continuous extension's weights (Hairer, Nørsett, Wanner, II.6, contd5).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// What a call did, for the step-size table and the benchmark.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub events: usize,
}

/// Buffers kept between calls (stepping does not allocate after the first call) and the step
/// size to try next.
#[derive(Clone, Debug)]
pub struct Work {
    k: [DVector<f64>; 7],
    start: DVector<f64>,
    probe: DVector<f64>,
    /// Points of the continuous extension while events are located.
    eval: DVector<f64>,
    pub next_dt: f64,
    pub stats: Stats,
}

impl Work {
    pub fn new(n: usize) -> Self {
        Work {
            k: std::array::from_fn(|_| DVector::zeros(n)),
            start: DVector::zeros(n),
            probe: DVector::zeros(n),
            eval: DVector::zeros(n),
            next_dt: 0.0,
            stats: Stats::default(),
        }
    }

    /// Buffers for `n` states, kept once made: a simulation holds a `Work::new(0)` whatever its
    /// integrator, so that one that never steps adaptively (the exact and RK4 runs, their FMU
    /// states) carries none of the 3 KiB of them.
    fn fit(&mut self, n: usize) {
        if self.start.len() != n {
            *self = Work { next_dt: self.next_dt, stats: self.stats, ..Work::new(n) };
        }
    }
}

/// One DOPRI5 step of dt from x (k[0] = f(t, x) on entry) into `probe`, the stages in k.
fn stage_step<S: Ode>(sys: &S, t: f64, x: &DVector<f64>, dt: f64, w: &mut Work) {
    for s in 1..7 {
        w.probe.copy_from(x);
        for (j, &a) in A[s][..s].iter().enumerate() {
            if a != 0.0 {
                w.probe.axpy(dt * a, &w.k[j], 1.0);
            }
        }
        sys.rate(t + C[s] * dt, &w.probe, &mut w.k[s]);
    }
    // Stage 7 was evaluated at the fifth-order solution (A[6] = b): that is the new point.
    w.probe.copy_from(x);
    for (j, &b) in A[6].iter().enumerate() {
        if b != 0.0 {
            w.probe.axpy(dt * b, &w.k[j], 1.0);
        }
    }
}

/// The scaled RMS of the error estimate between `start` and `probe`.
fn error_norm<S: Ode>(sys: &S, dt: f64, rtol: f64, w: &Work) -> f64 {
    let n = w.start.len();
    let mut sum = 0.0;
    for i in 0..n {
        let e: f64 = E.iter().zip(&w.k).map(|(e, k)| e * k[i]).sum::<f64>() * dt;
        let scale = rtol * (sys.scale(i) + w.start[i].abs().max(w.probe[i].abs()));
        sum += (e / scale).powi(2);
    }
    (sum / n as f64).sqrt()
}

/// The continuous extension at θ ∈ [0, 1] of the step of dt from `start` to `probe` (k[6] =
/// f at `probe`), written into `out`.
fn dense(w: &Work, dt: f64, theta: f64, out: &mut DVector<f64>) {
    for i in 0..out.len() {
        let (y0, y1) = (w.start[i], w.probe[i]);
        let r2 = y1 - y0;
        let r3 = dt * w.k[0][i] - r2;
        let r4 = r2 - dt * w.k[6][i] - r3;
        let r5 = dt * D.iter().zip(&w.k).map(|(d, k)| d * k[i]).sum::<f64>();
        out[i] = y0 + theta * (r2 + (1.0 - theta) * (r3 + theta * (r4 + (1.0 - theta) * r5)));
    }
}

/// The earliest θ ∈ (0, 1] at which an event function changes sign over the accepted step,
/// as the right end of a bracket (the new sign holds there), or None.
fn earliest_event<S: Ode>(
    sys: &S,
    (t, dt): (f64, f64),
    (before, after): (&[f64], &[f64]),
    w: &Work,
    buf: &mut DVector<f64>,
) -> Option<f64> {
    let m = sys.event_count();
    let mut earliest: Option<f64> = None;
    let mut values = [0.0; MAX_EVENTS];
    for e in 0..m {
        if before[e] == 0.0 || (before[e] > 0.0) == (after[e] > 0.0) {
            continue;
        }
        // Illinois regula falsi on the continuous extension, in θ.
        let (mut lo, mut hi, mut g_lo) = (0.0, earliest.unwrap_or(1.0), before[e]);
        let mut g_hi = after[e];
        if hi < 1.0 {
            dense(w, dt, hi, buf);
            sys.events(t + hi * dt, buf, &mut values);
            g_hi = values[e];
        }
        if (g_lo > 0.0) == (g_hi > 0.0) {
            continue; // changes sign only after an earlier event
        }
        let mut side = 0;
        for _ in 0..60 {
            if hi - lo <= 1e-10 {
                break;
            }
            let mid = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            let mid = if mid > lo && mid < hi { mid } else { 0.5 * (lo + hi) };
            dense(w, dt, mid, buf);
            sys.events(t + mid * dt, buf, &mut values);
            let g = values[e];
            if (g > 0.0) == (g_lo > 0.0) {
                lo = mid;
                g_lo = g;
                if side == -1 {
                    g_hi *= 0.5;
                }
                side = -1;
            } else {
                hi = mid;
                g_hi = g;
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
        // A root at the very start is the change just stepped onto, seen again because the
        // re-taken step landed a rounding short of it: nothing to cut.
        if hi > 1e-6 {
            earliest = Some(hi);
        }
    }
    earliest
}

/// The step the linear model's fastest mode allows this explicit pair at rest, about: RK4's
/// stability limit, whose region is close to DOPRI5's (|z| ≈ 2.8 and 3.3 on the negative real
/// axis), with the orifice at the default valves' opening. Where the eigenvalues cannot be found
/// (the stiffest sets: a 1.5 kg cargo under 4e7 N·s/m³ defeated the Schur iteration), 2.8 over
/// a bound of the spectral radius, which errs towards the smaller step.
pub fn stability_step(params: &Params) -> Option<f64> {
    let ss = StateSpace::new(params, OPEN);
    rk4::stable_step_limit(&ss).or_else(|| Some(2.8 / rk4::spectral_radius_bound(&ss)).filter(|step| step.is_finite()))
}

/// Advances x from t over h at relative tolerance rtol, stepping onto every sign change of the
/// event functions. Refuses (state left at the last accepted point, Err) when it would take
/// more than [`MAX_STEPS`] or when the step size underflows.
pub fn advance<S: Ode>(sys: &S, x: &mut DVector<f64>, t0: f64, h: f64, rtol: f64, w: &mut Work) -> Result<(), String> {
    w.fit(x.len());
    let m = sys.event_count();
    assert!(m <= MAX_EVENTS);
    let (mut before, mut after) = ([0.0; MAX_EVENTS], [0.0; MAX_EVENTS]);
    let mut buf = std::mem::replace(&mut w.eval, DVector::zeros(0));
    let end = t0 + h;
    let mut t = t0;
    // Each call has inputs of its own: f at the start is evaluated anew (FSAL within a call).
    sys.rate(t, x, &mut w.k[0]);
    sys.events(t, x, &mut before[..m]);
    if w.next_dt <= 0.0 || !w.next_dt.is_finite() {
        // The first call's length is a guess of the time scale, unless it is a remainder of
        // rounding: steps would start from there and be refused as fallen.
        w.next_dt = if h > UNDERFLOW * t0.abs().max(1.0) { (1e-3f64).min(h) } else { 1e-3 };
    }
    let mut steps = 0;
    let result = loop {
        let remaining = end - t;
        if remaining <= 1e-15 * end.abs().max(h) {
            break Ok(());
        }
        steps += 1;
        // Refused as soon as the pace so far says the cap would be passed: a stiff setting
        // costs a thousand steps, not a million, before the host hears of it.
        let projected = if t > t0 { steps as f64 * h / (t - t0) } else { f64::INFINITY };
        if steps > MAX_STEPS || (steps > PACE_STEPS && projected > MAX_STEPS as f64) {
            break Err(format!(
                "the adaptive integrator would need more than {MAX_STEPS} steps for a communication step of {h} s: its steps fell to {:e} s, the time scale of the fastest mode (a very light cargo layer or wheel on a stiff spring or damper, a very small RF), or rtol = {rtol} is too tight",
                w.next_dt
            ));
        }
        let last = w.next_dt >= remaining;
        let dt = if last { remaining } else { w.next_dt };
        // A last step as short as what remains is legal however short (a master's rounding
        // remainder); a step the error control cut that far is not.
        if !last && dt <= UNDERFLOW * t.abs().max(1.0) {
            break Err(format!(
                "the adaptive integrator's step fell to {dt:e} s at {:e} s into the step of {h:e} s (the solution is not smooth there)",
                t - t0
            ));
        }
        w.start.copy_from(x);
        stage_step(sys, t, x, dt, w);
        let err = error_norm(sys, dt, rtol, w);
        if !err.is_finite() || err > 1.0 {
            w.stats.rejected += 1;
            let factor = if err.is_finite() { (0.9 * err.powf(-0.2)).max(0.2) } else { 0.2 };
            w.next_dt = dt * factor;
            continue;
        }
        let factor = if err == 0.0 { 10.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 10.0) };
        if !last {
            w.next_dt = dt * factor;
        } else {
            w.next_dt = w.next_dt.max(dt * factor.min(1.0));
        }
        sys.events(t + dt, &w.probe, &mut after[..m]);
        let cut = earliest_event(sys, (t, dt), (&before[..m], &after[..m]), w, &mut buf);
        match cut {
            Some(theta) if theta < 1.0 - 1e-12 => {
                // Re-take the step to land on the change: no kink inside it.
                let dt_event = theta * dt;
                w.stats.events += 1;
                stage_step(sys, t, x, dt_event, w);
                x.copy_from(&w.probe);
                t += dt_event;
                sys.rate(t, x, &mut w.k[0]);
                sys.events(t, x, &mut before[..m]);
            }
            _ => {
                x.copy_from(&w.probe);
                t = if last { end } else { t + dt };
                // FSAL: the last stage is f at the new point.
                let (first, rest) = w.k.split_at_mut(6);
                std::mem::swap(&mut first[0], &mut rest[0]);
                before[..m].copy_from_slice(&after[..m]);
            }
        }
        w.stats.accepted += 1;
    };
    w.eval = buf;
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẍ = −ω²x, with an event at x = 0.
    struct Oscillator(f64);

    impl Ode for Oscillator {
        fn rate(&self, _: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
            out[0] = x[1];
            out[1] = -self.0 * self.0 * x[0];
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&self, _: f64, x: &DVector<f64>, out: &mut [f64]) {
            out[0] = x[0];
        }
        fn scale(&self, _: usize) -> f64 {
            1e-3
        }
    }

    #[test]
    fn the_error_follows_the_tolerance() {
        let w0 = 2.0 * std::f64::consts::PI;
        let mut errors = Vec::new();
        for rtol in [1e-4, 1e-6, 1e-8] {
            let mut x = DVector::from_vec(vec![1.0, 0.0]);
            let mut w = Work::new(2);
            for k in 0..100 {
                advance(&Oscillator(w0), &mut x, k as f64 * 0.1, 0.1, rtol, &mut w).unwrap();
            }
            // Ten periods: back to (1, 0).
            errors.push((x[0] - 1.0).abs().max(x[1].abs() / w0));
        }
        assert!(errors[0] < 1e-2 && errors[2] < 1e-6, "{errors:?}");
        assert!(errors[0] / errors[1] > 10.0 && errors[1] / errors[2] > 10.0, "{errors:?}");
    }

    /// The oscillator crosses zero at t = 1/4 + k/2: every crossing is stepped onto.
    #[test]
    fn steps_land_on_events() {
        let mut x = DVector::from_vec(vec![1.0, 0.0]);
        let mut w = Work::new(2);
        advance(&Oscillator(2.0 * std::f64::consts::PI), &mut x, 0.0, 2.1, 1e-8, &mut w).unwrap();
        assert_eq!(w.stats.events, 4, "{:?}", w.stats);
    }

    /// A master's rounding remainder (h far below the underflow limit) is a legal step: it is
    /// taken at any time, leaves the step-size guess alone, and the next ordinary step follows
    /// in a few steps, as from a call of its own.
    #[test]
    fn a_tiny_last_step_is_taken() {
        for (t0, first) in [(0.0, true), (0.0, false), (1e4, false)] {
            let mut x = DVector::from_vec(vec![1.0, 0.0]);
            let mut w = Work::new(2);
            if !first {
                advance(&Oscillator(1.0), &mut x, t0 - 0.01, 0.01, 1e-8, &mut w).unwrap();
            }
            let (before, guess) = (x.clone(), w.next_dt);
            for h in [1e-16, 3e-15, 5e-324] {
                advance(&Oscillator(1.0), &mut x, t0, h, 1e-8, &mut w).unwrap();
            }
            assert!((&x - &before).amax() < 1e-14, "{x} from {before}");
            if !first {
                assert_eq!(w.next_dt, guess);
            }
            let accepted = w.stats.accepted;
            advance(&Oscillator(1.0), &mut x, t0, 0.01, 1e-8, &mut w).unwrap();
            assert!(w.stats.accepted - accepted <= 10, "{:?}", w.stats);
        }
    }

    /// f is NaN from `blows_up` on: the error control cuts the step to nothing just before it.
    struct Blowup {
        blows_up: f64,
    }

    impl Ode for Blowup {
        fn rate(&self, t: f64, _: &DVector<f64>, out: &mut DVector<f64>) {
            out[0] = if t < self.blows_up { 1.0 } else { f64::NAN };
        }
        fn scale(&self, _: usize) -> f64 {
            1.0
        }
    }

    /// The refusal of a step the error control cut to nothing says when in the step it fell
    /// (the time since the step's start, not since the call's zero).
    #[test]
    fn a_fallen_step_says_when_it_fell() {
        let mut x = DVector::from_vec(vec![0.0]);
        let mut w = Work::new(1);
        let e = advance(&Blowup { blows_up: 100.3 }, &mut x, 100.0, 1.0, 1e-6, &mut w).unwrap_err();
        let at: f64 = e.split(" at ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
        assert!((at - 0.3).abs() < 1e-9, "{e}");
        assert!(e.contains("into the step of 1e0 s"), "{e}");
        assert!((x[0] - at).abs() < 1e-9, "{x}: the last accepted point");
    }

    /// A mode of 1e7 rad/s bounds DOPRI5's steps to about 0.3 µs: a second of it would take
    /// three million. Refused after the first thousand, not the millionth.
    #[test]
    fn a_stiff_call_is_refused_early() {
        let mut x = DVector::from_vec(vec![1.0, 0.0]);
        let mut w = Work::new(2);
        let e = advance(&Oscillator(1e7), &mut x, 0.0, 1.0, 1e-6, &mut w).unwrap_err();
        assert!(e.contains("would need more than"), "{e}");
        assert!(w.stats.accepted + w.stats.rejected <= 2 * PACE_STEPS, "{:?}", w.stats);
        assert!(x.iter().all(|v| v.is_finite()));
    }

    /// The default truck's fastest mode leaves DOPRI5 steps of milliseconds; a 7 kg body under
    /// cushions of 1.3e7 N·s/m³ (a set the fuzzer found, 36 s for 33 ms under ASan) a tiny one.
    #[test]
    fn the_stability_step_follows_the_fastest_mode() {
        let default = stability_step(&Params::default()).unwrap();
        assert!(default > 1e-4, "{default}");
        let stiff = Params { mb: 7.1, cc: 1.294e7, ctrl: 1.294e5, ..Params::default() };
        let step = stability_step(&stiff).unwrap();
        assert!(step < 1e-6, "{step}");
        // Its eigenvalues out of reach: the bound of the spectral radius answers.
        let stiffest = Params { mc: 1.5304, cc: 4.2578e7, ..Params::default() };
        assert!(rk4::stable_step_limit(&StateSpace::new(&stiffest, OPEN)).is_none());
        let step = stability_step(&stiffest).unwrap();
        assert!(step < 1e-7, "{step}");
    }
}
