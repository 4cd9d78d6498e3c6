//! What both binaries do as processes, in one place: stop gracefully on SIGINT/SIGTERM
//! ([`shutdown_signal`]), log to stderr ([`init_logging`]), read the shared token from a file
//! ([`read_token_file`]), name themselves after their host ([`default_process_name`]) and say what CPU limit they run under ([`cpu_quota`]). The only async
//! code under `common/`: a signal is an event of the
//! process, not of the domain.

mod cpus;
mod host;
mod signal;
mod token;

pub use cpus::{cpu_quota, CpuQuota};
pub use host::{default_process_name, host_name};
pub use signal::shutdown_signal;
pub use token::{read_token_file, TokenFileError};

/// Installs the process's tracing subscriber: events to stderr, filtered by `RUST_LOG` (default
/// `info`), without ANSI colours when stderr is not a terminal. Calling it twice is harmless
/// (the second call keeps the first subscriber).
pub fn init_logging() {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .with_target(false)
        .try_init();
}
