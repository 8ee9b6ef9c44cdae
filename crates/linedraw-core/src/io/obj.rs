//! Wavefront OBJ reader: `v`, `f`, `usemtl`, `g` and `o` statements; everything else is
//! ignored.
//!
//! Groups ([`Mesh::groups`]): when the file has any `usemtl` statement, each face's group is
//! its material (the name given by the last `usemtl` before it); otherwise, when it has any `g`
//! or `o` statement, its group name (the rest of the last such line, several names included;
//! `g` alone is the group `default`); otherwise the mesh has no groups. Ids number the distinct
//! names in order of first appearance; faces before the first statement form the group of the
//! empty name. `usemtl` without a name is an error.
//!
//! `v x y z [w]` (extra columns such as vertex colours ignored); `f` corners written `i`,
//! `i/t`, `i/t/n` or `i//n`, 1-based or negative (relative to the vertices read so far);
//! polygons fan-triangulated. Lines ending in `\` continue on the next line. Errors name the
//! (1-based) line.

use super::{
    Ctx, parse_f32, parse_i64, push_polygon, show, strip_comment, strip_cr, trim_end, words,
};
use crate::error::LoadError;
use crate::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;

/// The groups of an OBJ file being read: the current material and group names, and the id of
/// every face under either rule (both are kept, since which applies is known only at the end).
#[derive(Default)]
struct Groups {
    /// Distinct names seen for each rule, in order of first appearance: material, group.
    ids: [HashMap<Vec<u8>, u32>; 2],
    /// The current id under each rule.
    current: [u32; 2],
    /// Per face, the id under each rule.
    faces: [Vec<u32>; 2],
    /// Whether any statement of each rule was seen.
    seen: [bool; 2],
}

impl Groups {
    /// Starts `name` under rule `r` (0 material, 1 group) for the faces that follow.
    fn set(&mut self, r: usize, name: &[u8]) {
        if !self.seen[r] {
            self.seen[r] = true;
            // Faces so far got id 0, the empty name's.
            self.ids[r].insert(Vec::new(), 0);
        }
        let n = self.ids[r].len() as u32;
        self.current[r] = *self.ids[r].entry(name.to_vec()).or_insert(n);
    }

    /// Records the groups of `n` new faces.
    fn faces(&mut self, n: usize) {
        for r in 0..2 {
            let c = self.current[r];
            self.faces[r].extend(std::iter::repeat_n(c, n));
        }
    }

    /// The per-face ids of the rule that applies, if any.
    fn finish(self) -> Option<Vec<u32>> {
        let [m, g] = self.faces;
        match self.seen {
            [true, _] => Some(m),
            [false, true] => Some(g),
            _ => None,
        }
    }
}

/// The rest of a statement after its keyword, trimmed (a name may contain spaces).
fn rest_of(line: &[u8], keyword: &[u8]) -> Vec<u8> {
    let t = super::trim_start(line);
    let t = super::trim_start(&t[keyword.len().min(t.len())..]);
    trim_end(t).to_vec()
}

/// Whether the text has a line starting with `v ` (looked for in the first 64 KiB).
pub(super) fn looks_like_obj(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(1 << 16)];
    head.split(|&b| b == b'\n')
        .any(|l| l.starts_with(b"v ") || l.starts_with(b"v\t"))
}

pub(super) fn parse(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    // Positive indices referring to vertices defined later in the file: (line, raw, index).
    let mut forward: Vec<(usize, i64, u64)> = Vec::new();
    let mut joined: Vec<u8> = Vec::new();
    let mut groups = Groups::default();
    let mut lines = bytes.split(|&b| b == b'\n').enumerate();
    while let Some((i, raw)) = lines.next() {
        let line_no = i + 1;
        let mut line = strip_cr(raw);
        if trim_end(line).ends_with(b"\\") {
            joined.clear();
            let mut cur = line;
            loop {
                let t = trim_end(cur);
                match t.strip_suffix(b"\\") {
                    Some(head) => {
                        joined.extend_from_slice(head);
                        joined.push(b' ');
                        match lines.next() {
                            Some((_, next)) => cur = strip_cr(next),
                            None => break,
                        }
                    }
                    None => {
                        joined.extend_from_slice(cur);
                        break;
                    }
                }
            }
            line = &joined;
        }
        let line = strip_comment(line);
        let mut toks = words(line);
        let loc = || format!("line {line_no}");
        match toks.next() {
            Some(b"v") => {
                let mut p = [0.0f32; 3];
                for c in &mut p {
                    let Some(tok) = toks.next() else {
                        return Err(ctx.err(loc(), "vertex needs 3 coordinates"));
                    };
                    *c = parse_f32(tok).ok_or_else(|| {
                        ctx.err(loc(), format!("bad vertex coordinate {}", show(tok)))
                    })?;
                }
                let p = Vec3::from_array(p);
                if !p.is_finite() {
                    return Err(ctx.err(
                        loc(),
                        format!(
                            "vertex {} has a non-finite coordinate ({}, {}, {})",
                            positions.len() + 1,
                            p.x,
                            p.y,
                            p.z
                        ),
                    ));
                }
                positions.push(p);
            }
            Some(b"f") | Some(b"fo") => {
                corners.clear();
                let nv = positions.len() as u64;
                for tok in toks {
                    let head = tok.split(|&b| b == b'/').next().unwrap_or_default();
                    let Some(raw) = parse_i64(head) else {
                        return Err(ctx.err(loc(), format!("bad face corner {}", show(tok))));
                    };
                    let resolved: u64 = if raw > 0 {
                        let r = (raw - 1) as u64;
                        if r >= nv {
                            forward.push((line_no, raw, r));
                        }
                        r
                    } else if raw < 0 {
                        match (nv as i64).checked_add(raw) {
                            Some(r) if r >= 0 => r as u64,
                            _ => {
                                return Err(ctx.err(
                                    loc(),
                                    format!(
                                        "relative vertex index {raw} out of range ({nv} vertices \
                                         defined so far)"
                                    ),
                                ));
                            }
                        }
                    } else {
                        return Err(ctx.err(loc(), "vertex index 0 (OBJ indices start at 1)"));
                    };
                    let Ok(v) = u32::try_from(resolved) else {
                        return Err(ctx.err(loc(), format!("vertex index {raw} out of range")));
                    };
                    corners.push(v);
                }
                if corners.len() < 3 {
                    return Err(ctx.err(
                        loc(),
                        format!("face with {} corners (needs at least 3)", corners.len()),
                    ));
                }
                let before = faces.len();
                push_polygon(&mut faces, &corners);
                groups.faces(faces.len() - before);
            }
            Some(b"usemtl") => {
                let name = rest_of(line, b"usemtl");
                if name.is_empty() {
                    return Err(ctx.err(loc(), "'usemtl' without a material name"));
                }
                groups.set(0, &name);
            }
            Some(kw @ (b"g" | b"o")) => {
                let name = rest_of(line, kw);
                groups.set(1, if name.is_empty() { b"default" } else { &name });
            }
            _ => {}
        }
    }
    let nv = positions.len() as u64;
    if let Some(&(line, raw, _)) = forward.iter().find(|&&(_, _, r)| r >= nv) {
        return Err(ctx.err(
            format!("line {line}"),
            format!("vertex index {raw} out of range (file has {nv} vertices)"),
        ));
    }
    let mut mesh = Mesh::new(positions, faces);
    mesh.groups = groups.finish();
    Ok(mesh)
}
