//! The `illum` binary: parses the command line and dispatches. See `illum --help`.

use clap::Parser;
use illum::app::cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = illum::app::cli::parse();
    let result = match &cli.command {
        Some(command) => run(command),
        None => default_demo(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("illum: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: &Command) -> anyhow::Result<()> {
    match command {
        Command::Capture(args) => illum::app::capture::run(args),
        Command::View(args) => illum::app::viewer::run(args),
        Command::Devices(args) => illum::app::devices::run(args),
        Command::Bench(args) => illum::bench::run(&args.config()),
    }
}

/// No arguments: the viewer on the demo scene where a display exists, else a headless capture;
/// either with the defaults the command line documents (parsed, so there is one set of them).
fn default_demo() -> anyhow::Result<()> {
    let display = std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
    let words: &[&str] = if display {
        &["illum", "view"]
    } else {
        eprintln!("no display found: rendering the demo scene headless to illum-demo.png");
        &["illum", "capture", "--out", "illum-demo.png"]
    };
    match Cli::try_parse_from(words)?.command {
        Some(command) => run(&command),
        None => anyhow::bail!("the default command did not parse"),
    }
}
