//! Thin binary: parse the command line, call the library, print the error chain, exit code.

use clap::Parser;
use suspviz::app::{self, UsageError};
use suspviz::cli::{Cli, Command};

/// Writes `text` to a temporary file beside `path`, then renames it over `path`: a reader
/// never sees half a report, and a failed write leaves nothing behind.
fn write_whole(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    let name = path.file_name().with_context(|| format!("cannot write the report to {}: not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write the report to {}", path.display()))
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(a) => app::run(a),
        Command::Report(a) => suspviz::report::report(&a.dir, a.format).and_then(|s| match &a.output {
            Some(path) => write_whole(path, &s),
            None => {
                print!("{s}");
                Ok(())
            }
        }),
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
