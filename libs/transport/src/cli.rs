//! What every process main shares: its command line and logging set-up.

use clap::Parser;
use std::path::PathBuf;

/// Command line of every Fairway process (the supervisor passes these).
#[derive(Debug, Clone, Parser)]
pub struct ProcessArgs {
    /// The resolved scenario of the run.
    #[arg(long)]
    pub scenario: PathBuf,
    /// iceoryx2 file prefix isolating this run's services.
    #[arg(long)]
    pub prefix: String,
    /// Output folder of the run (the recorder writes there).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Lockstep roles the plant waits for, comma separated (plant only).
    #[arg(long, value_delimiter = ',')]
    pub participants: Vec<String>,
    /// Publish on the command service the plant applies (controllers in charge only).
    #[arg(long)]
    pub in_charge: bool,
}

/// Starts `tracing` to stderr, filtered by `RUST_LOG` (default `info`), without colours when
/// stderr is a file (the supervisor sends each process's stderr to `logs/<name>.log`).
pub fn init_logging() {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}

/// Exit code for bad input (the contract of `scripts/run-all.sh`).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code for a failure of the system.
pub const EXIT_FAILURE: i32 = 1;

/// Logs `msg` as an error and exits with `code`: how a process main reports a fatal error.
pub fn exit_with(code: i32, msg: impl std::fmt::Display) -> ! {
    tracing::error!("{msg}");
    std::process::exit(code);
}
