//! `linedraw info`: counts, topology, bounds, feature size and timings; for glTF, the scene's
//! primitives, instances, materials and vertices before and after welding.

use crate::args::*;
use crate::model::*;
use crate::output::*;
use anyhow::Result;
use glam::Vec3;
use serde_json::json;

pub(crate) fn info(a: InfoArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let t = &s.topology();
    let (lo, hi) = s.positions().iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    // Face groups (materials) and the edges between them.
    let groups = s.groups().as_ref().map_or(0, |g| {
        g.iter().collect::<std::collections::BTreeSet<_>>().len()
    });
    // Without face groups there are no material edges: the edge lines (dihedral angles for
    // creases, as much again as the faces) are not built just to count none.
    let material_edges: u32 = match s.groups() {
        Some(_) => s
            .edge_lines()
            .material_sides
            .iter()
            .map(|b| b.count_ones())
            .sum(),
        None => 0,
    };
    let gltf = m.report.gltf;
    let peak = peak_memory_bytes();
    // What the refusal check (linedraw_core::memory) expects this mesh to need.
    let estimate = linedraw_core::memory::prepare_bytes(s.vertex_count(), s.face_count());
    let text = match a.format {
        InfoFormat::Json => {
            let mut doc = json!({
                "model": a.model,
                "vertices": s.vertex_count(),
                "faces": s.face_count(),
                "unreferenced_vertices": t.unreferenced_vertices,
                "edges": t.edge_count(),
                "boundary_edges": t.boundary_edges,
                "nonmanifold_edges": t.nonmanifold_edges,
                "components": t.components(s.faces()),
                "face_groups": groups,
                "material_edges": material_edges,
                "bounding_box": { "min": lo.to_array(), "max": hi.to_array() },
                "bounding_sphere": { "center": s.bsphere().center.to_array(), "radius": s.bsphere().radius },
                "feature_size": s.feature_size(),
                "load_ms": ms(m.load_time),
                "prepare_ms": ms(m.prepare_time),
                "threads": rayon::current_num_threads(),
                "peak_memory_bytes": peak,
                "memory_estimate_bytes": estimate,
                "notes": m.report.notes,
            });
            if let Some(g) = gltf {
                doc["gltf"] = json!({
                    "primitives": g.primitives,
                    "instances": g.instances,
                    "materials": g.materials,
                    "vertices_before_weld": g.vertices_before_weld,
                    "vertices_after_weld": g.vertices_after_weld,
                    "skipped_primitives": g.skipped_primitives,
                });
            }
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        InfoFormat::Text => {
            let c = s.bsphere().center;
            format!(
                "model                 {}\nvertices              {}\nfaces                 {}\nunreferenced vertices {}\nedges                 {}\nboundary edges        {}\nnon-manifold edges    {}\ncomponents            {}\nface groups           {}\nmaterial edges        {}\nbounding box          ({}, {}, {}) to ({}, {}, {})\nbounding sphere       centre ({}, {}, {}) radius {}\nfeature size          {}\nload                  {:.2} ms\nprepare               {:.2} ms on {} threads\npeak memory           {}\nmemory estimate       {:.1} MB\n",
                a.model,
                s.vertex_count(),
                s.face_count(),
                t.unreferenced_vertices,
                t.edge_count(),
                t.boundary_edges,
                t.nonmanifold_edges,
                t.components(s.faces()),
                groups,
                material_edges,
                lo.x,
                lo.y,
                lo.z,
                hi.x,
                hi.y,
                hi.z,
                c.x,
                c.y,
                c.z,
                s.bsphere().radius,
                s.feature_size(),
                ms(m.load_time),
                ms(m.prepare_time),
                rayon::current_num_threads(),
                peak.map_or_else(
                    || "unknown".to_string(),
                    |b| format!(
                        "{:.1} MB ({:.0} bytes a face)",
                        b as f64 / 1e6,
                        b as f64 / s.face_count().max(1) as f64
                    )
                ),
                estimate as f64 / 1e6,
            ) + &gltf.map_or_else(String::new, |g| {
                format!(
                    "gltf primitives       {}\ngltf instances        {}\ngltf materials        {}\nvertices before weld  {}\nvertices after weld   {}\nskipped primitives    {}\n",
                    g.primitives,
                    g.instances,
                    g.materials,
                    g.vertices_before_weld,
                    g.vertices_after_weld,
                    g.skipped_primitives,
                )
            })
        }
    };
    write_output(None, text.as_bytes())
}

/// The process's peak resident memory so far, bytes (`VmHWM` of `/proc/self/status`; `None`
/// where that is not available).
fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line["VmHWM:".len()..]
        .trim()
        .strip_suffix("kB")?
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}
