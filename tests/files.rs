//! What armlab writes: `run --export` and the export sink (no clobbering, clear refusals, a
//! later failure taking back what was placed, no temporary file left), and figures, through the
//! built binary and rendered with a real SVG renderer.

#[path = "support/files.rs"]
mod files;

#[path = "files/cli_export.rs"]
mod cli_export;
#[path = "files/cli_figures.rs"]
mod cli_figures;
#[path = "files/errors_export.rs"]
mod errors_export;
#[path = "files/figures_render.rs"]
mod figures_render;
#[path = "files/rel_round3.rs"]
mod rel_round3;
