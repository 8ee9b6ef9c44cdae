//! Safe, deterministic output names: a model's folder under OUTDIR comes from its input (file
//! stem, built-in shape name or manifest name) but can never leave OUTDIR or hide itself.
//!
//! A safe name holds only `A-Z a-z 0-9 . _ -`, does not start with a dot, holds no `..`, is
//! at most [`MAX_NAME_LEN`] bytes and is never empty; every other character (a path separator
//! included) becomes `_`. Names that clash (compared without case, for case-insensitive file
//! systems) get a short hash suffix ([`unique_names`]).

use crate::options::fnv1a64;

/// Longest safe name, bytes (hash suffix included).
pub const MAX_NAME_LEN: usize = 96;

/// The name a model gets when nothing usable is left of its own.
pub const FALLBACK_NAME: &str = "model";

/// `raw` made safe: allowed characters kept, others `_`, a dot that would start the name or
/// follow another dot `_`, cut to [`MAX_NAME_LEN`] bytes; [`FALLBACK_NAME`] if nothing remains.
pub fn safe_name(raw: &str) -> String {
    let mut out = String::new();
    for c in raw.chars() {
        let c = match c {
            'A'..='Z' | 'a'..='z' | '0'..='9' | '_' | '-' => c,
            '.' if !out.is_empty() && !out.ends_with('.') => '.',
            _ => '_',
        };
        if out.len() < MAX_NAME_LEN {
            out.push(c);
        }
    }
    if out.chars().all(|c| c == '_' || c == '.') {
        return FALLBACK_NAME.to_string();
    }
    out
}

/// Safe names for items whose raw names are `raw[i]` and whose identities (input spec and
/// position) are `keys[i]`: [`safe_name`] of each, and where two or more fold to the same
/// name (ignoring case), every one after the first gets `-` and 8 hex digits of the FNV-1a hash
/// of its key; so does a name of the batch's own files (`index.jsonl`, `index.shard-*.jsonl`). Deterministic: the same inputs give the same names, in any process.
pub fn unique_names(raw: &[String], keys: &[String]) -> Vec<String> {
    assert_eq!(raw.len(), keys.len(), "one key per name");
    let mut taken = std::collections::HashSet::new();
    let mut out = Vec::with_capacity(raw.len());
    for (r, k) in raw.iter().zip(keys) {
        let base = safe_name(r);
        let mut name = base.clone();
        let mut salt = 0u32;
        while is_reserved(&name) || !taken.insert(name.to_ascii_lowercase()) {
            let h = fnv1a64(format!("{k}#{salt}").as_bytes()) as u32;
            let stem: String = base.chars().take(MAX_NAME_LEN - 9).collect();
            name = format!("{stem}-{h:08x}");
            salt += 1;
        }
        out.push(name);
    }
    out
}

/// True for names the batch's own files use in OUTDIR (`index.jsonl`,
/// `index.shard-K-of-N.jsonl`): a model folder named so gets a hash suffix too.
fn is_reserved(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    n == "index.jsonl" || (n.starts_with("index.shard-") && n.ends_with(".jsonl"))
}

/// The file stem of a view: `v000`, `v001`, ... (at least three digits).
pub fn view_stem(view: usize) -> String {
    format!("v{view:03}")
}
