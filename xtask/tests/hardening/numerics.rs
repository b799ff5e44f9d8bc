//! Numerical robustness: long runs, whole parameter ranges, huge steps and inputs.

use super::*;

/// V10·(p1 − P10) + V20·(p2 − P10) − γ·P10·ν·h of the rear-left and rear-right springs: the
/// gas the orifice exchanges is conserved, so this must not move over any run.
fn conserved(fmu: &Fmu) -> [f64; 2] {
    let p = fmu.reals(&["V10", "V20", "gamma", "P10", "nu"].map(vr));
    let [v10, v20, gamma, p10, nu] = p[..] else { unreachable!() };
    let side = |p1: &str, p2: &str, h: &str| {
        let x = fmu.reals(&[vr(p1), vr(p2), vr(h)]);
        v10 * (x[0] - p10) + v20 * (x[1] - p10) - gamma * p10 * nu * x[2]
    };
    [side("p1_rl", "p2_rl", "h_rl"), side("p1_rr", "p2_rr", "h_rr")]
}

/// One hour over a bumpy road (exact and rk4), then the road held still: the conserved gas
/// does not drift, the outputs stay bounded, and at the end the truck is back at rest.
#[test]
fn a_one_hour_run_does_not_drift() {
    let h = if long() { H } else { 0.02 };
    let steps = (3600.0 / h).round() as usize;
    for integrator in [1, 2] {
        let fmu = Fmu::new("hour");
        assert_eq!(fmu.set_integer(&[vr("integrator")], &[integrator]), OK);
        fmu.initialize(road(0.0));
        let start = conserved(&fmu);
        // A drift of the conserved quantity by δ is a common pressure offset δ/(V10 + V20).
        let volume = fmu.reals(&[vr("V10")])[0] + fmu.reals(&[vr("V20")])[0];
        let mut peak = 0.0f64;
        let last = steps - (60.0 / h) as usize;
        for k in 0..steps {
            let t = k as f64 * h;
            let q = if k < last { road(t) } else { road(last as f64 * h) };
            assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), OK);
            assert_eq!(fmu.do_step(t, h), OK);
            if k % 1000 == 0 {
                let y = fmu.reals(&OUTPUTS.map(vr));
                assert!(y.iter().all(|v| v.is_finite()), "integrator {integrator}, t = {t}");
                peak = peak.max(y.iter().fold(0.0, |m, v| m.max(v.abs())));
            }
        }
        let end = conserved(&fmu);
        for side in 0..2 {
            let drift = (end[side] - start[side]).abs() / volume;
            assert!(drift < 1e-3, "integrator {integrator}: the conserved gas drifted by {drift:e} Pa of pressure");
        }
        assert!(peak < 100.0, "integrator {integrator}: outputs up to {peak}");
        let y = fmu.reals(&OUTPUTS.map(vr));
        assert!(
            y.iter().all(|v| v.abs() < 1e-6),
            "integrator {integrator}: not at rest after a minute of still road: {y:?}"
        );
        let drift = [0, 1].map(|side| (end[side] - start[side]).abs() / volume);
        eprintln!("integrator {integrator}: {steps} steps of {h} s, peak output {peak:.3}, drift {drift:?} Pa");
    }
}

/// A parameter set, a step size and an integrator: the run (a 5 mm bump under one wheel, then
/// `steps` steps) either is refused at initialization with a message naming a parameter, or
/// stays finite; the peak |state| of each of the 14 displacements, or the refusal message.
fn probe(settings: &[(&str, f64)], rear: c_int, integrator: c_int, h: f64, steps: usize) -> Result<Vec<f64>, String> {
    let fmu = Fmu::new("probe");
    for &(name, value) in settings {
        assert_eq!(fmu.set_real(&[vr(name)], &[value]), OK, "{name} = {value}: {:#?}", fmu.log());
    }
    assert_eq!(fmu.set_integer(&[vr("rearSuspension"), vr("integrator")], &[rear, integrator]), OK);
    // fmi2Warning (P10 not carrying a changed load) starts the run all the same.
    let status = fmu.exit_initialization();
    if !matches!(status, OK | WARNING) {
        let message = fmu.log().into_iter().find(|r| r.status == Status::Error).map(|r| r.message).unwrap_or_default();
        assert!(message.contains("parameter"), "refused without naming a parameter: {message}");
        return Err(message);
    }
    assert_eq!(fmu.set_real(&[vr("q3")], &[0.005]), OK);
    let displacements: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| {
            v.causality == Causality::Local
                && (v.name.ends_with("_z") || v.name.ends_with("_pitch") || v.name.ends_with("_roll"))
        })
        .map(|v| v.vr)
        .collect();
    let mut peak = vec![0.0f64; displacements.len()];
    for k in 0..steps {
        assert_eq!(fmu.do_step(k as f64 * h, h), OK, "{:#?}", fmu.log());
        let x = fmu.reals(&displacements);
        for (p, v) in peak.iter_mut().zip(&x) {
            assert!(v.is_finite(), "{settings:?} rear {rear} integrator {integrator} h {h}: not finite at step {k}");
            *p = p.max(v.abs());
        }
        let y = fmu.reals(&OUTPUTS.map(vr));
        assert!(y.iter().all(|v| v.is_finite()));
    }
    Ok(peak)
}

/// Whether the physics' own stability check refuses `rk4_step` for this set (what the FMU must
/// answer at initialization).
fn rk4_step_is_refused(rf: f64, mc: f64, rear: c_int, rk4_step: f64) -> bool {
    use vehicle_cargo::model::{rk4, state_space::StateSpace, Integrator, Params, Suspension, OPEN};
    let rear_suspension = if rear == 1 { Suspension::Air } else { Suspension::Leaf };
    let p = Params { rf, mc, rear_suspension, integrator: Integrator::Rk4, rk4_step, ..Params::default() };
    rk4::check_stability(&StateSpace::new(&p, OPEN), rk4_step).is_err()
}

/// RF over its whole range, the cargo mass from its minimum to 10 t (and the 20 t maximum),
/// steps from 1 µs to 1 s, both suspensions, both integrators: exact always runs and stays
/// bounded; rk4 is refused (naming rk4_step) exactly where its stability limit says, and
/// otherwise stays within the exact response.
#[test]
fn whole_parameter_ranges_and_step_sizes_stay_finite_or_are_refused_as_the_stability_check_says() {
    let rfs: &[f64] = if long() { &[1e4, 1e5, 1e6, 1e7, 1e8, 1e9] } else { &[1e4, 1e6, 1e9] };
    let masses: &[f64] =
        if long() { &[1.0, 10.0, 100.0, 1000.0, 3000.0, 10_000.0, 20_000.0] } else { &[1.0, 3000.0, 10_000.0] };
    let steps: &[f64] = if long() { &[1e-6, 1e-5, 1e-4, 1e-3, 0.0025, 0.01, 0.1, 1.0] } else { &[1e-6, 0.0025, 1.0] };
    let (mut cases, mut refused) = (0, 0);
    for &rf in rfs {
        for &mc in masses {
            for rear in [1, 2] {
                for &h in steps {
                    let settings = [("RF", rf), ("Mc", mc)];
                    let n = 40;
                    let exact =
                        probe(&settings, rear, 1, h, n).expect("the exact integrator takes every parameter set");
                    let scale = exact.iter().cloned().fold(0.0, f64::max);
                    assert!(scale < 1.0, "RF {rf} Mc {mc} rear {rear} h {h}: exact peak {scale} m for a 5 mm bump");
                    cases += 1;
                    for rk4_step in [0.0025, 1e-4] {
                        let settings = [("RF", rf), ("Mc", mc), ("rk4_step", rk4_step)];
                        // Keep the sub-step count sane: n steps of h in sub-steps of rk4_step.
                        if h / rk4_step > 2e3 {
                            continue;
                        }
                        cases += 1;
                        // Refused exactly when rk4_step is past the set's stability limit.
                        let past_limit = rk4_step_is_refused(rf, mc, rear, rk4_step);
                        match probe(&settings, rear, 2, h, n) {
                            Err(message) => {
                                assert!(
                                    past_limit,
                                    "RF {rf} Mc {mc} rear {rear}: rk4_step {rk4_step} refused: {message}"
                                );
                                assert!(message.contains("rk4_step"), "{message}");
                                refused += 1;
                            }
                            Ok(peak) => {
                                assert!(!past_limit, "RF {rf} Mc {mc} rear {rear}: rk4_step {rk4_step} accepted");
                                for (r, e) in peak.iter().zip(&exact) {
                                    assert!(
                                        *r <= 10.0 * e.max(1e-3 * scale) + 1e-12,
                                        "rk4 {settings:?} rear {rear} h {h}: {r} vs exact {e}"
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    eprintln!("{cases} cases, {refused} rk4 settings refused at initialization");
}

/// RK4's amplification |R(z)|, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
fn amplification(re: f64, im: f64) -> f64 {
    let z = (re, im);
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let mut r = (1.0 / 24.0, 0.0);
    for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
        r = mul(r, z);
        r.0 += c;
    }
    (r.0 * r.0 + r.1 * r.1).sqrt()
}

/// The FMU's stability check bisects each eigenvalue's ray for the edge of RK4's region,
/// assuming the region is star-shaped about 0 within |z| < 3: along every ray into the left
/// half-plane, the stable part must be one interval from 0 (no unstable gap below the edge).
#[test]
fn rk4_stability_region_is_star_shaped_as_the_check_assumes() {
    for k in 0..=1800 {
        let angle = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 1800.0;
        let (c, s) = (angle.cos(), angle.sin());
        let mut left = false;
        for i in 1..=30_000 {
            let r = 3.0 * i as f64 / 30_000.0;
            let stable = amplification(r * c, r * s) <= 1.0 + 1e-12;
            if !stable {
                left = true;
            } else {
                assert!(!left, "angle {angle}: stable again at |z| = {r} after an unstable stretch");
            }
        }
        assert!(left, "angle {angle}: stable up to |z| = 3, past the bisection's bracket");
    }
}

/// With rk4, only rk4_step decides stability: a communication step many times rk4_step is
/// split into sub-steps no longer than it. Just inside the limit the FMU accepts and stays
/// bounded over many communication steps of every size; just outside it refuses.
#[test]
fn rk4_just_inside_its_limit_stays_bounded_for_any_communication_step() {
    for (rf, mc) in [(1e4, 3000.0), (1e6, 1.0), (1e9, 20_000.0)] {
        let p = vehicle_cargo::model::Params {
            rf,
            mc,
            integrator: vehicle_cargo::model::Integrator::Rk4,
            ..Default::default()
        };
        let ss = vehicle_cargo::model::state_space::StateSpace::new(&p, vehicle_cargo::model::OPEN);
        let limit = vehicle_cargo::model::rk4::stable_step_limit(&ss).unwrap();
        if limit < 1e-6 {
            continue;
        }
        // 2 % past the limit is refused, where that is inside rk4_step's range (≤ 1 s).
        if limit * 1.02 <= 1.0 {
            let outside = probe(&[("RF", rf), ("Mc", mc), ("rk4_step", limit * 1.02)], 1, 2, 0.01, 1);
            let message = outside.expect_err(&format!("RF {rf} Mc {mc}: rk4_step 2% past the limit {limit} accepted"));
            assert!(message.contains("beyond RK4's stability limit"), "{message}");
        }
        let inside = limit * 0.999;
        let exact = probe(&[("RF", rf), ("Mc", mc)], 1, 1, 0.05, 100).unwrap();
        for h in [inside, 3.0 * inside, 0.05] {
            let n = ((5.0 / h) as usize).min(2000);
            let peak = probe(&[("RF", rf), ("Mc", mc), ("rk4_step", inside)], 1, 2, h, n).unwrap();
            let scale = exact.iter().cloned().fold(0.0, f64::max);
            for (r, e) in peak.iter().zip(&exact) {
                assert!(*r <= 10.0 * e.max(1e-3 * scale), "RF {rf} Mc {mc} rk4_step {inside} h {h}: {r} vs exact {e}");
            }
        }
    }
}

/// Parameters inside their declared ranges (K2) that leave the rear air springs with no static
/// stiffness (ν = 0 and α = 0: KV12 + KA = 0): the body has no static equilibrium. The FMU
/// must refuse them with a message naming the parameters, not panic in the Cholesky solve.
#[test]
fn air_springs_without_static_stiffness_are_refused_not_a_panic() {
    let fmu = Fmu::new("stiffness");
    assert_eq!(fmu.set_real(&[vr("nu"), vr("alpha")], &[0.0, 0.0]), OK);
    let status = fmu.exit_initialization();
    let log = fmu.log();
    assert!(!log.iter().any(|r| r.message.contains("internal error")), "a panic was caught: {log:#?}");
    fmu.assert_refused(status, &["fmi2ExitInitializationMode", "nu"]);
}

/// A finite input near the top of the f64 range (K1): the static equilibrium (tyre force Kt·q)
/// overflowed, and fmi2GetReal returned inf or NaN with fmi2OK. Found by the api_sequence
/// fuzzer (fuzz/regressions/api_sequence/huge-input.input). Refused by fmi2SetReal, outside
/// q1's range; the equilibrium of the start value stays readable.
#[test]
fn a_huge_finite_input_is_refused() {
    let fmu = Fmu::new("huge input");
    // SAFETY: a live component.
    unsafe {
        assert_eq!((fmu.api.setup_experiment)(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmu.api.enter_initialization_mode)(fmu.c), OK);
    }
    let status = fmu.set_real(&[vr("q1")], &[-3.5e305]);
    fmu.assert_refused(status, &["fmi2SetReal", "q1 = -35000000", "is outside its range [-10, 10]"]);
    let (read, values) = fmu.get_real(&observed());
    let bad: Vec<&str> =
        observed().iter().zip(&values).filter(|(_, v)| !v.is_finite()).map(|(&r, _)| variable(r).name).collect();
    assert_eq!((read, bad), (OK, vec![]), "after the refusal");
}

/// A huge communication step with the exact integrator (K3): the matrix exponential overflowed
/// and the state became NaN, reported with fmi2OK. Refused before the state changes; the last
/// point stays readable and finite.
#[test]
fn a_huge_exact_step_is_refused() {
    for h in [1e100, 1e300] {
        let fmu = Fmu::new("huge step");
        fmu.initialize([0.01, 0.0, 0.0, 0.0]);
        fmu.assert_refused(fmu.do_step(0.0, h), &["fmi2DoStep", "overflows the exact discretization"]);
        let (read, values) = fmu.get_real(&observed());
        assert!(read == OK && values.iter().all(|v| v.is_finite()), "h = {h}: fmi2GetReal {read}, {values:?}");
    }
}

/// A finite but huge input derivative (K13, found by `deserialize` in a restored state): the
/// step overflowed the state, fmi2DoStep said so, and then every value read in the error state
/// was NaN with fmi2OK. Now the step is discarded before it starts (K23: the ramp leaves q2's
/// range; a shorter step would not) and the last good point stays readable.
#[test]
fn a_step_that_overflows_leaves_the_last_point_readable() {
    for integrator in [1, 2] {
        let fmu = Fmu::new("overflowing step");
        assert_eq!(fmu.set_integer(&[vr("integrator")], &[integrator]), OK);
        fmu.initialize([0.01, 0.0, 0.0, 0.0]);
        assert_eq!(fmu.do_step(0.0, H), OK);
        let before = fmu.reals(&observed());
        // SAFETY: arrays of one element.
        let s = unsafe {
            (fmu.api.set_real_input_derivatives)(fmu.c, [vr("q2")].as_ptr(), 1, [1].as_ptr(), [-9e307].as_ptr())
        };
        assert_eq!(s, OK);
        fmu.assert_discarded(fmu.do_step(H, H), &["fmi2DoStep", "q2 would reach", "outside its range"]);
        assert_eq!(fmu.reals(&observed()), before, "integrator {integrator}");
    }
}

/// A huge communication step with rk4 (K3): the number of sub-steps, h/rk4_step, was not
/// bounded, and `as usize` saturates, so fmi2DoStep(0, 1e300) never returned. Counted, not
/// timed: the step is refused from its sub-step count (4e302 > 1e6) before the first one.
#[test]
fn a_huge_rk4_step_is_refused_before_its_first_substep() {
    let fmu = Fmu::new("rk4 huge step");
    assert_eq!(fmu.set_integer(&[vr("integrator")], &[2]), OK);
    fmu.initialize([0.01, 0.0, 0.0, 0.0]);
    let before = fmu.reals(&observed());
    fmu.assert_refused(fmu.do_step(0.0, 1e300), &["fmi2DoStep", "needs more than 1e6 RK4 sub-steps"]);
    assert_eq!(fmu.reals(&observed()), before);
}

/// fmi2DoStep's time must be the FMU's own "up to rounding" (K7): the tolerance was 1e-9
/// relative to the time, so at t = 1e9 s a time half a second off was taken (and the FMU
/// jumped to it). Rounding of t + h is a few ulp (1e-7 s at 1e9 s), not 0.5 s.
#[test]
fn a_time_half_a_second_off_is_refused_late_in_a_long_run() {
    let fmu = Fmu::new("late");
    // SAFETY: a live component.
    unsafe {
        assert_eq!((fmu.api.setup_experiment)(fmu.c, 0, 0.0, 1e9, 0, 0.0), OK);
        assert_eq!((fmu.api.enter_initialization_mode)(fmu.c), OK);
        assert_eq!((fmu.api.exit_initialization_mode)(fmu.c), OK);
    }
    assert_eq!(fmu.do_step(1e9, H), OK);
    let status = fmu.do_step(1e9 + H + 0.5, H);
    assert_eq!(status, ERROR, "a time 0.5 s off the FMU's {} was accepted", 1e9 + H);
}

/// A serialized state with a valid checksum whose numbers are finite but absurd (K8): a state
/// of 1.2e307 (found by the deserialize fuzzer: fuzz/regressions/deserialize/inf-in-state.state),
/// or an input far outside its declared ±10 m. Accepted, the outputs overflowed to inf and
/// were read with fmi2OK; the FMU refuses both, naming the number.
#[test]
fn a_hostile_state_with_huge_finite_numbers_is_refused() {
    let bytes = running_blob(1);
    let blob = Blob::parse(&bytes);
    let l = layout(&blob.payload);
    for (at, value, names) in [
        (l.x.unwrap() + 8 * 20, -1.2e307f64, &["x[20] = -12000000", "beyond"][..]),
        (l.inputs, 1e300, &["q1 = 1000000", "outside its range"][..]),
    ] {
        let mut hostile = Blob { header: blob.header.clone(), payload: blob.payload.clone() };
        hostile.payload[at..at + 8].copy_from_slice(&value.to_le_bytes());
        let fmu = Fmu::new("hostile");
        fmu.assert_refused(fmu.restore(&hostile.build()), &[&["fmi2DeSerializeFMUstate"][..], names].concat());
    }
}

/// fmi2DoStep with the exact integrator and a huge step (1e40 s; found by the api_sequence
/// fuzzer with 4e54 s: fuzz/regressions/api_sequence/exact-step-1e54-hangs.input) never
/// returned (K9): nalgebra's `exp` takes its scaling exponent from a norm estimate of (h·A)^8
/// that overflows to inf, `inf as u64` is u64::MAX, and it then squares the matrix u64::MAX
/// times. Counted, not timed: ‖h·M‖ is checked first, and the step is refused without one
/// squaring; the last point stays readable.
#[test]
fn a_huge_exact_step_is_refused_before_the_exponential() {
    for h in [1e40, 4e54] {
        let fmu = Fmu::new("exact huge step");
        fmu.initialize([0.01, 0.0, 0.0, 0.0]);
        let before = fmu.reals(&observed());
        fmu.assert_refused(fmu.do_step(0.0, h), &["fmi2DoStep", "overflows the exact discretization"]);
        assert_eq!(fmu.reals(&observed()), before, "h = {h}");
    }
}

/// fmi2GetDirectionalDerivative checks that the seeds are finite, not that the probe stays so:
/// before the run the equilibrium follows the inputs, and a seed of −1.7e307 on q3 overflows it
/// (K10, found by the api_sequence fuzzer after the fixes:
/// fuzz/regressions/api_sequence/directional-derivative-overflow.input): NaN with fmi2OK.
#[test]
fn a_huge_directional_derivative_seed_is_refused() {
    let fmu = Fmu::new("seed");
    // SAFETY: a live component.
    unsafe {
        assert_eq!((fmu.api.setup_experiment)(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmu.api.enter_initialization_mode)(fmu.c), OK);
    }
    let (unknowns, knowns) = ([vr("body_z"), vr("floor_acc_z"), vr("p1_rl")], [vr("q3")]);
    let mut out = [0.0; 3];
    // SAFETY: arrays of the counts given.
    let status = unsafe {
        (fmu.api.get_directional_derivative)(
            fmu.c,
            unknowns.as_ptr(),
            3,
            knowns.as_ptr(),
            1,
            [-1.665509816122414e307].as_ptr(),
            out.as_mut_ptr(),
        )
    };
    fmu.assert_refused(status, &["fmi2GetDirectionalDerivative", "overflows for this seed"]);
}

/// rk4's stability check computes every eigenvalue of A (nalgebra's Schur decomposition, with
/// no iteration limit and no balancing). For some stiff parameter sets inside the declared
/// ranges it barely converges: leaf springs, Cc = 1e8 − 100, cargo_height = 0.1424 m took 12 s
/// (release build) in fmi2ExitInitializationMode, and again in every getter that rebuilds the
/// model afterwards (K11, found by the parameters fuzzer as a 35 s timeout:
/// fuzz/regressions/parameters/slow-eigenvalues.input). The iteration is bounded now, and this
/// set needs more than its bound (counted in `rk4::tests::a_stiff_set_gives_up_on_its_eigenvalues_at_the_iteration_bound`):
/// initialization refuses rk4_step as uncheckable, where iterating on would end in a limit.
#[test]
fn bug_rk4_stability_check_gives_up_within_its_iteration_bound() {
    let fmu = Fmu::new("eigenvalues");
    let height = ((0.01f64).ln() + (28013.0 / 65535.0) * ((5.0f64).ln() - (0.01f64).ln())).exp();
    assert_eq!(fmu.set_real(&[vr("Cc"), vr("cargo_height")], &[1e8 - 100.0, height]), OK);
    assert_eq!(fmu.set_integer(&[vr("rearSuspension"), vr("integrator")], &[2, 2]), OK);
    let status = fmu.exit_initialization();
    fmu.assert_refused(status, &["fmi2ExitInitializationMode", "rk4_step", "cannot be checked"]);
}

/// The fix of K2 refuses a static air-spring stiffness ≤ 0, but ν = 3e-322 (a subnormal,
/// inside [0, 1]) with α = 0 leaves it at ≈ 3e-316 N/m: positive, and numerically nothing. The
/// Cholesky solve of the equilibrium still fails and its `expect` panics ("internal error" at
/// the C boundary). K12, found by the parameters fuzzer after the fixes:
/// fuzz/regressions/parameters/subnormal-nu.input.
#[test]
fn bug_a_subnormal_air_spring_stiffness_is_refused_not_a_panic() {
    let fmu = Fmu::new("subnormal");
    assert_eq!(fmu.set_real(&[vr("nu"), vr("alpha")], &[f64::from_bits(63), 0.0]), OK);
    let status = fmu.exit_initialization();
    let log = fmu.log();
    assert!(!log.iter().any(|r| r.message.contains("internal error")), "a panic was caught: {log:#?}");
    fmu.assert_refused(status, &["fmi2ExitInitializationMode", "nu"]);
}

/// fmi2SetRealInputDerivatives(q1, order 1, 1e6 m/s) and a step of 1 s: fmi2OK with
/// h_fl = 196,801 m and wheel_load_fl = −9.3e11 N (K23, the hostile pass of issue 23): the
/// ramp took q1 to 1e6 m, far past its declared ±10 m. The step is discarded naming the input,
/// the value it would reach and its range (fmi2Discard: a shorter step keeps the ramp inside),
/// the last point stays readable with the step's start as the last successful time, and the
/// same ramp over a step short enough is taken from a state saved before; a ramp that ends on
/// the range's edge is taken.
#[test]
fn an_input_ramp_past_its_range_is_refused_naming_the_input() {
    for integrator in [1, 2, 3] {
        let fmu = Fmu::new("ramp");
        assert_eq!(fmu.set_integer(&[vr("integrator")], &[integrator]), OK);
        fmu.initialize([0.0; 4]);
        assert_eq!(fmu.do_step(0.0, H), OK);
        let before = fmu.reals(&observed());
        let ramp = |q: &str, slope: f64| {
            // SAFETY: arrays of one element.
            unsafe { (fmu.api.set_real_input_derivatives)(fmu.c, [vr(q)].as_ptr(), 1, [1].as_ptr(), [slope].as_ptr()) }
        };
        assert_eq!(ramp("q1", 1e6), OK);
        let saved = fmu.serialize();
        fmu.assert_discarded(fmu.do_step(H, 1.0), &["fmi2DoStep", "q1 would reach 1000000.0 m", "[-10, 10]"]);
        assert_eq!(fmu.reals(&observed()), before, "integrator {integrator}");
        assert_eq!(fmu.time(), Some(H), "the last successful time is the discarded step's start");
        assert_eq!(fmu.restore(&saved), OK);
        let status = fmu.do_step(H, 5e-6);
        assert!(fmu.stepped(status), "q1 ramped to 5 m over 5 us: {status} {:#?}", fmu.log());
        assert_eq!(fmu.time(), Some(H + 5e-6));

        let fmu = Fmu::new("ramp to the edge");
        assert_eq!(fmu.set_integer(&[vr("integrator")], &[integrator]), OK);
        fmu.initialize([0.0, 0.0, 0.0, -0.01]);
        // SAFETY: arrays of one element.
        let s = unsafe {
            (fmu.api.set_real_input_derivatives)(fmu.c, [vr("q4")].as_ptr(), 1, [1].as_ptr(), [-9.99 / H].as_ptr())
        };
        assert_eq!(s, OK);
        let status = fmu.do_step(0.0, H);
        assert!(fmu.stepped(status), "q4 ramped from -0.01 m to -10 m: {status} {:#?}", fmu.log());
        assert!(fmu.reals(&observed()).iter().all(|v| v.is_finite()));
    }
}

/// A master's rounding remainder (a step of 1e-16 s) killed the adaptive instance with "step
/// fell to 1e-16 s at t = 0 s", whatever the time (K24, issue 23); exact and rk4 took it. Every
/// integrator, linear and nonlinear, takes it now at the start and late in a run, and the
/// ordinary step after it too.
#[test]
fn a_tiny_step_is_taken_by_every_integrator() {
    for (model, integrator) in [(1, 1), (1, 2), (1, 3), (2, 2), (2, 3)] {
        let fmu = Fmu::new("tiny step");
        assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[model, integrator]), OK);
        fmu.initialize([0.01, 0.0, 0.0, 0.0]);
        let mut t = 0.0;
        for h in [1e-16, H, H, 1e-16, 5e-324, H] {
            assert_eq!(
                fmu.do_step(t, h),
                OK,
                "modelType {model} integrator {integrator}, {h} s at {t} s: {:#?}",
                fmu.log()
            );
            t += h;
        }
        assert!(fmu.reals(&observed()).iter().all(|v| v.is_finite()));
    }
}

/// With q1 = −1 m before a nonlinear initialization the refusal blamed P10 ("parameter P10 =
/// 570000 gives the nonlinear model no static equilibrium", K25, issue 23): P10 balances a
/// level road; the road input does not. The message names the input and the physical reason;
/// a P10 that balances no road (with the bump stops out of reach) is still blamed on P10.
#[test]
fn a_nonlinear_start_without_equilibrium_names_its_cause() {
    for (p10, q1, names, not) in [
        (None, -1.0, &["q1 = -1 m", "level road"][..], "P10"),
        (None, 0.5, &["q1 = 0.5 m", "the forces could not be balanced"][..], "P10"),
        (Some(0.15e6), 0.0, &["parameter P10 = 150000", "the air spring"][..], "q1"),
    ] {
        let fmu = Fmu::new("nonlinear start");
        assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[2, 3]), OK);
        if let Some(p10) = p10 {
            // The default bump stops hold every P10 of the range: far ones let the gas fail.
            assert_eq!(fmu.set_real(&[vr("P10"), vr("bump_clearance_rear")], &[p10, 0.5]), OK);
        }
        fmu.enter_initialization();
        assert_eq!(fmu.set_real(&[vr("q1")], &[q1]), OK);
        let status = fmu.call(fmu.api.exit_initialization_mode);
        let log = fmu.log();
        assert!(!log.iter().any(|r| r.message.contains(not)), "blames {not}: {log:#?}");
        fmu.assert_refused(status, &[&["fmi2ExitInitializationMode"][..], names].concat());
    }
}
