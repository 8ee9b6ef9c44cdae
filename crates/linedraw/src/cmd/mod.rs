//! One module per subcommand; [`run`] dispatches.

pub(crate) mod batch;
pub(crate) mod bench;
pub(crate) mod coherence;
pub(crate) mod curvature;
pub(crate) mod info;
pub(crate) mod lines;
pub(crate) mod render;
pub(crate) mod subdivide;
pub(crate) mod view;

use crate::args::Command;
use anyhow::Result;

/// Runs one subcommand.
pub fn run(cmd: Command) -> Result<()> {
    match cmd {
        Command::Render(a) => render::render(a),
        Command::Batch(a) => batch::batch(a),
        Command::Lines(a) => lines::lines(a),
        Command::Curvature(a) => curvature::curvature(a),
        Command::Info(a) => info::info(a),
        Command::Bench(a) => bench::bench(a),
        Command::Coherence(a) => coherence::coherence(a),
        Command::Subdivide(a) => subdivide::subdivide(a),
        Command::View(a) => view::view(a),
    }
}
