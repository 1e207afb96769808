//! Rig outputs: the six actuator lengths on the wire, in the format the rig's controller
//! understands, always through one safety layer.
//!
//! ```text
//! legs (m) ──▶ safety (soft start, park, intensity, speed/accel limits, clamp)
//!          ──▶ encoder (SimTools/FlyPT template, or MOOG 6DOF2000E DOF mode)
//!          ──▶ transport (udp:HOST:PORT, serial:DEVICE[:BAUD])
//! ```
//!
//! - [`profile`]: `rigs/*.toml` output profiles, loaded and checked.
//! - [`template`], [`scale`]: template strings and the leg ↔ value scale.
//! - [`safety`], [`state`]: the pure safety layer and the rig's states.
//! - [`moog`], [`moog_fake`]: the MOOG protocol and state machine, and a fake base.
//! - [`transport`], [`output`]: the edge (sockets, serial ports).
//! - [`decode`]: frames back to leg lengths (tests, `rig-test --dry-run`).
//! - [`sweep`]: the `rig-test` motion.

pub mod decode;
pub mod moog;
pub mod moog_fake;
pub mod output;
pub mod profile;
pub mod safety;
pub mod scale;
pub mod state;
pub mod sweep;
pub mod template;
pub mod transport;

pub use decode::{Decoded, FrameDecoder};
pub use output::RigOutput;
pub use profile::Profile;
pub use safety::{SafetyConfig, SafetyLayer, SafetySettings};
pub use state::{RigState, StateChange};
