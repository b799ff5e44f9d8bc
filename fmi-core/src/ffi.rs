//! What both standards' C boundaries share: host strings and arrays turned into safe Rust,
//! instances and FMU states registered and looked up in the [registry of live
//! handles](crate::handles) by address before anything behind them is read, every panic
//! caught, and the six FMU-state functions. Each standard's own `ffi` module is one thin layer
//! of its C types over these. Safety contract of every `unsafe fn` here: pointers are NULL or
//! valid for the counts given, as the standards say.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr};
use std::ops::DerefMut;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::handles::{self, Kind};
use super::instance::Instance;
use super::life::Snapshot;
use super::logger::Log;
use super::state_machine::{Interface, Standard};
use super::{Model, Status};

/// A standard's instance type (see [`standard_instance!`](crate::standard_instance)): the
/// core's instance of its model and standard, and the tag of its handles.
pub trait Shell: DerefMut<Target = Instance<Self::Model, Self::Standard>> + Sized + 'static {
    type Model: Model;
    type Standard: Standard;
    /// The tag of this model's handles in this standard (instances and FMU states alike; the
    /// registry tells the kinds apart).
    const TAG: u64 = handles::tag(<Self::Model as Model>::GUID) ^ handles::tag(standard_name::<Self::Standard>());
    fn new(core: Instance<Self::Model, Self::Standard>) -> Self;
}

/// The standard's state tag as text, which salts its handle tags.
const fn standard_name<S: Standard>() -> &'static str {
    match std::str::from_utf8(S::STATE_TAG) {
        Ok(name) => name,
        Err(_) => panic!("a standard's state tag is ASCII"),
    }
}

/// A host string as UTF-8, or None when it is NULL or not UTF-8.
pub unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: FMI strings are NUL-terminated; the caller keeps them alive during the call.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// The array `p[0..n]`, or an error message when it is NULL with a non-zero count.
pub unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts(p, n)),
    }
}

/// The mutable array `p[0..n]`, or an error message when it is NULL with a non-zero count.
pub unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts_mut(p, n)),
    }
}

/// The host's instantiation token (FMI 2.0's GUID), checked against the model's; `what` is
/// the standard's name of it.
pub fn check_token<M: Model>(given: Option<&str>, what: &str) -> Result<(), String> {
    match given {
        Some(g) if g == M::GUID => Ok(()),
        Some(g) => Err(format!("{what} \"{g}\" does not match this binary's {}", M::GUID)),
        None => Err(format!("the {what} is NULL or not UTF-8 (this binary's is {})", M::GUID)),
    }
}

/// A new instance of `I` for `interface`, registered as a live handle; the reason when none
/// can be made.
pub fn instantiate<I: Shell>(log: Log, interface: Interface) -> Result<*mut c_void, &'static str> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        log.log(Status::Ok, "instantiated");
        handles::hand_out(I::TAG, I::new(Instance::new(log, interface)))
    }));
    match result {
        Ok(Some(instance)) => Ok(instance.cast()),
        Ok(None) => Err(handles::FULL),
        Err(_) => Err("internal error"),
    }
}

/// Frees the instance behind `c` and the FMU states it made (FreeInstance frees all the memory
/// the FMU allocated for the instance).
pub unsafe fn free_instance<I: Shell>(c: *mut c_void) {
    let _ = catch_unwind(AssertUnwindSafe(|| handles::free_instance::<I, Snapshot<I::Model>>(c, I::TAG)));
}

/// Runs `f` for C function `function` on the instance behind `c` (if it is a live instance
/// of this model and standard: nothing is read otherwise), turning a panic into Error.
pub unsafe fn with<I: Shell>(c: *mut c_void, function: &'static str, f: impl FnOnce(&mut I) -> Status) -> Status {
    let Some(instance) = handles::look_up::<I>(c, I::TAG, Kind::Component) else { return Status::Error };
    instance.serve(function);
    match catch_unwind(AssertUnwindSafe(|| f(instance))) {
        Ok(status) => status,
        Err(_) => instance.fail("internal error (a panic was caught); reset the instance"),
    }
}

/// Runs `f` with the arrays `make` checks out of the raw pointers, or fails with its message.
pub unsafe fn with_arrays<I: Shell, A>(
    c: *mut c_void,
    function: &'static str,
    make: impl FnOnce() -> Result<A, String>,
    f: impl FnOnce(&mut I, A) -> Status,
) -> Status {
    with::<I>(c, function, |i| match make() {
        Ok(arrays) => f(i, arrays),
        Err(e) => i.fail(&e),
    })
}

/// The state behind `s` if it is a live FMU state of this model and standard; nothing is
/// read otherwise.
unsafe fn saved<'a, I: Shell>(s: *mut c_void) -> Result<&'a mut Snapshot<I::Model>, String> {
    handles::look_up::<Snapshot<I::Model>>(s, I::TAG, Kind::FmuState)
        .ok_or_else(|| format!("{} is not a live state of this FMU", I::Standard::FMU_STATE.handle))
}

/// Stores `snapshot` in `*out`: in `c`'s state already there (FMI's reuse), else in a new one
/// of `c`'s.
unsafe fn store_state<I: Shell>(
    c: *mut c_void,
    out: *mut *mut c_void,
    snapshot: Snapshot<I::Model>,
) -> Result<(), String> {
    handles::store(out, c, I::TAG, snapshot, I::Standard::FMU_STATE.handle)
}

pub unsafe fn get_fmu_state<I: Shell>(c: *mut c_void, out: *mut *mut c_void) -> Status {
    with::<I>(c, I::Standard::FMU_STATE.get, |i| match i.get_fmu_state() {
        Ok(snapshot) => match store_state::<I>(c, out, snapshot) {
            Ok(()) => Status::Ok,
            Err(e) => i.fail(&e),
        },
        Err(status) => status,
    })
}

pub unsafe fn set_fmu_state<I: Shell>(c: *mut c_void, state: *mut c_void) -> Status {
    with::<I>(c, I::Standard::FMU_STATE.set, |i| match saved::<I>(state) {
        Ok(snapshot) => i.set_fmu_state(snapshot),
        Err(e) => i.fail(&e),
    })
}

pub unsafe fn free_fmu_state<I: Shell>(c: *mut c_void, state: *mut *mut c_void) -> Status {
    let names = &I::Standard::FMU_STATE;
    with::<I>(c, names.free, |i| {
        i.fmu_state_call(|| {
            let state = state.as_mut().ok_or_else(|| format!("{} is NULL", names.handle))?;
            if !state.is_null() {
                if !handles::free_state::<Snapshot<I::Model>>(c, *state, I::TAG) {
                    return Err(format!("{} is not a live state of this instance", names.handle));
                }
                *state = ptr::null_mut();
            }
            Ok(())
        })
    })
}

pub unsafe fn serialized_size<I: Shell>(c: *mut c_void, state: *mut c_void, size: *mut usize) -> Status {
    with::<I>(c, I::Standard::FMU_STATE.size, |i| {
        i.fmu_state_call(|| {
            let bytes = saved::<I>(state)?.serialize(I::Standard::STATE_TAG);
            *size.as_mut().ok_or("size is NULL")? = bytes.len();
            Ok(())
        })
    })
}

pub unsafe fn serialize<I: Shell>(c: *mut c_void, state: *mut c_void, out: *mut u8, size: usize) -> Status {
    let names = &I::Standard::FMU_STATE;
    with::<I>(c, names.serialize, |i| {
        i.fmu_state_call(|| {
            let bytes = saved::<I>(state)?.serialize(I::Standard::STATE_TAG);
            if size != bytes.len() {
                return Err(format!("size {size} is not the {} bytes that {} gives", bytes.len(), names.size));
            }
            array_mut(out, size, "serializedState")?.copy_from_slice(&bytes);
            Ok(())
        })
    })
}

pub unsafe fn deserialize<I: Shell>(c: *mut c_void, bytes: *const u8, size: usize, out: *mut *mut c_void) -> Status {
    with::<I>(c, I::Standard::FMU_STATE.deserialize, |i| {
        i.fmu_state_call(|| {
            let bytes = array(bytes, size, "serializedState")?;
            store_state::<I>(c, out, Snapshot::deserialize(bytes, I::Standard::STATE_TAG)?)
        })
    })
}

/// Exports the six FMU-state functions of one standard under its names for them (get, set,
/// free, serialized size, serialize, deserialize) for the instance type `I`: their C
/// signatures are the same in FMI 2.0 and 3.0 (an instance, a state handle, bytes, sizes), so
/// they are declared once, here.
#[macro_export]
macro_rules! fmu_state_symbols {
    ($instance:ty: $get:ident, $set:ident, $free:ident, $size:ident, $serialize:ident, $deserialize:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: *mut ::std::ffi::c_void,
            state: *mut *mut ::std::ffi::c_void,
        ) -> $crate::Status {
            unsafe { $crate::ffi::get_fmu_state::<$instance>(c, state) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: *mut ::std::ffi::c_void, state: *mut ::std::ffi::c_void) -> $crate::Status {
            unsafe { $crate::ffi::set_fmu_state::<$instance>(c, state) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $free(
            c: *mut ::std::ffi::c_void,
            state: *mut *mut ::std::ffi::c_void,
        ) -> $crate::Status {
            unsafe { $crate::ffi::free_fmu_state::<$instance>(c, state) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $size(
            c: *mut ::std::ffi::c_void,
            state: *mut ::std::ffi::c_void,
            size: *mut usize,
        ) -> $crate::Status {
            unsafe { $crate::ffi::serialized_size::<$instance>(c, state, size) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $serialize(
            c: *mut ::std::ffi::c_void,
            state: *mut ::std::ffi::c_void,
            bytes: *mut u8,
            size: usize,
        ) -> $crate::Status {
            unsafe { $crate::ffi::serialize::<$instance>(c, state, bytes, size) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $deserialize(
            c: *mut ::std::ffi::c_void,
            bytes: *const u8,
            size: usize,
            state: *mut *mut ::std::ffi::c_void,
        ) -> $crate::Status {
            unsafe { $crate::ffi::deserialize::<$instance>(c, bytes, size, state) }
        }
    };
}
