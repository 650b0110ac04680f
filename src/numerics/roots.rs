//! Bracketed one-dimensional root finding.
