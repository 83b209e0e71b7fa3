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
    // Past a file-size limit (`ulimit -f`), a write fails with EFBIG, which the outputs report
    // (exit 1, the file named, nothing half-written kept), instead of the signal killing the
    // process with its temporary folder left behind.
    #[cfg(unix)]
    // SAFETY: as above.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    // `println!` panics when standard output cannot be written (a full disk, a closed
    // descriptor): say so and exit 1, the code of a failure of the machine, not with a panic.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(err) = msg.strip_prefix("failed printing to stdout: ") {
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "error: cannot write to standard output: {err}"
            );
            std::process::exit(1);
        }
        // Nothing can be said where standard error cannot be written.
        if msg.starts_with("failed printing to stderr: ") {
            std::process::exit(1);
        }
        default_hook(info);
    }));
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
