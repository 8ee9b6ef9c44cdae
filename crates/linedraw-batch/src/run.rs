//! Drawing: one model's views ([`run_item`]) and a whole batch ([`run_batch`]).
//!
//! A model is loaded and prepared once; its views are drawn in parallel over the one
//! [`Surface`], which is dropped as soon as they are done. Every file is written atomically
//! (a temporary beside it, then renamed), the view's row (`VIEW.json`) last, so that a killed
//! run leaves only whole files and a rerun keeps exactly the drawings that were finished. Two
//! processes drawing the same item at once each rename whole files into place: the outcome is
//! one complete set, never a half-written or doubled file.
//!
//! Nothing here panics on bad input: a missing or malformed model, a view with the eye inside
//! the model, an output path that is a symbolic link, a failed write — each becomes a row with
//! [`Status::Error`] naming the model, the view and what is wrong, and the batch goes on. A
//! panic inside the drawing code (a bug) is caught and recorded the same way.

use crate::index::{CameraRow, Row, Status, Timings};
use crate::names::view_stem;
use crate::npz::lines_npz;
use crate::options::{OptionError, OutputFormat, Settings};
use crate::plan::Item;
use crate::views::{self, ViewSpec};
use linedraw_core::export::{ImageFormat, Visibility, export_image};
use linedraw_core::extract::extract_view;
use linedraw_core::lines::sort_segments;
use linedraw_core::raster::DrawOptions;
use linedraw_core::view::camera::Projection;
use linedraw_core::{Camera, LineType, Surface, View, io, memory};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    let msg = p
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    format!("internal error (a bug; please report it): {msg}")
}

/// The views of `item`: its own (from a manifest) or the settings' view set.
pub fn item_views(item: &Item, settings: &Settings) -> Vec<ViewSpec> {
    item.views
        .clone()
        .unwrap_or_else(|| ViewSpec::from_settings(settings))
}

/// The files of view `view` of `item` under OUTDIR, relative to it, in format order.
pub fn view_files(item: &Item, view: usize, settings: &Settings) -> Vec<String> {
    let stem = view_stem(view);
    settings
        .formats
        .iter()
        .map(|f| format!("{}/{stem}.{}", item.name, f.extension()))
        .collect()
}

/// The size and modification time of the file `spec` names (`BYTES:SECONDS.NANOS` since the
/// Unix epoch), `None` for a built-in shape or a file that cannot be read.
pub fn input_stamp(spec: &str) -> Option<String> {
    if spec.starts_with(io::BUILTIN_PREFIX) {
        return None;
    }
    let m = std::fs::metadata(spec).ok()?;
    let t = m
        .modified()
        .ok()?
        .duration_since(std::time::UNIX_EPOCH)
        .ok()?;
    Some(format!(
        "{}:{}.{:09}",
        m.len(),
        t.as_secs(),
        t.subsec_nanos()
    ))
}

/// A row of `item`'s view `view` before drawing: what the plan knows.
fn base_row(
    item: &Item,
    view: usize,
    spec: &ViewSpec,
    fingerprint: &str,
    input: &Option<String>,
) -> Row {
    let (az, el, d) = match spec {
        ViewSpec::Around {
            view,
            distance_radii,
        } => (
            Some(view.azimuth_deg),
            Some(view.elevation_deg),
            *distance_radii,
        ),
        ViewSpec::Eye { .. } => (None, None, None),
    };
    Row {
        model: item.spec.clone(),
        name: item.name.clone(),
        view,
        status: Status::Error,
        error: None,
        resumed: false,
        settings: fingerprint.to_string(),
        input: input.clone(),
        source: item.source.clone(),
        camera: None,
        azimuth_deg: az,
        elevation_deg: el,
        distance_radii: d,
        counts: BTreeMap::new(),
        segments: 0,
        files: Vec::new(),
        timings: Timings::default(),
        notes: Vec::new(),
    }
}

fn failed(mut row: Row, msg: String) -> Row {
    row.status = Status::Error;
    row.error = Some(msg);
    row
}

/// True if `p` exists as a plain file (a symbolic link does not count).
fn plain_file(p: &Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_file())
}

/// Checks the model's folder `dir`: `Ok(true)` if it is a folder, `Ok(false)` if missing; a
/// symbolic link or a file there is an error, never followed.
fn check_dir(dir: &Path) -> Result<bool, String> {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => Err(format!(
            "{}: is a symbolic link; refusing to write through it (outputs stay inside the output folder)",
            dir.display()
        )),
        Ok(m) if !m.is_dir() => Err(format!("{}: exists and is not a folder", dir.display())),
        Ok(_) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(format!("{}: {e}", dir.display())),
    }
}

/// Makes the model's folder `dir` if missing (just before its first file is written, so that
/// a model that fails to load leaves no empty folder), checked by [`check_dir`].
fn make_dir(dir: &Path) -> Result<(), String> {
    if check_dir(dir)? {
        return Ok(());
    }
    match std::fs::create_dir(dir) {
        Ok(()) => Ok(()),
        // Another view or process made it meanwhile: check what it is.
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => check_dir(dir).map(|_| ()),
        Err(e) => Err(format!("{}: {e}", dir.display())),
    }
}

/// The finished row of view `view`, if an earlier run left one for the same model and
/// settings, the same input file (size and modification time) and every file in place.
fn finished(
    item: &Item,
    view: usize,
    settings: &Settings,
    fp: &str,
    stamp: &Option<String>,
    dir: &Path,
) -> Option<Row> {
    let json = dir.join(format!("{}.json", view_stem(view)));
    if !plain_file(&json) {
        return None;
    }
    let row = Row::from_json(&std::fs::read_to_string(&json).ok()?).ok()?;
    let files = view_files(item, view, settings);
    let out = dir.parent()?;
    let whole = matches!(row.status, Status::Ok | Status::Skipped)
        && row.settings == fp
        && row.model == item.spec
        && row.input == *stamp
        && row.view == view
        && row.files == files
        && files.iter().all(|f| plain_file(&out.join(f)));
    whole.then_some(Row {
        status: Status::Skipped,
        resumed: true,
        ..row
    })
}

/// Draws every view of `item` with `settings` into `out` (created if missing): files
/// `out/NAME/vNNN.{png,svg,pdf,npz}` and the row `out/NAME/vNNN.json`, and returns the rows in
/// view order. Views finished by an earlier run with the same settings are kept (status
/// [`Status::Skipped`]) unless [`Settings::force`]; when all are, the model is not even
/// loaded. Never panics: every failure is an error row (see the module docs). Safe to run
/// again, or twice at once for the same item.
pub fn run_item(item: &Item, settings: &Settings, out: &Path) -> Vec<Row> {
    let fp = settings.fingerprint();
    let specs = item_views(item, settings);
    let stamp = input_stamp(&item.spec);
    let base: Vec<Row> = specs
        .iter()
        .enumerate()
        .map(|(i, s)| base_row(item, i, s, &fp, &stamp))
        .collect();
    let all_failed = |msg: String| -> Vec<Row> {
        base.iter()
            .map(|r| failed(r.clone(), msg.clone()))
            .collect()
    };
    if let Some(e) = &item.error {
        return all_failed(e.clone());
    }
    if let Err(e) = settings.validate() {
        return all_failed(format!("bad settings: {e}"));
    }
    let opts = match settings.draw_options() {
        Ok(o) => o,
        Err(e) => return all_failed(format!("bad settings: {e}")),
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        return all_failed(format!("{}: {e}", out.display()));
    }
    let dir = out.join(&item.name);
    match check_dir(&dir) {
        Err(e) => return all_failed(e),
        // What a killed earlier run left half written goes; it never counts as an output.
        Ok(true) => {
            let _ = linedraw_core::output::remove_stale_temporaries(&dir);
        }
        Ok(false) => {}
    }
    let mut rows: Vec<Option<Row>> = (0..specs.len())
        .map(|i| {
            (!settings.force)
                .then(|| finished(item, i, settings, &fp, &stamp, &dir))
                .flatten()
        })
        .collect();
    let pending: Vec<usize> = (0..specs.len()).filter(|&i| rows[i].is_none()).collect();
    if pending.is_empty() {
        return rows.into_iter().flatten().collect();
    }
    let with_source = |msg: String| match &item.source {
        Some(s) => format!("{s}: {msg}"),
        None => msg,
    };
    let t0 = Instant::now();
    let loaded = catch_unwind(|| io::load_spec_with_report(&item.spec));
    let load_ms = ms(t0);
    let (mesh, notes) = match loaded {
        Ok(Ok((_, mesh, report))) => (mesh, report.notes),
        Ok(Err(e)) => {
            for &i in &pending {
                rows[i] = Some(failed(base[i].clone(), with_source(e.to_string())));
            }
            return rows.into_iter().flatten().collect();
        }
        Err(p) => {
            let msg = with_source(format!("{}: loading: {}", item.spec, panic_text(p)));
            for &i in &pending {
                rows[i] = Some(failed(base[i].clone(), msg.clone()));
            }
            return rows.into_iter().flatten().collect();
        }
    };
    let t1 = Instant::now();
    let surf = match catch_unwind(AssertUnwindSafe(|| Surface::prepare(mesh))) {
        Ok(s) => s,
        Err(p) => {
            let msg = with_source(format!("{}: preparing: {}", item.spec, panic_text(p)));
            for &i in &pending {
                rows[i] = Some(failed(base[i].clone(), msg.clone()));
            }
            return rows.into_iter().flatten().collect();
        }
    };
    let prepare_ms = ms(t1);
    // Exact visibility builds a ray-casting hierarchy beside the surface: refused here, with
    // the reason in the index, where it would not fit (not aborted while drawing).
    let exact = settings.vector.visibility == Visibility::Exact
        && settings
            .formats
            .iter()
            .any(|f| matches!(f, OutputFormat::Svg | OutputFormat::Pdf));
    if exact
        && let Err(e) = memory::check_visibility(
            Path::new(&item.spec),
            surf.vertex_count(),
            surf.face_count(),
            true,
        )
    {
        for &i in &pending {
            rows[i] = Some(failed(base[i].clone(), with_source(e.to_string())));
        }
        return rows.into_iter().flatten().collect();
    }
    let ctx = ViewContext {
        item,
        settings,
        opts: &opts,
        surf: &surf,
        dir: &dir,
        out,
        load_ms,
        prepare_ms,
        notes: &notes,
    };
    let drawn: Vec<(usize, Row)> = pending
        .par_iter()
        .map(|&i| {
            let row = base[i].clone();
            let r = match catch_unwind(AssertUnwindSafe(|| ctx.draw(i, &specs[i], row.clone()))) {
                Ok(r) => r,
                Err(p) => failed(
                    row,
                    with_source(format!("{}: view {i}: {}", item.spec, panic_text(p))),
                ),
            };
            (i, r)
        })
        .collect();
    drop(surf);
    for (i, r) in drawn {
        rows[i] = Some(r);
    }
    rows.into_iter().flatten().collect()
}

/// What every view of one model shares.
struct ViewContext<'a> {
    item: &'a Item,
    settings: &'a Settings,
    opts: &'a DrawOptions,
    surf: &'a Surface,
    dir: &'a Path,
    out: &'a Path,
    load_ms: f64,
    prepare_ms: f64,
    notes: &'a [String],
}

impl ViewContext<'_> {
    /// Draws and writes view `i`; its row (the files, then `VIEW.json`).
    fn draw(&self, i: usize, spec: &ViewSpec, mut row: Row) -> Row {
        let s = self.settings;
        let item = self.item;
        let fail = |row: Row, msg: String| {
            let msg = match &item.source {
                Some(src) => format!("{src}: {}: view {i}: {msg}", item.spec),
                None => format!("{}: view {i}: {msg}", item.spec),
            };
            failed(row, msg)
        };
        row.notes = self.notes.to_vec();
        row.timings.load_ms = self.load_ms;
        row.timings.prepare_ms = self.prepare_ms;
        let b = self.surf.bsphere();
        row.distance_radii = row.distance_radii.or(match spec {
            ViewSpec::Around { .. } => Some(s.distance_radii),
            ViewSpec::Eye { .. } => None,
        });
        let cam = match views::camera(self.surf, spec, s) {
            Ok(c) => c,
            Err(e) => return fail(row, e.to_string()),
        };
        if let ViewSpec::Eye { .. } = spec {
            row.distance_radii = Some(cam.eye.distance(b.center) / b.radius);
        }
        row.camera = Some(camera_row(&cam, b.center, b.radius));
        let t = Instant::now();
        let view = View::from_camera(&cam, b.center, s.light);
        let mut segs = extract_view(self.surf, &view, s.fields, &s.extract);
        sort_segments(&mut segs);
        row.timings.extract_ms = ms(t);
        let mut counts = [0u64; LineType::COUNT];
        for seg in &segs {
            counts[seg.kind as usize] += 1;
        }
        row.counts = s
            .extract
            .lines
            .iter()
            .map(|k| (k.short_name().to_string(), counts[k as usize]))
            .collect();
        row.segments = segs.len() as u64;
        let t = Instant::now();
        let mut files = Vec::new();
        for f in s.formats.iter() {
            let bytes = match f {
                OutputFormat::Npz => {
                    let c = row.camera.as_ref().expect("set above");
                    let m = |r: &[[f32; 4]; 4]| glam::Mat4::from_cols_array_2d(r).transpose();
                    lines_npz(
                        &segs,
                        &m(&c.view_matrix),
                        &m(&c.projection_matrix),
                        (cam.width, cam.height),
                    )
                    .map_err(|e| e.to_string())
                }
                f => {
                    let format = match f {
                        OutputFormat::Png => ImageFormat::Png,
                        OutputFormat::Svg => ImageFormat::Svg,
                        _ => ImageFormat::Pdf,
                    };
                    export_image(self.surf, &segs, &cam, self.opts, &s.vector, format)
                        .map(|e| e.bytes)
                        .map_err(|e| e.to_string())
                }
            };
            match bytes {
                Ok(b) => files.push((f, b)),
                Err(e) => return fail(row, format!("{}: {e}", f.extension())),
            }
        }
        row.timings.draw_ms = ms(t);
        let t = Instant::now();
        let names = view_files(item, i, s);
        if let Err(e) = make_dir(self.dir) {
            return fail(row, e);
        }
        for ((_, bytes), rel) in files.iter().zip(&names) {
            if let Err(e) = write_file(&self.out.join(rel), bytes) {
                return fail(row, e);
            }
        }
        row.files = names;
        row.status = Status::Ok;
        row.timings.write_ms = ms(t);
        let json = self.dir.join(format!("{}.json", view_stem(i)));
        let mut text = row.to_json();
        text.push('\n');
        if let Err(e) = write_file(&json, text.as_bytes()) {
            return fail(row, e);
        }
        row
    }
}

/// Writes `bytes` to `path` atomically; a symbolic link at `path` is refused.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(format!(
            "{}: is a symbolic link; refusing to replace it",
            path.display()
        ));
    }
    linedraw_core::output::write_atomic(path, bytes).map_err(|e| e.to_string())
}

/// The index row's camera: eye, target, up, field of view, size, clip range and matrices.
pub fn camera_row(cam: &Camera, center: glam::Vec3, radius: f32) -> CameraRow {
    let (near, far) = views::near_far(cam, center, radius);
    CameraRow {
        eye: cam.eye.to_array(),
        target: cam.target.to_array(),
        up: cam.up.to_array(),
        fov_y_deg: views::fov_y_deg(cam),
        ortho: matches!(cam.projection, Projection::Orthographic { .. }),
        ortho_height: match cam.projection {
            Projection::Orthographic { height } => Some(height),
            Projection::Perspective { .. } => None,
        },
        width: cam.width,
        height: cam.height,
        near,
        far,
        view_matrix: views::rows(&views::view_matrix(cam)),
        projection_matrix: views::rows(&views::projection_matrix(cam, near, far)),
    }
}

/// Why a batch could not start.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The settings are invalid.
    #[error("{0}")]
    Settings(#[from] OptionError),
    /// The output folder cannot be made or is not a folder.
    #[error("{path}: cannot use it as the output folder: {message}")]
    OutDir {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The index could not be written.
    #[error(transparent)]
    Index(#[from] linedraw_core::WriteError),
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
}

/// What a batch did.
#[derive(Debug)]
pub struct BatchReport {
    /// Every row, in plan order (item by item, view by view).
    pub rows: Vec<Row>,
    /// The index file written.
    pub index: PathBuf,
    /// Rows with [`Status::Error`].
    pub failed: usize,
}

/// Draws `items` (a plan, or one shard of it: [`crate::plan::shard`]) into `out` and writes
/// the index ([`crate::index::write`], named for `shard`). Models run in parallel, as many
/// at once as the current rayon pool has threads (so at most that many prepared surfaces
/// are held), each model's views in parallel too. `on_model` is called (from a worker
/// thread) with each model's rows as it finishes, for progress. Fails only when the batch
/// cannot start or its index cannot be written; a drawing's failure is its row's.
pub fn run_batch(
    items: &[Item],
    settings: &Settings,
    out: &Path,
    shard: Option<(u32, u32)>,
    on_model: &(dyn Fn(&Item, &[Row]) + Sync),
) -> Result<BatchReport, BatchError> {
    settings.validate()?;
    let out_err = |message: String| BatchError::OutDir {
        path: out.to_path_buf(),
        message,
    };
    std::fs::create_dir_all(out).map_err(|e| out_err(e.to_string()))?;
    if !out.is_dir() {
        return Err(out_err("not a folder".into()));
    }
    let threads = rayon::current_num_threads().max(1);
    // A pool of its own, entered from `workers` plain threads, one model each: at most
    // `workers` models are loaded at once, however rayon steals work inside a model.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BatchError::Threads(e.to_string()))?;
    let workers = threads.min(items.len()).max(1);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Vec<Row>>>> = Mutex::new(vec![None; items.len()]);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(k) else { break };
                    let rows = pool.install(|| run_item(item, settings, out));
                    on_model(item, &rows);
                    results.lock().unwrap_or_else(|p| p.into_inner())[k] = Some(rows);
                }
            });
        }
    });
    let rows: Vec<Row> = results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .flatten()
        .flatten()
        .collect();
    let index = crate::index::write(out, &rows, shard)?;
    let failed = rows.iter().filter(|r| r.failed()).count();
    Ok(BatchReport {
        rows,
        index,
        failed,
    })
}

/// The number of drawings `items` will give with `settings` (for a progress bar).
pub fn drawing_count(items: &[Item], settings: &Settings) -> usize {
    let per_model = ViewSpec::from_settings(settings).len();
    items
        .iter()
        .map(|it| it.views.as_ref().map_or(per_model, Vec::len))
        .sum()
}
