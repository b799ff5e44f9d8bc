//! The state space against its definitions: products, sprung rows, equilibrium, Kair, gas
//! conservation, valves and static loads.

use super::*;
use crate::model::kernels::Kernel;
use nalgebra::{Complex, DMatrix};

/// The fast products give exactly nalgebra's bits, for the model's sizes and any other.
#[test]
fn products_equal_nalgebras_gemv_bit_for_bit() {
    for n in [5, 28, 32, 33] {
        let m = DMatrix::from_fn(n, n, |i, j| ((i * 31 + j * 17) % 13) as f64 / 7.0 - 0.9);
        let b = DMatrix::from_fn(n, 4, |i, j| ((i * 5 + j * 3) % 7) as f64 / 3.0 - 1.1);
        let x = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
        let q = Inputs::from_column_slice(&[0.1, -0.3, 0.7, 1e-3]);
        let mut expected = DVector::zeros(n);
        expected.gemv(1.0, &m, &x, 0.0);
        expected.gemv(1.0, &b, &q, 1.0);
        let mut out = vec![f64::NAN; n];
        matvec::product(&mut out, &[(m.as_slice(), x.as_slice()), (b.as_slice(), q.as_slice())]);
        assert_eq!(out, expected.as_slice(), "n = {n}");
    }
}

#[test]
fn sprung_accelerations_are_rows_of_the_derivative() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let ss = StateSpace::new(&Params { rear_suspension: rear, ctrl: 500.0, ..Params::default() }, OPEN);
        let x = DVector::from_fn(ss.states(), |i, _| 1e-3 * (i as f64 * 0.7).cos());
        let (q, rate) = (inputs([0.01, -0.02, 0.005, 0.0]), inputs([0.1, 0.0, -0.2, 0.3]));
        for rate in [Inputs::zeros(), rate] {
            let xdot = ss.derivative(&x, &q, &rate);
            // On every kernel path: the same bits as the derivative's (and the baseline's).
            for kernel in Kernel::available() {
                let zdd = sprung_product(kernel, &ss.sprung, [x.as_slice(), q.as_slice(), rate.as_slice()]);
                for (k, &value) in zdd.iter().enumerate() {
                    assert_eq!(value, xdot[N + dof::SEAT + k], "{rear:?} row {k} on {}", kernel.name());
                }
            }
            assert_eq!(ss.sprung_accelerations(&x, &q, &rate)[..], xdot.as_slice()[N + dof::SEAT..N + N]);
        }
    }
}

fn inputs(v: [f64; 4]) -> Inputs {
    Inputs::from_column_slice(&v)
}

#[test]
fn sizes() {
    assert_eq!(StateSpace::new(&Params::default(), OPEN).states(), 40);
    let leaf = Params { rear_suspension: Suspension::Leaf, ..Params::default() };
    assert_eq!(StateSpace::new(&leaf, OPEN).states(), 36);
}

#[test]
fn equal_road_offsets_shift_every_vertical_coordinate_by_the_offset() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let ss = StateSpace::new(&Params { rear_suspension: rear, ..Params::default() }, OPEN);
        let x = ss.equilibrium(&inputs([0.03; 4])).unwrap();
        for i in 0..N {
            let expected = if dof::VERTICAL.contains(&i) { 0.03 } else { 0.0 };
            assert!((x[i] - expected).abs() < 1e-12, "{rear:?} coordinate {i}: {}", x[i]);
        }
        assert!(x.rows(N, x.len() - N).norm() < 1e-12);
    }
}

#[test]
fn equilibrium_is_at_rest_for_any_offsets() {
    let ss = StateSpace::new(&Params::default(), OPEN);
    let q = inputs([0.01, -0.02, 0.005, 0.03]);
    let x = ss.equilibrium(&q).unwrap();
    let xdot = ss.derivative(&x, &q, &Inputs::zeros());
    assert!(xdot.amax() < 1e-9, "{}", xdot.amax());
}

/// Drive the rear-left compression h harmonically and read F/h from the pneumatic states:
/// the transfer function of the state equations must equal the closed form of docs/model.md.
#[test]
fn kair_of_the_state_equations_equals_the_closed_form() {
    for rf in [0.5e6, 2e6, 8e6] {
        let ss = StateSpace::new(&Params { rf, ..Params::default() }, OPEN);
        let air = ss.air.unwrap();
        let (p1, p2) = (pressure_state(0), pressure_state(0) + 1);
        // Pneumatic subsystem: d/dt [p1 p2] = P·[p1 p2] + b·ḣ (in MPa).
        let sub = DMatrix::from_row_slice(2, 2, &[ss.a[(p1, p1)], ss.a[(p1, p2)], ss.a[(p2, p1)], ss.a[(p2, p2)]]);
        for f in [0.1, 1.0, 5.0, 11.6, 20.0] {
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let mut m = sub.map(|v| Complex::new(-v, 0.0));
            m[(0, 0)] += s;
            m[(1, 1)] += s;
            // (sI − P)·p = b·s·h with b = (c_h/unit, 0): p1 per unit h.
            let rhs = nalgebra::DVector::from_vec(vec![s * air.c_h / PRESSURE_UNIT, Complex::new(0.0, 0.0)]);
            let p = m.lu().solve(&rhs).unwrap();
            let k_states = p[0] * air.a0 * PRESSURE_UNIT + air.ka;
            let k_closed = air.kair(s);
            assert!((k_states - k_closed).norm() / k_closed.norm() < 1e-12, "RF {rf} f {f}: {k_states} vs {k_closed}");
        }
    }
}

#[test]
fn the_chambers_conserve_gas() {
    // V10·ṗ1 + V20·ṗ2 = γ·P10·ν·ḣ, so the combination has a zero eigenvalue in A.
    let p = Params::default();
    let ss = StateSpace::new(&p, OPEN);
    let (p1, p2) = (pressure_state(1), pressure_state(1) + 1);
    let g = &ss.geometry[3];
    for col in 0..ss.states() {
        let lhs = p.v10 * ss.a[(p1, col)] + p.v20 * ss.a[(p2, col)];
        let rhs = if (N..2 * N).contains(&col) { p.gamma * p.p10 * p.nu * g[col - N] / PRESSURE_UNIT } else { 0.0 };
        assert!((lhs - rhs).abs() < 1e-12, "column {col}: {lhs} vs {rhs}");
    }
}

/// A closed orifice leaves the main chamber alone: F/h is KV1 + KA at every frequency; a
/// half-open one is the open spring with twice the resistance.
#[test]
fn a_closed_valve_stiffens_the_air_spring_at_every_frequency() {
    let p = Params::default();
    let kair = |valves: Valves, f: f64| {
        let ss = StateSpace::new(&p, valves);
        let air = ss.air.unwrap();
        let (p1, p2) = (pressure_state(1), pressure_state(1) + 1);
        let sub = DMatrix::from_row_slice(2, 2, &[ss.a[(p1, p1)], ss.a[(p1, p2)], ss.a[(p2, p1)], ss.a[(p2, p2)]]);
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let mut m = sub.map(|v| Complex::new(-v, 0.0));
        m[(0, 0)] += s;
        m[(1, 1)] += s;
        let rhs = nalgebra::DVector::from_vec(vec![s * air.c_h / PRESSURE_UNIT, Complex::new(0.0, 0.0)]);
        let pressure = m.lu().solve(&rhs).unwrap();
        (pressure[0] * air.a0 * PRESSURE_UNIT + air.ka, air)
    };
    for f in [0.05, 1.0, 11.6, 50.0] {
        let (closed, air) = kair([1.0, 0.0], f);
        let high = air.kv1() + air.ka;
        assert!((closed - high).norm() / high < 1e-12, "f {f}: {closed} vs {high}");
        let (half, _) = kair([1.0, 0.5], f);
        let double_rf = AirSpring::new(&Params { rf: 2.0 * p.rf, ..p.clone() })
            .kair(Complex::new(0.0, 2.0 * std::f64::consts::PI * f));
        assert!((half - double_rf).norm() / double_rf.norm() < 1e-12, "f {f}: {half} vs {double_rf}");
    }
    // The left side is untouched by the right valve.
    let open = StateSpace::new(&p, OPEN);
    let right_closed = StateSpace::new(&p, [1.0, 0.0]);
    let p1 = pressure_state(0);
    assert_eq!(open.a[(p1, p1)], right_closed.a[(p1, p1)]);
}

/// The static wheel loads carry the whole weight, front and rear as the lever rule says.
#[test]
fn static_wheel_loads_carry_the_weight_by_the_lever_rule() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let p = Params { rear_suspension: rear, ..Params::default() };
        let ss = StateSpace::new(&p, OPEN);
        let m = elements::masses(&p);
        let loads = ss.static_wheel_loads(&m, Params::G).unwrap();
        let total = Params::G * (p.mfl + p.mfr + p.mrl + p.mrr + p.ms + p.mb + p.mc);
        assert!((loads.sum() - total).abs() < 1e-9 * total, "{rear:?}: {} vs {total}", loads.sum());
        let sprung_rear = Params::G * (p.mb * p.l1 + p.ms * (p.l1 - p.l6) + p.mc * (p.l1 + p.l9)) / (p.l1 + p.l2);
        let rear_axle = loads[2] + loads[3] - Params::G * (p.mrl + p.mrr);
        assert!((rear_axle - sprung_rear).abs() < 1e-9 * sprung_rear, "{rear:?}: {rear_axle} vs {sprung_rear}");
        assert!(loads.iter().all(|&l| l > 0.0));
    }
}

/// The tyre damping's road velocity acts as its elevation equivalent does: ẋ is the same.
#[test]
fn a_road_velocity_is_its_elevation_equivalent() {
    let p = Params { ctfl: 2e3, ctfr: 3e3, ctrl: 4e3, ctrr: 5e3, ..Params::default() };
    let ss = StateSpace::new(&p, OPEN);
    let x = DVector::from_fn(ss.states(), |i, _| 1e-3 * (i as f64 + 1.0).sin());
    let (q, v) = (inputs([0.01, -0.02, 0.03, 0.0]), inputs([0.5, -1.0, 0.25, 2.0]));
    let through_damping = ss.derivative(&x, &q, &v);
    let as_elevation = ss.derivative(&x, &(q + ss.elevation_equivalent(&v)), &Inputs::zeros());
    assert!(
        (&through_damping - &as_elevation).amax() <= 1e-12 * as_elevation.amax(),
        "{through_damping} {as_elevation}"
    );
    assert_ne!(ss.elevation_equivalent(&v), Inputs::zeros());
}

/// A new RF or opening patched into a copy is the model built for it, bit for bit.
#[test]
fn a_model_with_other_orifices_is_the_one_built_for_them() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let p = Params { rear_suspension: rear, ..Params::default() };
        let ss = StateSpace::new(&p, OPEN);
        for (rf, valves) in [(2e6, OPEN), (0.7e6, [0.0, 0.35]), (p.rf, [1.0, 0.5])] {
            let q = Params { rf, ..p.clone() };
            let (patched, built) = (ss.with_orifices(&q, valves), StateSpace::new(&q, valves));
            assert_eq!(format!("{patched:?}"), format!("{built:?}"), "{rear:?} RF {rf} {valves:?}");
        }
    }
}
