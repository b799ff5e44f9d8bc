//! The registry of live handles: which addresses are components and FMU states that this
//! library handed out and has not freed yet.
//!
//! An importer may pass any pointer: NULL, a stale one, a block of its own, a handle of another
//! FMU (loaded from another library or linked into the same one), or a pointer into the last
//! bytes before a guard page. None of these may be read, so a handle is looked up here by its
//! address alone, before anything behind it is touched; only an address registered for that
//! kind is read, and then only its first eight bytes, the tag, through a raw pointer: a
//! reference to the value is formed only once the tag says what type it is. What remains
//! undetectable is an address that was freed and then handed out again by this library for
//! the same model and kind: that is then a live handle (as the host's use of a freed pointer is
//! undefined by the standard).
//!
//! Every FMI call looks its handle up, from any number of threads, so a lookup takes no lock and
//! writes nothing: an open-addressing table of atomic words (linear probing, 2¹⁶ slots in static
//! memory, nothing on the heap, so nothing leaks when fmpy unloads the library). Registering and
//! unregistering (instantiate, free, FMU states) take a mutex and bump a sequence number around
//! their writes; deletion shifts the probe chain back instead of leaving tombstones, so chains
//! stay short. A lookup that finds its key is right whatever a writer does meanwhile (a key is
//! only ever moved by copying it forward first); one that misses while the sequence moved is
//! repeated under the mutex.

use std::sync::atomic::{fence, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// What a registered address is: its code is or-ed into the key (handles are 8-aligned).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Component = 2,
    FmuState = 4,
}

/// The model tag of a GUID: FNV-1a, 64 bits; the handle's first field holds it.
pub const fn tag(guid: &str) -> u64 {
    let bytes = guid.as_bytes();
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut i = 0;
    while i < bytes.len() {
        hash = (hash ^ bytes[i] as u64).wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    hash
}

const SLOTS: usize = 1 << 16;
const EMPTY: usize = 0;

static TABLE: [AtomicUsize; SLOTS] = [const { AtomicUsize::new(EMPTY) }; SLOTS];
/// Odd while a writer changes the table.
static SEQUENCE: AtomicU64 = AtomicU64::new(0);
static WRITER: Mutex<()> = Mutex::new(());

/// The key of an address, or None for one that cannot be a handle (NULL, not 8-aligned).
fn key(address: usize, kind: Kind) -> Option<usize> {
    (address != 0 && address.is_multiple_of(8)).then_some(address | kind as usize)
}

fn home(key: usize) -> usize {
    ((key as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 48) as usize
}

fn next(slot: usize) -> usize {
    (slot + 1) % SLOTS
}

/// Whether `key` is in the table, reading it without a lock.
fn probe(key: usize) -> bool {
    let mut slot = home(key);
    for _ in 0..SLOTS {
        match TABLE[slot].load(Ordering::Acquire) {
            k if k == key => return true,
            EMPTY => return false,
            _ => slot = next(slot),
        }
    }
    false
}

/// Whether `address` is a live handle of `kind` (of some model of this library: the caller
/// compares the tag behind it).
pub fn is_live(address: usize, kind: Kind) -> bool {
    let Some(key) = key(address, kind) else { return false };
    let before = SEQUENCE.load(Ordering::Acquire);
    if probe(key) {
        return true;
    }
    fence(Ordering::Acquire);
    if before.is_multiple_of(2) && SEQUENCE.load(Ordering::Relaxed) == before {
        return false;
    }
    let _writer = WRITER.lock().unwrap_or_else(PoisonError::into_inner);
    probe(key)
}

/// Runs `change` as the only writer, with the sequence odd meanwhile.
fn write<T>(change: impl FnOnce() -> T) -> T {
    let _writer = WRITER.lock().unwrap_or_else(PoisonError::into_inner);
    SEQUENCE.fetch_add(1, Ordering::AcqRel);
    fence(Ordering::Release);
    let result = change();
    SEQUENCE.fetch_add(1, Ordering::Release);
    result
}

/// Registers a new handle; false when it cannot be (the table is full: 65,536 live handles).
pub fn register(address: usize, kind: Kind) -> bool {
    let Some(key) = key(address, kind) else { return false };
    write(|| {
        let mut slot = home(key);
        for _ in 0..SLOTS - 1 {
            match TABLE[slot].load(Ordering::Relaxed) {
                k if k == key => return true,
                EMPTY => {
                    TABLE[slot].store(key, Ordering::Release);
                    return true;
                }
                _ => slot = next(slot),
            }
        }
        false
    })
}

/// Unregisters a live handle; false (and nothing changes) when it is none of this kind.
pub fn unregister(address: usize, kind: Kind) -> bool {
    let Some(key) = key(address, kind) else { return false };
    write(|| {
        let mut hole = home(key);
        loop {
            match TABLE[hole].load(Ordering::Relaxed) {
                k if k == key => break,
                EMPTY => return false,
                _ => hole = next(hole),
            }
        }
        // Shift the rest of the chain back over the hole (Knuth's algorithm R): each key is
        // copied into the hole before its old slot is reused, so a reader always finds it.
        let mut slot = hole;
        loop {
            slot = next(slot);
            let k = TABLE[slot].load(Ordering::Relaxed);
            if k == EMPTY {
                TABLE[hole].store(EMPTY, Ordering::Release);
                return true;
            }
            // k may fill the hole if its home is not cyclically within (hole, slot].
            let (from_hole, from_home) = ((slot + SLOTS - hole) % SLOTS, (slot + SLOTS - home(k)) % SLOTS);
            if from_home >= from_hole {
                TABLE[hole].store(k, Ordering::Release);
                hole = slot;
            }
        }
    })
}

/// What a handle points to: its tag in the first eight bytes, then the value. A
/// standard's layer gives each kind of value its own tag (see [`tag`]), so a handle of one
/// standard or model is never read as another's.
#[repr(C)]
pub struct Tagged<T> {
    tag: u64,
    pub value: T,
}

/// Boxes `value` under `tag` and registers it as a live handle; None when the registry is full.
pub fn hand_out<T>(tag: u64, value: T, kind: Kind) -> Option<*mut Tagged<T>> {
    let handle = Box::into_raw(Box::new(Tagged { tag, value }));
    if register(handle as usize, kind) {
        Some(handle)
    } else {
        // SAFETY: made just above, never handed out.
        drop(unsafe { Box::from_raw(handle) });
        None
    }
}

/// The value behind `handle` if it is a live handle of `kind` carrying `tag`; nothing behind an
/// unregistered address is read, and nothing behind a registered one but its tag until the tag
/// matches.
///
/// # Safety
/// Every handle registered for `kind` with `tag` must be a `Tagged<T>` made by [`hand_out`].
pub unsafe fn look_up<'a, T>(handle: *mut std::ffi::c_void, tag: u64, kind: Kind) -> Option<&'a mut T> {
    if !is_live(handle as usize, kind) {
        return None;
    }
    // Every live handle is a `Tagged<_>` of some type, its tag at offset 0 (`repr(C)`): read as
    // a u64 through the raw pointer, as no reference to a `Tagged<T>` may exist before the tag
    // says that it is one.
    if handle.cast::<u64>().read() != tag {
        return None;
    }
    Some(&mut (*handle.cast::<Tagged<T>>()).value)
}

/// Stores `value` in the handle at `*out`: in the live one already there (FMI's reuse of an FMU
/// state), else in a new one. `what` is the standard's name of the handle, for the messages.
///
/// # Safety
/// As for [`look_up`]; `out` is NULL or valid for reads and writes.
pub unsafe fn store<T>(
    out: *mut *mut std::ffi::c_void,
    tag: u64,
    kind: Kind,
    value: T,
    what: &str,
) -> Result<(), String> {
    let out = out.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    if out.is_null() {
        let handle =
            hand_out(tag, value, kind).ok_or("too many live instances and FMU states in this process (65,536)")?;
        *out = handle.cast();
    } else {
        *look_up::<T>(*out, tag, kind).ok_or_else(|| format!("{what} is not a live state of this FMU"))? = value;
    }
    Ok(())
}

/// Unregisters a live handle (as [`look_up`] finds it) and drops its value; false when it is
/// none.
///
/// # Safety
/// As for [`look_up`].
pub unsafe fn take_back<T>(handle: *mut std::ffi::c_void, tag: u64, kind: Kind) -> bool {
    if look_up::<T>(handle, tag, kind).is_none() || !unregister(handle as usize, kind) {
        return false;
    }
    drop(Box::from_raw(handle.cast::<Tagged<T>>()));
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_registered_kind_is_live_until_unregistered() {
        let address = 0x7000_0000_0010;
        assert!(register(address, Kind::Component));
        assert!(is_live(address, Kind::Component));
        assert!(!is_live(address, Kind::FmuState), "a component is no FMU state");
        assert!(!is_live(address + 8, Kind::Component));
        assert!(!is_live(address + 2, Kind::Component), "an unaligned pointer is no handle");
        assert!(!unregister(address, Kind::FmuState));
        assert!(unregister(address, Kind::Component));
        assert!(!is_live(address, Kind::Component), "a freed component is stale");
        assert!(!unregister(address, Kind::Component), "a double free is refused");
        assert!(!register(0, Kind::Component) && !is_live(0, Kind::Component));
    }

    /// Keys that share a home slot form one chain: deleting any of them keeps the others
    /// findable, and the chain leaves the table empty again.
    #[test]
    fn deleting_from_a_colliding_chain_keeps_every_other_key() {
        let base = 0x5000_0000_0000;
        // Addresses whose keys collide in their home slot, found by search.
        let target = home(base | Kind::FmuState as usize);
        let colliding: Vec<usize> =
            (0..).map(|i| base + 8 * i).filter(|&a| home(a | Kind::FmuState as usize) == target).take(6).collect();
        for &a in &colliding {
            assert!(register(a, Kind::FmuState));
        }
        let mut remaining = colliding.clone();
        for i in [3, 0, 5, 1, 4, 2] {
            let gone = colliding[i];
            assert!(unregister(gone, Kind::FmuState));
            remaining.retain(|&a| a != gone);
            assert!(!is_live(gone, Kind::FmuState), "key {i} still live after its removal");
            for &a in &remaining {
                assert!(is_live(a, Kind::FmuState), "removing key {i} lost another");
            }
        }
        assert!(colliding.iter().all(|&a| !is_live(a, Kind::FmuState)));
    }

    #[test]
    fn the_tags_of_two_guids_differ() {
        assert_ne!(tag("{model-a}"), tag("{model-b}"));
    }
}
