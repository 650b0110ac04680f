//! Test binary `serve`: `sleigh-roll serve` over loopback with the system OpenSSH client (SSH
//! sessions, limits, SFTP exports). Kept apart: these tests hold many sockets and compare
//! latencies, so they share the machine only with each other. Each module is one file of
//! tests/ (see tests/layout.rs).

mod serve_sftp;
mod serve_ssh;
