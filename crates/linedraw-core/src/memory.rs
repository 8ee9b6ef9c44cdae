//! How much memory loading and preparing a mesh takes, and how much there is: so that a mesh
//! that will not fit is refused with a clear error before the work starts
//! ([`LoadError::TooBig`]), not aborted half way by the allocator.
//!
//! [`prepare_bytes`] adds up the arrays held at each of the three moments when the most is
//! held (the derivative-of-curvature pass with the terms it keeps, the building of
//! the edges, and a drawing of the prepared [`Surface`](crate::Surface)) and takes the
//! largest;
//! [`load_bytes`] the file, read whole, and the mesh parsed from it.
//! Both add a tenth for the allocator and [`BASE_BYTES`] for the program itself and a drawing.
//! The sums without the tenth come within 4% of the peaks `linedraw info` measures from the
//! 4.4M-face bunny to Igea after five Loop levels (275M faces, 20.96 GB), under them or over by
//! at most 2.5% (the 25.6M-face dragon: 2.03 GB): the tenth is the margin. With it, the
//! estimates are 1.07 to 1.17 times the measured peaks from 1M faces (Igea after one Loop
//! level) to 275M, and more below 1M, where the base dominates.
//! `linedraw info` prints the estimate beside the measured peak.
//!
//! [`available_bytes`] is `LINEDRAW_MEMORY_LIMIT` if set (bytes, or with a K, M, G or T
//! suffix, powers of 1024), else the smaller of the kernel's `MemAvailable` and what the
//! process's cgroup (v2) may still use: on a shared node, a scheduler's limit counts.

use crate::error::LoadError;
use std::path::Path;

/// Memory for the program itself, its threads and one drawing (depth buffer, segments), and
/// for the rounding of the two dozen large arrays held at the peak to whole huge pages (under
/// 2 MiB each: [`HugePages`](crate::alloc::HugePages)), bytes. (At 32 MiB the estimate came
/// 4% under the peak of Igea after one Loop level, 1.07M faces.)
pub const BASE_BYTES: u64 = 48 << 20;

/// The environment variable that sets the memory limit (see the module docs).
pub const LIMIT_VAR: &str = "LINEDRAW_MEMORY_LIMIT";

/// Edges per face assumed by the estimates (a closed manifold mesh has 1.5).
const EDGES_PER_FACE: f64 = 1.5;

/// The allocator's share and the margin: a tenth (see the module docs).
const OVERHEAD: f64 = 1.1;

/// With the allocator's share ([`OVERHEAD`]) and the base added.
fn with_overhead(bytes: f64) -> u64 {
    (bytes * OVERHEAD) as u64 + BASE_BYTES
}

/// Estimated peak bytes of preparing (and then drawing) a mesh of `vertices` and `faces`, the
/// mesh itself included: the largest of the three moments when most is held.
pub fn prepare_bytes(vertices: usize, faces: usize) -> u64 {
    let (v, f) = (vertices as f64, faces as f64);
    let edges = EDGES_PER_FACE * f;
    // Positions and faces: held throughout.
    let mesh = 12.0 * v + 12.0 * f;
    // The vertex → corner lists: held through the per-vertex passes, dropped in the edge
    // build.
    let corners = 4.0 * v + 12.0 * f;
    // Normals, curvatures and pdir1, derivatives, as the passes make them (arrays of
    // vectors; pdir2 is not kept, the point areas go once the corner weights are made).
    let fields = (12.0 + 20.0 + 16.0) * v;
    // 1. The derivative pass: the corner weights (12 bytes a face), each vertex's first
    //    corner (4 a vertex) and the terms its parts keep for later (at most 8 a face; the
    //    curvature pass before it holds less: its sums are 12 bytes a vertex).
    let dcurv = mesh + corners + fields + 4.0 * v + 8.0 * f + 12.0 * f;
    // 2. The edges being built beside the fields: each face's edge ids (12 bytes a face) and
    //    each block's face counts (a byte an edge) beside the corner lists, then, those
    //    dropped, the counts joined beside the blocks' and each face's boundary sides (1).
    let building = mesh + fields + (corners + 12.0 * f + edges).max(13.0 * f + 2.0 * edges);
    // 3. The prepared surface (edge face counts, each face's edges and boundary sides, the
    //    per-vertex arrays split: 60 bytes a vertex) and one drawing: the view fields (17
    //    bytes a vertex) and the depth pass's face lists.
    let drawing = mesh + edges + 13.0 * f + 60.0 * v + 17.0 * v + 4.0 * f;
    with_overhead(dcurv.max(building).max(drawing))
}

/// Estimated peak bytes of `levels` levels of Loop subdivision
/// ([`loop_subdivide_n`](crate::mesh::subdivide::loop_subdivide_n)) of a mesh of `vertices`
/// and `faces`, that mesh included (held throughout) and the result streamed to a file after
/// ([`crate::io::write_ply_to`]): the largest moment of the largest level. A level of a mesh
/// of v vertices, f faces and e edges holds its input (12v + 12f bytes) and topology (17f +
/// 5e: each face's edge ids and boundary sides, each edge's face count and first side; the
/// corner lists, 4v + 12f, only while the edges are built), and in turn: the edge points and
/// the sums of opposite corners (24e), the moved vertices with the edge points and the vertex
/// rings (12v + 12e + 36v), the moved vertices and edge points joined (up to 24v + 24e while
/// they are copied), then the new positions (12v + 12e) beside the children (48f).
pub fn subdivide_bytes(vertices: usize, faces: usize, levels: u32) -> u64 {
    let (v0, f0) = (vertices as f64, faces as f64);
    let (mut v, mut f, mut peak) = (v0, f0, 0f64);
    for level in 0..levels {
        let e = EDGES_PER_FACE * f;
        let input = 12.0 * v + 12.0 * f;
        let held = if level == 0 {
            0.0
        } else {
            12.0 * v0 + 12.0 * f0
        };
        let topology = (17.0 * f + 5.0 * e).max(4.0 * v + 24.0 * f + e);
        let steps = [
            24.0 * e,
            48.0 * v + 12.0 * e,
            24.0 * v + 24.0 * e,
            12.0 * (v + e) + 48.0 * f,
        ];
        let most = steps.into_iter().fold(0.0, f64::max);
        peak = peak.max(held + input + topology + most);
        (v, f) = (v + e, 4.0 * f);
    }
    with_overhead(peak.max(12.0 * v0 + 12.0 * f0))
}

/// Estimated bytes that exact visibility (SVG and PDF output, [`crate::spatial::bvh::Bvh`])
/// adds to a prepared surface of `faces` faces: the larger of its build (28-byte build
/// records, binary nodes, triangles in leaf order) and the hierarchy it keeps (binary and
/// 4-wide nodes, triangles), with the allocator's fifth. Measured on the bunny after three and
/// four Loop levels: 105–126 bytes a face above the same PNG drawing.
pub fn visibility_bytes(faces: usize) -> u64 {
    let f = faces as f64;
    // About 1.15 binary nodes a face (32 bytes each), 40-byte triangles, ~24 bytes a face of
    // 4-wide nodes.
    let (nodes, tris) = (37.0 * f, 40.0 * f);
    let build = 28.0 * f + nodes + tris;
    let kept = nodes + tris + 24.0 * f;
    (build.max(kept) * 1.2) as u64
}

/// Refuses exact visibility on the mesh of `path` (`vertices`, `faces`) when it would need
/// more memory than is available ([`available_bytes`]); passes where that cannot be read.
/// Before the surface is prepared (`prepared` false) the need is the preparation's and the
/// hierarchy's ([`prepare_bytes`] + [`visibility_bytes`]); once it is held, the hierarchy's
/// alone against what the system has left, or both again against `LINEDRAW_MEMORY_LIMIT`
/// (a limit on the whole job).
pub fn check_visibility(
    path: &Path,
    vertices: usize,
    faces: usize,
    prepared: bool,
) -> Result<(), LoadError> {
    match visibility_shortfall(vertices, faces, prepared)? {
        Some((needed, available)) => Err(LoadError::VisibilityTooBig {
            path: path.to_path_buf(),
            faces,
            needed,
            available,
        }),
        None => Ok(()),
    }
}

/// [`check_visibility`]'s test without a file: `Some((needed, available))` where exact
/// visibility would not fit, else `None`.
pub fn visibility_shortfall(
    vertices: usize,
    faces: usize,
    prepared: bool,
) -> Result<Option<(u64, u64)>, LoadError> {
    let whole = !prepared || std::env::var_os(LIMIT_VAR).is_some();
    let surface = if whole {
        prepare_bytes(vertices, faces)
    } else {
        0
    };
    let needed = visibility_bytes(faces) + surface;
    Ok(shortfall_holding(needed, 0)?.map(|available| (needed, available)))
}

/// Estimated peak bytes of loading a mesh file of `file_bytes` (read whole) holding
/// `vertices` and `faces`.
pub fn load_bytes(file_bytes: u64, vertices: usize, faces: usize) -> u64 {
    with_overhead(file_bytes as f64 + 12.0 * vertices as f64 + 12.0 * faces as f64)
}

/// The memory this process may still use, bytes: `LINEDRAW_MEMORY_LIMIT`, or else the smaller
/// of `MemAvailable` and the cgroup's remaining allowance (`None` where neither can be read,
/// as on systems other than Linux). Errors if the variable is set but not a size.
pub fn available_bytes() -> Result<Option<u64>, LoadError> {
    if let Some(v) = std::env::var_os(LIMIT_VAR) {
        let text = v.to_string_lossy();
        return parse_size(&text)
            .map(Some)
            .ok_or_else(|| LoadError::BadMemoryLimit {
                value: text.into_owned(),
            });
    }
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kb: u64 = line["MemAvailable:".len()..]
            .trim()
            .trim_end_matches("kB")
            .trim()
            .parse()
            .ok()?;
        Some(kb * 1024)
    });
    let cgroup = cgroup_remaining();
    Ok(match (meminfo, cgroup) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    })
}

/// What the process's cgroup (v2) may still allocate: `memory.max` less `memory.current`, or
/// `None` without a limit.
fn cgroup_remaining() -> Option<u64> {
    let rel = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = rel.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let max: u64 = std::fs::read_to_string(dir.join("memory.max"))
        .ok()?
        .trim()
        .parse()
        .ok()?;
    let current: u64 = std::fs::read_to_string(dir.join("memory.current"))
        .ok()?
        .trim()
        .parse()
        .ok()?;
    Some(max.saturating_sub(current))
}

/// A size in bytes: digits, optionally followed by K, M, G or T (powers of 1024; `KiB`, `MB`
/// and the like read the same), case-insensitive.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let digits = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let n: u64 = t[..digits].parse().ok()?;
    let unit = t[digits..].trim().to_ascii_lowercase();
    let unit = unit.trim_end_matches('b').trim_end_matches('i');
    let shift = match unit {
        "" => 0,
        "k" => 10,
        "m" => 20,
        "g" => 30,
        "t" => 40,
        _ => return None,
    };
    n.checked_mul(1 << shift)
}

/// Refuses a job of `needed` bytes on the mesh of `path` (`faces` faces) when less memory is
/// available ([`available_bytes`]); passes where the available memory cannot be read.
pub fn check(path: &Path, faces: usize, needed: u64) -> Result<(), LoadError> {
    check_holding(path, faces, needed, 0)
}

/// [`check`] for a job of `needed` bytes in all that holds `held` of them already (the mesh
/// it loaded): against the memory available now ([`available_bytes`]) plus those, or, where
/// `LINEDRAW_MEMORY_LIMIT` is set (a limit on the whole job), against that limit. The error
/// gives the whole need and what the job has in all.
pub fn check_holding(path: &Path, faces: usize, needed: u64, held: u64) -> Result<(), LoadError> {
    match shortfall_holding(needed, held)? {
        Some(available) => Err(LoadError::TooBig {
            path: path.to_path_buf(),
            faces,
            needed,
            available,
        }),
        None => Ok(()),
    }
}

/// [`check_holding`]'s test without a file: `Some(available)`, the memory the job has in all,
/// where `needed` is more, else `None` (also where the available memory cannot be read).
pub fn shortfall_holding(needed: u64, held: u64) -> Result<Option<u64>, LoadError> {
    let whole_job = std::env::var_os(LIMIT_VAR).is_some();
    Ok(available_bytes()?.and_then(|a| short_of(needed, held, a, whole_job)))
}

/// The rule of [`shortfall_holding`]: of a job that needs `needed` bytes and holds `held`, with
/// `available` bytes left (or, `whole_job`, a limit on the whole job), the memory it has in
/// all where that is less than `needed`.
fn short_of(needed: u64, held: u64, available: u64, whole_job: bool) -> Option<u64> {
    let has = if whole_job {
        available
    } else {
        available.saturating_add(held)
    };
    (needed > has).then_some(has)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes_and_reject_the_rest() {
        assert_eq!(parse_size("4096"), Some(4096));
        assert_eq!(parse_size("512M"), Some(512 << 20));
        assert_eq!(parse_size("8g"), Some(8 << 30));
        assert_eq!(parse_size("2 GiB"), Some(2 << 30));
        assert_eq!(parse_size("1KB"), Some(1024));
        assert_eq!(parse_size("1T"), Some(1 << 40));
        assert_eq!(parse_size(""), None);
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("5X"), None);
        assert_eq!(parse_size("-3"), None);
        assert_eq!(parse_size("99999999999999999999"), None);
        assert_eq!(parse_size("20000000T"), None);
    }

    #[test]
    fn a_job_counts_what_it_holds_as_its_own_unless_the_limit_is_on_the_whole_job() {
        // 10 needed, 4 held, 7 left: the job has 11, it fits; against a limit of 7 on the
        // whole job it does not.
        assert_eq!(short_of(10, 4, 7, false), None);
        assert_eq!(short_of(10, 4, 7, true), Some(7));
        assert_eq!(short_of(12, 4, 7, false), Some(11));
        assert_eq!(short_of(11, 4, 7, false), None);
        assert_eq!(short_of(u64::MAX, u64::MAX, 7, false), None);
    }

    #[test]
    fn subdivision_estimates_grow_fourfold_a_level_and_cover_the_input() {
        // A closed mesh of v = f / 2: each level's peak about four times the last one's.
        let (v, f) = (500_000, 1_000_000);
        let raw = |levels| (subdivide_bytes(v, f, levels) - BASE_BYTES) as f64;
        for levels in 1..4 {
            let ratio = raw(levels + 1) / raw(levels);
            assert!((3.6..4.4).contains(&ratio), "{levels}: {ratio}");
        }
        // No level: the mesh itself; one level: more than the input and the four-times-larger
        // output together (24 bytes a vertex and face in, 12 a vertex and 48 a face out).
        assert_eq!(raw(0), (18e6 * OVERHEAD).floor());
        let (v1, f1) = (v as f64 + 1.5 * f as f64, 4.0 * f as f64);
        assert!(raw(1) > OVERHEAD * (12.0 * (v + f) as f64 + 12.0 * v1 + 12.0 * f1));
    }

    #[test]
    fn estimates_grow_linearly_with_the_mesh() {
        let a = prepare_bytes(1_000_000, 2_000_000) - BASE_BYTES;
        let b = prepare_bytes(2_000_000, 4_000_000) - BASE_BYTES;
        assert!((b as f64 / a as f64 - 2.0).abs() < 1e-6);
        // A mesh with twice the faces per vertex needs more, but less than twice as much.
        let c = prepare_bytes(1_000_000, 4_000_000);
        assert!(c > prepare_bytes(1_000_000, 2_000_000) && c < b + BASE_BYTES);
        // Loading reads the file whole.
        assert_eq!(
            load_bytes(1 << 30, 0, 0) - load_bytes(0, 0, 0),
            ((1u64 << 30) as f64 * OVERHEAD) as u64
        );
        assert_eq!(crate::error::human_bytes(3 << 29), "1.5 GiB");
        assert_eq!(crate::error::human_bytes(320 << 20), "320 MiB");
    }
}
