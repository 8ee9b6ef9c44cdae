//! `export_image` refuses exact visibility where its ray-casting hierarchy would not fit
//! (`memory::visibility_bytes`), with a typed error and before building it, while PNG and
//! depth visibility still draw. One test in its own process: it sets `LINEDRAW_MEMORY_LIMIT`.

use linedraw_core::export::{ExportError, ImageFormat, VectorSettings, Visibility, export_image};
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes;
use linedraw_core::raster::DrawOptions;
use linedraw_core::view::FieldParams;
use linedraw_core::{Camera, Surface, View, memory};

#[test]
fn exact_visibility_is_refused_where_its_hierarchy_will_not_fit() {
    let surf = Surface::prepare(shapes::builtin("blob").unwrap());
    let (v, f) = (surf.vertex_count(), surf.face_count());
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let cam = Camera::rtsc_default(c, r, 320, 240);
    let view = View::from_camera(&cam, c, Default::default());
    let segs = extract_view(
        &surf,
        &view,
        FieldParams::default(),
        &ExtractParams::default(),
    );
    assert!(!segs.is_empty());
    let opts = DrawOptions::default();
    let exact = VectorSettings::default();
    assert_eq!(exact.visibility, Visibility::Exact);
    let depth = VectorSettings {
        visibility: Visibility::Depth,
        ..VectorSettings::default()
    };
    // Room for the surface but not for the hierarchy besides (a limit bounds the whole job).
    let limit = memory::prepare_bytes(v, f) + memory::visibility_bytes(f) / 2;
    // SAFETY: this test binary runs this one test, on this thread, before any other reads the
    // environment.
    unsafe { std::env::set_var(memory::LIMIT_VAR, limit.to_string()) };
    let r = export_image(&surf, &segs, &cam, &opts, &exact, ImageFormat::Svg);
    match r {
        Err(ExportError::VisibilityTooBig {
            faces,
            needed,
            available,
        }) => {
            assert_eq!(faces, f);
            assert_eq!(available, limit);
            assert!(needed > available);
        }
        other => panic!("expected a refusal, got {:?}", other.map(|o| o.bytes.len())),
    }
    assert!(!surf.has_bvh(), "refused before the hierarchy was built");
    let msg = export_image(&surf, &segs, &cam, &opts, &exact, ImageFormat::Pdf)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains(&format!("exact visibility on {f} faces")),
        "{msg}"
    );
    // PNG and depth visibility need no hierarchy.
    let png = export_image(&surf, &segs, &cam, &opts, &exact, ImageFormat::Png).unwrap();
    assert!(png.bytes.starts_with(b"\x89PNG"));
    let svg = export_image(&surf, &segs, &cam, &opts, &depth, ImageFormat::Svg).unwrap();
    assert!(svg.bytes.starts_with(b"<?xml") || svg.bytes.starts_with(b"<svg"));
    // With room for it, the exact drawing is made, and a hierarchy once built is not counted
    // again.
    unsafe { std::env::set_var(memory::LIMIT_VAR, (2 * limit).to_string()) };
    let a = export_image(&surf, &segs, &cam, &opts, &exact, ImageFormat::Svg).unwrap();
    assert!(surf.has_bvh());
    unsafe { std::env::set_var(memory::LIMIT_VAR, "1") };
    let b = export_image(&surf, &segs, &cam, &opts, &exact, ImageFormat::Svg).unwrap();
    assert_eq!(a.bytes, b.bytes);
    unsafe { std::env::remove_var(memory::LIMIT_VAR) };
}
