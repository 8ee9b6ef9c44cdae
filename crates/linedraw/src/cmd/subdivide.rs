//! `linedraw subdivide`: Loop subdivision to binary PLY.

use crate::args::*;
use crate::model::*;
use crate::output::*;
use anyhow::{Result, bail};
use linedraw_core::io;
use std::path::Path;

pub(crate) fn subdivide(a: SubdivideArgs) -> Result<()> {
    let (_, mesh) = load_mesh(&a.model)?;
    let faces = mesh.face_count() as u64 * 4u64.pow(a.levels);
    if faces > 200_000_000 {
        bail!(
            "{} levels would make {faces} faces; at most 200 million",
            a.levels
        );
    }
    let out = linedraw_core::mesh::subdivide::loop_subdivide_n(&mesh, a.levels);
    write_output(Some(&a.output), &io::write_ply(&out))?;
    if a.output != Path::new("-") {
        eprintln!(
            "wrote {} ({} vertices, {} faces)",
            a.output.display(),
            out.vertex_count(),
            out.face_count()
        );
    }
    Ok(())
}
