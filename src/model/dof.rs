//! The 14 degrees of freedom in the paper's order (metres and radians, from static equilibrium).

pub const N: usize = 14;

pub const WHEEL_FL: usize = 0;
pub const WHEEL_FR: usize = 1;
pub const WHEEL_RL: usize = 2;
pub const WHEEL_RR: usize = 3;
pub const SEAT: usize = 4;
pub const BODY_Z: usize = 5;
pub const BODY_PITCH: usize = 6;
pub const BODY_ROLL: usize = 7;
pub const CARGO1_Z: usize = 8;
pub const CARGO1_PITCH: usize = 9;
pub const CARGO1_ROLL: usize = 10;
pub const CARGO2_Z: usize = 11;
pub const CARGO2_PITCH: usize = 12;
pub const CARGO2_ROLL: usize = 13;

/// The wheels, in the order of the road inputs q1–q4.
pub const WHEELS: [usize; 4] = [WHEEL_FL, WHEEL_FR, WHEEL_RL, WHEEL_RR];
/// The vertical coordinates (the ones a uniform road offset shifts one to one).
pub const VERTICAL: [usize; 8] = [WHEEL_FL, WHEEL_FR, WHEEL_RL, WHEEL_RR, SEAT, BODY_Z, CARGO1_Z, CARGO2_Z];
