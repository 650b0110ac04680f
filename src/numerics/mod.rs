//! Generic numerical building blocks: ODE integrators (adaptive Dormand-Prince 5(4), fixed-step
//! RK4 and order 8) and bracketed root finding.
//! Nothing here knows about sleighs or Hill equations.

pub mod ode;
pub mod rk8;
pub mod roots;
