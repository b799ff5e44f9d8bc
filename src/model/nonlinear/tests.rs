//! Checks that catch a wrong sign or a lost term: the reference is an equilibrium, the
//! linearization is the linear model, free flight is −g, the gas law holds, energy is kept.

use super::*;
use crate::model::adaptive::{self, Ode, Work};
use crate::model::state_space::StateSpace;
use crate::model::{Integrator, ModelType, Simulation, StartError};

fn nonlinear(p: Params) -> Params {
    Params { model_type: ModelType::Nonlinear, integrator: Integrator::Adaptive, ..p }
}

fn matched() -> Params {
    let p = Params::default();
    Params { p10: p.p10_static(), ..p }
}

fn rate(model: &Nonlinear, x: &DVector<f64>) -> DVector<f64> {
    let mut out = DVector::zeros(model.states());
    model.derivative_into(x, &Inputs::zeros(), &Inputs::zeros(), [1.0, 1.0], &mut out);
    out
}

#[test]
fn the_reference_is_at_rest_under_gravity() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let model = Nonlinear::new(&Params { rear_suspension: rear, ..matched() }).unwrap();
        let r = rate(&model, &DVector::zeros(model.states()));
        // Relative to g: rounding of the preloads (loads of 1e4–1e5 N).
        assert!(r.amax() < 1e-11, "{rear:?}: {}", r.amax());
        let eq = model.equilibrium(&Inputs::zeros(), &Vector14::zeros()).unwrap();
        assert!(eq.amax() < 1e-12, "{rear:?}: {}", eq.amax());
    }
}

/// More gas than the load needs lifts the rear until the adiabat carries it.
#[test]
fn a_higher_p10_raises_the_rear_until_the_gas_carries_the_load() {
    let p = Params { p10: 0.62e6, ..matched() };
    let model = Nonlinear::new(&p).unwrap();
    let x = model.equilibrium(&Inputs::zeros(), &Vector14::zeros()).unwrap();
    assert!(rate(&model, &x).amax() < 1e-9, "{}", rate(&model, &x).amax());
    let air = Pneumatics::new(&p);
    for (j, &i) in AIR_CORNERS.iter().enumerate() {
        let h = model.geometry[i].dot(&x.fixed_rows::<N>(0));
        assert!(h < -0.005, "side {j}: h = {h}");
        let p1 = p.p10 + x[pressure_state(j)] * PRESSURE_UNIT;
        assert!((p1 - air.balanced_pressure(h)).abs() < 1e-6, "{p1}");
        // It still carries about the static load of its side.
        let force = air.force(h, p1);
        assert!((force / model.rear_side_load - 1.0).abs() < 0.02, "{force}");
    }
}

/// The Jacobian at the reference (at rest, chambers at P10, every contact closed) is the linear
/// model's A, for any P10 and orifice setting.
#[test]
fn the_linearization_is_the_linear_model() {
    for (p, valves) in [
        (Params::default(), [1.0, 1.0]),
        (Params { p10: 0.75e6, rf: 2e6, ..Params::default() }, [0.3, 0.0]),
        (Params { rear_suspension: Suspension::Leaf, ctfl: 500.0, ..Params::default() }, [1.0, 1.0]),
    ] {
        let model = Nonlinear::new(&p).unwrap();
        let x = DVector::zeros(model.states());
        let j = model.jacobian(&x, &Inputs::zeros(), &Inputs::zeros(), valves);
        let a = StateSpace::new(&p, valves).a;
        for r in 0..a.nrows() {
            let scale = a.row(r).amax().max(1e-300);
            let diff = (j.row(r) - a.row(r)).amax();
            assert!(diff <= 1e-13 * scale, "row {r}: {diff} of {scale}");
        }
    }
}

/// The Jacobian is the derivative of the right-hand side, also away from the reference: a
/// compressed, moving spring with unequal chambers and a cushion partly lifted.
#[test]
fn the_jacobian_is_the_derivative_of_the_rates() {
    let p = Params::default();
    let model = Nonlinear::new(&p).unwrap();
    let mut x = model.equilibrium(&Inputs::zeros(), &Vector14::zeros()).unwrap();
    x[dof::WHEEL_RL] = 0.03;
    x[N + dof::WHEEL_RL] = 0.4;
    x[N + dof::BODY_Z] = -0.1;
    x[pressure_state(1) + 1] = 0.02;
    x[dof::CARGO2_PITCH] = 0.004; // the upper layer's front edge lifts off
    x[N + dof::CARGO2_Z] = 0.05;
    let q = Inputs::zeros();
    let j = model.jacobian(&x, &q, &q, [1.0, 0.5]);
    for c in 0..model.states() {
        let step = 1e-7;
        let (mut up, mut down) = (x.clone(), x.clone());
        up[c] += step;
        down[c] -= step;
        let (mut fu, mut fd) = (DVector::zeros(x.len()), DVector::zeros(x.len()));
        model.derivative_into(&up, &q, &q, [1.0, 0.5], &mut fu);
        model.derivative_into(&down, &q, &q, [1.0, 0.5], &mut fd);
        let column = (fu - fd) / (2.0 * step);
        let diff = (&column - j.column(c)).amax();
        assert!(diff <= 1e-5 * column.amax().max(1.0), "column {c}: {diff} of {}", column.amax());
    }
}

/// A layer in the air accelerates at −g, whatever it last rested on.
#[test]
fn a_layer_in_free_flight_falls_at_g() {
    let model = Nonlinear::new(&matched()).unwrap();
    let mut x = DVector::zeros(model.states());
    x[dof::CARGO2_Z] = 0.05;
    x[dof::CARGO2_PITCH] = 0.001;
    x[N + dof::CARGO2_Z] = -0.3;
    let a = model.accelerations(&x, &Inputs::zeros(), &Inputs::zeros());
    assert!((a[dof::CARGO2_Z] + Params::G).abs() <= 2.0 * f64::EPSILON * Params::G, "{}", a[dof::CARGO2_Z]);
    assert_eq!((a[dof::CARGO2_PITCH], a[dof::CARGO2_ROLL]), (0.0, 0.0));
    // A wheel off the ground: its tyre pushes nothing.
    x[dof::WHEEL_FL] = 0.2;
    let loads = model.tyre_loads(&x, &Inputs::zeros(), &Inputs::zeros());
    assert_eq!(loads[0], 0.0);
}

/// One rear side with a prescribed stroke and the work done on its gas as a third state.
struct Side {
    air: Pneumatics,
    valve: f64,
}

impl Side {
    fn stroke(t: f64) -> (f64, f64) {
        let (w1, w2) = (2.0 * std::f64::consts::PI * 1.3, 2.0 * std::f64::consts::PI * 0.17);
        (0.03 * (w1 * t).sin() + 0.02 * (w2 * t).sin(), 0.03 * w1 * (w1 * t).cos() + 0.02 * w2 * (w2 * t).cos())
    }
}

impl Ode for Side {
    fn rate(&self, t: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
        let (h, h_rate) = Self::stroke(t);
        let (r1, r2) = self.air.rates(h, h_rate, x[0], x[1], self.valve);
        out[0] = r1;
        out[1] = r2;
        out[2] = x[0] * self.air.nu * h_rate;
    }
    fn scale(&self, _: usize) -> f64 {
        1.0
    }
}

/// Per side, p1·V1 + p2·V20 − (γ − 1)·∫p1·ν·dh = P10·(V10 + V20) (pneumatics.rs) over an hour
/// of strokes of ±5 cm, the orifice opening and closing every 10 s.
#[test]
fn each_side_keeps_its_gas_for_an_hour() {
    let p = Params::default();
    let mut side = Side { air: Pneumatics::new(&p), valve: 1.0 };
    let air = side.air;
    let invariant =
        |x: &DVector<f64>, t: f64| x[0] * air.volume(Side::stroke(t).0) + x[1] * p.v20 - (p.gamma - 1.0) * x[2];
    let mut x = DVector::from_vec(vec![p.p10, p.p10, 0.0]);
    let reference = p.p10 * (p.v10 + p.v20);
    let mut w = Work::new(3);
    let mut worst: f64 = 0.0;
    for k in 0..360 {
        side.valve = [1.0, 0.0, 0.4][k % 3];
        adaptive::advance(&side, &mut x, k as f64 * 10.0, 10.0, 1e-10, &mut w).unwrap();
        worst = worst.max((invariant(&x, (k + 1) as f64 * 10.0) / reference - 1.0).abs());
    }
    // The integration's own error, accumulated over 4700 cycles at rtol = 1e-10 (a lost term,
    // such as the work or a factor γ, is of order 1e-2).
    assert!(worst < 1e-6, "{worst:e}");
}

/// Energy of the truck with every damper removed and leaf springs (the model's air spring is
/// not conservative: its ν differs from A0 and its area changes with h).
fn energy(model: &Nonlinear, x: &DVector<f64>) -> f64 {
    let (z, v) = Nonlinear::split(x);
    let m = model.minv.map(|x| 1.0 / x);
    let kinetic = 0.5 * v.component_mul(&v).dot(&m);
    let gravity = model.weight.dot(&z);
    let linear = 0.5 * z.dot(&(model.k_lin * z)) - model.preload.dot(&z);
    let tyres: f64 = (0..4)
        .map(|w| {
            let t = model.tyres[w];
            let deflection = (t.load / t.kt - z[dof::WHEELS[w]]).max(0.0);
            0.5 * t.kt * deflection * deflection
        })
        .sum();
    let cushions: f64 = model
        .cushions
        .iter()
        .map(|c| {
            let (delta, _) = c.planes(&z, &v);
            let mom = footprint::in_contact(c.a, c.b, &[delta]).matrix();
            let mut e = 0.0;
            for r in 0..3 {
                for k in 0..3 {
                    e += 0.5 * c.kc * delta[r] * mom[r][k] * delta[k];
                }
            }
            e
        })
        .sum();
    kinetic + gravity + linear + tyres + cushions
}

/// The upper layer dropped from 3 cm above its cushion, tilted, onto the lower one: with no
/// damping anywhere the energy stays what it was, through every impact and lift-off.
#[test]
fn an_undamped_drop_keeps_its_energy() {
    let p = nonlinear(Params {
        rear_suspension: Suspension::Leaf,
        cc: 0.0,
        cs: 0.0,
        cfl: 0.0,
        cfr: 0.0,
        crl: 0.0,
        crr: 0.0,
        rtol: 1e-10,
        ..Params::default()
    });
    let mut sim = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
    let model = Nonlinear::new(sim.params()).unwrap();
    let mut x = sim.state().clone();
    x[dof::CARGO2_Z] += 0.03;
    x[dof::CARGO2_PITCH] += 0.002;
    x[dof::CARGO2_ROLL] -= 0.003;
    sim.set_state(x.as_slice()).unwrap();
    let e0 = energy(&model, sim.state());
    let drop = 0.03 * Params::G * sim.params().layer_mass(1);
    let mut worst: f64 = 0.0;
    for _ in 0..400 {
        sim.step(0.005, &Inputs::zeros(), &Inputs::zeros()).unwrap();
        worst = worst.max((energy(&model, sim.state()) - e0).abs());
    }
    let stats = sim.adaptive_stats();
    assert!(stats.events > 4, "{stats:?}");
    assert!(worst < 1e-6 * drop, "{worst} J of a {drop} J drop, {stats:?}");
}

/// Slow compression of the rear-left side by warping the road 10 cm (left rear and right front
/// up, the other two down, so that the body cannot follow by tilting): the gas follows the
/// adiabat of both chambers with the orifice open and of the main chamber alone with it closed
/// (docs/model.md), within 0.5 % of the force.
#[test]
fn slow_compression_follows_the_adiabatic_laws() {
    for valve in [1.0, 0.0] {
        let p = nonlinear(matched());
        let mut sim = Simulation::at_equilibrium(p.clone(), &Inputs::zeros()).unwrap();
        sim.set_valves([valve, valve]).unwrap();
        let air = Pneumatics::new(&p);
        let (duration, dt) = (20.0, 0.05);
        let mut worst: f64 = 0.0;
        let mut deepest: f64 = 0.0;
        for k in 0..(duration / dt) as usize {
            let t = (k + 1) as f64 * dt;
            let w = 0.1 * 0.5 * (1.0 - (std::f64::consts::PI * (t / duration).min(1.0)).cos());
            let q = Inputs::from_column_slice(&[-w, w, w, -w]);
            sim.step(dt, &q, &Inputs::zeros()).unwrap();
            let h = sim.compressions()[2];
            let law = if valve > 0.0 { air.balanced_pressure(h) } else { air.closed_pressure(h) };
            let force = sim.spring_forces()[2] + p.rear_static_load() / 2.0;
            worst = worst.max((force / air.force(h, law) - 1.0).abs());
            deepest = deepest.max(h);
        }
        // Closed, the spring is stiffer (KV1 + KA against KV12 + KA) and compresses less.
        assert!(deepest > if valve > 0.0 { 0.05 } else { 0.035 }, "valve {valve}: {deepest}");
        assert!(worst < 5e-3, "valve {valve}: {worst}");
        if valve == 0.0 {
            // Closed, the main chamber alone: its law holds at any speed, to the tolerance.
            assert!(worst < 1e-5, "{worst}");
        }
    }
}

/// At 60 mm with the valve closed the adiabatic force is about 1.8× the linear one.
#[test]
fn the_closed_spring_hardens() {
    let p = matched();
    let air = Pneumatics::new(&p);
    let linear = crate::model::air_spring::AirSpring::new(&p);
    let h = 0.06;
    let dynamic = air.force(h, air.closed_pressure(h)) - air.force(0.0, p.p10);
    let ratio = dynamic / (2.0 * (linear.kv1() + linear.ka) * h);
    assert!((ratio - 1.8).abs() < 0.1, "{ratio}");
}

#[test]
fn a_reference_that_needs_a_spring_to_pull_is_refused() {
    let e = Nonlinear::new(&Params { l5: 4.0, l3: 0.1, ..Params::default() }).unwrap_err();
    assert_eq!(e.name, "l5");
    let e = Nonlinear::new(&Params { l9: -5.0, ..Params::default() }).unwrap_err();
    assert_eq!(e.name, "l9");
}

/// On a warped road (class C's first sample, a wheel nearly off the ground at the reference) the
/// equilibrium is found from the linear one.
#[test]
fn a_warped_road_has_an_equilibrium() {
    let p = Params::default();
    let model = Nonlinear::new(&p).unwrap();
    let q = Inputs::from_column_slice(&[-0.028, 0.0075, -0.025, -0.0127]);
    let linear = StateSpace::new(&p, [1.0, 1.0]).equilibrium(&q).unwrap();
    let x = model.equilibrium(&q, &linear.fixed_rows::<N>(0).into_owned()).unwrap();
    let mut r = DVector::zeros(x.len());
    model.derivative_into(&x, &q, &Inputs::zeros(), [1.0, 1.0], &mut r);
    assert!(r.amax() < 1e-9, "{}", r.amax());
}

/// A road beyond the springs' travel (no bump stops in the model) is refused, naming why, and
/// the state stays the last good one.
#[test]
fn a_stroke_beyond_the_gas_laws_is_refused_and_the_state_stays() {
    let mut sim = Simulation::at_equilibrium(nonlinear(Params::default()), &Inputs::zeros()).unwrap();
    let mut refused = None;
    for k in 0..400 {
        let lift = 0.002 * k as f64; // the rear-left wheel pushed up 2 mm per 2.5 ms step
        let before = sim.state().clone();
        if let Err(e) = sim.step(0.0025, &Inputs::from_column_slice(&[0.0, 0.0, lift, 0.0]), &Inputs::zeros()) {
            assert_eq!(sim.state(), &before);
            refused = Some(e);
            break;
        }
    }
    // The body rolls over the raised wheel: the other rear spring runs out of area first.
    let e = refused.expect("a 0.8 m stroke was accepted");
    assert!(e.contains("zero volume") || e.contains("zero effective area"), "{e}");
}

/// rk4's step is checked on the linearization at rest; a motion that stiffens the springs can
/// still make it unstable (found by fuzzing: ν ten times the default, a narrow front track, a
/// 6 mm step under one wheel, rk4_step = 21 ms): refused as rk4's, not blamed on the road.
#[test]
fn an_rk4_step_unstable_on_the_motion_is_refused_naming_it() {
    let p = Params {
        integrator: Integrator::Rk4,
        nu: 0.1686,
        l3: 0.2244,
        rk4_step: 0.02066,
        ..nonlinear(Params::default())
    };
    let mut sim = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
    let before = sim.state().clone();
    let e = sim.step(1.0, &Inputs::from_column_slice(&[-1e-4, -1e-4, -1e-4, 6.4e-3]), &Inputs::zeros()).unwrap_err();
    assert!(e.contains("rk4 at rk4_step = 0.02066 s is unstable"), "{e}");
    assert_eq!(sim.state(), &before);
}

/// With input derivatives the road is a ramp over the step: one step equals many held ones.
#[test]
fn a_ramped_step_equals_fine_held_steps() {
    let p = nonlinear(Params { rtol: 1e-10, ..Params::default() });
    let sim0 = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
    let slope = Inputs::from_column_slice(&[0.5, -0.2, 0.1, 0.3]);
    let (mut ramp, mut held) = (sim0.clone(), sim0);
    ramp.step(0.01, &Inputs::zeros(), &slope).unwrap();
    let n = 1000;
    for k in 0..n {
        let mid = slope * ((k as f64 + 0.5) * 0.01 / n as f64);
        held.step(0.01 / n as f64, &mid, &Inputs::zeros()).unwrap();
    }
    let diff = (ramp.state() - held.state()).amax() / ramp.state().amax();
    assert!(diff < 1e-5, "{diff}");
}

/// A start the nonlinear model cannot balance is blamed on what causes it: road inputs that
/// stretch an air spring beyond its validity (a level road balances) name the inputs, with
/// the physical reason; a P10 that balances no road names P10, with its reason too.
#[test]
fn a_start_without_equilibrium_blames_its_cause() {
    let start = |p: Params, q: Inputs| Simulation::at_equilibrium(nonlinear(p), &q).unwrap_err();
    for q1 in [-1.0, -0.5, 0.5] {
        let e = start(Params::default(), Inputs::new(q1, 0.0, 0.0, 0.0));
        let StartError::Inputs(reason) = &e else { panic!("q1 = {q1}: {e}") };
        assert!(reason.contains(&format!("q1 = {q1} m")) && !reason.contains("q2"), "{reason}");
    }
    let e = start(Params::default(), Inputs::new(-0.5, 0.0, 0.0, 0.0));
    assert!(e.to_string().contains("air spring is extended beyond zero effective area"), "{e}");
    // Starved of gas the springs balance no road: P10 is at fault on a twisted one too.
    for q in [Inputs::zeros(), Inputs::new(-0.5, 0.0, 0.0, 0.0)] {
        let e = start(Params { p10: 0.15e6, ..Params::default() }, q);
        let StartError::Parameter(p) = &e else { panic!("{e}") };
        assert_eq!(p.name, "p10", "{e}");
        assert!(p.reason.contains("P10_static") && p.reason.contains(": the air spring"), "{e}");
    }
}
