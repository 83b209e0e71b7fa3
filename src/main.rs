//! Thin binary: parse the command line, call the library, print the error chain, exit code.

use clap::Parser;
use suspviz::app::{self, UsageError};
use suspviz::cli::{Cli, Command};

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(a) => app::run(a),
        Command::Report(a) => suspviz::report::report(&a.dir, a.format).map(|s| print!("{s}")),
        Command::Replay(a) => app::replay(a),
        Command::Check(a) => app::check(a),
        Command::Schema => app::schema(),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(if e.downcast_ref::<UsageError>().is_some() { 2 } else { 1 })
        }
    }
}
