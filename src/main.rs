//! Thin binary: parse the command line, call the library, print the error chain, exit code.

use clap::Parser;
use suspviz::app::{self, Interrupted, UsageError};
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
            let code = if e.downcast_ref::<UsageError>().is_some() {
                2
            } else if let Some(Interrupted(c)) = e.downcast_ref::<Interrupted>() {
                *c as u8
            } else {
                1
            };
            std::process::ExitCode::from(code)
        }
    }
}
