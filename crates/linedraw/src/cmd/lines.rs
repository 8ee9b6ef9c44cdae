//! `linedraw lines`: every object-space segment as TSV or JSON.

use crate::args::*;
use crate::backend::*;
use crate::model::*;
use crate::output::*;
use crate::settings::*;
use anyhow::Result;
use linedraw_core::View;
use serde_json::json;
use std::fmt::Write as _;

pub(crate) fn lines(a: LinesArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let eye = a.eye.unwrap_or_else(|| default_eye(&m.surf));
    let (fp, ep, light) = line_params(&a.lines)?;
    let view = View::from_camera(&lines_camera(&m.surf, eye)?, m.surf.bsphere().center, light);
    let mut gpu = gpu_extractor(a.backend.backend, &m.surf)?;
    let segs = extract_on(&mut gpu, &m.surf, &view, fp, &ep)?;
    let text = match a.format {
        TextFormat::Tsv => {
            let mut s = String::with_capacity(64 * segs.len() + 256);
            let _ = writeln!(s, "# linedraw lines {}", a.model);
            let _ = writeln!(s, "# eye {} {} {}", eye.x, eye.y, eye.z);
            let _ = writeln!(
                s,
                "# feature_size {}",
                fp.feature_size.unwrap_or(m.surf.feature_size())
            );
            let _ = writeln!(s, "# segments {}", segs.len());
            let _ = writeln!(s, "# type x0 y0 z0 x1 y1 z1 alpha0 alpha1");
            for g in &segs {
                let [p, q] = g.p;
                let _ = writeln!(
                    s,
                    "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
                    g.kind.short_name(),
                    p.x,
                    p.y,
                    p.z,
                    q.x,
                    q.y,
                    q.z,
                    g.alpha[0],
                    g.alpha[1]
                );
            }
            s
        }
        TextFormat::Json => {
            let rows: Vec<_> = segs
                .iter()
                .map(|g| {
                    let edge = |e: u32| {
                        if e == linedraw_core::NO_EDGE {
                            serde_json::Value::Null
                        } else {
                            e.into()
                        }
                    };
                    json!({
                        "type": g.kind.short_name(),
                        "face": g.face,
                        "p0": g.p[0].to_array(),
                        "p1": g.p[1].to_array(),
                        "alpha": g.alpha,
                        "edges": [edge(g.edge[0]), edge(g.edge[1])],
                    })
                })
                .collect();
            let doc = json!({
                "model": a.model,
                "eye": eye.to_array(),
                "feature_size": fp.feature_size.unwrap_or(m.surf.feature_size()),
                "segments": rows,
            });
            serde_json::to_string(&doc)? + "\n"
        }
    };
    write_output(a.output.as_deref(), text.as_bytes())
}
