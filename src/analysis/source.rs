//! Where a point (delta, epsilon) of a chart gets its Hill equation from: directly
//! (nondimensional "hill" mode) or through the physical sleigh and the inverse map
//! ("sleigh" mode).
