//! FMI 3.0 makes the event indicators variables: for models that know their
//! [continuous states](fmi_core::ContinuousStates), the indicators fmi3GetFloat64 reads are
//! the model's, computed with the core's checks (the rest of Model Exchange is the core's,
//! `fmi_core::model_exchange`).

use fmi_core::{ContinuousStates, Model};

use super::instance::Indicators;

impl<M> Indicators<M>
where
    M: Model + ContinuousStates,
{
    /// The model's event indicators, as many as its modelDescription declares.
    pub const DECLARED: Self =
        Indicators { count: M::EVENT_INDICATORS, compute: |life, z| life.event_indicators(z, "eventIndicators") };
}
