//! The `spectone` binary: parses the command line, then runs a subcommand (`cli`) or, without
//! one, opens the viewer (`app`, feature `gui`). The two never call each other; this file picks.

use std::process::ExitCode;

use spectone::cli::{self, Action, Cli};

fn main() -> ExitCode {
    match Cli::parse_args().into_action() {
        Action::Subcommand(command) => cli::run(command),
        Action::Viewer(viewer) => open_viewer(viewer),
    }
}

#[cfg(feature = "gui")]
fn open_viewer(viewer: cli::Viewer) -> ExitCode {
    cli::exit_code(spectone::app::run(viewer.file, viewer.open, viewer.look, viewer.watch, viewer.compare))
}

#[cfg(not(feature = "gui"))]
fn open_viewer(_viewer: cli::Viewer) -> ExitCode {
    let help = Cli::definition().print_help().map_err(anyhow::Error::from);
    cli::exit_code(
        help.and_then(|()| {
            anyhow::bail!("this build has no viewer (built without the `gui` feature); use a subcommand")
        }),
    )
}
