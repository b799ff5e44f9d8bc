//! The registry of live handles: which addresses are components and FMU states that this
//! library handed out and has not freed yet, and which instance made each FMU state.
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
//! writes nothing: an open-addressing table of atomic words (linear probing, 2¹⁷ slots in static
//! memory). Registering and unregistering (instantiate, free, FMU states) take a mutex and bump
//! a sequence number around their writes; deletion shifts the probe chain back instead of
//! leaving tombstones. A lookup that finds its key is right whatever a writer does meanwhile (a
//! key is only ever moved by copying it into an earlier slot of its chain first); one that
//! misses while the sequence moved is repeated under the mutex. At most half the slots are
//! used (65,536 handles): every probe chain ends at an empty slot, so every loop here ends,
//! and stays short, full or not.
//!
//! An FMU state belongs to the instance that made it: only that instance overwrites or frees
//! it, and FreeInstance frees the states left, as both standards say it "frees all the
//! allocated memory and other resources that have been allocated by the functions of the FMU
//! interface" (FMI 2.0 §2.1.5, FMI 3.0 §2.3.1); any instance of the same model and standard
//! may restore or serialize a state while it lives.

use std::collections::BTreeSet;
use std::ffi::c_void;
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

/// The process's registry: nothing on the heap while no FMU state lives, so nothing leaks when
/// fmpy unloads the library.
static TABLE: Table<{ 1 << 17 }> = Table::new();

/// Why no handle can be made now.
pub const FULL: &str = "too many live instances and FMU states in this process (65,536)";

const EMPTY: usize = 0;

/// The key of an address, or None for one that cannot be a handle (NULL, not 8-aligned).
fn key(address: usize, kind: Kind) -> Option<usize> {
    (address != 0 && address.is_multiple_of(8)).then_some(address | kind as usize)
}

/// A table of live keys (generic in its size so that the tests can fill small ones).
struct Table<const SLOTS: usize> {
    slots: [AtomicUsize; SLOTS],
    /// Odd while a writer changes the slots.
    sequence: AtomicU64,
    books: Mutex<Books>,
}

/// What only writers read, under the table's mutex.
struct Books {
    /// Keys in the slots.
    live: usize,
    /// (instance, FMU state) addresses: which instance made each live state.
    states: BTreeSet<(usize, usize)>,
}

impl<const SLOTS: usize> Table<SLOTS> {
    /// Live keys at most: half the slots, so that an empty slot ends every chain.
    const CAPACITY: usize = SLOTS / 2;

    const fn new() -> Self {
        assert!(SLOTS.is_power_of_two() && SLOTS >= 2);
        Table {
            slots: [const { AtomicUsize::new(EMPTY) }; SLOTS],
            sequence: AtomicU64::new(0),
            books: Mutex::new(Books { live: 0, states: BTreeSet::new() }),
        }
    }

    fn home(key: usize) -> usize {
        ((key as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - SLOTS.trailing_zeros())) as usize
    }

    fn next(slot: usize) -> usize {
        (slot + 1) % SLOTS
    }

    /// The slot holding `key`, reading without a lock.
    fn find(&self, key: usize) -> Option<usize> {
        let mut slot = Self::home(key);
        for _ in 0..SLOTS {
            match self.slots[slot].load(Ordering::Acquire) {
                k if k == key => return Some(slot),
                EMPTY => return None,
                _ => slot = Self::next(slot),
            }
        }
        None
    }

    /// Whether `address` is a live handle of `kind`.
    fn is_live(&self, address: usize, kind: Kind) -> bool {
        let Some(key) = key(address, kind) else { return false };
        let before = self.sequence.load(Ordering::Acquire);
        if self.find(key).is_some() {
            return true;
        }
        fence(Ordering::Acquire);
        if before.is_multiple_of(2) && self.sequence.load(Ordering::Relaxed) == before {
            return false;
        }
        let _writer = self.books.lock().unwrap_or_else(PoisonError::into_inner);
        self.find(key).is_some()
    }

    /// Runs `change` as the only writer, with the sequence odd meanwhile.
    fn write<T>(&self, change: impl FnOnce(&mut Books) -> T) -> T {
        let mut books = self.books.lock().unwrap_or_else(PoisonError::into_inner);
        self.sequence.fetch_add(1, Ordering::AcqRel);
        fence(Ordering::Release);
        let result = change(&mut books);
        self.sequence.fetch_add(1, Ordering::Release);
        result
    }

    /// Registers a new handle (an FMU state with the instance that made it); false when the
    /// table is full or the address is live already.
    fn register(&self, address: usize, kind: Kind, owner: Option<usize>) -> bool {
        let Some(key) = key(address, kind) else { return false };
        self.write(|books| {
            if books.live == Self::CAPACITY || self.find(key).is_some() {
                return false;
            }
            let mut slot = Self::home(key);
            // Ends: fewer keys than slots.
            while self.slots[slot].load(Ordering::Relaxed) != EMPTY {
                slot = Self::next(slot);
            }
            self.slots[slot].store(key, Ordering::Release);
            books.live += 1;
            if let Some(owner) = owner {
                books.states.insert((owner, address));
            }
            true
        })
    }

    /// Takes `key` out of the table (the caller writes); false when it is not in it.
    fn remove(&self, books: &mut Books, key: usize) -> bool {
        let Some(mut hole) = self.find(key) else { return false };
        books.live -= 1;
        // Shift the rest of the chain back over the hole (Knuth's algorithm R): each key is
        // copied into the hole before its old slot is reused, so a reader always finds it. Ends
        // at the chain's empty slot, which there always is.
        let mut slot = hole;
        loop {
            slot = Self::next(slot);
            let k = self.slots[slot].load(Ordering::Relaxed);
            if k == EMPTY {
                self.slots[hole].store(EMPTY, Ordering::Release);
                return true;
            }
            // k may fill the hole if its home is not cyclically within (hole, slot].
            let (from_hole, from_home) = ((slot + SLOTS - hole) % SLOTS, (slot + SLOTS - Self::home(k)) % SLOTS);
            if from_home >= from_hole {
                self.slots[hole].store(k, Ordering::Release);
                hole = slot;
            }
        }
    }

    /// Unregisters the FMU state at `address` if `owner` made it; false (and nothing changes)
    /// otherwise.
    fn unregister_state(&self, owner: usize, address: usize) -> bool {
        let Some(key) = key(address, Kind::FmuState) else { return false };
        self.write(|books| {
            if !books.states.remove(&(owner, address)) {
                return false;
            }
            self.remove(books, key);
            books.tidy();
            true
        })
    }

    /// Unregisters a live component and every FMU state it made: their addresses, or None (and
    /// nothing changes) when `address` is no live component.
    fn unregister_instance(&self, address: usize) -> Option<Vec<usize>> {
        let key = key(address, Kind::Component)?;
        self.write(|books| {
            if !self.remove(books, key) {
                return None;
            }
            let states: Vec<usize> = books.states.range((address, 0)..=(address, usize::MAX)).map(|s| s.1).collect();
            for &state in &states {
                books.states.remove(&(address, state));
                self.remove(books, state | Kind::FmuState as usize);
            }
            books.tidy();
            Some(states)
        })
    }

    /// Whether `owner` made the live FMU state at `address`.
    fn owns(&self, owner: usize, address: usize) -> bool {
        self.books.lock().unwrap_or_else(PoisonError::into_inner).states.contains(&(owner, address))
    }
}

impl Books {
    /// Drops the set's last node once it is empty (a `BTreeSet` keeps it), so that an unloaded
    /// library leaves nothing behind.
    fn tidy(&mut self) {
        if self.states.is_empty() {
            self.states = BTreeSet::new();
        }
    }
}

/// What a handle points to: its tag in the first eight bytes, then the value. A standard's
/// layer gives each kind of value its own tag (see [`tag`]), so a handle of one standard or
/// model is never read as another's.
#[repr(C)]
pub struct Tagged<T> {
    tag: u64,
    pub value: T,
}

/// Boxes `value` under `tag` and registers it; None (and it is dropped) when the table is full.
fn register_box<T>(tag: u64, value: T, kind: Kind, owner: Option<usize>) -> Option<*mut Tagged<T>> {
    let handle = Box::into_raw(Box::new(Tagged { tag, value }));
    if TABLE.register(handle as usize, kind, owner) {
        Some(handle)
    } else {
        // SAFETY: made just above, never handed out.
        drop(unsafe { Box::from_raw(handle) });
        None
    }
}

/// Boxes an instance under `tag` and registers it as a live component; None when the registry
/// is full.
pub fn hand_out<T>(tag: u64, value: T) -> Option<*mut Tagged<T>> {
    register_box(tag, value, Kind::Component, None)
}

/// The value behind `handle` if it is a live handle of `kind` carrying `tag`; nothing behind an
/// unregistered address is read, and nothing behind a registered one but its tag until the tag
/// matches.
///
/// # Safety
/// Every handle registered for `kind` with `tag` must be a `Tagged<T>` made here.
pub unsafe fn look_up<'a, T>(handle: *mut c_void, tag: u64, kind: Kind) -> Option<&'a mut T> {
    if !TABLE.is_live(handle as usize, kind) {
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

/// Stores `value` in the FMU state at `*out`: in the live one `owner` made that is there
/// already (FMI's reuse), else in a new one of `owner`'s. `what` is the standard's name of the
/// handle, for the messages.
///
/// # Safety
/// As for [`look_up`]; `out` is NULL or valid for reads and writes.
pub unsafe fn store<T>(
    out: *mut *mut c_void,
    owner: *mut c_void,
    tag: u64,
    value: T,
    what: &str,
) -> Result<(), String> {
    let out = out.as_mut().ok_or_else(|| format!("{what} is NULL"))?;
    if out.is_null() {
        *out = register_box(tag, value, Kind::FmuState, Some(owner as usize)).ok_or(FULL)?.cast();
    } else {
        let state = look_up::<T>(*out, tag, Kind::FmuState).filter(|_| TABLE.owns(owner as usize, *out as usize));
        *state.ok_or_else(|| format!("{what} is not a live state of this instance"))? = value;
    }
    Ok(())
}

/// Frees the live FMU state `handle` (as [`look_up`] finds it) if `owner` made it; false when
/// it is none.
///
/// # Safety
/// As for [`look_up`].
pub unsafe fn free_state<T>(owner: *mut c_void, handle: *mut c_void, tag: u64) -> bool {
    if look_up::<T>(handle, tag, Kind::FmuState).is_none() || !TABLE.unregister_state(owner as usize, handle as usize) {
        return false;
    }
    drop(Box::from_raw(handle.cast::<Tagged<T>>()));
    true
}

/// Frees the live instance `handle` (as [`look_up`] finds it) and every FMU state it made;
/// false when it is none.
///
/// # Safety
/// As for [`look_up`] with `I`, and every state an instance of `tag` makes is a `Tagged<S>`.
pub unsafe fn free_instance<I, S>(handle: *mut c_void, tag: u64) -> bool {
    if look_up::<I>(handle, tag, Kind::Component).is_none() {
        return false;
    }
    let Some(states) = TABLE.unregister_instance(handle as usize) else { return false };
    drop(Box::from_raw(handle.cast::<Tagged<I>>()));
    for state in states {
        drop(Box::from_raw(state as *mut Tagged<S>));
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;

    /// A table of 16 slots: 8 live keys at most.
    type Small = Table<16>;

    /// `n` addresses from `base` whose keys of `kind` all have their home in `slot` of a
    /// [`Small`] table.
    fn colliding(base: usize, kind: Kind, slot: usize, n: usize) -> Vec<usize> {
        (0..).map(|i| base + 8 * i).filter(|&a| Small::home(a | kind as usize) == slot).take(n).collect()
    }

    fn is_empty<const SLOTS: usize>(table: &Table<SLOTS>) -> bool {
        let books = table.books.lock().unwrap();
        books.live == 0 && books.states.is_empty() && table.slots.iter().all(|s| s.load(Ordering::Relaxed) == EMPTY)
    }

    #[test]
    fn only_the_registered_kind_is_live_until_unregistered() {
        let table = Small::new();
        let address = 0x7000_0000_0010;
        assert!(table.register(address, Kind::Component, None));
        assert!(table.is_live(address, Kind::Component));
        assert!(!table.is_live(address, Kind::FmuState), "a component is no FMU state");
        assert!(!table.is_live(address + 8, Kind::Component));
        assert!(!table.is_live(address + 2, Kind::Component), "an unaligned pointer is no handle");
        assert!(!table.register(address, Kind::Component, None), "registered twice");
        assert!(!table.unregister_state(address, address));
        assert_eq!(table.unregister_instance(address), Some(vec![]));
        assert!(!table.is_live(address, Kind::Component), "a freed component is stale");
        assert_eq!(table.unregister_instance(address), None, "a double free is refused");
        assert!(!table.register(0, Kind::Component, None) && !table.is_live(0, Kind::Component));
        assert!(is_empty(&table));
    }

    /// Keys that share a home slot form one chain (here wrapping round the table's end):
    /// deleting any of them keeps the others findable, and the chain leaves the table empty.
    #[test]
    fn deleting_from_a_colliding_chain_keeps_every_other_key() {
        let table = Small::new();
        let chain = colliding(0x5000_0000_0000, Kind::Component, 14, 6);
        for &a in &chain {
            assert!(table.register(a, Kind::Component, None));
        }
        let mut remaining = chain.clone();
        for i in [3, 0, 5, 1, 4, 2] {
            assert!(table.unregister_instance(chain[i]).is_some());
            remaining.retain(|&a| a != chain[i]);
            assert!(!table.is_live(chain[i], Kind::Component), "key {i} still live after its removal");
            assert!(remaining.iter().all(|&a| table.is_live(a, Kind::Component)), "removing key {i} lost another");
        }
        assert!(is_empty(&table));
    }

    /// A full table refuses one more handle; every removal then returns (it used to search
    /// the table round for an empty slot for ever) and makes room for exactly one.
    #[test]
    fn a_full_table_refuses_one_more_and_frees_at_once() {
        let table = Small::new();
        let chain = colliding(0x6000_0000_0000, Kind::FmuState, 3, 9);
        let owner = 0x6100_0000_0000;
        assert!(table.register(owner, Kind::Component, None));
        for &a in &chain[..7] {
            assert!(table.register(a, Kind::FmuState, Some(owner)));
        }
        assert!(!table.register(chain[7], Kind::FmuState, Some(owner)), "a ninth key in eight places");
        assert!(!table.is_live(chain[7], Kind::FmuState) && !table.is_live(chain[8], Kind::FmuState));
        assert!(table.unregister_state(owner, chain[2]));
        assert!(table.register(chain[7], Kind::FmuState, Some(owner)));
        assert!(!table.register(chain[8], Kind::FmuState, Some(owner)));
        let mut freed = table.unregister_instance(owner).unwrap();
        freed.sort();
        let mut made: Vec<usize> = chain[..8].iter().copied().filter(|&a| a != chain[2]).collect();
        made.sort();
        assert_eq!(freed, made, "freeing the instance frees exactly its states");
        assert!(is_empty(&table));
    }

    /// A state is its instance's: another instance can neither free it nor take it along.
    #[test]
    fn a_state_is_freed_by_its_instance_only() {
        let table = Small::new();
        let (a, b, state) = (0x7100_0000_0000, 0x7200_0000_0000, 0x7300_0000_0000);
        assert!(table.register(a, Kind::Component, None) && table.register(b, Kind::Component, None));
        assert!(table.register(state, Kind::FmuState, Some(a)));
        assert!(table.owns(a, state) && !table.owns(b, state));
        assert!(!table.unregister_state(b, state), "freed by another instance");
        assert_eq!(table.unregister_instance(b), Some(vec![]), "taken along by another instance");
        assert!(table.is_live(state, Kind::FmuState));
        assert_eq!(table.unregister_instance(a), Some(vec![state]));
        assert!(!table.is_live(state, Kind::FmuState) && is_empty(&table));
    }

    /// Writers free and re-register the keys of one colliding chain (wrapping round the
    /// table's end), so every removal shifts the keys behind it back, while readers look every
    /// key up. A key live for a reader's whole lookup (its generation even and unchanged
    /// across it) must be found. The bare probe (`find` without the sequence check) misses
    /// such keys while a shift moves them past it: the readers count those misses to show that
    /// the threads raced, and go on until they have seen enough of them.
    #[test]
    fn lookups_find_every_live_key_while_other_threads_shift_its_chain() {
        const WRITERS: usize = 2;
        const READERS: usize = 2;
        const KEYS_EACH: usize = 3;
        /// Bare-probe misses to see before the readers stop: the race was run that often.
        const RACES: u64 = 100;
        /// Lookups per reader at most, should the threads not race.
        const LOOKUPS: u64 = 20_000_000;
        let table = Small::new();
        let chain = colliding(0x4000_0000_0000, Kind::Component, 14, WRITERS * KEYS_EACH + 1);
        let (keys, ghost) = chain.split_at(WRITERS * KEYS_EACH);
        // Even while its key is live: bumped after the key's registration and before its removal.
        let generations: Vec<AtomicU64> = keys.iter().map(|_| AtomicU64::new(1)).collect();
        let (done, bare_misses, misses) = (AtomicBool::new(false), AtomicU64::new(0), AtomicU64::new(0));
        std::thread::scope(|s| {
            for w in 0..WRITERS {
                let (table, keys, generations, done) = (&table, keys, &generations, &done);
                s.spawn(move || {
                    let mine = w * KEYS_EACH..(w + 1) * KEYS_EACH;
                    for i in mine.clone() {
                        assert!(table.register(keys[i], Kind::Component, None));
                        generations[i].fetch_add(1, Ordering::Release);
                    }
                    for i in mine.cycle() {
                        if done.load(Ordering::Relaxed) {
                            break;
                        }
                        generations[i].fetch_add(1, Ordering::Release);
                        assert!(table.unregister_instance(keys[i]).is_some(), "key {i} was not live");
                        assert!(!table.is_live(keys[i], Kind::Component), "key {i} live after its removal");
                        assert!(table.register(keys[i], Kind::Component, None), "key {i} not registered");
                        generations[i].fetch_add(1, Ordering::Release);
                    }
                });
            }
            let readers: Vec<_> = (0..READERS)
                .map(|_| {
                    let (table, keys, generations) = (&table, keys, &generations);
                    let (bare_misses, misses) = (&bare_misses, &misses);
                    s.spawn(move || {
                        for i in (0..keys.len()).cycle().take(LOOKUPS as usize) {
                            if bare_misses.load(Ordering::Relaxed) >= RACES {
                                break;
                            }
                            let before = generations[i].load(Ordering::Acquire);
                            let bare = table.find(keys[i] | Kind::Component as usize).is_some();
                            let found = table.is_live(keys[i], Kind::Component);
                            if before % 2 == 0 && generations[i].load(Ordering::Acquire) == before {
                                bare_misses.fetch_add(u64::from(!bare), Ordering::Relaxed);
                                misses.fetch_add(u64::from(!found), Ordering::Relaxed);
                            }
                            assert!(!table.is_live(ghost[0], Kind::Component), "a key never registered is live");
                        }
                    })
                })
                .collect();
            for reader in readers {
                reader.join().unwrap();
            }
            done.store(true, Ordering::Relaxed);
        });
        let (bare_misses, misses) = (bare_misses.into_inner(), misses.into_inner());
        assert_eq!(misses, 0, "is_live missed a key live throughout the lookup ({bare_misses} bare misses)");
        assert!(bare_misses > 0, "the bare probe never missed a live key: the threads did not race");
        for &key in keys {
            assert!(table.unregister_instance(key).is_some());
        }
        assert!(is_empty(&table));
    }

    #[test]
    fn the_tags_of_two_guids_differ() {
        assert_ne!(tag("{model-a}"), tag("{model-b}"));
    }
}
