//! The registry of live handles at its limit, through the real debug cdylib, in a test binary of
//! its own (a full table refuses every other instance of the process). 65,536 live handles (an
//! instance and 65,535 FMU states, or 65,536 instances) refuse the next handle with a message,
//! and every free then returns at once; FreeInstance frees the instance's FMU states, so a host
//! that leaves them to it can instantiate, save and free for ever. Every test fills the one
//! table, so they take turns. Counts, not time: a hang is a test that never ends.

#[path = "common/mod.rs"]
mod common;
#[path = "common/raw_fmu.rs"]
mod raw_fmu;
#[path = "common/raw_fmu3.rs"]
mod raw_fmu3;

use std::ffi::{c_int, c_void, CString};
use std::ptr;
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};

use raw_fmu::{RawFmu, OK};
use raw_fmu3::RawFmu3;
use vehicle_cargo::package::GUID;
use xtask::host::raw::{self, Api};
use xtask::host::raw3::Api3;
use xtask::host::{FmuType, RawInstance};

/// Live handles the registry holds: instances and FMU states together.
const HANDLES: usize = 65_536;

type State = *mut c_void;

fn apis() -> (Api, Api3) {
    static APIS: OnceLock<(Api, Api3)> = OnceLock::new();
    *APIS.get_or_init(|| {
        let path = common::cdylib();
        let fmi2 = raw::open(path).unwrap_or_else(|e| panic!("{e}")).1;
        (fmi2, raw::open_with::<Api3>(path).unwrap_or_else(|e| panic!("{e}")).1)
    })
}

fn token() -> CString {
    CString::new(GUID).unwrap()
}

/// The table to oneself.
fn turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Saves new states with `get` until one is refused, at most `HANDLES` tries: the states made
/// and the refusal's status (OK if none was refused).
fn fill(get: impl Fn(*mut State) -> c_int) -> (Vec<State>, c_int) {
    let mut states = Vec::new();
    for _ in 0..HANDLES {
        let mut state: State = ptr::null_mut();
        let status = get(&mut state);
        if status != OK {
            assert!(state.is_null(), "a refused GetFMUState handed out {state:?}");
            return (states, status);
        }
        states.push(state);
    }
    (states, OK)
}

/// At a full table a new instance of either standard is refused with the reason.
fn assert_no_instance_fits(fmi2: Api, fmi3: Api3) {
    let refused = RawFmu3::co_simulation(fmi3, c"one too many", &token(), false).err().expect("an instance fit");
    assert!(refused.iter().any(|r| r.message.contains("65,536")), "{refused:?}");
    let token = token().into_string().unwrap();
    let refused = RawInstance::instantiate(fmi2, "one too many", FmuType::CoSimulation, &token, true);
    let log = refused.err().expect("an FMI 2.0 instance fit into a full table");
    assert!(log.iter().any(|r| r.message.contains("fmi2Instantiate") && r.message.contains("65,536")), "{log:#?}");
}

#[test]
fn fmi2_a_full_table_refuses_the_next_state_and_every_free_returns() {
    let _turn = turn();
    let (fmi2, fmi3) = apis();
    let fmu = RawFmu::of_type(fmi2, "filler", GUID, 1);
    // SAFETY (every call below): the live component, pointers to states it made or to NULL.
    let get = |out: *mut State| unsafe { (fmi2.get_fmu_state)(fmu.c, out) };
    let (mut states, refused) = fill(get);
    assert_eq!(states.len(), HANDLES - 1, "the instance and its states fill the table");
    fmu.assert_refused(refused, &["fmi2GetFMUstate", "65,536"]);
    assert_no_instance_fits(fmi2, fmi3);
    // A free at a full table returns (it used to spin for ever), and makes room for one.
    assert_eq!(unsafe { (fmi2.free_fmu_state)(fmu.c, &mut states[0]) }, OK);
    assert!(states[0].is_null());
    assert_eq!(get(&mut states[0]), OK, "the freed handle's place is taken again");
    assert_eq!(fill(get).0.len(), 0, "full again");
    for state in states.iter_mut().step_by(2) {
        assert_eq!(unsafe { (fmi2.free_fmu_state)(fmu.c, state) }, OK);
    }
    // FreeInstance takes the other half with it: the whole table is free again.
    drop(fmu);
    let again = RawFmu::of_type(fmi2, "again", GUID, 1);
    let (states, refused) = fill(|out| unsafe { (fmi2.get_fmu_state)(again.c, out) });
    assert_eq!((states.len(), refused != OK), (HANDLES - 1, true), "FreeInstance left states behind");
    drop(again);
}

#[test]
fn fmi3_a_full_table_refuses_the_next_state_and_free_instance_returns() {
    let _turn = turn();
    let (fmi2, fmi3) = apis();
    let fmu = RawFmu3::co_simulation(fmi3, c"filler", &token(), false).unwrap();
    // SAFETY (every call below): the live instance, pointers to states it made or to NULL.
    let get = |out: *mut State| unsafe { (fmi3.get_fmu_state)(fmu.i, out) };
    let (mut states, refused) = fill(get);
    assert_eq!(states.len(), HANDLES - 1, "the instance and its states fill the table");
    fmu.assert_refused(refused, &["fmi3GetFMUState", "65,536"]);
    assert_no_instance_fits(fmi2, fmi3);
    let last = states.last_mut().unwrap();
    assert_eq!(unsafe { (fmi3.free_fmu_state)(fmu.i, last) }, OK);
    assert_eq!(get(last), OK);
    // fmi3FreeInstance at a full table returns and frees all 65,535 states.
    drop(fmu);
    let again = RawFmu3::co_simulation(fmi3, c"again", &token(), false).unwrap();
    let (states, refused) = fill(|out| unsafe { (fmi3.get_fmu_state)(again.i, out) });
    assert_eq!((states.len(), refused != OK), (HANDLES - 1, true), "fmi3FreeInstance left states behind");
}

/// 65,536 live instances (of both standards) fill the table: the next is refused with the
/// reason, and fmi2FreeInstance / fmi3FreeInstance then return at once (they used to spin for
/// ever) and each make room for one more.
#[test]
fn a_table_full_of_instances_refuses_one_more_and_every_free_instance_returns() {
    let _turn = turn();
    let (fmi2, fmi3) = apis();
    let mut fmi2s: Vec<RawFmu> = (0..HANDLES / 2).map(|_| RawFmu::of_type(fmi2, "filler", GUID, 1)).collect();
    let mut fmi3s: Vec<RawFmu3> = (0..HANDLES / 2)
        .map(|n| RawFmu3::co_simulation(fmi3, c"filler", &token(), false).unwrap_or_else(|log| panic!("{n}: {log:?}")))
        .collect();
    assert_no_instance_fits(fmi2, fmi3);
    fmi2s.pop();
    fmi2s.push(RawFmu::of_type(fmi2, "again", GUID, 1));
    fmi3s.pop();
    fmi3s.push(RawFmu3::co_simulation(fmi3, c"again", &token(), false).unwrap_or_else(|log| panic!("{log:?}")));
    assert_no_instance_fits(fmi2, fmi3);
    drop((fmi2s, fmi3s));
    let fmu = RawFmu::of_type(fmi2, "after", GUID, 1);
    let (states, refused) = fill(|out| unsafe { (fmi2.get_fmu_state)(fmu.c, out) });
    assert_eq!((states.len(), refused != OK), (HANDLES - 1, true), "FreeInstance left instances behind");
}

/// A state is its instance's: another instance of the model may restore it, but neither free
/// it nor save into it; FreeInstance of that other instance leaves it live.
#[test]
fn only_the_instance_that_made_a_state_frees_it_or_saves_into_it() {
    let _turn = turn();
    let (fmi2, _) = apis();
    let (maker, other) = (RawFmu::of_type(fmi2, "maker", GUID, 1), RawFmu::of_type(fmi2, "other", GUID, 1));
    let mut state: State = ptr::null_mut();
    // SAFETY (every call below): live components, a state `maker` made or NULL.
    unsafe {
        assert_eq!((fmi2.get_fmu_state)(maker.c, &mut state), OK);
        assert_eq!((fmi2.set_fmu_state)(other.c, state), OK, "{:?}", other.log());
        other.assert_refused((fmi2.free_fmu_state)(other.c, &mut state), &["fmi2FreeFMUstate", "of this instance"]);
        assert!(!state.is_null(), "a refused free cleared the pointer");
        let kept = state;
        other.assert_refused((fmi2.get_fmu_state)(other.c, &mut state), &["fmi2GetFMUstate", "of this instance"]);
        assert_eq!(state, kept, "a refused save replaced the state");
        drop(other);
        assert_eq!((fmi2.set_fmu_state)(maker.c, state), OK, "another's FreeInstance took the state");
        assert_eq!((fmi2.free_fmu_state)(maker.c, &mut state), OK);
        assert!(state.is_null());
    }
}

/// A host that leaves its FMU states to FreeInstance (as the standards let it: FreeInstance
/// frees all memory the FMU allocated for the instance): more cycles than the table holds,
/// each with fmi2OK / fmi3OK.
#[test]
fn seventy_thousand_instantiate_save_free_cycles_of_each_standard() {
    let _turn = turn();
    let (fmi2, fmi3) = apis();
    for cycle in 0..70_000 {
        let fmu = RawFmu::of_type(fmi2, "cycle", GUID, 1);
        let mut state: State = ptr::null_mut();
        // SAFETY: the live component, a NULL state to fill.
        assert_eq!(unsafe { (fmi2.get_fmu_state)(fmu.c, &mut state) }, OK, "FMI 2.0 cycle {cycle}: {:?}", fmu.log());
    }
    for cycle in 0..70_000 {
        let fmu = RawFmu3::co_simulation(fmi3, c"cycle", &token(), false).unwrap_or_else(|log| panic!("{log:?}"));
        let mut state: State = ptr::null_mut();
        // SAFETY: the live instance, a NULL state to fill.
        assert_eq!(unsafe { (fmi3.get_fmu_state)(fmu.i, &mut state) }, OK, "FMI 3.0 cycle {cycle}: {:?}", fmu.log());
    }
}
