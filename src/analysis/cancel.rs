//! Cancellation of long computations (chart sweeps, trajectories) through a flag.

/// The computation was cancelled through its flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("chart sweep cancelled")]
pub struct Cancelled;
