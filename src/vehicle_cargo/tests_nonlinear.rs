//! The nonlinear mode through the glue: refused with exact, serialized and restored bit for
//! bit, output derivatives and directional derivatives against differences.

use super::*;
use crate::fmi::Causality;

fn nonlinear() -> VehicleCargo {
    let mut m = VehicleCargo::new();
    m.set_integer(vr::MODELTYPE, variables::ModelType::Nonlinear as i32).unwrap();
    m.set_integer(vr::INTEGRATOR, variables::Integrator::Adaptive as i32).unwrap();
    m
}

fn started(mut m: VehicleCargo) -> VehicleCargo {
    m.start().unwrap();
    m
}

/// Every output and local of the current point.
fn observed(m: &mut VehicleCargo) -> Vec<f64> {
    let Stage::Running(motion) = &mut m.stage else { panic!("not running") };
    motion.observe(&m.drive).to_vec()
}

fn bump(t: f64) -> [f64; 4] {
    let q = 0.04 * (-((t - 0.1) / 0.03).powi(2)).exp();
    [q, q, 0.5 * q, 0.5 * q]
}

fn drive(run: &mut VehicleCargo, from: usize, to: usize, h: f64) {
    for k in from..to {
        for (vr, value) in INPUTS.into_iter().zip(bump(k as f64 * h)) {
            run.set_real(vr, value).unwrap();
        }
        run.do_step(h).unwrap();
    }
}

#[test]
fn nonlinear_with_the_exact_integrator_is_refused_with_the_reason() {
    let mut m = VehicleCargo::new();
    m.set_integer(vr::MODELTYPE, variables::ModelType::Nonlinear as i32).unwrap();
    let e = m.start().err().unwrap();
    assert!(e.starts_with("parameter integrator = 1 (exact) cannot run modelType = nonlinear"), "{e}");
    assert!(e.contains("not linear"), "{e}");
}

#[test]
fn a_serialized_nonlinear_state_continues_identically() {
    let h = 0.0025;
    let mut original = started(nonlinear());
    drive(&mut original, 0, 40, h);
    let mut out = Writer::default();
    original.serialize(&mut out, true);
    let mut restored = VehicleCargo::deserialize(&mut Reader::new(&out.0), true).unwrap();
    drive(&mut original, 40, 120, h);
    drive(&mut restored, 40, 120, h);
    let (a, b) = (observed(&mut original), observed(&mut restored));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())));
}

/// Every output's derivative against the central difference of two short steps.
#[test]
fn output_derivatives_match_differences_in_time() {
    let mut run = started(nonlinear());
    drive(&mut run, 0, 30, 0.0025);
    let (mut before, mut after, mut half) = (run.clone(), run.clone(), run.clone());
    let dt = 1e-6;
    // Steps go forward only: one-sided differences, made second order by Richardson,
    // 2·D(dt/2) − D(dt).
    after.do_step(dt).unwrap();
    half.do_step(dt / 2.0).unwrap();
    let outputs: Vec<u32> = VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
    for vr in outputs {
        let x0 = before.get_real(vr).unwrap();
        let d1 = (after.get_real(vr).unwrap() - x0) / dt;
        let d2 = (half.get_real(vr).unwrap() - x0) / (dt / 2.0);
        let difference = 2.0 * d2 - d1;
        let derivative = run.output_derivative(vr).unwrap();
        let scale = derivative.abs().max(difference.abs()).max(1e-3);
        assert!(
            (derivative - difference).abs() < 1e-3 * scale,
            "{}: {derivative} vs {difference}",
            VARIABLES[vr as usize].name
        );
    }
}

/// About a running point only the wheel loads feed through, with the tyres' stiffness.
#[test]
fn directional_derivatives_are_the_tyres_stiffness() {
    let mut run = started(nonlinear());
    drive(&mut run, 0, 10, 0.0025);
    let unknowns = [vr::WHEEL_LOAD_FL, vr::WHEEL_LOAD_RR, vr::FLOOR_ACC_Z];
    let d = run.directional_derivative(&unknowns, &[vr::Q1, vr::Q4], &[1.0, 2.0]).unwrap();
    let p = Params::default();
    assert!((d[0] / p.ktfl - 1.0).abs() < 1e-6 && (d[1] / (2.0 * p.ktrr) - 1.0).abs() < 1e-6, "{d:?}");
    assert_eq!(d[2], 0.0);
}
