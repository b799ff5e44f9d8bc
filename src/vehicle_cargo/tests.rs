//! The glue against the physics: start values, every variable readable, parameter slots,
//! serialization, derivatives.

use super::motion::ACCELERATIONS;
use super::*;
use crate::fmi::{Causality, ValueType};

/// The XML's start values are the physics defaults, so the FMU starts where it says.
#[test]
fn start_values_of_the_xml_are_the_models_defaults() {
    let mut m = VehicleCargo::new();
    for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
        let actual = match v.value_type {
            ValueType::Real => m.get_real(v.vr).unwrap(),
            _ => m.get_integer(v.vr).unwrap() as f64,
        };
        assert_eq!(actual, v.start.unwrap(), "{}", v.name);
    }
}

#[test]
fn every_variable_can_be_read() {
    let mut m = VehicleCargo::new();
    m.start().unwrap();
    for v in VARIABLES.iter() {
        let value = match v.value_type {
            ValueType::Real => m.get_real(v.vr).unwrap(),
            _ => m.get_integer(v.vr).unwrap() as f64,
        };
        assert!(value.is_finite(), "{} = {value}", v.name);
    }
}

#[test]
fn every_parameter_maps_to_its_own_field() {
    let mut m = VehicleCargo::new();
    let reals: Vec<_> =
        VARIABLES.iter().filter(|v| v.causality == Causality::Parameter && v.value_type == ValueType::Real).collect();
    for (k, v) in reals.iter().enumerate() {
        let value = v.min.unwrap() + (v.max.unwrap() - v.min.unwrap()) * (k as f64 + 1.0) / 1000.0;
        m.set_real(v.vr, value).unwrap();
    }
    for (k, v) in reals.iter().enumerate() {
        let value = v.min.unwrap() + (v.max.unwrap() - v.min.unwrap()) * (k as f64 + 1.0) / 1000.0;
        assert_eq!(m.get_real(v.vr).unwrap(), value, "{}", v.name);
    }
}

fn running(q: [f64; 4]) -> VehicleCargo {
    let mut m = VehicleCargo::new();
    for (vr, value) in INPUTS.into_iter().zip(q) {
        m.set_real(vr, value).unwrap();
    }
    m.start().unwrap();
    m
}

fn outputs(m: &mut VehicleCargo) -> Vec<f64> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| m.get_real(v.vr).unwrap()).collect()
}

#[test]
fn a_serialized_state_continues_identically() {
    let mut a = running([0.01, 0.0, -0.01, 0.02]);
    a.set_real(vr::RF, 2e6).unwrap();
    a.do_step(0.01).unwrap();
    a.set_input_derivative(vr::Q2, 0.3).unwrap();
    let mut bytes = Writer::default();
    a.serialize(&mut bytes, true);
    let mut reader = Reader::new(&bytes.0);
    let mut b = VehicleCargo::deserialize(&mut reader, true).unwrap();
    reader.finish().unwrap();
    for m in [&mut a, &mut b] {
        for _ in 0..50 {
            m.do_step(0.0025).unwrap();
        }
    }
    assert_eq!(outputs(&mut a), outputs(&mut b));
    assert_eq!(a.get_real(vr::RF).unwrap(), 2e6);
    assert_eq!(b.get_real(vr::RF).unwrap(), 2e6);
}

/// Outputs have no direct feedthrough (D = 0); before the run the equilibrium follows the
/// inputs, so locals such as body_z do depend on them.
#[test]
fn directional_derivatives_equal_finite_differences() {
    let q = [0.01, 0.02, -0.01, 0.0];
    let mut before = VehicleCargo::new();
    let unknowns = [vr::FLOOR_ACC_Z, vr::BODY_Z, vr::CARGO2_PITCH, vr::P1_RL, vr::P10_STATIC];
    let dv = [1.0, -0.5];
    let knowns = [vr::Q1, vr::Q3];
    let d = before.directional_derivative(&unknowns, &knowns, &dv).unwrap();
    let mut moved = VehicleCargo::new();
    for (vr, v) in INPUTS.into_iter().zip(q) {
        before.set_real(vr, v).unwrap();
        moved.set_real(vr, v).unwrap();
    }
    moved.set_real(vr::Q1, q[0] + 1e-3 * dv[0]).unwrap();
    moved.set_real(vr::Q3, q[2] + 1e-3 * dv[1]).unwrap();
    for (k, &vr) in unknowns.iter().enumerate() {
        let fd = (moved.get_real(vr).unwrap() - before.get_real(vr).unwrap()) / 1e-3;
        // Accelerations at an equilibrium are zero up to rounding.
        assert!((fd - d[k]).abs() <= 1e-6 * d[k].abs() + 1e-9, "{vr}: {fd} vs {}", d[k]);
    }
    assert!(d[1].abs() > 1e-3, "body_z follows the road before the run");

    let mut m = running(q);
    m.do_step(0.05).unwrap();
    let d = m.directional_derivative(&unknowns, &knowns, &dv).unwrap();
    assert!(d.iter().all(|&x| x == 0.0), "{d:?}");
}

/// Every output's derivative (valves half closed, a road slope pending, tyre damping on):
/// second-order forward differences of the outputs over a short step.
#[test]
fn output_derivatives_equal_finite_differences() {
    let mut m = VehicleCargo::new();
    m.set_real(vr::CTRL, 800.0).unwrap();
    m.start().unwrap();
    m.set_real(vr::Q1, 0.02).unwrap();
    m.set_real(vr::Q3, -0.01).unwrap();
    m.do_step(0.05).unwrap();
    m.set_real(vr::VALVE_RR, 0.3).unwrap();
    m.set_input_derivative(vr::Q3, 0.4).unwrap();
    let outputs: Vec<u32> = VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
    let derivative: Vec<f64> = outputs.iter().map(|&vr| m.output_derivative(vr).unwrap()).collect();
    let before = self::outputs(&mut m);
    // Richardson extrapolation of two forward differences: second-order accurate. The road
    // moves on its slope over the probe (first-order hold), as the derivative assumes.
    let forward = |h: f64| -> Vec<f64> {
        let mut probe = m.clone();
        probe.do_step(h).unwrap();
        probe.set_real(vr::Q3, -0.01 + 0.4 * h).unwrap();
        probe.set_input_derivative(vr::Q3, 0.4).unwrap();
        self::outputs(&mut probe).iter().zip(&before).map(|(a, b)| (a - b) / h).collect()
    };
    let (coarse, fine) = (forward(1e-5), forward(5e-6));
    for (k, &vr) in outputs.iter().enumerate() {
        let fd = 2.0 * fine[k] - coarse[k];
        assert!(
            (fd - derivative[k]).abs() <= 3e-5 * derivative[k].abs().max(fd.abs()) + 1e-9,
            "{}: {fd} vs {}",
            VARIABLES[vr as usize].name,
            derivative[k]
        );
    }
}

#[test]
fn input_derivatives_hold_for_one_step_only() {
    let mut foh = running([0.0; 4]);
    foh.set_input_derivative(vr::Q1, 1.0).unwrap();
    foh.do_step(0.01).unwrap();
    foh.do_step(0.01).unwrap();
    let mut zoh = running([0.0; 4]);
    let n = 400;
    for k in 0..n {
        zoh.set_real(vr::Q1, (k as f64 + 0.5) * 0.01 / n as f64).unwrap();
        zoh.do_step(0.01 / n as f64).unwrap();
    }
    zoh.set_real(vr::Q1, 0.0).unwrap();
    zoh.do_step(0.01).unwrap();
    let (a, b) = (outputs(&mut foh), outputs(&mut zoh));
    let peak = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5 * peak, "{x} vs {y}");
    }
}

#[test]
fn constant_road_offsets_keep_the_outputs_at_zero() {
    let mut m = VehicleCargo::new();
    for (i, vr) in INPUTS.into_iter().enumerate() {
        m.set_real(vr, 0.01 * (i as f64 + 1.0)).unwrap();
    }
    m.start().unwrap();
    for _ in 0..100 {
        m.do_step(0.0025).unwrap();
    }
    for (vr, _) in ACCELERATIONS {
        assert!(m.get_real(vr).unwrap().abs() < 1e-9);
    }
}
