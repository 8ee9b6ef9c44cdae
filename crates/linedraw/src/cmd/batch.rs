//! `linedraw batch`: many models and views into a folder, on [`linedraw_batch`] (the library
//! the Python package calls too, so both write the same files).

use crate::args::*;
use crate::settings::*;
use anyhow::Result;
use linedraw_batch::index::{Row, Status};
use linedraw_batch::options::{DEFAULT_GRID_AZIMUTHS, OptionError, Settings, ViewSet};
use linedraw_batch::plan::{self, Item};
use linedraw_batch::run;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How `batch` ended when not every drawing succeeded: the process's exit code (the number of
/// failed drawings, at most 100; 101 when the batch could not start) and why.
#[derive(Debug)]
pub(crate) struct BatchExit {
    pub(crate) code: u8,
    message: String,
}

impl std::fmt::Display for BatchExit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for BatchExit {}

/// Exit code of a batch that could not start.
const CANNOT_START: u8 = 101;
/// Highest exit code counting failures.
const MAX_FAILURES_CODE: usize = 100;

fn cannot_start(e: impl std::fmt::Display) -> anyhow::Error {
    BatchExit {
        code: CANNOT_START,
        message: e.to_string(),
    }
    .into()
}

/// A settings error named as the command line's flag.
fn option_error(e: OptionError) -> anyhow::Error {
    match e {
        OptionError::Param(p) => flag_error(p),
        OptionError::BadValue { key, message } => {
            anyhow::anyhow!("--{}: {message}", key.replace('_', "-"))
        }
        e => e.into(),
    }
}

/// The batch settings of the flags: the same [`Settings`] the Python keywords fill, validated
/// by [`Settings::validate`].
fn settings_of(a: &BatchArgs) -> Result<Settings> {
    let (fields, extract, light) = line_params(&a.lines)?;
    let mut s = Settings::DEFAULT;
    s.fields = fields;
    s.extract = extract;
    s.light = light;
    s.hidden = hidden_lines(a.style.hidden);
    s.shading = shading(a.style.shading);
    s.contour_width_px = a.style.width;
    s.vector = vector_settings(&a.style.vector)?;
    s.size = a.size;
    s.fov_y_deg = a.fov;
    s.ortho = a.ortho;
    s.formats = a.format;
    s.views = match (a.views, a.azimuths, &a.elevations) {
        (Some(n), _, _) => ViewSet::Fibonacci(n),
        (None, None, None) => Settings::DEFAULT.views,
        (None, az, el) => ViewSet::Grid {
            azimuths: az.unwrap_or(DEFAULT_GRID_AZIMUTHS),
            elevations: el.clone().unwrap_or_else(|| vec![0.0]),
        },
    };
    s.distance_radii = a.distance;
    s.force = a.force;
    s.validate().map_err(option_error)?;
    Ok(s)
}

pub(crate) fn batch(a: BatchArgs) -> Result<()> {
    let settings = settings_of(&a).map_err(|e| cannot_start(format!("{e:#}")))?;
    let items = plan::expand(&a.inputs).map_err(cannot_start)?;
    let planned = items.len();
    let items = match a.shard {
        Some((k, n)) => plan::shard(&items, k, n),
        None => items,
    };
    let total = run::drawing_count(&items, &settings);
    let t0 = Instant::now();
    let bar = std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new(total as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} drawings  {per_sec}  ETA {eta}  {msg}",
            )
            .expect("a valid template"),
        );
        pb.enable_steady_tick(Duration::from_millis(200));
        pb
    });
    if let Some((k, n)) = a.shard {
        let line = format!(
            "shard {k}/{n}: {} of {planned} models, {total} drawings",
            items.len()
        );
        match &bar {
            Some(pb) => pb.println(line),
            None => eprintln!("{line}"),
        }
    }
    let models_done = AtomicUsize::new(0);
    let on_model = |item: &Item, rows: &[Row]| {
        let m = models_done.fetch_add(1, Ordering::Relaxed) + 1;
        let count = |st: Status| rows.iter().filter(|r| r.status == st).count();
        let (ok, kept, bad) = (
            count(Status::Ok),
            count(Status::Skipped),
            count(Status::Error),
        );
        // Each distinct error once (a model that does not load fails all its views alike).
        let mut errors: Vec<&str> = rows.iter().filter_map(|r| r.error.as_deref()).collect();
        errors.dedup();
        match &bar {
            Some(pb) => {
                pb.inc(rows.len() as u64);
                pb.set_message(item.name.clone());
                for e in errors {
                    pb.println(format!("error: {e}"));
                }
            }
            None => {
                for e in errors {
                    eprintln!("error: {e}");
                }
                eprintln!(
                    "[{m}/{}] {}: {ok} drawn, {kept} kept, {bad} failed ({:.1} s)",
                    items.len(),
                    item.name,
                    t0.elapsed().as_secs_f64()
                );
            }
        }
    };
    let report =
        run::run_batch(&items, &settings, &a.output, a.shard, &on_model).map_err(cannot_start)?;
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    let secs = t0.elapsed().as_secs_f64();
    let count = |st: Status| report.rows.iter().filter(|r| r.status == st).count();
    let drawn = count(Status::Ok);
    eprintln!(
        "{drawn} drawn, {} kept, {} failed of {} drawings in {secs:.1} s ({:.1} drawn/s); index {}",
        count(Status::Skipped),
        report.failed,
        report.rows.len(),
        drawn as f64 / secs.max(1e-9),
        report.index.display()
    );
    if report.failed > 0 {
        return Err(BatchExit {
            code: report.failed.min(MAX_FAILURES_CODE) as u8,
            message: format!(
                "{} of {} drawings failed (their rows in {} say why)",
                report.failed,
                report.rows.len(),
                report.index.display()
            ),
        }
        .into());
    }
    Ok(())
}
