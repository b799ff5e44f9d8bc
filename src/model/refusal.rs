//! Why the simulation refuses a state or a step: the state is outside the model's domain (no
//! law of the model holds there, though the states near the last good one are inside, so a
//! shorter step may do), a step the integrator could not finish within its limits (a shorter
//! one may), or anything else.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum Refusal {
    /// `states` are the simulation's indices whose values put the state there (a chamber's
    /// pressure, the positions that make a corner's compression), `reason` says which law fails.
    OutsideDomain { states: Vec<usize>, reason: String },
    /// A step the adaptive integrator gave up on (too many steps, or its step fell to rounding);
    /// the state is as before it, and a shorter communication step may be completed.
    Unfinished(String),
    /// A state that does not fit the model, a step the integrator cannot take.
    Other(String),
}

impl Refusal {
    /// Outside the domain because of the positions that make up a corner's compression, whose
    /// geometry row is `g`.
    pub fn compression(g: &[f64], reason: String) -> Refusal {
        Refusal::OutsideDomain { states: (0..g.len()).filter(|&i| g[i] != 0.0).collect(), reason }
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::OutsideDomain { reason, .. } | Refusal::Unfinished(reason) | Refusal::Other(reason) => {
                f.write_str(reason)
            }
        }
    }
}

impl std::error::Error for Refusal {}

impl From<String> for Refusal {
    fn from(reason: String) -> Self {
        Refusal::Other(reason)
    }
}

impl From<Refusal> for String {
    fn from(refusal: Refusal) -> Self {
        refusal.to_string()
    }
}
