//! Loading, validating, overriding (`--set`) and atomically saving scenarios.
