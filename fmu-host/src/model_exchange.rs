//! Model Exchange's own calls on an instance made with `FmuType::ModelExchange`: the modes,
//! time, the continuous states and their derivatives and nominals. The host integrates.

use std::ffi::c_int;

use super::raw::{EventInfo, ModelExchangeApi};
use super::{Instance, Status};

impl Instance<'_> {
    /// The library's Model Exchange functions; a test of ME on a CS-only binary is a bug.
    fn me(&self) -> &ModelExchangeApi {
        self.library.model_exchange().expect("the binary exports Model Exchange's functions")
    }

    pub fn enter_event_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.me().enter_event_mode)(self.raw.c) })
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.me().enter_continuous_time_mode)(self.raw.c) })
    }

    /// fmi2NewDiscreteStates, with the event information it fills in.
    pub fn new_discrete_states(&mut self) -> (Status, EventInfo) {
        let mut info = EventInfo::default();
        // SAFETY: a live component and a writable fmi2EventInfo.
        let status = Status::from_raw(unsafe { (self.me().new_discrete_states)(self.raw.c, &mut info) });
        (status, info)
    }

    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> (Status, bool, bool) {
        let (mut event, mut terminate): (c_int, c_int) = (-1, -1);
        // SAFETY: a live component and two writable Booleans.
        let status = Status::from_raw(unsafe {
            (self.me().completed_integrator_step)(self.raw.c, 1, &mut event, &mut terminate)
        });
        (status, event != 0, terminate != 0)
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.me().set_time)(self.raw.c, t) })
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        // SAFETY: `x` holds x.len() values.
        Status::from_raw(unsafe { (self.me().set_continuous_states)(self.raw.c, x.as_ptr(), x.len()) })
    }

    pub fn get_continuous_states(&self, x: &mut [f64]) -> Status {
        // SAFETY: `x` has room for x.len() values.
        Status::from_raw(unsafe { (self.me().get_continuous_states)(self.raw.c, x.as_mut_ptr(), x.len()) })
    }

    pub fn get_derivatives(&self, dx: &mut [f64]) -> Status {
        // SAFETY: `dx` has room for dx.len() values.
        Status::from_raw(unsafe { (self.me().get_derivatives)(self.raw.c, dx.as_mut_ptr(), dx.len()) })
    }

    pub fn get_nominals(&self, nominals: &mut [f64]) -> Status {
        // SAFETY: `nominals` has room for nominals.len() values.
        Status::from_raw(unsafe {
            (self.me().get_nominals_of_continuous_states)(self.raw.c, nominals.as_mut_ptr(), nominals.len())
        })
    }

    pub fn get_event_indicators(&self, z: &mut [f64]) -> Status {
        // SAFETY: `z` has room for z.len() values.
        Status::from_raw(unsafe { (self.me().get_event_indicators)(self.raw.c, z.as_mut_ptr(), z.len()) })
    }
}
