//! Line types and the segments extraction emits.

use glam::Vec3;

/// A kind of line. The short name (`c`, `sc`, `ridge`, ...) is the one used on the command line,
/// in the `lines` TSV output and in the viewer; the numeric value (`kind as u8`) is the type id
/// the GPU path writes and the index into per-type tables such as [`Style`](crate::raster::Style).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum LineType {
    /// Occluding contour: zero set of n·v, trimmed to where κr ≥ 0.
    Contour = 0,
    /// Suggestive contour: zero set of κr where D_w κr > 0 (DeCarlo et al. 2003).
    Suggestive = 1,
    /// Mesh boundary (border): edges with exactly one adjacent face.
    Boundary = 2,
    /// Ridge: extremum of the larger principal curvature along its direction where curv1 > 0
    /// (view-independent; rtsc's test and fade).
    Ridge = 3,
    /// Valley: as [`LineType::Ridge`] where curv1 < 0.
    Valley = 4,
    /// Apparent ridge (Judd et al. 2007): zero of Dt1 q1 where q1, the maximum view-dependent
    /// curvature, is large.
    ApparentRidge = 5,
    /// Principal highlight, ridge flavour (DeCarlo and Rusinkiewicz 2007).
    HighlightRidge = 6,
    /// Principal highlight, valley flavour.
    HighlightValley = 7,
    /// Suggestive highlight: zero of κr where D_w κr < 0 on front faces.
    SuggestiveHighlight = 8,
    /// Parabolic line: zero set of the Gaussian curvature K = curv1 · curv2.
    K0 = 9,
    /// Zero set of the mean curvature H = (curv1 + curv2) / 2.
    H0 = 10,
    /// The line where D_w κr equals the suggestive-contour threshold (rtsc's DwKr line).
    Dwkr = 11,
    /// Isophote: a level of n·l for a light direction l.
    Isophote = 12,
    /// Topographic line: a level of depth along the view direction.
    Topo = 13,
    /// Exterior silhouette: the outline of the whole shape against the background, the parts
    /// of contours, boundaries and outline creases with background beside them (per view, on
    /// the CPU: [`crate::extract::silhouette`]).
    Silhouette = 14,
    /// Crease: a mesh edge whose dihedral angle (between its face normals) exceeds
    /// [`ExtractParams::crease_angle_deg`](crate::ExtractParams::crease_angle_deg)
    /// ([`crate::prepare::edges`]).
    Crease = 15,
    /// Material or group boundary: a mesh edge between faces of different
    /// [groups](crate::Mesh::groups).
    Material = 16,
    /// Intersection line: where two parts of the surface pierce each other (view-independent,
    /// on the CPU: [`crate::extract::intersect`]); ends on the mesh edge that pierces.
    Intersection = 17,
}

impl LineType {
    /// How many line types exist (the length of [`LineType::ALL`]).
    pub const COUNT: usize = 18;

    /// Every line type, in type-id order.
    pub const ALL: [LineType; LineType::COUNT] = [
        LineType::Contour,
        LineType::Suggestive,
        LineType::Boundary,
        LineType::Ridge,
        LineType::Valley,
        LineType::ApparentRidge,
        LineType::HighlightRidge,
        LineType::HighlightValley,
        LineType::SuggestiveHighlight,
        LineType::K0,
        LineType::H0,
        LineType::Dwkr,
        LineType::Isophote,
        LineType::Topo,
        LineType::Silhouette,
        LineType::Crease,
        LineType::Material,
        LineType::Intersection,
    ];

    /// Every line type in drawing order (later types draw on top): the exterior silhouette
    /// first, under everything (drawn thick, it shows as an outline around the other lines),
    /// then the others in type-id order.
    pub const DRAW_ORDER: [LineType; LineType::COUNT] = {
        let mut t = [LineType::Silhouette; LineType::COUNT];
        let mut i = 0;
        let mut k = 1;
        while i < LineType::COUNT {
            if !matches!(LineType::ALL[i], LineType::Silhouette) {
                t[k] = LineType::ALL[i];
                k += 1;
            }
            i += 1;
        }
        t
    };

    /// The line type with this type id (`kind as u8`), if any.
    pub fn from_id(id: u8) -> Option<LineType> {
        LineType::ALL.get(id as usize).copied()
    }

    /// Short name used on the command line and in TSV output.
    pub fn short_name(self) -> &'static str {
        match self {
            LineType::Contour => "c",
            LineType::Suggestive => "sc",
            LineType::Boundary => "bdy",
            LineType::Ridge => "ridge",
            LineType::Valley => "valley",
            LineType::ApparentRidge => "ar",
            LineType::HighlightRidge => "phr",
            LineType::HighlightValley => "phv",
            LineType::SuggestiveHighlight => "sh",
            LineType::K0 => "k0",
            LineType::H0 => "h0",
            LineType::Dwkr => "dwkr",
            LineType::Isophote => "iso",
            LineType::Topo => "topo",
            LineType::Silhouette => "sil",
            LineType::Crease => "crease",
            LineType::Material => "material",
            LineType::Intersection => "isect",
        }
    }

    /// Long, human-readable name (used for SVG layer ids and in the viewer).
    pub fn long_name(self) -> &'static str {
        match self {
            LineType::Contour => "contour",
            LineType::Suggestive => "suggestive",
            LineType::Boundary => "boundary",
            LineType::Ridge => "ridge",
            LineType::Valley => "valley",
            LineType::ApparentRidge => "apparent-ridge",
            LineType::HighlightRidge => "highlight-ridge",
            LineType::HighlightValley => "highlight-valley",
            LineType::SuggestiveHighlight => "suggestive-highlight",
            LineType::K0 => "parabolic",
            LineType::H0 => "mean-zero",
            LineType::Dwkr => "dwkr-threshold",
            LineType::Isophote => "isophote",
            LineType::Topo => "topographic",
            LineType::Silhouette => "silhouette",
            LineType::Crease => "crease",
            LineType::Material => "material",
            LineType::Intersection => "intersection",
        }
    }

    /// Parses a short or long name.
    pub fn parse(name: &str) -> Option<LineType> {
        LineType::ALL
            .into_iter()
            .find(|t| t.short_name() == name || t.long_name() == name)
    }

    /// True for lines made of whole mesh edges (boundaries, creases, material boundaries):
    /// their segments run from vertex to vertex along the edge `Segment::edge[0]`.
    pub const fn lies_on_mesh_edges(self) -> bool {
        matches!(
            self,
            LineType::Boundary | LineType::Crease | LineType::Material
        )
    }

    /// Default stroke width in pixels and sRGB colour, after rtsc's colour scheme (contours and
    /// suggestive contours in black and dark gray as in its plain style).
    pub fn default_style(self) -> (f32, [u8; 3]) {
        match self {
            LineType::Contour => (2.0, [0, 0, 0]),
            LineType::Suggestive => (1.5, [64, 64, 64]),
            LineType::Boundary => (1.5, [40, 80, 200]),
            LineType::Ridge => (2.0, [77, 0, 77]),
            LineType::Valley => (2.0, [128, 77, 51]),
            LineType::ApparentRidge => (2.5, [102, 102, 0]),
            LineType::HighlightRidge | LineType::HighlightValley => (2.0, [128, 0, 0]),
            LineType::SuggestiveHighlight => (2.5, [128, 0, 0]),
            LineType::K0 | LineType::H0 | LineType::Dwkr => (2.0, [255, 0, 0]),
            LineType::Isophote => (1.5, [102, 204, 102]),
            LineType::Topo => (1.0, [128, 128, 128]),
            LineType::Silhouette => (4.0, [0, 0, 0]),
            LineType::Crease => (1.5, [0, 0, 0]),
            LineType::Material => (1.5, [0, 110, 110]),
            LineType::Intersection => (1.5, [200, 40, 40]),
        }
    }
}

/// A set of line types, one bit per type id.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct LineSet(u32);

impl LineSet {
    /// No line types.
    pub const EMPTY: LineSet = LineSet(0);

    /// rtsc's default drawing: occluding contours, suggestive contours and boundaries.
    pub const DEFAULT: LineSet = LineSet(
        1 << LineType::Contour as u32
            | 1 << LineType::Suggestive as u32
            | 1 << LineType::Boundary as u32,
    );

    /// Every line type.
    pub const ALL: LineSet = LineSet((1 << LineType::COUNT) - 1);

    /// The set holding just `kind`.
    pub const fn only(kind: LineType) -> LineSet {
        LineSet(1 << kind as u32)
    }

    /// True if `kind` is in the set.
    pub const fn contains(self, kind: LineType) -> bool {
        self.0 & (1 << kind as u32) != 0
    }

    /// Adds or removes `kind`.
    pub fn set(&mut self, kind: LineType, on: bool) {
        if on {
            self.0 |= 1 << kind as u32;
        } else {
            self.0 &= !(1 << kind as u32);
        }
    }

    /// The set with `kind` added.
    pub const fn with(self, kind: LineType) -> LineSet {
        LineSet(self.0 | 1 << kind as u32)
    }

    /// The set with `kind` removed.
    pub const fn without(self, kind: LineType) -> LineSet {
        LineSet(self.0 & !(1 << kind as u32))
    }

    /// The types in either set.
    pub const fn union(self, other: LineSet) -> LineSet {
        LineSet(self.0 | other.0)
    }

    /// True if no type is in the set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The raw bits (bit `kind as u8` set for each member), as the GPU path uploads them.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// The members, in type-id order.
    pub fn iter(self) -> impl Iterator<Item = LineType> {
        LineType::ALL.into_iter().filter(move |&k| self.contains(k))
    }
}

impl FromIterator<LineType> for LineSet {
    fn from_iter<I: IntoIterator<Item = LineType>>(iter: I) -> Self {
        let mut s = LineSet::EMPTY;
        for k in iter {
            s.set(k, true);
        }
        s
    }
}

/// Marks a segment end that lies inside its face rather than on a mesh edge
/// (an end made by trimming).
pub const NO_EDGE: u32 = u32::MAX;

/// One straight piece of a line inside one triangle, in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// What kind of line this is.
    pub kind: LineType,
    /// Index of the face it was extracted from.
    pub face: u32,
    /// End points, object space.
    pub p: [Vec3; 2],
    /// Mesh edge (index into `Topology::edges`) each end lies on, or [`NO_EDGE`].
    pub edge: [u32; 2],
    /// Opacity at each end, in [0, 1] (1 = fully drawn; suggestive contours fade towards 0).
    pub alpha: [f32; 2],
}

/// The deterministic order of a view's segments that every output is drawn in: by face, then
/// line type ([`LineType`]'s order: contour, suggestive, boundary, ...), keeping the order of
/// `segs` within a face and type (a stable sort). The GPU path returns its segments in this
/// order; applied to the CPU path's output ([`crate::extract::extract_view`], which emits
/// boundaries, contours and suggestive contours in face order per chunk) it gives exactly the
/// GPU path's order, so that both draw the same image.
pub fn sort_segments(segs: &mut [Segment]) {
    segs.sort_by_key(|s| (s.face, s.kind));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_parse_back() {
        for (i, k) in LineType::ALL.into_iter().enumerate() {
            assert_eq!(k as usize, i, "ALL is in type-id order");
            assert_eq!(LineType::from_id(i as u8), Some(k));
            assert_eq!(LineType::parse(k.short_name()), Some(k));
            assert_eq!(LineType::parse(k.long_name()), Some(k));
            for j in LineType::ALL.into_iter().filter(|&j| j != k) {
                assert_ne!(k.short_name(), j.short_name());
                assert_ne!(k.long_name(), j.long_name());
                assert_ne!(k.short_name(), j.long_name());
            }
        }
        assert_eq!(LineType::from_id(LineType::COUNT as u8), None);
        let mut order = LineType::DRAW_ORDER;
        assert_eq!(order[0], LineType::Silhouette);
        order.sort();
        assert_eq!(order, LineType::ALL, "each type once");
    }

    #[test]
    fn line_set_round_trips() {
        let s: LineSet = [LineType::Ridge, LineType::Contour, LineType::Intersection]
            .into_iter()
            .collect();
        assert_eq!(
            s.iter().collect::<Vec<_>>(),
            [LineType::Contour, LineType::Ridge, LineType::Intersection]
        );
        assert!(s.contains(LineType::Ridge) && !s.contains(LineType::Valley));
        assert_eq!(s.without(LineType::Ridge).with(LineType::Ridge), s);
        assert_eq!(LineSet::ALL.iter().count(), LineType::COUNT);
        assert_eq!(
            LineSet::DEFAULT.iter().collect::<Vec<_>>(),
            [LineType::Contour, LineType::Suggestive, LineType::Boundary]
        );
    }
}
