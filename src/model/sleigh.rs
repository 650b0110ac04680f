//! The full nonlinear reduced equations of the sleigh, `eq:full`, plus the path (x, y, theta).
