//! Line types and the segments extraction emits.

use glam::Vec3;

/// A kind of line. The short name (`c`, `sc`, `bdy`) is the one used on the command line and in
/// the `lines` TSV output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum LineType {
    /// Occluding contour: zero set of n·v, trimmed to where κr ≥ 0.
    Contour = 0,
    /// Suggestive contour: zero set of κr where D_w κr > 0 (DeCarlo et al. 2003).
    Suggestive = 1,
    /// Mesh boundary: edges with exactly one adjacent face.
    Boundary = 2,
}

impl LineType {
    /// Every line type, in drawing order.
    pub const ALL: [LineType; 3] = [LineType::Contour, LineType::Suggestive, LineType::Boundary];

    /// Short name used on the command line and in TSV output.
    pub fn short_name(self) -> &'static str {
        match self {
            LineType::Contour => "c",
            LineType::Suggestive => "sc",
            LineType::Boundary => "bdy",
        }
    }

    /// Long, human-readable name (used for SVG layer ids).
    pub fn long_name(self) -> &'static str {
        match self {
            LineType::Contour => "contour",
            LineType::Suggestive => "suggestive",
            LineType::Boundary => "boundary",
        }
    }

    /// Parses a short or long name.
    pub fn parse(name: &str) -> Option<LineType> {
        LineType::ALL
            .into_iter()
            .find(|t| t.short_name() == name || t.long_name() == name)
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
