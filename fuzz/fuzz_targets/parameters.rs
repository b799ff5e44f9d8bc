//! Random parameter sets (every Real parameter, values inside and outside their ranges, both
//! suspensions, all three integrators, both model types), then initialization and a bumpy road: either a clear error
//! (fmi2Error, logged, naming the parameter for a refused value), or outputs that stay finite;
//! a step may be refused only by the adaptive integrator (too stiff) or the nonlinear mode (out
//! of the gas laws' validity), with that reason logged.
//! With rk4 accepted, the response is also compared with the exact integrator's on the same
//! parameters: an accepted rk4_step must not let a mode grow.
#![no_main]

fuzz_harness::target!(vehicle_cargo);

use arbitrary::Arbitrary;
use fuzz_harness::Num;
use libfuzzer_sys::fuzz_target;
use target::{api, real_parameters, vr, Fmu, VARIABLES};
use vehicle_cargo::fmi::types::Status;

#[derive(Arbitrary, Debug)]
enum Value {
    /// A fraction of the declared range, linear or logarithmic (for ranges that allow it).
    Inside(u16, bool),
    /// A value at or just past an end of the range.
    Edge(bool, u8),
    Any(Num),
}

#[derive(Arbitrary, Debug)]
struct Input {
    values: Vec<(u8, Value)>,
    suspension: u8,
    integrator: u8,
    model: u8,
    /// Communication step: 10^(−6 + 6·k/255) s.
    step: u8,
    steps: u8,
    bump: [i8; 4],
}

fn pick(min: f64, max: f64, v: &Value) -> f64 {
    match *v {
        Value::Inside(k, log) => {
            let f = k as f64 / 65535.0;
            if log && min > 0.0 {
                (min.ln() + f * (max.ln() - min.ln())).exp()
            } else {
                min + f * (max - min)
            }
        }
        Value::Edge(upper, k) => {
            let end = if upper { max } else { min };
            let nudge = [0.0, 1e-12, -1e-12, 1e-6, -1e-6, 0.5, -0.5][k as usize % 7];
            end + nudge * end.abs().max(1.0)
        }
        Value::Any(n) => n.value(),
    }
}

fuzz_target!(|input: Input| {
    let params = real_parameters();
    let mut set: Vec<(u32, f64)> = Vec::new();
    for (i, v) in input.values.iter().take(64) {
        let (vr, min, max) = params[*i as usize % params.len()];
        set.push((vr, pick(min, max, v)));
    }
    let suspension = 1 + (input.suspension % 3) as i32 % 2 + if input.suspension == 255 { 5 } else { 0 };
    let integrator = 1 + (input.integrator % 3) as i32;
    let model = 1 + (input.model % 2) as i32;
    let h = 10f64.powf(-6.0 + 6.0 * input.step as f64 / 255.0);
    let steps = 1 + input.steps as usize % 64;
    if integrator == 2 {
        // Keep executions fast: at most 2e3 RK4 sub-steps per communication step (64 steps of
        // 1e4 took 7 s under ASan with the weighting's states, past the timeout on a loaded machine).
        let rk4 = set.iter().rev().find(|(v, _)| *v == vr("rk4_step")).map_or(0.0025, |p| p.1);
        if rk4.is_nan() || rk4 <= 0.0 || h / rk4 > 2e3 {
            return;
        }
    }
    if integrator == 3 && h * steps as f64 > 0.5 {
        // The adaptive integrator's cost follows the simulated time: keep executions fast.
        return;
    }
    let bump = input.bump.map(|b| b as f64 * 1e-4);
    let run = |integrator: i32, model: i32| -> Option<Vec<f64>> {
        let fmu = Fmu::new("parameters");
        let mut accepted = true;
        for &(vr, value) in &set {
            let s = fmu.set_real(&[vr], &[value]);
            let v = &VARIABLES[vr as usize];
            let inside = value.is_finite() && v.range_violation(value).is_none();
            assert_eq!(s == Status::Ok, inside, "{} = {value} inside its range: {inside}, status {s:?}", v.name);
            if s != Status::Ok {
                // The refusal names the parameter.
                accepted = false;
                break;
            }
        }
        if !accepted {
            return None;
        }
        let s = fmu
            .set_integer(&[vr("rearSuspension"), vr("integrator"), vr("modelType")], &[suspension, integrator, model]);
        if s != Status::Ok {
            assert!(suspension > 2, "a valid enumeration value was refused");
            return None;
        }
        // SAFETY: a live component.
        let (s, messages) = unsafe {
            fmu.check(api::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            fmu.check(api::fmi2EnterInitializationMode(fmu.c), "fmi2EnterInitializationMode");
            let s = api::fmi2ExitInitializationMode(fmu.c);
            let messages: Vec<String> = fmu.messages();
            if s == Status::Error {
                // A clear error: it names a parameter.
                let named =
                    messages.iter().any(|m| VARIABLES.iter().any(|v| m.contains(&format!("parameter {}", v.name))));
                assert!(named, "initialization refused without naming a parameter: {messages:?}");
            }
            (fmu.check(s, "fmi2ExitInitializationMode"), messages)
        };
        // fmi2Warning: P10 does not carry the load; the run goes on and must hold up as well.
        if !matches!(s, Status::Ok | Status::Warning) {
            return None;
        }
        // Warned that the adaptive integrator will crawl (steps below 10 µs): legal and slow,
        // and beyond the target's time budget under ASan (36 s for 33 ms once).
        if messages.iter().any(|m| m.contains("bounds the adaptive integrator's steps")) {
            return None;
        }
        fmu.assert_observations_finite("initialized");
        let mut peak = vec![0.0f64; 32];
        let states: Vec<u32> = VARIABLES
            .iter()
            .filter(|v| v.name.ends_with("_z") || v.name.ends_with("_vel") || v.name.starts_with("p"))
            .map(|v| v.vr)
            .collect();
        fmu.set_real(&[vr("q1"), vr("q2"), vr("q3"), vr("q4")], &bump);
        for k in 0..steps {
            // SAFETY: a live component.
            let s = unsafe { api::fmi2DoStep(fmu.c, k as f64 * h, h, 1) };
            let log: Vec<String> = fmu.messages();
            let s = fmu.check(s, "fmi2DoStep");
            // Taken: OK, or the warning that the run left the model's range (docs/validity.md).
            let left_its_range = s == Status::Warning && log.iter().any(|m| m.contains("leaves its range"));
            if s != Status::Ok && !left_its_range {
                // These refusals are right: an error for a motion of the nonlinear mode that a
                // large rk4_step (stable at rest) cannot follow; a discard (the state as before
                // the step, a shorter one may do) for a motion that leaves the gas laws'
                // validity, or a parameter set so stiff that the adaptive integrator would need
                // more than a million steps. The linear exact and rk4 runs have none of them.
                let errors = ["rk4 at rk4_step"];
                let discards = ["the air spring", "an air-spring pressure", "an end stop"];
                let said = |reasons: &[&str]| log.iter().any(|m| reasons.iter().any(|r| m.contains(r)));
                let expected = match s {
                    Status::Error => said(&errors) && model == 2,
                    Status::Discard => said(&discards) || (said(&["the adaptive integrator"]) && integrator == 3),
                    _ => false,
                };
                assert!(expected, "step {k} of {h}: {s:?}, {log:?}");
                return None;
            }
            let (s, values) = fmu.get_real(&states);
            assert_eq!(s, Status::Ok);
            for (i, v) in values.iter().enumerate() {
                assert!(v.is_finite(), "{} = {v} after step {k} of {h} s", VARIABLES[states[i] as usize].name);
                if i < peak.len() {
                    peak[i] = peak[i].max(v.abs());
                }
            }
            fmu.assert_observations_finite("stepped");
        }
        Some(peak)
    };
    let Some(peak) = run(integrator, model) else { return };
    if integrator == 2 && model == 1 {
        let exact = run(1, 1).expect("the exact integrator takes what rk4 takes");
        let scale = exact.iter().cloned().fold(0.0, f64::max);
        for (i, (r, e)) in peak.iter().zip(&exact).enumerate() {
            assert!(*r <= 1e3 * e.max(1e-6 * scale) + 1e-12, "rk4 grew: state {i} peaks at {r}, exact at {e}");
        }
    }
});
