//! A line drawing from the library alone: a model (a file or `builtin:NAME`), rtsc's default
//! view, contours, suggestive contours and boundaries, exact hidden-line removal, SVG.
//!
//! ```sh
//! cargo run --release -p linedraw-core --example contours_svg -- builtin:blob blob.svg
//! ```

use linedraw_core::export::{ImageFormat, VectorSettings, export_image};
use linedraw_core::raster::DrawOptions;
use linedraw_core::{Camera, ExtractParams, FieldParams, Light, Surface, View};
use linedraw_core::{extract::extract_view, io, output};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| "builtin:blob".into());
    let out = args.next().unwrap_or_else(|| "drawing.svg".into());
    let (name, mesh) = io::load_spec(&spec)?;
    let surf = Surface::prepare(mesh);
    let b = surf.bsphere();
    let cam = Camera::rtsc_default(b.center, b.radius, 1440, 900);
    let view = View::from_camera(&cam, b.center, Light::HEADLIGHT);
    let segs = extract_view(&surf, &view, FieldParams::DEFAULT, &ExtractParams::DEFAULT);
    let svg = export_image(
        &surf,
        &segs,
        &cam,
        &DrawOptions::default(),
        &VectorSettings::default(),
        ImageFormat::Svg,
    )?;
    output::write_atomic(std::path::Path::new(&out), &svg.bytes)?;
    println!("{name}: {} segments -> {out}", segs.len());
    Ok(())
}
