//! What a host's integrator needs of a model (Model Exchange, FMI 2 and FMI 3 alike): the
//! continuous states, their derivatives and their nominal values, as plain vectors in the
//! order of the modelDescription's `<Derivatives>`. Nothing here is specific to one version of
//! the standard: each version's layer checks sizes, finiteness and the state machine, then
//! calls these.

use super::{ModelResult, Outcome};

/// One continuous state: its variable, the variable of its derivative and its nominal value,
/// all from the modelDescription (codegen generates the table in `<Derivatives>` order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousState {
    pub state: u32,
    pub derivative: u32,
    /// The state's order of magnitude: a solver's absolute tolerance is its relative tolerance
    /// times this (1 when the XML declares none).
    pub nominal: f64,
}

/// A model whose states a host may integrate (before the run, the getters answer at the point
/// the run would start from; the state machine lets a host set states during the run only). Slices handed in and out have exactly `Self::STATES.len()` entries (the layer
/// checks this), values handed in are finite (the layer checks this too).
pub trait ContinuousStates {
    /// The states in `<Derivatives>` order; fixed by the modelDescription for every
    /// configuration, so their number never changes.
    const STATES: &'static [ContinuousState];

    /// The number of event indicators, the modelDescription's `numberOfEventIndicators`
    /// (codegen's `EVENT_INDICATORS`); fixed for every configuration like the states.
    const EVENT_INDICATORS: usize;

    /// The current states.
    fn continuous_states(&mut self, x: &mut [f64]) -> ModelResult<()>;

    /// Replaces the states (the host's integrator moved them); refused values change nothing,
    /// and a [`Failure::Discard`](crate::Failure::Discard) says they are outside the model's
    /// domain (the host's solver may try other ones).
    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome<()>;

    /// dx/dt at the current states, inputs and time.
    fn derivatives(&mut self, dx: &mut [f64]) -> ModelResult<()>;

    /// The event indicators at the current states, inputs and time (`Self::EVENT_INDICATORS`
    /// entries): a sign change between two points is an event the host locates.
    fn event_indicators(&mut self, z: &mut [f64]) -> ModelResult<()>;

    /// The nominal values of the states; the declared ones unless a model knows better.
    fn nominals(&mut self, nominals: &mut [f64]) -> ModelResult<()> {
        for (out, s) in nominals.iter_mut().zip(Self::STATES) {
            *out = s.nominal;
        }
        Ok(())
    }
}
