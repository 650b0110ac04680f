//! The inverse map (delta, epsilon [, xi_bar]) -> (A, Omega [, C_psi]).
