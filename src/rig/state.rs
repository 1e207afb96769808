//! The rig's state, as every output reports it, and the log of its changes.

/// Where the rig is in its life cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RigState {
    /// The transport is not open.
    Disconnected,
    /// The transport is open; the rig holds its park position until engaged.
    Connected,
    /// Soft start: moving smoothly from park to the live pose.
    Starting,
    /// Following the live pose.
    Engaged,
    /// Moving smoothly to the park position (exit, signal, source timeout, a request).
    Parking,
    /// At the park position after a park; may be engaged again.
    Parked,
    /// An internal error: parks, and stays latched until reset at park.
    Fault,
    /// The emergency stop: parks, and stays latched until reset at park.
    EStop,
}

impl RigState {
    /// Lower-case name for messages (`e-stop`, `parking`).
    pub fn name(self) -> &'static str {
        match self {
            RigState::Disconnected => "disconnected",
            RigState::Connected => "connected",
            RigState::Starting => "starting",
            RigState::Engaged => "engaged",
            RigState::Parking => "parking",
            RigState::Parked => "parked",
            RigState::Fault => "fault",
            RigState::EStop => "e-stop",
        }
    }

    /// True in the states where the rig follows (part of) the live pose.
    pub fn is_moving_live(self) -> bool {
        matches!(self, RigState::Starting | RigState::Engaged)
    }
}

impl std::fmt::Display for RigState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One state change, at the output's own time.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StateChange {
    /// Output time of the change (s since the output was created).
    pub t_s: f64,
    /// The state before.
    pub from: RigState,
    /// The state after.
    pub to: RigState,
    /// Why.
    pub why: String,
}

impl std::fmt::Display for StateChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t = {:.3} s: {} → {} ({})",
            self.t_s, self.from, self.to, self.why
        )
    }
}
