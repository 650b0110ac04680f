//! Test binary `serve`: `sleigh-roll serve` over loopback with the system OpenSSH client (SSH
//! sessions, limits, SFTP exports). Kept apart: these tests hold many sockets and compare
//! latencies, so they share the machine only with each other. Each module is one file of
//! tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod serve_sftp;
mod serve_ssh;
