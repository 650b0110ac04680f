//! Specialised fixed-step kernels for the 2x2 linear Hill system (the hot loop of charts).
