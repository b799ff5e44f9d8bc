//! FMI 2.0 Model Exchange: random call sequences against an ME instance (states, derivatives,
//! time, inputs of any value, arrays of the wrong size or NULL, calls in the wrong mode), FMU
//! states saved, restored and serialized into a second ME instance or a Co-Simulation one, and
//! ME calls on the Co-Simulation instance (which must refuse them).
//!
//! Oracles: those of `api_sequence` (src/lib.rs), and: every state, derivative, nominal and
//! directional derivative returned with fmi2OK finite; an array of the wrong size refused; an
//! ME function on a Co-Simulation instance, and fmi2DoStep on an ME one, refused.
#![no_main]

fuzz_harness::target!(vehicle_cargo);

use arbitrary::Arbitrary;
use fuzz_harness::fmi2::types::Component;
use fuzz_harness::fmi2::types::{EventInfo, Status};
use fuzz_harness::fmi2::ContinuousStates;
use fuzz_harness::{euler_step, MeCalls, Num, StateCalls, StateOp, Vr, When};
use libfuzzer_sys::fuzz_target;
use std::ptr;
use target::{api, vr, Fmu, VARIABLES};
use vehicle_cargo::fmi2_model_exchange_exports as me;

/// The number of continuous states.
const NX: usize = <vehicle_cargo::vehicle_cargo::VehicleCargo as ContinuousStates>::STATES.len();

/// The calls that take only the instance.
const CALLS: [(&str, unsafe extern "C" fn(Component) -> Status); 6] = [
    ("fmi2EnterInitializationMode", api::fmi2EnterInitializationMode),
    ("fmi2ExitInitializationMode", api::fmi2ExitInitializationMode),
    ("fmi2Terminate", api::fmi2Terminate),
    ("fmi2Reset", api::fmi2Reset),
    ("fmi2EnterEventMode", me::fmi2EnterEventMode),
    ("fmi2EnterContinuousTimeMode", me::fmi2EnterContinuousTimeMode),
];

const STATE_CALLS: StateCalls = StateCalls {
    get: ("fmi2GetFMUstate", api::fmi2GetFMUstate),
    set: ("fmi2SetFMUstate", api::fmi2SetFMUstate),
    free: ("fmi2FreeFMUstate", api::fmi2FreeFMUstate),
};

/// The length of an array argument: right, too long, too short, or NULL with the right count.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Size {
    Exact,
    Longer(u8),
    Shorter(u8),
    Null,
}

impl Size {
    /// The count passed for an array of `n`, and whether it is the right one.
    fn count(self, n: usize) -> (usize, bool) {
        match self {
            Size::Exact | Size::Null => (n, true),
            Size::Longer(k) => (n + 1 + k as usize % 4, false),
            Size::Shorter(k) => (n.saturating_sub(1 + k as usize % 4), n == 0),
        }
    }
}

/// One of ME's arrays the host reads.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Array {
    States,
    Derivatives,
    Nominals,
    EventIndicators,
}

#[derive(Arbitrary, Debug)]
enum Op {
    SetupExperiment {
        start: Num,
        stop: Option<Num>,
        tolerance: Option<Num>,
    },
    /// One of [`CALLS`].
    Call(u8),
    NewDiscreteStates {
        null: bool,
    },
    CompletedIntegratorStep {
        null: bool,
    },
    SetTime(When),
    /// States from fuzzed numbers (cycled to the length), or the FMU's own with one changed.
    SetStates {
        values: Vec<Num>,
        perturb: Option<(u8, Num)>,
        size: Size,
    },
    Get(Array, Size),
    SetReal(Vec<(Vr, Num)>),
    GetReal(Vec<Vr>),
    /// modelType (1 + k % 2) and integrator (1 + k / 2 % 3): ME refuses the nonlinear mode.
    Mode(u8),
    SetInteger(Vec<(Vr, i32)>),
    /// Explicit Euler steps of h through the ME calls, with the road inputs q1–q4 held.
    Euler {
        h: Num,
        count: u8,
        q: Option<[Num; 4]>,
    },
    DirectionalDerivative {
        unknowns: Vec<Vr>,
        knowns: Vec<(Vr, Num)>,
    },
    /// FMU states; a transfer goes to 0 this instance, 1 the second ME one, 2 the
    /// Co-Simulation one.
    State(StateOp),
    /// An ME call on the Co-Simulation instance, or fmi2DoStep on the ME one.
    WrongInterface(u8),
    DebugLogging(bool),
    ReadEverything,
}

/// The instances and the time the ME host last set.
struct Run {
    fmu: Fmu,
    other: Fmu,
    cs: Fmu,
    t: f64,
}

fuzz_target!(|ops: Vec<Op>| {
    let mut run =
        Run { fmu: Fmu::with_type("me %s%n", 0), other: Fmu::with_type("other", 0), cs: Fmu::new("cs"), t: 0.0 };
    for op in ops.into_iter().take(64) {
        run.op(op);
    }
    run.fmu.assert_observations_finite("end");
});

/// A vector read with fmi2OK must be finite.
#[track_caller]
fn assert_finite(s: Status, what: &str, values: &[f64]) {
    if s == Status::Ok {
        assert!(values.iter().all(|v| v.is_finite()), "{what} = {values:?} with fmi2OK");
    }
}

impl Run {
    fn op(&mut self, op: Op) {
        let fmu = &mut self.fmu;
        let c = fmu.c;
        let n = VARIABLES.len();
        // SAFETY: every pointer passed below is valid for its count (NULL ones only where the
        // FMU must refuse them), and states are the FMU's own.
        unsafe {
            match op {
                Op::SetupExperiment { start, stop, tolerance } => {
                    let (stop_defined, stop) = (stop.is_some() as i32, stop.map_or(0.0, Num::value));
                    let tolerance = fuzz_harness::tolerance(tolerance);
                    let s =
                        api::fmi2SetupExperiment(c, tolerance.0 as i32, tolerance.1, start.value(), stop_defined, stop);
                    let s = fmu.check(s, "fmi2SetupExperiment");
                    fuzz_harness::assert_tolerance_checked(tolerance, s, "fmi2SetupExperiment");
                    if s == Status::Ok {
                        self.t = start.value();
                    }
                }
                Op::Call(k) => {
                    let (name, call) = CALLS[k as usize % CALLS.len()];
                    fmu.check(call(c), name);
                }
                Op::NewDiscreteStates { null } => {
                    let mut info = EventInfo {
                        new_discrete_states_needed: 7,
                        terminate_simulation: 7,
                        nominals_of_continuous_states_changed: 7,
                        values_of_continuous_states_changed: 7,
                        next_event_time_defined: 7,
                        next_event_time: f64::NAN,
                    };
                    let p = if null { ptr::null_mut() } else { &mut info as *mut EventInfo };
                    let s = fmu.check(me::fmi2NewDiscreteStates(c, p), "fmi2NewDiscreteStates");
                    assert!(!null || s == Status::Error, "fmi2NewDiscreteStates(NULL) gave {s:?}");
                    if s == Status::Ok && info.next_event_time_defined == 1 {
                        assert!(info.next_event_time.is_finite(), "{info:?}");
                    }
                }
                Op::CompletedIntegratorStep { null } => {
                    let (mut event, mut terminate) = (7, 7);
                    let (e, t) = if null {
                        (ptr::null_mut(), ptr::null_mut())
                    } else {
                        (&mut event as *mut i32, &mut terminate as *mut i32)
                    };
                    let s = fmu.check(me::fmi2CompletedIntegratorStep(c, 1, e, t), "fmi2CompletedIntegratorStep");
                    assert!(!null || s == Status::Error, "fmi2CompletedIntegratorStep(NULL) gave {s:?}");
                }
                Op::SetTime(when) => {
                    let t = when.at(self.t);
                    if fmu.check(me::fmi2SetTime(c, t), "fmi2SetTime") == Status::Ok {
                        assert!(t.is_finite(), "fmi2SetTime({t}) accepted");
                        self.t = t;
                    }
                }
                Op::SetStates { values, perturb, size } => {
                    let mut x = vec![0.0; NX + 8];
                    fmu.check(me::fmi2GetContinuousStates(c, x.as_mut_ptr(), NX), "fmi2GetContinuousStates");
                    if !values.is_empty() {
                        x.iter_mut().zip(values.iter().cycle()).for_each(|(x, v)| *x = v.value());
                    }
                    if let Some((i, v)) = perturb {
                        x[i as usize % NX] = v.value();
                    }
                    let (count, right) = size.count(NX);
                    let p = if matches!(size, Size::Null) { ptr::null() } else { x.as_ptr() };
                    let s = fmu.check(me::fmi2SetContinuousStates(c, p, count), "fmi2SetContinuousStates");
                    if s == Status::Ok {
                        assert!(right && !matches!(size, Size::Null), "{count} states accepted of {NX}");
                        assert!(x[..NX].iter().all(|v| v.is_finite()), "states {x:?} accepted");
                        fmu.assert_observations_finite("after fmi2SetContinuousStates");
                    }
                }
                Op::Get(array, size) => {
                    let n = if matches!(array, Array::EventIndicators) { 0 } else { NX };
                    let (count, right) = size.count(n);
                    let mut out = vec![f64::NAN; count];
                    let p = if matches!(size, Size::Null) && count > 0 { ptr::null_mut() } else { out.as_mut_ptr() };
                    let (s, what) = match array {
                        Array::States => (me::fmi2GetContinuousStates(c, p, count), "fmi2GetContinuousStates"),
                        Array::Derivatives => (me::fmi2GetDerivatives(c, p, count), "fmi2GetDerivatives"),
                        Array::Nominals => (me::fmi2GetNominalsOfContinuousStates(c, p, count), "fmi2GetNominals"),
                        Array::EventIndicators => (me::fmi2GetEventIndicators(c, p, count), "fmi2GetEventIndicators"),
                    };
                    let s = fmu.check(s, what);
                    if s == Status::Ok {
                        assert!(right && (count == 0 || !p.is_null()), "{what} accepted {count} of {n}");
                    }
                    assert_finite(s, what, &out);
                }
                Op::SetReal(pairs) => {
                    let (vrs, values): (Vec<u32>, Vec<f64>) = pairs.iter().map(|(v, x)| (v.get(n), x.value())).unzip();
                    if fmu.set_real(&vrs, &values) == Status::Ok {
                        fmu.assert_observations_finite("after fmi2SetReal");
                    }
                }
                Op::GetReal(vrs) => {
                    let vrs: Vec<u32> = vrs.iter().map(|v| v.get(n)).collect();
                    let (s, values) = fmu.get_real(&vrs);
                    assert_finite(s, "fmi2GetReal", &values);
                }
                Op::Mode(k) => {
                    fmu.set_integer(
                        &[vr("modelType"), vr("integrator")],
                        &[1 + (k % 2) as i32, 1 + (k / 2 % 3) as i32],
                    );
                }
                Op::SetInteger(pairs) => {
                    let (vrs, values): (Vec<u32>, Vec<i32>) = pairs.iter().map(|(v, x)| (v.get(n), *x)).unzip();
                    fmu.set_integer(&vrs, &values);
                }
                Op::Euler { h, count, q } => self.euler(h.value(), count % 64, q.map(|q| q.map(Num::value))),
                Op::DirectionalDerivative { unknowns, knowns } => {
                    let unknowns: Vec<u32> = unknowns.iter().map(|v| v.get(n)).collect();
                    let (known, dv): (Vec<u32>, Vec<f64>) = knowns.iter().map(|(v, x)| (v.get(n), x.value())).unzip();
                    fmu.directional_derivative(&unknowns, &known, &dv);
                }
                Op::State(op) => self.state(op),
                Op::WrongInterface(k) => self.wrong_interface(k),
                Op::DebugLogging(on) => {
                    let all = c"logAll";
                    let s = api::fmi2SetDebugLogging(c, on as i32, 1, [all.as_ptr()].as_ptr());
                    fmu.errors_logged &= on;
                    fmu.check(s, "fmi2SetDebugLogging");
                }
                Op::ReadEverything => fmu.assert_observations_finite("read"),
            }
        }
    }

    fn state(&mut self, op: StateOp) {
        if let StateOp::Transfer { slot, flips, truncate, to } = op {
            let Some(&state) = self.fmu.states.get(slot as usize % self.fmu.states.len().max(1)) else { return };
            let target = [&self.fmu, &self.other, &self.cs][to as usize % 3];
            // SAFETY: a state this instance saved.
            if unsafe { self.fmu.transfer(state, &flips, truncate, target) } {
                let mut x = [f64::NAN; NX];
                // SAFETY: a live instance, an array of NX.
                let s = unsafe { me::fmi2GetDerivatives(target.c, x.as_mut_ptr(), NX) };
                assert_finite(target.check(s, "fmi2GetDerivatives"), "derivatives of a deserialized state", &x);
            }
            return;
        }
        let fmu = &mut self.fmu;
        let mut states = std::mem::take(&mut fmu.states);
        // SAFETY: our live instance and its own states.
        if unsafe { op.run(&STATE_CALLS, fmu.c, &mut states, |s, what| fmu.check(s, what)) } {
            fmu.assert_observations_finite("a restored state");
        }
        fmu.states = states;
    }

    /// What an ME integrator does: derivatives, a step in time and states, the step completed.
    fn euler(&mut self, h: f64, count: u8, q: Option<[f64; 4]>) {
        let fmu = &self.fmu;
        let c = fmu.c;
        for _ in 0..count {
            if let Some(q) = q {
                fmu.set_real(&[vr("q1"), vr("q2"), vr("q3"), vr("q4")], &q);
            }
            // SAFETY: our live instance; each array is passed with its length.
            let done = unsafe {
                let calls = MeCalls {
                    states: &|x| {
                        fmu.check(me::fmi2GetContinuousStates(c, x.as_mut_ptr(), x.len()), "fmi2GetContinuousStates")
                    },
                    derivatives: &|dx| {
                        fmu.check(me::fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), "fmi2GetDerivatives")
                    },
                    set_time: &|t| fmu.check(me::fmi2SetTime(c, t), "fmi2SetTime"),
                    set_states: &|x| {
                        fmu.check(me::fmi2SetContinuousStates(c, x.as_ptr(), x.len()), "fmi2SetContinuousStates")
                    },
                    completed: &|| {
                        let (mut event, mut terminate) = (0, 0);
                        let s = me::fmi2CompletedIntegratorStep(c, 1, &mut event, &mut terminate);
                        fmu.check(s, "fmi2CompletedIntegratorStep")
                    },
                };
                euler_step(&calls, NX, &mut self.t, h)
            };
            if !done {
                return;
            }
            fmu.assert_observations_finite("after an Euler step");
        }
    }

    /// ME's calls on a Co-Simulation instance, and Co-Simulation's step on an ME one: refused.
    fn wrong_interface(&self, k: u8) {
        let (cs, mut x) = (self.cs.c, [0.0; NX]);
        let (mut event, mut terminate) = (0, 0);
        // SAFETY: live components, arrays of NX elements.
        let (s, what) = unsafe {
            match k % 8 {
                0 => (me::fmi2EnterEventMode(cs), "fmi2EnterEventMode"),
                1 => (me::fmi2EnterContinuousTimeMode(cs), "fmi2EnterContinuousTimeMode"),
                2 => (me::fmi2SetTime(cs, self.t), "fmi2SetTime"),
                3 => (me::fmi2GetContinuousStates(cs, x.as_mut_ptr(), NX), "fmi2GetContinuousStates"),
                4 => (me::fmi2SetContinuousStates(cs, x.as_ptr(), NX), "fmi2SetContinuousStates"),
                5 => (me::fmi2GetDerivatives(cs, x.as_mut_ptr(), NX), "fmi2GetDerivatives"),
                6 => {
                    (me::fmi2CompletedIntegratorStep(cs, 1, &mut event, &mut terminate), "fmi2CompletedIntegratorStep")
                }
                _ => {
                    let s = api::fmi2DoStep(self.fmu.c, self.t, 0.001, 1);
                    assert_eq!(self.fmu.check(s, "fmi2DoStep on ME"), Status::Error, "fmi2DoStep on an ME instance");
                    return;
                }
            }
        };
        assert_eq!(self.cs.check(s, what), Status::Error, "{what} on a Co-Simulation instance");
    }
}
