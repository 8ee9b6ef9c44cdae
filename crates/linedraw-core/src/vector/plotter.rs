//! Pen-plotter post-processing of [`Stroke`]s: keep or drop faded parts, merge strokes whose
//! ends meet, drop short ones, simplify, and order them to cut pen-up travel.
//!
//! A pen has no opacity: where a line fades (its per-point alpha), each segment is either
//! drawn in full or left out, by [`PlotterOptions::min_alpha`] (see [`plot_order`]). Every
//! stroke that comes out is one pen-down, so a drawing written from them (one path a stroke,
//! as [`crate::export`] writes plotter SVG and PDF) has as many paths as
//! [`PlotReport::after`] counts strokes.
//!
//! Frame: everything is measured in image pixels on (x, y) (origin top-left, y down); depth is
//! carried along but ignored. The pen starts at (0, 0). An open stroke is drawn from its first
//! point to its last; a closed one from its first point around and back to it.

use super::Stroke;
use crate::lines::LineType;
use glam::{Vec2, Vec3};
use std::fmt;
use std::time::{Duration, Instant};

/// Default [`PlotterOptions::min_alpha`]: a segment of a fading line is plotted when its
/// mean alpha is at least one half.
pub const DEFAULT_MIN_ALPHA: f32 = 0.5;

/// Strokes shorter than this (pixels) are always dropped, whatever
/// [`PlotterOptions::min_length_px`] says: they would draw nothing a writer keeps (SVG output
/// drops points closer than 1e-6 px to the previous one).
pub const MIN_DRAWN_PX: f32 = 1e-3;

/// What [`plot_order`] does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotterOptions {
    /// Keep-or-drop rule for fading lines (a pen draws at one opacity): a segment of a stroke
    /// (between consecutive points) is kept when the mean of its two points' alphas is at
    /// least this, and dropped otherwise, cutting the stroke there. Default
    /// [`DEFAULT_MIN_ALPHA`]; 0 keeps everything.
    pub min_alpha: f32,
    /// Open strokes of the same kind and visibility whose end points lie within this distance
    /// (pixels) are joined into one (reversing one when needed; the result keeps the first
    /// one's chain id and qi); an open stroke whose own ends then meet becomes closed. Negative disables merging (0 joins only coincident ends).
    pub merge_tol_px: f32,
    /// Strokes shorter than this (pixels, after merging, closing side included) are dropped.
    pub min_length_px: f32,
    /// Ramer–Douglas–Peucker tolerance (pixels): points whose removal moves the polyline by
    /// at most this much are dropped. 0 or less keeps every point.
    pub simplify_tol_px: f32,
    /// Improve the nearest-neighbour order with 2-opt moves (reversing runs of strokes).
    pub two_opt: bool,
    /// Wall-clock budget for 2-opt over all layers together.
    pub time_limit: Duration,
    /// Most 2-opt passes over a layer.
    pub max_passes: usize,
    /// Nearest stroke ends each stroke end considers as a new neighbour in 2-opt.
    pub neighbours: usize,
}

impl Default for PlotterOptions {
    /// Keep segments of mean alpha 0.5 and more, merge within 0.5 px, drop strokes under 1 px,
    /// simplify within 0.2 px, 2-opt for at most 2 s and 50 passes with 10 neighbours.
    fn default() -> Self {
        PlotterOptions {
            min_alpha: DEFAULT_MIN_ALPHA,
            merge_tol_px: 0.5,
            min_length_px: 1.0,
            simplify_tol_px: 0.2,
            two_opt: true,
            time_limit: Duration::from_secs(2),
            max_passes: 50,
            neighbours: 10,
        }
    }
}

/// Pen statistics of strokes plotted in order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PenStats {
    /// Total drawing length, pixels ([`Stroke::length`] summed).
    pub pen_down_px: f64,
    /// Total travel with the pen up, pixels: from (0, 0) to the first stroke's start, then
    /// from each stroke's end (its first point again when closed) to the next one's start.
    pub pen_up_px: f64,
    /// Number of strokes.
    pub strokes: usize,
}

/// What [`plot_order`] changed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlotReport {
    /// Statistics of the strokes as given, in the given order, after the faded parts were
    /// dropped ([`PlotterOptions::min_alpha`]).
    pub before: PenStats,
    /// Statistics of the strokes returned, in the returned order.
    pub after: PenStats,
    /// Strokes absorbed into others by merging.
    pub merged: usize,
    /// Strokes dropped as shorter than [`PlotterOptions::min_length_px`] (or empty).
    pub dropped: usize,
    /// Points removed by simplification.
    pub points_removed: usize,
    /// Faded runs (maximal runs of segments below [`PlotterOptions::min_alpha`]) left out.
    pub faded: usize,
}

impl fmt::Display for PlotReport {
    /// A small table: strokes, pen-down and pen-up length before and after, then the counts.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<8} {:>9} {:>14} {:>14}",
            "", "strokes", "pen-down px", "pen-up px"
        )?;
        for (name, s) in [("before", &self.before), ("after", &self.after)] {
            writeln!(
                f,
                "{:<8} {:>9} {:>14.1} {:>14.1}",
                name, s.strokes, s.pen_down_px, s.pen_up_px
            )?;
        }
        write!(
            f,
            "merged {}, dropped {}, points removed {}, faded parts left out {}",
            self.merged, self.dropped, self.points_removed, self.faded
        )
    }
}

fn xy(p: Vec3) -> Vec2 {
    p.truncate()
}

/// Where the pen goes down for a stroke.
fn start_of(s: &Stroke) -> Vec2 {
    xy(s.points[0])
}

/// Where the pen comes up after a stroke (its first point when closed).
fn end_of(s: &Stroke) -> Vec2 {
    if s.closed {
        xy(s.points[0])
    } else {
        xy(s.points[s.points.len() - 1])
    }
}

/// Pen statistics of plotting `strokes` in order, starting from (0, 0). Strokes without points
/// are skipped.
pub fn pen_stats(strokes: &[Stroke]) -> PenStats {
    let mut st = PenStats::default();
    let mut at = Vec2::ZERO;
    for s in strokes.iter().filter(|s| !s.points.is_empty()) {
        st.pen_down_px += s.length() as f64;
        st.pen_up_px += at.distance(start_of(s)) as f64;
        at = end_of(s);
        st.strokes += 1;
    }
    st
}

/// Pen layers in plotting order: contour visible, contour hidden, suggestive visible, ...
fn layer_index(kind: LineType, visible: bool) -> usize {
    kind as usize * 2 + usize::from(!visible)
}

/// Post-processes strokes for a pen plotter and orders them.
///
/// First, strokes are cut where they fade: segments whose mean alpha is below
/// [`PlotterOptions::min_alpha`] are left out (a NaN or missing alpha counts as 1), a stroke
/// with some left out falls apart into the runs of kept segments (open ones; a closed stroke
/// cut once becomes one open stroke from the cut around), and the report's `before` describes
/// the strokes after this step. Then, per pen layer (one per line type and visibility, plotted in the order contour
/// visible, contour hidden, suggestive visible, suggestive hidden, boundary visible, boundary
/// hidden): drop non-finite points; merge strokes whose ends meet within
/// [`PlotterOptions::merge_tol_px`] (the joined point is kept once if the ends coincide, both
/// otherwise, so the gap gets drawn); drop strokes shorter than
/// [`PlotterOptions::min_length_px`] (and always those shorter than [`MIN_DRAWN_PX`]); simplify each with Ramer–Douglas–Peucker (closed strokes
/// as loops; alpha and depth kept at kept points); order greedily by nearest start (open
/// strokes may be reversed, closed ones rotated to start at any point), using a uniform grid;
/// then 2-opt with run reversal over neighbour lists until no move helps, the pass cap or the
/// time limit. The travel between layers is part of the cost, so 2-opt never makes the total
/// pen-up travel longer than the nearest-neighbour order.
pub fn plot_order(strokes: Vec<Stroke>, opts: &PlotterOptions) -> (Vec<Stroke>, PlotReport) {
    let deadline = Instant::now() + opts.time_limit;
    let (strokes, faded) = keep_opaque(strokes, opts.min_alpha);
    let mut report = PlotReport {
        before: pen_stats(&strokes),
        faded,
        ..PlotReport::default()
    };
    let mut layers: Vec<Vec<Stroke>> = vec![Vec::new(); 6];
    for mut s in strokes {
        let n0 = s.points.len();
        let mut alpha = Vec::with_capacity(n0);
        let mut pts = Vec::with_capacity(n0);
        for (i, p) in s.points.iter().enumerate() {
            if p.is_finite() {
                pts.push(*p);
                alpha.push(s.alpha.get(i).copied().unwrap_or(1.0));
            }
        }
        s.points = pts;
        s.alpha = alpha;
        if s.points.is_empty() {
            report.dropped += 1;
            continue;
        }
        layers[layer_index(s.kind, s.visible)].push(s);
    }
    for layer in layers.iter_mut() {
        if opts.merge_tol_px >= 0.0 {
            let (merged, absorbed) = merge(std::mem::take(layer), opts.merge_tol_px);
            *layer = merged;
            report.merged += absorbed;
        }
        let before = layer.len();
        let min = if opts.min_length_px.is_nan() {
            MIN_DRAWN_PX
        } else {
            opts.min_length_px.max(MIN_DRAWN_PX)
        };
        layer.retain(|s| s.length() >= min);
        report.dropped += before - layer.len();
        if opts.simplify_tol_px > 0.0 {
            for s in layer.iter_mut() {
                report.points_removed += simplify(s, opts.simplify_tol_px);
            }
        }
    }

    // Nearest neighbour, layer after layer.
    let mut orders: Vec<Vec<Oriented>> = Vec::with_capacity(6);
    let mut at = Vec2::ZERO;
    for layer in &layers {
        let ord = nearest_neighbour(layer, at);
        if let Some(last) = ord.last() {
            at = last.exit;
        }
        orders.push(ord);
    }
    if opts.two_opt {
        let mut at = Vec2::ZERO;
        for l in 0..orders.len() {
            let next = orders[l + 1..]
                .iter()
                .find_map(|o| o.first())
                .map(|o| o.entry);
            two_opt(&mut orders[l], at, next, opts, deadline);
            if let Some(last) = orders[l].last() {
                at = last.exit;
            }
        }
    }

    let mut out = Vec::with_capacity(layers.iter().map(Vec::len).sum());
    for (layer, ord) in layers.into_iter().zip(orders) {
        let mut slots: Vec<Option<Stroke>> = layer.into_iter().map(Some).collect();
        for o in ord {
            let mut s = slots[o.stroke].take().expect("each stroke ordered once");
            if s.closed {
                s.points.rotate_left(o.start);
                s.alpha.rotate_left(o.start);
            } else if o.reversed ^ o.flipped {
                s.points.reverse();
                s.alpha.reverse();
            }
            out.push(s);
        }
    }
    report.after = pen_stats(&out);
    (out, report)
}

/// The fade rule of [`plot_order`]: the runs of segments of mean alpha at least `min_alpha`,
/// and how many runs of segments below it were left out. Strokes without a faded segment (and
/// strokes of fewer than two points) are returned unchanged.
fn keep_opaque(strokes: Vec<Stroke>, min_alpha: f32) -> (Vec<Stroke>, usize) {
    let mut out = Vec::with_capacity(strokes.len());
    let mut faded = 0;
    for s in strokes {
        let n = s.points.len();
        let nseg = if s.closed { n } else { n.saturating_sub(1) };
        let alpha = |i: usize| match s.alpha.get(i) {
            Some(a) if !a.is_nan() => *a,
            _ => 1.0,
        };
        let keep: Vec<bool> = (0..nseg)
            .map(|k| 0.5 * (alpha(k) + alpha((k + 1) % n)) >= min_alpha)
            .collect();
        if n < 2 || keep.iter().all(|&k| k) {
            out.push(s);
            continue;
        }
        // A closed stroke is walked from the start of a kept run, so that no run wraps around
        // the walk's start.
        let start = if s.closed {
            (0..nseg)
                .find(|&k| keep[k] && !keep[(k + nseg - 1) % nseg])
                .unwrap_or(0)
        } else {
            0
        };
        let mut run: Option<Stroke> = None;
        for j in 0..nseg {
            let k = (start + j) % nseg;
            let next = (k + 1) % n;
            if !keep[k] {
                if j == 0 || keep[(k + nseg - 1) % nseg] {
                    faded += 1;
                }
                out.extend(run.take());
                continue;
            }
            let r = run.get_or_insert_with(|| Stroke {
                kind: s.kind,
                chain: s.chain,
                visible: s.visible,
                qi: s.qi,
                closed: false,
                points: vec![s.points[k]],
                alpha: vec![alpha(k)],
            });
            r.points.push(s.points[next]);
            r.alpha.push(alpha(next));
        }
        out.extend(run);
    }
    (out, faded)
}

/// Joins open strokes whose ends meet within `tol` (see [`plot_order`]). Returns the strokes and
/// how many were absorbed.
fn merge(strokes: Vec<Stroke>, tol: f32) -> (Vec<Stroke>, usize) {
    let cell = tol.max(1.0);
    let key = |p: Vec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<(usize, bool)>> =
        std::collections::HashMap::new();
    for (i, s) in strokes.iter().enumerate() {
        if s.closed {
            continue;
        }
        grid.entry(key(start_of(s))).or_default().push((i, false));
        grid.entry(key(end_of(s))).or_default().push((i, true));
    }
    let mut used = vec![false; strokes.len()];
    let tol2 = tol * tol;
    // The unused open stroke end nearest to p within tol: (stroke, is its last point).
    let find = |p: Vec2, used: &[bool]| -> Option<(usize, bool)> {
        let (kx, ky) = key(p);
        let mut best: Option<(f32, usize, bool)> = None;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let Some(v) = grid.get(&(kx + dx, ky + dy)) else {
                    continue;
                };
                for &(j, last) in v {
                    if used[j] {
                        continue;
                    }
                    let s = &strokes[j];
                    let q = if last { end_of(s) } else { start_of(s) };
                    let d = p.distance_squared(q);
                    if d <= tol2 && best.is_none_or(|b| (d, j) < (b.0, b.1)) {
                        best = Some((d, j, last));
                    }
                }
            }
        }
        best.map(|b| (b.1, b.2))
    };
    let mut out = Vec::new();
    let mut absorbed = 0;
    for i in 0..strokes.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut cur = strokes[i].clone();
        if !cur.closed {
            let mut flipped = false;
            for _side in 0..2 {
                while let Some((j, last)) = find(end_of(&cur), &used) {
                    used[j] = true;
                    absorbed += 1;
                    let s = &strokes[j];
                    let mut pts = s.points.clone();
                    let mut alpha = s.alpha.clone();
                    alpha.resize(pts.len(), 1.0);
                    if last {
                        pts.reverse();
                        alpha.reverse();
                    }
                    cur.alpha.resize(cur.points.len(), 1.0);
                    let skip = usize::from(xy(pts[0]) == end_of(&cur));
                    cur.points.extend_from_slice(&pts[skip..]);
                    cur.alpha.extend_from_slice(&alpha[skip..]);
                }
                cur.points.reverse();
                cur.alpha.reverse();
                flipped = !flipped;
            }
            debug_assert!(!flipped);
            let n = cur.points.len();
            if n >= 3 && start_of(&cur).distance_squared(end_of(&cur)) <= tol2 {
                if xy(cur.points[0]) == xy(cur.points[n - 1]) {
                    cur.points.pop();
                    cur.alpha.truncate(cur.points.len());
                }
                cur.closed = cur.points.len() >= 3;
            }
        }
        out.push(cur);
    }
    (out, absorbed)
}

/// Distance from p to the segment a-b.
fn seg_dist(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + d * t)
}

/// Ramer–Douglas–Peucker on a stroke in place; returns how many points were removed.
fn simplify(s: &mut Stroke, tol: f32) -> usize {
    let n = s.points.len();
    if n < 3 {
        return 0;
    }
    // For a closed stroke, simplify the loop as two open halves: from the first point to the
    // farthest one and back to the first.
    let (ext, spans): (Vec<Vec2>, Vec<(usize, usize)>) = if s.closed {
        let p0 = xy(s.points[0]);
        let k = (1..n)
            .max_by(|&a, &b| {
                p0.distance_squared(xy(s.points[a]))
                    .total_cmp(&p0.distance_squared(xy(s.points[b])))
            })
            .unwrap_or(1);
        let mut ext: Vec<Vec2> = s.points.iter().map(|&p| xy(p)).collect();
        ext.push(p0);
        (ext, vec![(0, k), (k, n)])
    } else {
        (s.points.iter().map(|&p| xy(p)).collect(), vec![(0, n - 1)])
    };
    let mut keep = vec![false; ext.len()];
    let mut stack = spans;
    for &(a, b) in &stack {
        keep[a] = true;
        keep[b] = true;
    }
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut far, mut fd) = (a, -1.0f32);
        for (i, &p) in ext.iter().enumerate().take(b).skip(a + 1) {
            let d = seg_dist(p, ext[a], ext[b]);
            if d > fd {
                (far, fd) = (i, d);
            }
        }
        if fd > tol {
            keep[far] = true;
            stack.push((a, far));
            stack.push((far, b));
        }
    }
    keep.truncate(n);
    let has_alpha = s.alpha.len() == n;
    let mut k = keep.iter();
    s.points.retain(|_| *k.next().unwrap());
    if has_alpha {
        let mut k = keep.iter();
        s.alpha.retain(|_| *k.next().unwrap());
    }
    n - s.points.len()
}

/// A stroke placed in the plotting order of its layer.
#[derive(Clone, Copy, Debug)]
struct Oriented {
    /// Index in the layer.
    stroke: usize,
    /// Nearest neighbour drew the open stroke from its last point.
    reversed: bool,
    /// 2-opt reversed it (again) afterwards.
    flipped: bool,
    /// Closed stroke: index of the point it starts (and ends) at.
    start: usize,
    /// Where the pen goes down and where it comes up.
    entry: Vec2,
    exit: Vec2,
}

impl Oriented {
    fn flip(&mut self) {
        self.flipped = !self.flipped;
        std::mem::swap(&mut self.entry, &mut self.exit);
    }
}

/// A grid entry: a point, its stroke and the point's index in the stroke.
type Entry = (Vec2, u32, u32);

/// A uniform grid of stroke points over a bounding box.
struct Grid {
    min: Vec2,
    cell: f32,
    nx: i64,
    ny: i64,
    cells: Vec<Vec<Entry>>,
}

impl Grid {
    /// A grid over the entries' bounding box and `extra`, about two entries per cell.
    fn new(entries: &[Entry], extra: Vec2) -> Grid {
        let (mut lo, mut hi) = (extra, extra);
        for e in entries {
            lo = lo.min(e.0);
            hi = hi.max(e.0);
        }
        let size = (hi - lo).max(Vec2::splat(1e-3));
        let cell = (size.x * size.y / entries.len().max(1) as f32 * 2.0)
            .sqrt()
            .max(size.x.max(size.y) / 2048.0)
            .max(1e-3);
        let nx = ((size.x / cell).floor() as i64 + 1).max(1);
        let ny = ((size.y / cell).floor() as i64 + 1).max(1);
        let mut g = Grid {
            min: lo,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); (nx * ny) as usize],
        };
        for &e in entries {
            let c = g.cell_of(e.0);
            g.cells[c].push(e);
        }
        g
    }

    fn coords(&self, p: Vec2) -> (i64, i64) {
        let q = (p - self.min) / self.cell;
        (
            (q.x.floor() as i64).clamp(0, self.nx - 1),
            (q.y.floor() as i64).clamp(0, self.ny - 1),
        )
    }

    fn cell_of(&self, p: Vec2) -> usize {
        let (x, y) = self.coords(p);
        (y * self.nx + x) as usize
    }

    /// Calls `f` on every entry of the cells at Chebyshev distance `r` from (cx, cy).
    fn ring(&self, cx: i64, cy: i64, r: i64, mut f: impl FnMut(&Entry)) {
        let (y0, y1) = ((cy - r).max(0), (cy + r).min(self.ny - 1));
        for y in y0..=y1 {
            let full_row = y == cy - r || y == cy + r;
            let step = if full_row { 1 } else { (2 * r).max(1) };
            let mut x = cx - r;
            while x <= cx + r {
                if x >= 0 && x < self.nx {
                    self.cells[(y * self.nx + x) as usize]
                        .iter()
                        .for_each(&mut f);
                }
                x += step;
            }
        }
    }

    /// The `k` entries nearest to p (fewer if there are fewer) for which `accept` holds, nearest
    /// first; ties go to the lower (stroke, index).
    fn k_nearest(&self, p: Vec2, k: usize, accept: impl Fn(&Entry) -> bool) -> Vec<Entry> {
        let (cx, cy) = self.coords(p);
        let mut best: Vec<(f32, u32, u32, Vec2)> = Vec::with_capacity(k + 1);
        if k == 0 {
            return Vec::new();
        }
        for r in 0..=self.nx.max(self.ny) {
            self.ring(cx, cy, r, |e| {
                if !accept(e) {
                    return;
                }
                let cand = (p.distance_squared(e.0), e.1, e.2, e.0);
                if best.len() == k {
                    let w = best[k - 1];
                    if (cand.0, cand.1, cand.2) >= (w.0, w.1, w.2) {
                        return;
                    }
                    best.pop();
                }
                let at = best.partition_point(|b| (b.0, b.1, b.2) < (cand.0, cand.1, cand.2));
                best.insert(at, cand);
            });
            // Every cell not yet visited is at least r cells away from the query's cell.
            let bound = r as f32 * self.cell;
            if best.len() == k && best[k - 1].0 <= bound * bound {
                break;
            }
        }
        best.into_iter().map(|b| (b.3, b.1, b.2)).collect()
    }

    /// Removes every entry of stroke `s` at the given points.
    fn remove(&mut self, s: u32, points: impl Iterator<Item = Vec2>) {
        let mut cells: Vec<usize> = points.map(|p| self.cell_of(p)).collect();
        cells.sort_unstable();
        cells.dedup();
        for c in cells {
            self.cells[c].retain(|e| e.1 != s);
        }
    }
}

/// Greedy nearest-neighbour order of one layer starting from `from`: repeatedly the stroke
/// with the nearest possible starting point (either end of an open stroke, any point of a
/// closed one).
fn nearest_neighbour(layer: &[Stroke], from: Vec2) -> Vec<Oriented> {
    let mut entries: Vec<Entry> = Vec::new();
    for (i, s) in layer.iter().enumerate() {
        let n = s.points.len();
        if s.closed {
            entries.extend(
                s.points
                    .iter()
                    .enumerate()
                    .map(|(k, &p)| (xy(p), i as u32, k as u32)),
            );
        } else {
            entries.push((xy(s.points[0]), i as u32, 0));
            if n > 1 {
                entries.push((xy(s.points[n - 1]), i as u32, (n - 1) as u32));
            }
        }
    }
    let mut grid = Grid::new(&entries, from);
    let mut at = from;
    let mut out = Vec::with_capacity(layer.len());
    for _ in 0..layer.len() {
        let Some(&(p, si, k)) = grid.k_nearest(at, 1, |_| true).first() else {
            break;
        };
        let s = &layer[si as usize];
        let n = s.points.len();
        let o = if s.closed {
            Oriented {
                stroke: si as usize,
                reversed: false,
                flipped: false,
                start: k as usize,
                entry: p,
                exit: p,
            }
        } else {
            let reversed = k as usize == n - 1 && n > 1;
            let other = if reversed {
                xy(s.points[0])
            } else {
                xy(s.points[n - 1])
            };
            Oriented {
                stroke: si as usize,
                reversed,
                flipped: false,
                start: 0,
                entry: p,
                exit: other,
            }
        };
        if s.closed {
            grid.remove(si, s.points.iter().map(|&q| xy(q)));
        } else {
            grid.remove(si, [xy(s.points[0]), xy(s.points[n - 1])].into_iter());
        }
        at = o.exit;
        out.push(o);
    }
    out
}

/// Improves an order in place with 2-opt moves: reversing the run `i..=j` of strokes (each
/// drawn the other way) replaces the pen-up moves `exit(i-1) → entry(i)` and
/// `exit(j) → entry(j+1)` by `exit(i-1) → exit(j)` and `entry(i) → entry(j+1)`. `from` is
/// where the pen is before the first stroke; `next`, where it must go after the last (the next
/// layer's first entry), if anywhere. Candidate moves: for each stroke end, runs that would
/// bring one of its `neighbours` nearest stroke ends next to it, plus all runs of up to
/// `WINDOW` strokes. Only moves that shorten the travel are made.
fn two_opt(
    ord: &mut [Oriented],
    from: Vec2,
    next: Option<Vec2>,
    opts: &PlotterOptions,
    deadline: Instant,
) {
    const WINDOW: usize = 8;
    const EPS: f64 = 1e-4;
    let n = ord.len();
    if n == 0 {
        return;
    }
    // Stroke ends: 2 * position-independent id + side, side 0 = entry after nearest neighbour.
    let mut ends: Vec<Entry> = Vec::with_capacity(2 * n);
    for (id, o) in ord.iter().enumerate() {
        ends.push((o.entry, id as u32, 0));
        ends.push((o.exit, id as u32, 1));
    }
    // ids: ord[pos[id]] is the stroke that was at position id after nearest neighbour.
    let mut ids: Vec<usize> = (0..n).collect();
    let mut pos: Vec<usize> = (0..n).collect();
    let grid = Grid::new(&ends, from);
    let k = opts.neighbours;
    let near: Vec<Vec<(u32, u32)>> = ends
        .iter()
        .map(|e| {
            grid.k_nearest(e.0, k, |c| c.1 != e.1)
                .into_iter()
                .map(|c| (c.1, c.2))
                .collect()
        })
        .collect();
    let d = |a: Vec2, b: Vec2| a.distance(b) as f64;
    // Current side of an end: 0 if it is its stroke's entry now.
    let is_entry = |ord: &[Oriented], id: u32, side: u32, pos: &[usize]| {
        let o = &ord[pos[id as usize]];
        (side == 0) != o.flipped
    };
    let delta = |ord: &[Oriented], i: usize, j: usize| -> f64 {
        let prev = if i == 0 { from } else { ord[i - 1].exit };
        let after = if j + 1 < n {
            Some(ord[j + 1].entry)
        } else {
            next
        };
        let (si, ej) = (ord[i].entry, ord[j].exit);
        let mut dl = d(prev, ej) - d(prev, si);
        if let Some(a) = after {
            dl += d(si, a) - d(ej, a);
        }
        dl
    };
    let apply = |ord: &mut [Oriented], ids: &mut [usize], pos: &mut [usize], i: usize, j: usize| {
        ord[i..=j].reverse();
        ids[i..=j].reverse();
        for p in i..=j {
            ord[p].flip();
            pos[ids[p]] = p;
        }
    };
    let mut checks = 0u32;
    for _pass in 0..opts.max_passes {
        let mut improved = false;
        for i in 0..n {
            checks += 1;
            if checks.is_multiple_of(256) && Instant::now() >= deadline {
                return;
            }
            // Short runs starting at i.
            for j in i..(i + WINDOW).min(n) {
                if delta(ord, i, j) < -EPS {
                    apply(ord, &mut ids, &mut pos, i, j);
                    improved = true;
                }
            }
            if i == 0 {
                continue;
            }
            // New move exit(i-1) → exit(j): ends near the exit of the stroke at i - 1.
            let id = ids[i - 1];
            let side = u32::from(!ord[i - 1].flipped);
            for &(cid, cside) in &near[2 * id + side as usize] {
                let j = pos[cid as usize];
                if j >= i && !is_entry(ord, cid, cside, &pos) && delta(ord, i, j) < -EPS {
                    apply(ord, &mut ids, &mut pos, i, j);
                    improved = true;
                    break;
                }
            }
            // New move entry(h) → entry(i): ends near the entry of the stroke at i.
            let id = ids[i];
            let side = u32::from(ord[i].flipped);
            for &(cid, cside) in &near[2 * id + side as usize] {
                let h = pos[cid as usize];
                if h < i && is_entry(ord, cid, cside, &pos) && delta(ord, h, i - 1) < -EPS {
                    apply(ord, &mut ids, &mut pos, h, i - 1);
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            break;
        }
    }
}
