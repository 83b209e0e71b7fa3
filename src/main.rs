//! Thin binary: parse the CLI, call the library, print the error chain, exit code.

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use suspviz::{UsageError, app, chain_text};

fn main() -> std::process::ExitCode {
    // Piped into `head` and the like, stop quietly when the reader goes away, as Unix tools
    // do, instead of panicking on the failed write.
    #[cfg(unix)]
    // SAFETY: restoring the default action of one signal before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    if let Err(e) = app::isa_from_env() {
        eprintln!("error: {e:#}");
        return std::process::ExitCode::from(2);
    }
    let result = match &cli.command {
        Command::Run(a) => app::run(&a.into()),
        Command::Merge(a) => app::merge(&a.into()),
        Command::Report(a) => app::report(&a.dir, a.format.into(), a.output.as_deref()),
        Command::Replay(a) => app::replay(&a.into()),
        Command::Check(a) => app::check(&a.into()),
        Command::Road(a) => app::road(&a.into()),
        Command::Rainflow(a) => app::rainflow(&a.into()),
        Command::Schema => app::schema(),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain_text(&e));
            std::process::ExitCode::from(if e.downcast_ref::<UsageError>().is_some() {
                2
            } else {
                1
            })
        }
    }
}
