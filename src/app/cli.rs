//! The headless command-line interface (clap).
