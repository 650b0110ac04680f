//! Generic numerical building blocks: ODE integrators (adaptive Dormand-Prince 5(4), fixed-step
//! RK4 and order 8) and bracketed root finding.
//! Nothing here knows about sleighs or Hill equations.

pub mod count;
pub mod ode;
pub mod rk8;
pub mod roots;

/// The CPU has AVX2 (checked once by the standard library and cached): the kernels compiled
/// for it are chosen at run time.
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
