//! The `illum` binary: parses the command line and dispatches. See `illum --help`.

use clap::Parser;
use illum::app::cli::{CaptureArgs, Cli, Command, DeviceArgs, ViewSettingsArgs};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Capture(args)) => illum::app::capture::run(args),
        Some(Command::View(args)) => illum::app::viewer::run(args),
        Some(Command::Devices(args)) => illum::app::devices::run(args),
        Some(Command::Bench(args)) => illum::bench::run(&args.config()),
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

/// No arguments: the viewer on the demo scene where a display exists, else a headless capture.
fn default_demo() -> anyhow::Result<()> {
    let display = std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
    if display {
        let args = illum::app::cli::ViewArgs::default_demo();
        illum::app::viewer::run(&args)
    } else {
        eprintln!("no display found: rendering the demo scene headless to illum-demo.png");
        let args = CaptureArgs {
            out: "illum-demo.png".into(),
            size: illum::app::cli::Size { width: 1280, height: 720 },
            scene: None,
            frames: 3,
            settings: ViewSettingsArgs {
                model: None,
                texture: None,
                contours: None,
                compare: false,
                line_width: None,
                line_color: None,
            },
            gpu: DeviceArgs { device: None, validation: false },
        };
        illum::app::capture::run(&args)
    }
}
