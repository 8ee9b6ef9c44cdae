//! `linedraw subdivide`: Loop subdivision to binary PLY.

use crate::args::*;
use crate::model::*;
use anyhow::{Context, Result, bail};
use linedraw_core::error::human_bytes;
use linedraw_core::mesh::subdivide::{loop_subdivide_n, subdivided_faces};
use linedraw_core::{io, memory};
use std::io::Write;
use std::path::Path;

pub(crate) fn subdivide(a: SubdivideArgs) -> Result<()> {
    let (_, mesh) = load_mesh(&a.model)?;
    let (v, f) = (mesh.vertex_count(), mesh.face_count());
    // Refused before the work starts: more faces than 32-bit ids number, or more memory than
    // there is.
    let Some(faces) = subdivided_faces(v, f, a.levels) else {
        bail!(
            "{}: {} levels of {f} faces would make {} faces, more than 32-bit vertex and corner ids can number",
            a.model,
            a.levels,
            f as u128 * 4u128.pow(a.levels)
        );
    };
    let needed = memory::subdivide_bytes(v, f, a.levels);
    if let Some(available) = memory::shortfall_holding(needed, mesh.heap_bytes())? {
        bail!(
            "{}: {} levels make {faces} faces and need about {} of memory, more than the {} available (set {} to change the limit)",
            a.model,
            a.levels,
            human_bytes(needed),
            human_bytes(available),
            memory::LIMIT_VAR
        );
    }
    let out = loop_subdivide_n(&mesh, a.levels);
    drop(mesh);
    // Streamed: a mesh of hundreds of millions of faces is not encoded in memory first.
    if a.output == Path::new("-") {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, std::io::stdout().lock());
        io::write_ply_to(&out, &mut w)
            .and_then(|()| w.flush())
            .context("writing to stdout")?;
    } else {
        linedraw_core::output::write_atomic_with(&a.output, |w| io::write_ply_to(&out, w))?;
        eprintln!(
            "wrote {} ({} vertices, {} faces)",
            a.output.display(),
            out.vertex_count(),
            out.face_count()
        );
    }
    Ok(())
}
