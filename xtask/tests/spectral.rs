//! The spectral engine (`xtask::engine::spectral`) through the debug cdylib of VehicleCargo:
//! its exact mean squares are what long time-domain runs of the same road converge to, output
//! by output, for independent, correlated and isotropic tracks and both rear suspensions; and
//! what it cannot do is refused, naming the case.
//!
//! Why these lengths and this tolerance: the time-domain mean square of one output over T
//! seconds is a random estimate, scattering from road to road by about 1/√(B·T), B the output's
//! statistical bandwidth (0.5–2 Hz here). The test averages the mean squares of SEEDS roads of
//! SECONDS each (4,000 s of road, 1.6 million steps: about 9 s of CPU for the three cases in
//! the test profile) and allows 2 %. Measured on these roads (2026-12-24) the largest deviation
//! of any output is 1.1 % (floor_acc_roll, seat_acc_z_Wk); an error of the method moves some
//! output by far more (a road PSD off by a factor 2: 41 % in every RMS; the coherence of 0.7
//! ignored: the roll's mean square 1/0.3 times; a lost input or a delay between the axles of
//! the wrong length: the pitch). The time domain's discretization (2.5 ms
//! steps, inputs held) costs under 0.5 % below 20 Hz: the Wk-weighted seat, whose weighting
//! reaches highest, reads 0.6–1.1 % low in all three cases.

mod common;

use road::Coherence;
use xtask::cosim::{Fmu, Value};
use xtask::engine::surface::{self, Surface};
use xtask::engine::{Case, Engine, Inputs, RoadCase};

const H: f64 = 0.0025;
const SECONDS: f64 = 500.0;
const SEEDS: u64 = 8;
const WARMUP: usize = 2000;
const TOLERANCE: f64 = 0.02;
/// The accelerations, and a wheel load whose mean (the static load) the spectral RMS must
/// include.
const OUTPUTS: [&str; 9] = [
    "floor_acc_z",
    "floor_acc_pitch",
    "floor_acc_roll",
    "cargo2_acc_z",
    "cargo2_acc_pitch",
    "cargo2_acc_roll",
    "floor_cargo_acc_z",
    "seat_acc_z_Wk",
    "wheel_load_rl",
];

fn truck() -> Fmu {
    Fmu::load(common::cdylib(), vehicle_cargo::package::MODEL_DESCRIPTION_XML).unwrap()
}

fn case(seed: u64, coherence: Coherence, starts: &[(&str, Value)]) -> Case {
    let road = RoadCase {
        class: "C".parse().unwrap(),
        seed,
        speed: 15.0,
        coherence,
        wheelbase: None,
        surface: Surface::default(),
    };
    let steps = WARMUP + (SECONDS / H) as usize;
    let mut case = Case::new(&format!("seed{seed}"), H, steps, &OUTPUTS, Inputs::Road(road));
    case.skip = WARMUP;
    case.starts.extend(starts.iter().map(|&(name, value)| (name.to_owned(), value)));
    case
}

fn converges(coherence: Coherence, starts: &[(&str, Value)]) {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let mut exact = case(1, coherence, starts);
    exact.spectral = true;
    let exact = engine.run(&exact).unwrap();
    let mut mean_square = [0.0; OUTPUTS.len()];
    for seed in 1..=SEEDS {
        let outcome = engine.run(&case(seed, coherence, starts)).unwrap();
        for (sum, metrics) in mean_square.iter_mut().zip(&outcome.metrics) {
            *sum += metrics.mean_square / SEEDS as f64;
        }
    }
    for (o, name) in OUTPUTS.iter().enumerate() {
        let (stepped, spectral) = (mean_square[o].sqrt(), exact.metrics[o].rms);
        let error = stepped / spectral - 1.0;
        assert!(
            error.abs() <= TOLERANCE,
            "{coherence:?} {starts:?}: {name} RMS {stepped} stepped, {spectral} spectral"
        );
    }
}

#[test]
fn independent_tracks_on_the_air_suspension() {
    converges(Coherence::Correlation(0.0), &[("rearSuspension", Value::Integer(1))]);
}

#[test]
fn correlated_tracks_on_the_leaf_springs_with_a_heavy_load() {
    converges(Coherence::Correlation(0.7), &[("rearSuspension", Value::Integer(2)), ("Mc", Value::Real(5000.0))]);
}

#[test]
fn isotropic_tracks_with_a_nearly_closed_orifice() {
    converges(Coherence::Isotropic, &[("rearSuspension", Value::Integer(1)), ("RF", Value::Real(8e6))]);
}

#[test]
fn what_the_spectral_method_cannot_do_is_refused_naming_the_case() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let mut nonlinear = case(1, Coherence::Correlation(0.0), &[("modelType", Value::Integer(2))]);
    nonlinear.spectral = true;
    let error = engine.run(&nonlinear).unwrap_err().to_string();
    assert!(error.contains("case seed1") && error.contains("linear model"), "{error}");
    let mut table = Case::new("tabled", H, 10, &OUTPUTS, Inputs::Table(vec![[0.0; 4]; 10]));
    table.spectral = true;
    let error = engine.run(&table).unwrap_err().to_string();
    assert!(error.contains("case tabled") && error.contains("non-stationary"), "{error}");
    // A minimum over the cushion's corners, all equal at rest: no transfer function.
    let mut kinked = case(1, Coherence::Correlation(0.0), &[]);
    kinked.outputs.push("cushion2_margin".into());
    kinked.spectral = true;
    let error = engine.run(&kinked).unwrap_err().to_string();
    assert!(error.contains("case seed1") && error.contains("output cushion2_margin has a kink"), "{error}");
    // A block on the road: a discrete obstacle, not a stationary input.
    let mut obstacle = case(1, Coherence::Correlation(0.0), &[]);
    let Inputs::Road(road) = &mut obstacle.inputs else { unreachable!("case() runs the road crate's road") };
    road.surface.events.push(surface::event(&["block", "5", "0.3", "0.12"]).unwrap());
    obstacle.spectral = true;
    let error = engine.run(&obstacle).unwrap_err().to_string();
    assert!(error.contains("case seed1") && error.contains("discrete"), "{error}");
    // The engine goes on: a good case after the refused ones.
    let mut good = case(1, Coherence::Correlation(0.0), &[]);
    good.spectral = true;
    assert!(engine.run(&good).unwrap().metrics.iter().all(|m| m.rms.is_finite() && m.rms > 0.0));
}
