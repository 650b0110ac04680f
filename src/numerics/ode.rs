//! ODE integrators: adaptive Dormand-Prince 5(4) with dense output, and fixed-step RK4.
