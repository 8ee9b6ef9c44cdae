//! Plotter output through `export_image`: what a pen can draw and what the report says. No
//! background, no opacity anywhere, one path per reported stroke (SVG), one stroked path per
//! reported stroke and no transparency (PDF).

#[path = "common/svg_doc.rs"]
mod svg_doc;

use linedraw_core::View;
use linedraw_core::export::{ImageFormat, VectorSettings, Visibility, export_image};
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes::builtin_blob;
use linedraw_core::raster::{DrawOptions, HiddenLines};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{Camera, Segment, Surface};
use svg_doc::parse;

fn blob() -> (Surface, Camera, Vec<Segment>) {
    let s = Surface::prepare(builtin_blob());
    let cam = Camera::rtsc_default(s.bsphere().center, s.bsphere().radius, 800, 600);
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(cam.eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    );
    (s, cam, segs)
}

fn plotter(visibility: Visibility) -> VectorSettings {
    VectorSettings {
        visibility,
        plotter: true,
        ..VectorSettings::default()
    }
}

#[test]
fn plotter_svg_has_no_background_no_opacity_and_one_path_per_reported_stroke() {
    let (s, cam, segs) = blob();
    // The blob's suggestive contours fade: there is something for the fade rule to do.
    assert!(
        segs.iter().any(|g| g.alpha.iter().any(|&a| a < 0.5)),
        "no faded segment"
    );
    for visibility in [Visibility::Exact, Visibility::Depth] {
        for hidden in [HiddenLines::None, HiddenLines::Show, HiddenLines::Dashed] {
            let opts = DrawOptions {
                hidden,
                ..DrawOptions::default()
            };
            let out = export_image(
                &s,
                &segs,
                &cam,
                &opts,
                &plotter(visibility),
                ImageFormat::Svg,
            )
            .unwrap();
            let report = out.plotter_report.expect("a plotter report");
            let doc = String::from_utf8(out.bytes).unwrap();
            let (_, elems) = parse(&doc);
            let what = format!("{visibility:?} {hidden:?}");
            assert!(elems.iter().all(|e| e.name != "rect"), "{what}: background");
            for e in &elems {
                for k in e.attrs.keys() {
                    assert!(!k.contains("opacity"), "{what}: {k} on <{}>", e.name);
                }
            }
            let paths = elems.iter().filter(|e| e.name == "path").count();
            assert!(paths >= 3, "{what}: {paths} paths");
            assert_eq!(paths, report.after.strokes, "{what}: paths vs report");
            assert_eq!(doc.matches("<path").count(), paths);
            // Every path is one pen-down: one subpath.
            for e in elems.iter().filter(|e| e.name == "path") {
                assert_eq!(svg_doc::subpaths(&e.attrs["d"]).len(), 1, "{what}");
            }
            if visibility == Visibility::Exact && hidden == HiddenLines::None {
                assert!(report.faded > 0, "the fade rule left nothing out");
            }
        }
    }
}

#[test]
fn plotter_pdf_has_no_transparency_and_one_stroke_per_reported_stroke() {
    let (s, cam, segs) = blob();
    let out = export_image(
        &s,
        &segs,
        &cam,
        &DrawOptions::default(),
        &plotter(Visibility::Exact),
        ImageFormat::Pdf,
    )
    .unwrap();
    let report = out.plotter_report.expect("a plotter report");
    let text = String::from_utf8_lossy(&out.bytes);
    assert!(
        !text.contains("/CA") && !text.contains("/ca"),
        "transparency"
    );
    let strokes = text.lines().filter(|l| l.trim() == "S").count();
    assert_eq!(strokes, report.after.strokes);
}

#[test]
fn without_plotter_the_same_view_keeps_background_and_opacity() {
    // The plotter rules are the plotter's only: the ordinary SVG still has them.
    let (s, cam, segs) = blob();
    let out = export_image(
        &s,
        &segs,
        &cam,
        &DrawOptions::default(),
        &VectorSettings::default(),
        ImageFormat::Svg,
    )
    .unwrap();
    let doc = String::from_utf8(out.bytes).unwrap();
    assert!(doc.contains("<rect"));
    assert!(doc.contains("stroke-opacity"));
}
