//! Checks that catch a wrong sign or a lost term: the reference is an equilibrium, the
//! linearization is the linear model, free flight is −g, the gas law holds, the chambers keep
//! their gas and energy and relax as the closed form says, energy is kept, the stops bound.

use super::*;
use crate::model::adaptive::{self, Ode, Work};
use crate::model::state_space::StateSpace;
use crate::model::{Integrator, ModelType, Refusal, Simulation, StartError};

fn nonlinear(p: Params) -> Params {
    Params { model_type: ModelType::Nonlinear, integrator: Integrator::Adaptive, ..p }
}

fn matched() -> Params {
    let p = Params::default();
    Params { p10: p.p10_static(), ..p }
}

/// Adiabatic chambers: what the linear model linearizes.
fn adiabatic(p: Params) -> Params {
    Params { ha1: 0.0, ha2: 0.0, ..p }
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

/// The Jacobian at the reference (at rest, chambers at P10 and T0, every contact closed, no
/// stop reached) is the linear model's A on the linear model's states, for any P10 and orifice
/// setting. With adiabatic chambers nothing of the temperatures enters the truck's rates: the
/// linear model is exactly their linearization; the walls' conductances add the heat exchange.
#[test]
fn the_linearization_is_the_linear_model() {
    for (p, valves) in [
        (Params::default(), [1.0, 1.0]),
        (adiabatic(Params::default()), [1.0, 1.0]),
        (adiabatic(Params { p10: 0.75e6, rf: 2e6, ..Params::default() }), [0.3, 0.0]),
        (Params { rear_suspension: Suspension::Leaf, ctfl: 500.0, ..Params::default() }, [1.0, 1.0]),
    ] {
        let model = Nonlinear::new(&p).unwrap();
        let x = DVector::zeros(model.states());
        let j = model.jacobian(&x, &Inputs::zeros(), &Inputs::zeros(), valves);
        let a = StateSpace::new(&p, valves).a;
        let n = a.nrows();
        for r in 0..n {
            let scale = a.row(r).amax().max(1e-300);
            let diff = (j.view((r, 0), (1, n)) - a.row(r)).amax();
            assert!(diff <= 1e-13 * scale, "row {r}: {diff} of {scale}");
            if p.ha1 == 0.0 && p.ha2 == 0.0 {
                assert!(j.view((r, n), (1, j.ncols() - n)).amax() == 0.0, "row {r}: a temperature enters");
            }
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
    x[pressure_state(0) + 1] = -0.01; // both orifices flowing (the upwind side is a kink)
    x[temperature_state(0)] = 4.0; // warm main chambers, a cool tank on the right
    x[temperature_state(1)] = 3.0;
    x[temperature_state(1) + 1] = -2.0;
    x[dof::CARGO2_PITCH] = 0.004; // the upper layer's front edge lifts off
    x[N + dof::CARGO2_Z] = 0.05;
    x[dof::WHEEL_FL] = 0.11; // into the front-left bump stop, the wheel off the road
    x[N + dof::WHEEL_FR] = 0.3;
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

/// One rear side with a prescribed stroke; beside the gas (p1, p2, T1, T2) the work done on it,
/// ∫p1·ν·dh, and the heat it took from the walls, ∫Σ hA·(T0 − T) dt.
struct Side {
    air: Pneumatics,
    valve: f64,
    stroke: fn(f64) -> (f64, f64),
}

/// Strokes of ±5 cm at 1.3 and 0.17 Hz.
fn strokes(t: f64) -> (f64, f64) {
    let (w1, w2) = (2.0 * std::f64::consts::PI * 1.3, 2.0 * std::f64::consts::PI * 0.17);
    (0.03 * (w1 * t).sin() + 0.02 * (w2 * t).sin(), 0.03 * w1 * (w1 * t).cos() + 0.02 * w2 * (w2 * t).cos())
}

impl Side {
    fn new(p: &Params, stroke: fn(f64) -> (f64, f64)) -> Self {
        Side { air: Pneumatics::new(p), valve: 1.0, stroke }
    }

    fn start(&self) -> DVector<f64> {
        DVector::from_vec(vec![self.air.p10, self.air.p10, self.air.t0, self.air.t0, 0.0, 0.0])
    }

    /// The gas's energy Σ p·V/(γ − 1) less the work and the heat it received: constant.
    fn energy_balance(&self, x: &DVector<f64>, t: f64) -> f64 {
        let v1 = self.air.volume((self.stroke)(t).0);
        (x[0] * v1 + x[1] * self.air.v20) / (self.air.gamma - 1.0) - x[4] - x[5]
    }

    fn mass(&self, x: &DVector<f64>, t: f64) -> f64 {
        self.air.masses((self.stroke)(t).0, &[x[0], x[1], x[2], x[3]]).iter().sum()
    }
}

impl Ode for Side {
    fn rate(&self, t: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
        let (h, h_rate) = (self.stroke)(t);
        let rates = self.air.rates(h, h_rate, &[x[0], x[1], x[2], x[3]], self.valve);
        out.rows_mut(0, 4).copy_from_slice(&rates);
        out[4] = x[0] * self.air.nu * h_rate;
        out[5] = self.air.ha[0] * (self.air.t0 - x[2]) + self.air.ha[1] * (self.air.t0 - x[3]);
    }
    fn scale(&self, _: usize) -> f64 {
        1.0
    }
}

/// Per side the gas mass m1 + m2 and the first law, Σ p·V/(γ − 1) − ∫p1·ν·dh − ∫Σ hA·(T0 − T) dt,
/// stay what they were over an hour of strokes of ±5 cm, the orifice opening and closing every
/// 10 s: with adiabatic chambers (the orifice's throttling heats the gas) and with the walls'.
#[test]
fn each_side_keeps_its_gas_and_its_energy_for_an_hour() {
    for p in [adiabatic(Params::default()), Params::default()] {
        let mut side = Side::new(&p, strokes);
        let mut x = side.start();
        let (mass0, energy0) = (side.mass(&x, 0.0), side.energy_balance(&x, 0.0));
        let mut w = Work::new(6);
        let (mut worst_mass, mut worst_energy): (f64, f64) = (0.0, 0.0);
        for k in 0..360 {
            side.valve = [1.0, 0.0, 0.4][k % 3];
            let t = (k + 1) as f64 * 10.0;
            adaptive::advance(&side, &mut x, t - 10.0, 10.0, 1e-10, &mut w).unwrap();
            worst_mass = worst_mass.max((side.mass(&x, t) / mass0 - 1.0).abs());
            worst_energy = worst_energy.max((side.energy_balance(&x, t) / energy0 - 1.0).abs());
        }
        // The integration's own error, accumulated over 4700 cycles at rtol = 1e-10 (a lost
        // term, such as the work, the upwind enthalpy or a factor γ, is of order 1e-2).
        assert!(worst_mass < 1e-6 && worst_energy < 1e-6, "hA = {:?}: {worst_mass:e}, {worst_energy:e}", side.air.ha);
    }
}

/// A fast compression of 4 cm in 10 ms, then held: isochoric, the closed main chamber's gas
/// relaxes to the walls' temperature as p(t) = p∞ + (p(0⁺) − p∞)·e^(−t/τ1), τ1 = m1·c_v/hA1 and
/// p∞ = p(0⁻)·V1(0⁻)/V1(0⁺) (docs/model.md). The time constant read off the run is τ1 to 5 %
/// (in fact to the heat lost during the compression), and p∞ is the isotherm's.
#[test]
fn a_closed_chamber_relaxes_with_its_time_constant() {
    fn compression(t: f64) -> (f64, f64) {
        let (depth, time) = (0.04, 0.01);
        match t < time {
            true => (depth * t / time, depth / time),
            false => (depth, 0.0),
        }
    }
    let p = Params::default();
    let mut side = Side::new(&p, compression);
    side.valve = 0.0;
    let air = side.air;
    let mut x = side.start();
    let mut w = Work::new(6);
    adaptive::advance(&side, &mut x, 0.0, 0.01, 1e-10, &mut w).unwrap();
    let (h, p0) = (compression(1.0).0, x[0]);
    let m1 = air.masses(h, &[x[0], x[1], x[2], x[3]])[0];
    let tau = m1 * air.r / (air.gamma - 1.0) / air.ha[0];
    let p_inf = air.p10 * air.v10 / air.volume(h);
    assert!(p0 > p_inf * 1.01, "{p0} vs {p_inf}");
    // Sample the relaxation at τ/10 steps over 4τ: e^(−t/τ) at each.
    let (dt, mut t, mut crossed) = (tau / 10.0, 0.0, None);
    let mut worst: f64 = 0.0;
    for _ in 0..40 {
        let before = (x[0] - p_inf) / (p0 - p_inf);
        adaptive::advance(&side, &mut x, 0.01 + t, dt, 1e-10, &mut w).unwrap();
        t += dt;
        let ratio = (x[0] - p_inf) / (p0 - p_inf);
        worst = worst.max((ratio - (-t / tau).exp()).abs());
        if before > (-1.0f64).exp() && ratio <= (-1.0f64).exp() {
            // The time it fell to 1/e, interpolated in its logarithm.
            crossed = Some(t - dt + dt * (-1.0 - before.ln()) / (ratio.ln() - before.ln()));
        }
    }
    let measured = crossed.expect("never fell to 1/e");
    assert!((measured / tau - 1.0).abs() < 0.05, "τ = {measured} s against m1·c_v/hA1 = {tau} s");
    assert!(worst < 0.01, "{worst}");
    assert!(tau > 5.0 && tau < 15.0, "{tau}: about 10 s for the bellows");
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
/// up, the other two down, so that the body cannot follow by tilting): the gas of adiabatic
/// chambers follows the adiabat of both chambers with the orifice open and of the main chamber
/// alone with it closed (docs/model.md), within 0.5 % of the force.
#[test]
fn slow_compression_follows_the_adiabatic_laws() {
    for valve in [1.0, 0.0] {
        let p = nonlinear(adiabatic(matched()));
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

/// The rear-left wheel pushed up 0.8 m at 0.8 m/s: its bump stop takes the stroke, the body
/// rides up on it, and the air spring stays inside its gas laws (without the stops its main
/// chamber was squeezed to nothing at h = V10/ν = 173 mm and the step refused).
#[test]
fn the_bump_stop_takes_a_stroke_beyond_the_gas_laws() {
    let p = nonlinear(Params::default());
    let mut sim = Simulation::at_equilibrium(p.clone(), &Inputs::zeros()).unwrap();
    let (mut deepest, mut strongest): (f64, f64) = (0.0, 0.0);
    for k in 0..400 {
        let lift = 0.002 * k as f64;
        sim.step(0.0025, &Inputs::from_column_slice(&[0.0, 0.0, lift, 0.0]), &Inputs::zeros()).unwrap();
        deepest = deepest.max(sim.compressions()[2]);
        strongest = strongest.max(sim.stop_forces()[2]);
    }
    assert!(deepest > p.bump_clearance_rear && deepest < p.v10 / p.nu, "{deepest}");
    // Lifting its share of the body: kilonewtons to tens of kN, not MN.
    assert!(strongest > 1e3 && strongest < 2e5, "{strongest}");
}

/// What the gas laws cannot hold even with the stops, or a stop crushed past its law, is
/// outside the model's domain: refused naming the corner, why and the states that put it there,
/// and the state stays the last good one.
#[test]
fn a_state_beyond_the_stops_is_refused_naming_the_corner() {
    let mut sim = Simulation::at_equilibrium(nonlinear(Params::default()), &Inputs::zeros()).unwrap();
    let before = sim.state().clone();
    let refused = |sim: &mut Simulation, x: &DVector<f64>| match sim.set_state(x.as_slice()) {
        Err(Refusal::OutsideDomain { states, reason }) => (states, reason),
        other => panic!("{other:?}: expected a state outside the domain"),
    };
    let mut crushed = before.clone();
    crushed[dof::WHEEL_FR] = 0.08 + stops::MAX_PENETRATION + 0.01;
    let (states, e) = refused(&mut sim, &crushed);
    assert!(e.contains("end stop is penetrated") && e.contains("(corner fr)"), "{e}");
    assert!(states.contains(&dof::WHEEL_FR) && !states.contains(&dof::WHEEL_FL), "{states:?}");
    let mut squeezed = before.clone();
    squeezed[dof::WHEEL_RL] = 0.2;
    let (states, e) = refused(&mut sim, &squeezed);
    assert!(e.contains("zero volume") && e.contains("(corner rl)"), "{e}");
    assert!(states.contains(&dof::WHEEL_RL) && states.iter().all(|&i| i < dof::N), "{states:?}");
    let mut frozen = before.clone();
    frozen[temperature_state(1)] = -400.0;
    let (states, e) = refused(&mut sim, &frozen);
    assert!(e.contains("temperature is not positive") && e.contains("(corner rr)"), "{e}");
    assert_eq!(states, [temperature_state(1)]);
    assert_eq!(sim.state(), &before);
}

/// Too little gas for the load: the rear sags into its bump stops, which carry what the gas
/// cannot (the statics of the rear sides: spring and stop together carry the side's load).
#[test]
fn a_rear_short_of_gas_rests_on_its_bump_stops() {
    // Half the pressure that carries the load: the rear sinks 89 mm, 19 mm into its stops.
    let p = nonlinear(Params { p10: 0.3e6, ..matched() });
    let sim = Simulation::at_equilibrium(p.clone(), &Inputs::zeros()).unwrap();
    let (h, stops, springs) = (sim.compressions(), sim.stop_forces(), sim.spring_forces());
    let side = p.rear_static_load() / 2.0;
    for i in [2, 3] {
        assert!(h[i] > p.bump_clearance_rear, "{h}");
        assert!(stops[i] > 0.0);
        let carried = springs[i] + side + stops[i];
        assert!((carried / side - 1.0).abs() < 0.02, "corner {i}: {carried} of {side}");
    }
    // Without the stops in reach the rear sinks deeper.
    let free = Simulation::at_equilibrium(Params { bump_clearance_rear: 0.5, ..p }, &Inputs::zeros()).unwrap();
    assert!(free.compressions()[2] > h[2] + 0.01, "{} vs {}", free.compressions()[2], h[2]);
}

/// None of the second pass enters the linear mode: its states, outputs and steps are the same
/// bits whatever the conductances and clearances, and it reports no stop force and T0.
#[test]
fn the_linear_mode_ignores_the_heat_and_the_stops() {
    let q = Inputs::from_column_slice(&[0.05, -0.03, 0.2, 0.1]);
    let run = |p: Params| {
        let mut sim = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
        for _ in 0..200 {
            sim.step(0.0025, &q, &Inputs::zeros()).unwrap();
        }
        assert_eq!(sim.stop_forces(), Inputs::zeros());
        assert_eq!(sim.temperatures(), [(sim.params().t0, sim.params().t0); 2]);
        sim.state().clone()
    };
    let other = Params {
        ha1: 0.0,
        ha2: 20.0,
        bump_clearance_front: 0.001,
        bump_clearance_rear: 0.001,
        rebound_clearance_front: 0.5,
        rebound_clearance_rear: 0.001,
        ..Params::default()
    };
    let x = run(Params::default());
    assert_eq!(x.len(), 40);
    assert_eq!(x, run(other));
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
    // Not the model's domain but the integrator's stability: a shorter step would not help.
    assert!(matches!(&e, Refusal::Other(e) if e.contains("rk4 at rk4_step = 0.02066 s is unstable")), "{e}");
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
    // The end stops keep the suspension within its travel, so no gas law is broken: the
    // reason is that Newton's iteration could not balance the forces.
    let e = start(Params::default(), Inputs::new(-0.5, 0.0, 0.0, 0.0));
    assert!(e.to_string().contains("the forces could not be balanced"), "{e}");
    // Starved of gas, with bump stops too far away to catch the axle (the default ones hold
    // every P10 of the range), the springs balance no road: P10 is at fault on a twisted one too.
    let starved = Params { p10: 0.15e6, bump_clearance_rear: 0.5, ..Params::default() };
    for q in [Inputs::zeros(), Inputs::new(-0.5, 0.0, 0.0, 0.0)] {
        let e = start(starved.clone(), q);
        let StartError::Parameter(p) = &e else { panic!("{e}") };
        assert_eq!(p.name, "p10", "{e}");
        assert!(p.reason.contains("P10_static") && p.reason.contains(": the air spring"), "{e}");
    }
}
