//! `linedraw curvature`: the per-vertex curvature table.

use crate::args::*;
use crate::model::*;
use crate::output::*;
use anyhow::Result;
use std::fmt::Write as _;

pub(crate) fn curvature(a: CurvatureArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let c = s.view_inputs();
    let mut out = String::with_capacity(200 * s.vertex_count() + 128);
    out.push_str(
        "index\tx\ty\tz\tnx\tny\tnz\tcurv1\tcurv2\tp1x\tp1y\tp1z\tp2x\tp2y\tp2z\td0\td1\td2\td3\n",
    );
    // Rows in the file's vertex order, numbered as the file numbers them.
    for (i, v) in s.vertices_in_file_order().into_iter().enumerate() {
        let v = v as usize;
        let (p, n, d1, d2, d) = (
            s.positions()[v],
            c.normal(v),
            c.pdir1(v),
            c.pdir2(v),
            c.dcurv(v),
        );
        let _ = writeln!(
            out,
            "{i}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            p.x,
            p.y,
            p.z,
            n.x,
            n.y,
            n.z,
            c.curv1()[v],
            c.curv2()[v],
            d1.x,
            d1.y,
            d1.z,
            d2.x,
            d2.y,
            d2.z,
            d[0],
            d[1],
            d[2],
            d[3]
        );
    }
    write_output(a.output.as_deref(), out.as_bytes())
}
