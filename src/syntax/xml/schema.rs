//! The elements of the XML languages: the attributes each takes and the elements each holds, as
//! the readers check them (`check_attrs`, `unknown_element`). The language server completes from
//! the same lists, so that what it offers is what the readers accept.

/// A seed-dialect root `<behavior>` (slot, Fourier and ODW alike).
pub const ROOT: [&str; 4] = ["name", "type", "robot", "mirror"];
/// A root in FCP's slot dialect (its `description` is the behavior's name).
pub const FCP_ROOT: [&str; 4] = ["description", "auto_head", "robot", "mirror"];
pub const PARAM: [&str; 4] = ["name", "value", "min", "max"];
pub const SLOT: [&str; 2] = ["name", "delta"];
pub const FCP_SLOT: [&str; 1] = ["delta"];
pub const MOVE: [&str; 7] = ["id", "angle", "phasei", "phasef", "kp", "ki", "kd"];
pub const FCP_MOVE: [&str; 2] = ["id", "angle"];
pub const FOURIER: [&str; 5] = ["joint", "id", "kp", "ki", "kd"];
pub const SINE: [&str; 4] = ["amplitude", "period", "phase", "offset"];
pub const WALK: [&str; 14] = ["psi", "ar", "ap", "ay", "vshort", "oshort", "vload", "vswing", "oswing", "phase", "lead", "kp", "ki", "kd"];

/// What a slot behavior's root holds.
pub const SLOT_BEHAVIOR_HOLDS: [&str; 2] = ["slot", "param"];
/// What a Fourier behavior's root holds.
pub const FOURIER_BEHAVIOR_HOLDS: [&str; 3] = ["fourier", "delta", "param"];
/// What an ODW behavior's root holds.
pub const ODW_BEHAVIOR_HOLDS: [&str; 2] = ["walk", "param"];
pub const SLOT_HOLDS: [&str; 1] = ["move"];
pub const FOURIER_HOLDS: [&str; 2] = ["sine", "delta"];
