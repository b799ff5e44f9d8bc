//! FMU state: fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and serialization.

use super::raw::FmuStatePointer;
use super::{FmuState, Instance, Status};

impl Instance<'_> {
    /// fmi2GetFMUstate into a new state; `Err` carries the status when the FMU refused.
    pub fn get_fmu_state(&mut self) -> std::result::Result<FmuState, Status> {
        let mut state: FmuStatePointer = std::ptr::null_mut();
        // SAFETY: a live component; `state` is NULL, so the FMU allocates a new one.
        let status = Status::from_raw(unsafe { (self.library.api.get_fmu_state)(self.raw.c, &mut state) });
        match status {
            Status::Ok | Status::Warning if !state.is_null() => Ok(FmuState(state)),
            _ => Err(status),
        }
    }

    /// fmi2GetFMUstate into an existing state (the FMU overwrites it in place).
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Status {
        // SAFETY: a live component and a state it made.
        Status::from_raw(unsafe { (self.library.api.get_fmu_state)(self.raw.c, &mut state.0) })
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Status {
        // SAFETY: a live component and a state it made.
        Status::from_raw(unsafe { (self.library.api.set_fmu_state)(self.raw.c, state.0) })
    }

    /// fmi2FreeFMUstate; the state is gone afterwards whatever the status.
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Status {
        // SAFETY: a live component and a state it made, freed exactly once (it is moved in).
        Status::from_raw(unsafe { (self.library.api.free_fmu_state)(self.raw.c, &mut state.0) })
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_fmu_state_size(&mut self, state: &FmuState) -> std::result::Result<usize, Status> {
        let mut size = 0;
        // SAFETY: a live component, a state it made and a valid out-pointer.
        let status =
            Status::from_raw(unsafe { (self.library.api.serialized_fmu_state_size)(self.raw.c, state.0, &mut size) });
        if status == Status::Ok {
            Ok(size)
        } else {
            Err(status)
        }
    }

    /// fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate into a buffer of that size.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> std::result::Result<Vec<u8>, Status> {
        let mut bytes = vec![0u8; self.serialized_fmu_state_size(state)?];
        // SAFETY: a live component, a state it made and a buffer of the size given.
        let status = Status::from_raw(unsafe {
            (self.library.api.serialize_fmu_state)(self.raw.c, state.0, bytes.as_mut_ptr().cast(), bytes.len())
        });
        if status == Status::Ok {
            Ok(bytes)
        } else {
            Err(status)
        }
    }

    /// fmi2SerializeFMUstate into `buffer` as it is: its length is passed as the size, right
    /// or wrong, so tests can check that the FMU refuses a size other than its own.
    pub fn serialize_fmu_state_into(&mut self, state: &FmuState, buffer: &mut [u8]) -> Status {
        // SAFETY: a live component, a state it made and a buffer of the length passed.
        Status::from_raw(unsafe {
            (self.library.api.serialize_fmu_state)(self.raw.c, state.0, buffer.as_mut_ptr().cast(), buffer.len())
        })
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> std::result::Result<FmuState, Status> {
        let mut state: FmuStatePointer = std::ptr::null_mut();
        // SAFETY: a live component, a buffer of the length given and a NULL state to fill.
        let status = Status::from_raw(unsafe {
            (self.library.api.deserialize_fmu_state)(self.raw.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
        });
        match status {
            Status::Ok | Status::Warning if !state.is_null() => Ok(FmuState(state)),
            _ => Err(status),
        }
    }
}
