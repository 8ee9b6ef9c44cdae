//! linedraw-batch: line drawings of many models from many views, made for long runs.
//!
//! The library under `linedraw batch` and the Python package's `linedraw.batch.run`, so that
//! both write the same files. Its parts, in the order a batch uses them:
//!
//! - [`options`]: [`Settings`] — every option of `linedraw render` and `lines`, the image
//!   size, the views and the formats; set by name ([`Settings::set`]), validated
//!   ([`Settings::validate`]), fingerprinted for resuming ([`Settings::fingerprint`]);
//! - [`plan`]: inputs (files, `builtin:NAME`, directories, globs, JSONL/CSV manifests) to an
//!   ordered list of [`plan::Item`]s, and [`plan::shard`] for `--shard K/N`;
//! - [`names`]: safe, deterministic folder names that never leave the output folder;
//! - [`views`]: view sets ([`views::fibonacci`], [`views::grid`], [`views::orbit`]) to
//!   cameras ([`views::camera`]) and their OpenGL-style matrices;
//! - [`run`]: one model's views ([`run::run_item`]) and a whole batch ([`run::run_batch`]);
//! - [`npz`]: the lines of a view as a NumPy `.npz` (hand-written stored zip);
//! - [`index`]: the row of each drawing ([`index::Row`]) and `index.jsonl`.
//!
//! Layout: `OUTDIR/MODEL/v000.png` (and `.svg`, `.pdf`, `.npz` as asked), the drawing's row
//! `OUTDIR/MODEL/v000.json` (written last: it marks the drawing finished) and
//! `OUTDIR/index.jsonl`, one row a drawing in plan order.
//!
//! # Example: two views of a built-in shape as SVG and lines
//!
//! ```
//! use linedraw_batch::{Settings, index::Status, plan, run};
//!
//! let out = std::env::temp_dir().join(format!("linedraw-batch-doc-{}", std::process::id()));
//! let mut settings = Settings::DEFAULT;
//! settings.set("size", "160x120")?;
//! settings.set("views", "2")?;
//! settings.set("format", "svg,npz")?;
//! settings.validate()?;
//! let items = plan::expand(&["builtin:sphere".to_string()])?;
//! let rows = run::run_item(&items[0], &settings, &out);
//! assert_eq!(rows.len(), 2);
//! assert!(rows.iter().all(|r| r.status == Status::Ok));
//! assert!(out.join("sphere/v001.svg").is_file() && out.join("sphere/v001.npz").is_file());
//! // A rerun keeps the finished drawings.
//! let again = run::run_item(&items[0], &settings, &out);
//! assert!(again.iter().all(|r| r.status == Status::Skipped && r.resumed));
//! # std::fs::remove_dir_all(&out)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod index;
pub mod names;
pub mod npz;
pub mod options;
pub mod plan;
pub mod run;
pub mod views;

pub use options::{OptionError, Settings};
