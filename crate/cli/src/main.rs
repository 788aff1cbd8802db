//! `sttw`: the command line of the single-track two-wheeled robot project.

use clap::Parser;
use sttw_cli::app::{run, Cli};

/// Dies quietly on a closed pipe (`sttw ... | head`) like any Unix tool,
/// instead of panicking in `println!`.
#[allow(unsafe_code)] // the one libc call of the workspace
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default at start-up,
    // before any thread exists, has no memory-safety preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() {
    restore_sigpipe();
    let cli = Cli::parse();
    if let Err(e) = run(&cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
