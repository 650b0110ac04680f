//! Transition curves: where a Floquet multiplier crosses +1 or -1.
