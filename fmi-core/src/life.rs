//! The life of an instance: its model, the phase the model is in, its time, and the FMU state
//! that saves all of it (and its serialized form).

use super::bytes::{checksum, Reader, Writer};
use super::state_machine::Interface;
use super::{Model, ModelResult};

/// Where an instance is in its life: the state of the standard's state machine follows from
/// it, so the two cannot disagree. The model has been started ([`Model::start`]) exactly when
/// the phase is `Running`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Instantiated, or in initialization mode.
    Configuring { initializing: bool },
    /// Step complete (Model Exchange: event or continuous-time mode), or terminated; FMI 2.0's
    /// stepFailed after a discarded step (the model as it was before it).
    Running { terminated: bool, continuous_time: bool, step_failed: bool },
}

/// Everything of an instance but its logger: what an FMU state saves.
#[derive(Clone)]
pub struct Life<M: Model> {
    /// Fixed at instantiation; a saved state of one interface is refused by the other.
    pub interface: Interface,
    pub phase: Phase,
    pub model: M,
    /// An error happened: only getters, FMU states and reset work until reset.
    pub failed: bool,
    pub time: f64,
    pub stop_time: Option<f64>,
}

/// A saved FMU state.
#[derive(Clone)]
pub struct Snapshot<M: Model>(pub Life<M>);

/// The layout version of a serialized FMU state (its tag is the standard's,
/// [`Standard::STATE_TAG`](crate::Standard::STATE_TAG)). 2: the phase (and the error flag) decide what of the model follows; 3: the interface
/// and Model Exchange's mode follow the model's bytes (phase 4, FMI 2.0's stepFailed, reads as
/// none of this FMU's phases in a library from before it).
const STATE_FORMAT: u32 = 3;

impl Phase {
    /// Whether the run has started (the model was started, and has not been reset since).
    pub fn is_running(&self) -> bool {
        matches!(self, Phase::Running { .. })
    }

    /// The phase as it is serialized: the standard's order of these states.
    fn code(&self) -> u8 {
        match self {
            Phase::Configuring { initializing, .. } => *initializing as u8,
            Phase::Running { terminated: true, .. } => 3,
            Phase::Running { step_failed: true, .. } => 4,
            Phase::Running { .. } => 2,
        }
    }

    fn decode(code: u8) -> ModelResult<Self> {
        Ok(match code {
            0 | 1 => Phase::Configuring { initializing: code == 1 },
            2..=4 => Phase::Running { terminated: code == 3, continuous_time: false, step_failed: code == 4 },
            _ => return Err(format!("the serialized FMU state holds phase {code}, which is none of this FMU's")),
        })
    }
}

impl<M: Model> Snapshot<M> {
    /// The standard's tag, format version, GUID, payload, then a checksum of all of it.
    pub fn serialize(&self, tag: &[u8; 8]) -> Vec<u8> {
        let life = &self.0;
        let mut payload = Writer::default();
        payload.u8(life.phase.code());
        payload.u8(life.failed as u8);
        payload.f64(life.time);
        payload.u8(life.stop_time.is_some() as u8);
        payload.f64(life.stop_time.unwrap_or(0.0));
        life.model.serialize(&mut payload, life.phase.is_running());
        payload.u8((life.interface == Interface::ModelExchange) as u8);
        let continuous_time = matches!(life.phase, Phase::Running { continuous_time: true, .. });
        payload.u8(continuous_time as u8);
        let mut w = Writer::default();
        w.0.extend_from_slice(tag);
        w.u32(STATE_FORMAT);
        w.bytes(M::GUID.as_bytes());
        w.bytes(&payload.0);
        let sum = checksum(&w.0);
        w.u64(sum);
        w.0
    }

    pub fn deserialize(bytes: &[u8], tag: &[u8; 8]) -> ModelResult<Self> {
        if bytes.len() < tag.len() + 8 || &bytes[..tag.len()] != tag {
            return Err("the bytes are not a serialized FMU state of this FMU (wrong tag)".into());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if checksum(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
            return Err("the serialized FMU state is corrupted or truncated (checksum mismatch)".into());
        }
        let mut r = Reader::new(&body[tag.len()..]);
        let format = r.u32()?;
        if format != STATE_FORMAT {
            return Err(format!("serialized FMU state format {format} is not supported (expected {STATE_FORMAT})"));
        }
        let guid = r.bytes()?;
        if guid != M::GUID.as_bytes() {
            return Err(format!(
                "the serialized FMU state belongs to GUID \"{}\", not {}",
                // Its bytes as they are, escaped: they may not be text at all.
                guid.escape_ascii(),
                M::GUID
            ));
        }
        // The interface and the mode close the payload: the model's bytes are checked first.
        let payload = r.bytes()?;
        r.finish()?;
        let (fields, modes) = payload.split_at(payload.len().saturating_sub(2));
        let mut p = Reader::new(fields);
        let code = p.u8()?;
        let flag = |value: u8, what: &str| match value {
            0 => Ok(false),
            1 => Ok(true),
            flag => Err(format!("the serialized FMU state holds {what} of {flag}")),
        };
        let failed = flag(p.u8()?, "an error flag")?;
        let time = p.f64()?;
        let stop_defined = p.u8()? != 0;
        let stop = p.f64()?;
        let mut phase = Phase::decode(code)?;
        let model = M::deserialize(&mut p, phase.is_running())?;
        p.finish()?;
        let [interface, continuous_time] = modes else {
            return Err("the serialized FMU state is truncated (no interface)".into());
        };
        let interface = match flag(*interface, "an interface flag")? {
            true if M::MODEL_EXCHANGE => Interface::ModelExchange,
            true => return Err("the serialized FMU state is of Model Exchange, which this FMU does not offer".into()),
            false => Interface::CoSimulation,
        };
        let continuous_time = flag(*continuous_time, "a mode flag")?;
        match &mut phase {
            Phase::Running { step_failed: true, .. } if interface == Interface::ModelExchange => {
                return Err("the serialized FMU state is a failed Co-Simulation step of a Model Exchange run".into())
            }
            Phase::Running { continuous_time: ct, terminated: false, .. } if interface == Interface::ModelExchange => {
                *ct = continuous_time
            }
            _ if continuous_time => {
                return Err("the serialized FMU state is in continuous-time mode outside a Model Exchange run".into())
            }
            _ => {}
        }
        if !(time.is_finite() && stop.is_finite()) {
            return Err("the serialized FMU state holds a time that is not finite".into());
        }
        Ok(Snapshot(Life { interface, phase, model, failed, time, stop_time: stop_defined.then_some(stop) }))
    }
}

impl<M: Model> Life<M> {
    /// Instantiated for `interface`, every variable at its start value.
    pub fn start(interface: Interface) -> Self {
        Life {
            interface,
            phase: Phase::Configuring { initializing: false },
            model: M::new(),
            failed: false,
            time: 0.0,
            stop_time: None,
        }
    }
}
