//! `linedraw coherence`: how much visible line length pops between frames.

use crate::args::*;
use crate::model::*;
use crate::output::*;
use anyhow::{Result, bail};
use glam::Vec3;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::raster::SurfaceRef;
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};
use linedraw_core::{Light, View};
use serde_json::json;
use std::fmt::Write as _;

/// One configuration of the coherence comparison.
pub(crate) struct CoherenceConfig {
    name: &'static str,
    fade: f32,
    lod: bool,
}

pub(crate) fn coherence(a: CoherenceArgs) -> Result<()> {
    use crate::coherence::{FrameChange, LineSamples};
    use linedraw_core::raster::{DepthBuffer, split_visibility};
    if a.frames < 2 {
        bail!("--frames must be at least 2");
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        bail!("--tolerance must be a positive number of pixels");
    }
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let (c, r) = (s.bsphere().center, s.bsphere().radius);
    let (w, h) = a.size;
    let fov = fit_fov_y_deg(w, h);
    let sref = SurfaceRef::of(s);
    let configs = [
        CoherenceConfig {
            name: "plain",
            fade: 0.0,
            lod: false,
        },
        CoherenceConfig {
            name: "fade",
            fade: 0.03,
            lod: false,
        },
        CoherenceConfig {
            name: "fade+lod",
            fade: 0.03,
            lod: true,
        },
    ];
    let mut table: Vec<Vec<FrameChange>> = Vec::new();
    let mut depth = DepthBuffer::new(w, h);
    let mut pieces = Vec::new();
    for cfg in &configs {
        let mut prev: Option<LineSamples> = None;
        let mut rows = Vec::with_capacity(a.frames);
        for i in 0..a.frames {
            let phase = i as f32 / a.frames as f32 * std::f32::consts::TAU;
            let dist = r * (6.0 - 2.0 * phase.cos());
            let rot = glam::Quat::from_rotation_y((a.step * i as f32).to_radians());
            let eye = c + rot * Vec3::new(0.0, 0.0, dist);
            let cam = Camera {
                eye,
                target: c,
                up: Vec3::Y,
                projection: Projection::Perspective { fov_y_deg: fov },
                width: w,
                height: h,
            };
            let fp = FieldParams {
                lod: cfg.lod,
                ..FieldParams::default()
            };
            let ep = ExtractParams {
                fade: cfg.fade,
                ..ExtractParams::default()
            };
            let segs = extract_view(s, &View::from_camera(&cam, c, Light::HEADLIGHT), fp, &ep);
            let proj = cam.projector();
            depth.clear();
            depth.rasterize(&sref, &proj);
            split_visibility(&segs, &proj, &depth, &mut pieces);
            let cur = LineSamples::new(&pieces, &proj, 1.0);
            if let Some(p) = &prev {
                rows.push(cur.change_from(p, &proj, a.tolerance));
            }
            prev = Some(cur);
        }
        table.push(rows);
    }
    let summary = |rows: &[FrameChange]| {
        let n = rows.len().max(1) as f32;
        let app = rows.iter().map(|r| r.appeared).sum::<f32>() / n;
        let dis = rows.iter().map(|r| r.disappeared).sum::<f32>() / n;
        let tot = rows.iter().map(|r| r.total).sum::<f32>() / n;
        (app, dis, tot, 100.0 * (app + dis) / tot.max(1e-9))
    };
    let text = match a.format {
        InfoFormat::Json => {
            let doc = json!({
                "model": a.model,
                "frames": a.frames,
                "step_deg": a.step,
                "tolerance_px": a.tolerance,
                "configs": configs.iter().zip(&table).map(|(cfg, rows)| {
                    let (app, dis, tot, pct) = summary(rows);
                    json!({
                        "name": cfg.name,
                        "appeared_px_mean": app,
                        "disappeared_px_mean": dis,
                        "visible_px_mean": tot,
                        "changed_percent": pct,
                        "frames": if a.per_frame { rows.iter().map(|r| json!([r.appeared, r.disappeared, r.total])).collect::<Vec<_>>() } else { Vec::new() },
                    })
                }).collect::<Vec<_>>(),
            });
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        InfoFormat::Text => {
            let mut t = String::new();
            let _ = writeln!(
                t,
                "# {} frames of {}x{}, orbit {}°/frame, distance 4r..8r, tolerance {} px; lengths in opacity-weighted pixels per frame",
                a.frames, w, h, a.step, a.tolerance
            );
            if a.per_frame {
                let _ = write!(t, "frame");
                for cfg in &configs {
                    let _ = write!(t, "\t{0}_appeared\t{0}_disappeared\t{0}_visible", cfg.name);
                }
                let _ = writeln!(t);
                for i in 0..a.frames - 1 {
                    let _ = write!(t, "{}", i + 1);
                    for rows in &table {
                        let r = rows[i];
                        let _ = write!(
                            t,
                            "\t{:.1}\t{:.1}\t{:.1}",
                            r.appeared, r.disappeared, r.total
                        );
                    }
                    let _ = writeln!(t);
                }
            }
            let _ = writeln!(
                t,
                "{:<10} {:>10} {:>12} {:>10} {:>9}",
                "config", "appeared", "disappeared", "visible", "changed"
            );
            for (cfg, rows) in configs.iter().zip(&table) {
                let (app, dis, tot, pct) = summary(rows);
                let _ = writeln!(
                    t,
                    "{:<10} {:>10.1} {:>12.1} {:>10.1} {:>8.2}%",
                    cfg.name, app, dis, tot, pct
                );
            }
            t
        }
    };
    write_output(None, text.as_bytes())
}
