//! The server's log (standard error).

/// One log line on stderr.
pub fn log(line: impl std::fmt::Display) {
    eprintln!("sleigh-roll serve: {line}");
}
