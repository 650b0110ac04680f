//! The `sleigh-roll` binary: see `sleigh_roll::app::cli`.

fn main() -> std::process::ExitCode {
    let code = sleigh_roll::app::cli::run(std::env::args_os());
    #[cfg(feature = "counters")]
    if std::env::var_os("SR_COUNT").is_some() {
        eprint!("{}", sleigh_roll::numerics::count::report());
    }
    code
}
