//! The plan of a batch: its inputs turned into an ordered list of [`Item`]s (one model each),
//! and a deterministic share of it for one worker ([`shard`]).
//!
//! An input is a mesh file, `builtin:NAME`, a directory (every file a loader reads, found
//! recursively, sorted by path; hidden files and symbolic links to directories skipped), a
//! glob (`models/*.ply`, `**` for any depth) or a manifest:
//!
//! - `.jsonl`: one JSON object a line, `{"path": "bunny.ply", "name": "bunny", "views":
//!   [{"azimuth": 30, "elevation": 10, "distance": 6}, {"eye": [0, 0, 5], "target": [0, 0,
//!   0], "up": [0, 1, 0]}]}`; `name` and `views` optional (the batch's views when absent);
//!   blank lines and lines starting with `#` skipped.
//! - `.csv`: a header naming the columns, of `path` (required), `name`, `azimuth`,
//!   `elevation`, `distance`, `eye`, `target`, `up` (vectors as `x y z` or `x;y;z`); one
//!   view a row, consecutive rows with the same path and name making one item; fields may be
//!   quoted (`"a, b"`, `""` for a quote).
//!
//! Relative paths in a manifest are read against the manifest's folder. A manifest row that
//! cannot be read becomes an item with an [`Item::error`] naming the manifest and its line, so
//! that the batch records it and goes on. Items keep the order of the inputs.

use crate::names::unique_names;
use crate::views::{ViewDir, ViewSpec};
use linedraw_core::io::{BUILTIN_PREFIX, Format};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One model of a batch and its views.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Item {
    /// Position in the whole plan (before sharding), from 0.
    pub index: usize,
    /// What to load: a mesh file's path or `builtin:NAME` ([`linedraw_core::io::load_spec`]).
    pub spec: String,
    /// The model's folder under OUTDIR: a safe name, unique in the plan ([`crate::names`]).
    pub name: String,
    /// The manifest row's own views, else `None` (the batch's views).
    #[serde(default)]
    pub views: Option<Vec<ViewSpec>>,
    /// Where the item came from when a manifest named it: `MANIFEST line N`.
    #[serde(default)]
    pub source: Option<String>,
    /// Why the item cannot be drawn (a bad manifest row); its views become error rows.
    #[serde(default)]
    pub error: Option<String>,
}

impl Item {
    /// The item as one line of JSON (for a remote worker).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("an item serialises")
    }

    /// The item of [`Self::to_json`]'s text.
    pub fn from_json(text: &str) -> Result<Item, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// Why the inputs give no plan.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// No input was given, or the inputs hold no model.
    #[error("no models to draw (give mesh files, builtin:NAME, directories, globs or manifests)")]
    NoInputs,
    /// A glob pattern is malformed.
    #[error("{pattern}: bad glob pattern: {message}")]
    BadGlob {
        /// The pattern.
        pattern: String,
        /// What is wrong.
        message: String,
    },
    /// A glob pattern matches no file.
    #[error("{pattern}: no file matches")]
    NoMatch {
        /// The pattern.
        pattern: String,
    },
    /// A directory or manifest cannot be read.
    #[error("{path}: {source}")]
    Unreadable {
        /// The directory or manifest.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
}

/// An item before naming: spec, raw name, views, source, error.
struct Raw {
    spec: String,
    name: String,
    views: Option<Vec<ViewSpec>>,
    source: Option<String>,
    error: Option<String>,
}

impl Raw {
    fn file(path: &Path) -> Raw {
        Raw {
            spec: path.to_string_lossy().into_owned(),
            name: stem(path),
            views: None,
            source: None,
            error: None,
        }
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned())
}

/// True if a loader reads files with this path's extension.
pub fn is_mesh_file(path: &Path) -> bool {
    Format::from_path(path).is_some()
}

fn is_manifest(path: &Path) -> bool {
    matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("jsonl" | "csv")
    )
}

/// The plan of `inputs`, in their order (see the module docs), each item named
/// ([`unique_names`]) and numbered.
pub fn expand(inputs: &[String]) -> Result<Vec<Item>, PlanError> {
    let mut raw = Vec::new();
    for input in inputs {
        expand_one(input, &mut raw)?;
    }
    if raw.is_empty() {
        return Err(PlanError::NoInputs);
    }
    let names: Vec<_> = raw.iter().map(|r| r.name.clone()).collect();
    let keys: Vec<_> = raw
        .iter()
        .enumerate()
        .map(|(i, r)| format!("{}\u{0}{i}", r.spec))
        .collect();
    let safe = unique_names(&names, &keys);
    Ok(raw
        .into_iter()
        .zip(safe)
        .enumerate()
        .map(|(index, (r, name))| Item {
            index,
            spec: r.spec,
            name,
            views: r.views,
            source: r.source,
            error: r.error,
        })
        .collect())
}

fn expand_one(input: &str, out: &mut Vec<Raw>) -> Result<(), PlanError> {
    if let Some(name) = input.strip_prefix(BUILTIN_PREFIX) {
        out.push(Raw {
            spec: input.to_string(),
            name: name.to_string(),
            views: None,
            source: None,
            error: None,
        });
        return Ok(());
    }
    let path = Path::new(input);
    if path.is_dir() {
        let mut files = Vec::new();
        walk(path, &mut files)?;
        files.sort();
        out.extend(files.iter().map(|f| Raw::file(f)));
        return Ok(());
    }
    if is_manifest(path) {
        return read_manifest(path, out);
    }
    if !path.exists() && input.contains(['*', '?', '[']) {
        // As a shell: `*` does not match a leading dot (hidden files, temporaries).
        let opts = glob::MatchOptions {
            require_literal_leading_dot: true,
            ..glob::MatchOptions::new()
        };
        let matches = glob::glob_with(input, opts).map_err(|e| PlanError::BadGlob {
            pattern: input.to_string(),
            message: e.to_string(),
        })?;
        let mut files: Vec<PathBuf> = matches.filter_map(Result::ok).collect();
        files.sort();
        let before = out.len();
        for f in files {
            if f.is_dir() {
                let mut inner = Vec::new();
                walk(&f, &mut inner)?;
                inner.sort();
                out.extend(inner.iter().map(|f| Raw::file(f)));
            } else if is_manifest(&f) {
                read_manifest(&f, out)?;
            } else if is_mesh_file(&f) {
                out.push(Raw::file(&f));
            }
        }
        if out.len() == before {
            return Err(PlanError::NoMatch {
                pattern: input.to_string(),
            });
        }
        return Ok(());
    }
    // A file, or a path that does not exist: loading it reports what is wrong, as an error
    // row of the batch.
    out.push(Raw::file(path));
    Ok(())
}

/// Every mesh file under `dir`, recursively (hidden entries and linked directories skipped).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), PlanError> {
    let unreadable = |source| PlanError::Unreadable {
        path: dir.to_path_buf(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(unreadable)? {
        let entry = entry.map_err(unreadable)?;
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let p = entry.path();
        let ft = entry.file_type().map_err(unreadable)?;
        if ft.is_dir() {
            walk(&p, out)?;
        } else if (ft.is_file() || (ft.is_symlink() && p.is_file())) && is_mesh_file(&p) {
            out.push(p);
        }
    }
    Ok(())
}

fn read_manifest(path: &Path, out: &mut Vec<Raw>) -> Result<(), PlanError> {
    let text = std::fs::read(path).map_err(|source| PlanError::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&text);
    let base = path.parent().unwrap_or(Path::new(""));
    let csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let rows = if csv {
        parse_csv(&text)
    } else {
        parse_jsonl(&text)
    };
    let shown = path.display().to_string();
    for r in rows {
        let source = format!("{shown} line {}", r.line);
        let (spec, name) = match &r.path {
            Some(p) if p.starts_with(BUILTIN_PREFIX) => (
                p.clone(),
                r.name
                    .clone()
                    .unwrap_or_else(|| p[BUILTIN_PREFIX.len()..].to_string()),
            ),
            Some(p) => {
                let full = base.join(p);
                let name = r.name.clone().unwrap_or_else(|| stem(Path::new(p)));
                (full.to_string_lossy().into_owned(), name)
            }
            None => (
                String::new(),
                r.name.clone().unwrap_or_else(|| "model".into()),
            ),
        };
        let error = r.error.map(|e| format!("{source}: {e}"));
        out.push(Raw {
            spec,
            name,
            views: r.views,
            source: Some(source),
            error,
        });
    }
    Ok(())
}

/// One manifest row, read.
#[derive(Debug, Default, PartialEq)]
struct Row {
    line: usize,
    path: Option<String>,
    name: Option<String>,
    views: Option<Vec<ViewSpec>>,
    error: Option<String>,
}

fn bad_row(line: usize, e: String) -> Row {
    Row {
        line,
        error: Some(e),
        ..Row::default()
    }
}

fn parse_jsonl(text: &str) -> Vec<Row> {
    let mut rows = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let line = i + 1;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        rows.push(match serde_json::from_str::<serde_json::Value>(t) {
            Ok(v) => json_row(line, &v).unwrap_or_else(|e| {
                // Keep what can be read of a bad row, so that its error row is named after it.
                let text = |k: &str| v.get(k).and_then(|x| x.as_str()).map(str::to_string);
                Row {
                    path: text("path"),
                    name: text("name"),
                    ..bad_row(line, e)
                }
            }),
            Err(e) => bad_row(line, format!("not JSON: {e}")),
        });
    }
    rows
}

fn json_row(line: usize, v: &serde_json::Value) -> Result<Row, String> {
    let obj = v.as_object().ok_or("expected a JSON object")?;
    for k in obj.keys() {
        if !matches!(k.as_str(), "path" | "name" | "views") {
            return Err(format!("unknown field '{k}' (expected path, name, views)"));
        }
    }
    let path = obj
        .get("path")
        .and_then(|p| p.as_str())
        .filter(|p| !p.is_empty())
        .ok_or("no \"path\" (a string)")?
        .to_string();
    let name = match obj.get("name") {
        None | Some(serde_json::Value::Null) => None,
        Some(n) => Some(n.as_str().ok_or("\"name\" must be a string")?.to_string()),
    };
    let views = match obj.get("views") {
        None | Some(serde_json::Value::Null) => None,
        Some(vs) => {
            let list = vs.as_array().ok_or("\"views\" must be a list")?;
            if list.is_empty() {
                return Err("\"views\" is empty".into());
            }
            let mut out = Vec::new();
            for (k, v) in list.iter().enumerate() {
                out.push(json_view(v).map_err(|e| format!("view {k}: {e}"))?);
            }
            Some(out)
        }
    };
    Ok(Row {
        line,
        path: Some(path),
        name,
        views,
        error: None,
    })
}

fn json_view(v: &serde_json::Value) -> Result<ViewSpec, String> {
    let obj = v.as_object().ok_or("expected an object")?;
    let num = |k: &str| -> Result<Option<f32>, String> {
        match obj.get(k) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(x) => {
                let f = x.as_f64().ok_or(format!("\"{k}\" must be a number"))? as f32;
                if f.is_finite() {
                    Ok(Some(f))
                } else {
                    Err(format!("\"{k}\" is not a finite number"))
                }
            }
        }
    };
    let vec3 = |k: &str| -> Result<Option<[f32; 3]>, String> {
        match obj.get(k) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(x) => {
                let a = x.as_array().filter(|a| a.len() == 3);
                let a = a.ok_or(format!("\"{k}\" must be three numbers"))?;
                let mut out = [0f32; 3];
                for (o, c) in out.iter_mut().zip(a) {
                    *o = c.as_f64().ok_or(format!("\"{k}\" must be three numbers"))? as f32;
                }
                if out.iter().all(|c| c.is_finite()) {
                    Ok(Some(out))
                } else {
                    Err(format!("\"{k}\" is not finite"))
                }
            }
        }
    };
    for k in obj.keys() {
        if !matches!(
            k.as_str(),
            "azimuth" | "elevation" | "distance" | "eye" | "target" | "up"
        ) {
            return Err(format!(
                "unknown field '{k}' (expected azimuth, elevation, distance or eye, target, up)"
            ));
        }
    }
    view_spec(
        num("azimuth")?,
        num("elevation")?,
        num("distance")?,
        vec3("eye")?,
        vec3("target")?,
        vec3("up")?,
    )
}

/// A view from a manifest's fields: an eye (with optional target and up), or angles (with an
/// optional distance in bounding radii).
fn view_spec(
    azimuth: Option<f32>,
    elevation: Option<f32>,
    distance: Option<f32>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
) -> Result<ViewSpec, String> {
    match eye {
        Some(eye) => {
            if azimuth.is_some() || elevation.is_some() || distance.is_some() {
                return Err("give either eye (target, up) or azimuth/elevation/distance".into());
            }
            Ok(ViewSpec::Eye { eye, target, up })
        }
        None => {
            if target.is_some() || up.is_some() {
                return Err("target and up need an eye".into());
            }
            if let Some(e) = elevation
                && !(-90.0..=90.0).contains(&e)
            {
                return Err(format!("elevation {e} is not between -90 and 90 degrees"));
            }
            Ok(ViewSpec::Around {
                view: ViewDir::from_angles(azimuth.unwrap_or(0.0), elevation.unwrap_or(0.0)),
                distance_radii: distance,
            })
        }
    }
}

/// Splits one CSV line into fields (RFC 4180 quoting within the line).
fn csv_fields(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut was_quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => cur.push(c),
            (false, '"') if cur.trim().is_empty() && !was_quoted => {
                cur.clear();
                quoted = true;
                was_quoted = true;
            }
            (false, ',') => {
                fields.push(std::mem::take(&mut cur));
                was_quoted = false;
            }
            (false, c) => cur.push(c),
        }
    }
    if quoted {
        return Err("a quoted field is not closed".into());
    }
    fields.push(cur);
    Ok(fields.into_iter().map(|f| f.trim().to_string()).collect())
}

fn parse_csv(text: &str) -> Vec<Row> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Vec::new();
    };
    const COLUMNS: [&str; 8] = [
        "path",
        "name",
        "azimuth",
        "elevation",
        "distance",
        "eye",
        "target",
        "up",
    ];
    let header = match csv_fields(header) {
        Ok(h) => h.iter().map(|c| c.to_ascii_lowercase()).collect::<Vec<_>>(),
        Err(e) => return vec![bad_row(hline, format!("header: {e}"))],
    };
    if let Some(c) = header.iter().find(|c| !COLUMNS.contains(&c.as_str())) {
        return vec![bad_row(
            hline,
            format!(
                "header: unknown column '{c}' (expected {})",
                COLUMNS.join(", ")
            ),
        )];
    }
    if !header.iter().any(|c| c == "path") {
        return vec![bad_row(hline, "header: no 'path' column".into())];
    }
    let mut rows: Vec<Row> = Vec::new();
    for (line, l) in lines {
        let row = csv_row(line, l, &header);
        // Consecutive rows of one model merge into one item with their views.
        if let (Some(last), Ok((path, name, Some(view)))) = (rows.last_mut(), &row)
            && last.error.is_none()
            && last.path.as_ref() == Some(path)
            && last.name == *name
            && let Some(vs) = last.views.as_mut()
        {
            vs.push(view.clone());
            continue;
        }
        rows.push(match row {
            Ok((path, name, view)) => Row {
                line,
                path: Some(path),
                name,
                views: view.map(|v| vec![v]),
                error: None,
            },
            Err(e) => {
                let path = csv_fields(l).ok().and_then(|f| {
                    let i = header.iter().position(|h| h == "path")?;
                    f.get(i).filter(|p| !p.is_empty()).cloned()
                });
                Row {
                    path,
                    ..bad_row(line, e)
                }
            }
        });
    }
    rows
}

type CsvRow = (String, Option<String>, Option<ViewSpec>);

fn csv_row(_line: usize, l: &str, header: &[String]) -> Result<CsvRow, String> {
    let fields = csv_fields(l)?;
    if fields.len() != header.len() {
        return Err(format!(
            "{} fields, the header has {}",
            fields.len(),
            header.len()
        ));
    }
    let get = |c: &str| {
        header
            .iter()
            .position(|h| h == c)
            .map(|i| fields[i].as_str())
            .filter(|v| !v.is_empty())
    };
    let path = get("path").ok_or("no path")?.to_string();
    let name = get("name").map(str::to_string);
    let num = |c: &str| -> Result<Option<f32>, String> {
        get(c)
            .map(|v| {
                v.parse::<f32>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or(format!("{c} '{v}' is not a finite number"))
            })
            .transpose()
    };
    let vec3 = |c: &str| -> Result<Option<[f32; 3]>, String> {
        get(c)
            .map(|v| {
                let parts: Vec<f32> = v
                    .split([' ', ';'])
                    .filter(|t| !t.is_empty())
                    .map(|t| t.parse::<f32>().map_err(|_| ()))
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("{c} '{v}' is not three numbers"))?;
                match parts[..] {
                    [x, y, z] if parts.iter().all(|p| p.is_finite()) => Ok([x, y, z]),
                    _ => Err(format!("{c} '{v}' is not three finite numbers")),
                }
            })
            .transpose()
    };
    let (az, el, d) = (num("azimuth")?, num("elevation")?, num("distance")?);
    let (eye, target, up) = (vec3("eye")?, vec3("target")?, vec3("up")?);
    let any = az.is_some()
        || el.is_some()
        || d.is_some()
        || eye.is_some()
        || target.is_some()
        || up.is_some();
    let view = if any {
        Some(view_spec(az, el, d, eye, target, up)?)
    } else {
        None
    };
    Ok((path, name, view))
}

/// The share of `items` that worker `k` of `n` draws: items `i` with `i % n == k` (by
/// [`Item::index`]), so that `n` workers together draw each item exactly once. `k < n`.
pub fn shard(items: &[Item], k: u32, n: u32) -> Vec<Item> {
    let n = n.max(1) as usize;
    items
        .iter()
        .filter(|it| it.index % n == k as usize)
        .cloned()
        .collect()
}

/// Parses `K/N` (a shard of a batch split `N` ways, `0 <= K < N`).
pub fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N, got '{s}'"))?;
    let parse = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|e| format!("'{t}' in '{s}': {e}"))
    };
    let (k, n) = (parse(k)?, parse(n)?);
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: K must be in 0..N and N at least 1"));
    }
    Ok((k, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quoting() {
        assert_eq!(
            csv_fields(r#"a, "b, c" ,"say ""hi""",d"#).unwrap(),
            ["a", "b, c", "say \"hi\"", "d"]
        );
        assert!(csv_fields(r#""open"#).is_err());
    }

    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("1/4"), Ok((1, 4)));
        assert!(parse_shard("4/4").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("x").is_err());
    }
}
