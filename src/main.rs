//! The `sleigh-roll` binary: see `sleigh_roll::app::cli`.

fn main() -> std::process::ExitCode {
    sleigh_roll::app::cli::run(std::env::args_os())
}
