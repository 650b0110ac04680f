//! Generic numerical building blocks: ODE integrators and bracketed root finding.
//! Nothing here knows about sleighs or Hill equations.

pub mod ode;
pub mod roots;
