//! The default built-in shape earns its place: from rtsc's default view its drawing shows
//! suggestive contours alongside the contours, which the blob (the default before it) does
//! not, and it is a clean closed surface.

use glam::Vec3;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::io::{DEFAULT_MODEL, load_spec};
use linedraw_core::mesh::shapes::{BUILTIN_NAMES, builtin, builtin_blob, builtin_swirl};
use linedraw_core::params::RTSC_EYE_DISTANCE_RADII;
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineSet, LineType, Mesh, Segment, Surface, View};

/// The lowest ratio of suggestive-contour to contour length (object space, rtsc's default
/// view and thresholds) that a default shape must reach: a drawing where suggestive contours
/// are a visible part of the picture, not a few specks.
const MIN_SUGGESTIVE_PER_CONTOUR: f32 = 0.4;

/// Segments of rtsc's default line set from rtsc's default view: eye at the bounding-sphere
/// centre + (0, 0, 5r).
fn default_view_segments(mesh: Mesh) -> Vec<Segment> {
    let s = Surface::prepare(mesh);
    let b = s.bsphere();
    let eye = b.center + Vec3::new(0.0, 0.0, RTSC_EYE_DISTANCE_RADII * b.radius);
    extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    )
}

/// Total object-space length of the segments of one type.
fn length(segs: &[Segment], kind: LineType) -> f32 {
    segs.iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.p[0].distance(s.p[1]))
        .sum()
}

fn suggestive_per_contour(segs: &[Segment]) -> f32 {
    length(segs, LineType::Suggestive) / length(segs, LineType::Contour)
}

#[test]
fn the_swirl_shows_suggestive_contours_where_the_blob_hardly_does() {
    let swirl = default_view_segments(builtin_swirl());
    let blob = default_view_segments(builtin_blob());
    let (rs, rb) = (
        suggestive_per_contour(&swirl),
        suggestive_per_contour(&blob),
    );
    println!("suggestive / contour length: swirl {rs:.3}, blob {rb:.3}");
    assert!(
        rs >= MIN_SUGGESTIVE_PER_CONTOUR,
        "swirl: suggestive/contour length {rs}"
    );
    // The bound means something: the old default fails it.
    assert!(
        rb < MIN_SUGGESTIVE_PER_CONTOUR,
        "blob: suggestive/contour length {rb}"
    );
    // Closed: no boundaries. Many separate suggestive contours, not one long one: a fold's
    // flank each, and the nine folds seen from the front all carry some.
    assert_eq!(length(&swirl, LineType::Boundary), 0.0);
    let count = |k| swirl.iter().filter(|s| s.kind == k).count();
    assert!(
        count(LineType::Suggestive) > 500,
        "{}",
        count(LineType::Suggestive)
    );
    // The folds' suggestive contours surround the view axis: every quadrant of the image
    // plane (x, y about the centre) has a share of them.
    let c = Surface::prepare(builtin_swirl()).bsphere().center;
    let mut quadrant = [0.0f32; 4];
    for s in swirl.iter().filter(|s| s.kind == LineType::Suggestive) {
        let m = (s.p[0] + s.p[1]) / 2.0 - c;
        quadrant[usize::from(m.x > 0.0) + 2 * usize::from(m.y > 0.0)] += s.p[0].distance(s.p[1]);
    }
    let total: f32 = quadrant.iter().sum();
    assert!(
        quadrant.iter().all(|&q| q > 0.1 * total),
        "suggestive length by quadrant {quadrant:?}"
    );
}

#[test]
fn the_swirl_does_not_pierce_itself() {
    // Displacing a sphere along its radii by less than it could fold over keeps it embedded:
    // the intersection-line pass (exact, over every pair of nearby faces) finds nothing.
    let s = Surface::prepare(builtin_swirl());
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(Vec3::new(0.0, 0.0, 6.0))),
        FieldParams::default(),
        &ExtractParams {
            lines: LineSet::only(LineType::Intersection),
            ..ExtractParams::default()
        },
    );
    assert!(segs.is_empty(), "{} intersection segments", segs.len());
}

#[test]
fn every_builtin_name_gives_its_shape_and_the_default_is_first() {
    assert_eq!(BUILTIN_NAMES[0], "swirl");
    for name in BUILTIN_NAMES {
        assert!(builtin(name).is_some(), "{name}");
    }
    assert_eq!(
        builtin("swirl").unwrap().positions,
        builtin_swirl().positions
    );
    assert!(builtin("swirly").is_none());
}

#[test]
fn the_default_model_is_the_swirl() {
    // `linedraw render` and the viewer open it when given no model.
    let (name, mesh) = load_spec(DEFAULT_MODEL).unwrap();
    assert_eq!(name, "swirl");
    assert_eq!(mesh, builtin_swirl());
}
