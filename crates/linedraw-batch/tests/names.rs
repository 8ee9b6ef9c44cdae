//! Safe names never leave the output folder, never hide, and clashes are told apart.

use linedraw_batch::names::{MAX_NAME_LEN, safe_name, unique_names, view_stem};

fn is_safe(n: &str) -> bool {
    !n.is_empty()
        && !n.starts_with('.')
        && !n.contains("..")
        && n.len() <= MAX_NAME_LEN
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
}

#[test]
fn hostile_names_become_safe() {
    for raw in [
        "..",
        "../../etc/passwd",
        "/abs/path/model",
        "C:\\Windows\\x",
        ".hidden",
        "a..b",
        "name with spaces & ünïcödé",
        "tab\tnew\nline",
        "",
        "...",
        "nul\0byte",
        &"x".repeat(500),
    ] {
        let n = safe_name(raw);
        assert!(is_safe(&n), "{raw:?} -> {n:?}");
        // One path component: joining it to a folder stays in the folder.
        let p = std::path::Path::new("out").join(&n);
        assert_eq!(p.parent(), Some(std::path::Path::new("out")), "{n}");
        assert_eq!(p.components().count(), 2);
    }
    assert_eq!(safe_name("bunny"), "bunny");
    assert_eq!(safe_name("stanford-bunny.v2"), "stanford-bunny.v2");
    assert_eq!(safe_name("../x"), "_._x");
    assert_eq!(safe_name("a b"), "a_b");
}

#[test]
fn clashes_get_distinct_deterministic_suffixes() {
    let raw: Vec<String> = ["bunny", "bunny", "Bunny", "b/unny", "b?unny", "other"]
        .map(String::from)
        .to_vec();
    let keys: Vec<String> = (0..raw.len()).map(|i| format!("spec{i}")).collect();
    let names = unique_names(&raw, &keys);
    assert_eq!(names[0], "bunny");
    assert_eq!(names[5], "other");
    let mut lower: Vec<String> = names.iter().map(|n| n.to_ascii_lowercase()).collect();
    lower.sort();
    lower.dedup();
    assert_eq!(lower.len(), names.len(), "unique without case: {names:?}");
    for n in &names {
        assert!(is_safe(n), "{n}");
    }
    // The first of each clash keeps its name; the others get `-` and 8 hex digits.
    assert_eq!(names[3], "b_unny");
    for (n, base) in [
        (&names[1], "bunny"),
        (&names[2], "Bunny"),
        (&names[4], "b_unny"),
    ] {
        let (stem, hash) = n.rsplit_once('-').unwrap();
        assert_eq!(stem, base);
        assert!(
            hash.len() == 8 && hash.chars().all(|c| c.is_ascii_hexdigit()),
            "{n}"
        );
    }
    assert_eq!(unique_names(&raw, &keys), names, "deterministic");
    // A model cannot take the index's name.
    let idx = unique_names(
        &["index.jsonl".into(), "INDEX.shard-0-of-2.jsonl".into()],
        &["a".into(), "b".into()],
    );
    assert!(
        idx.iter()
            .all(|n| n.len() > 12 && n.rsplit_once('-').unwrap().1.len() == 8),
        "{idx:?}"
    );
    assert_eq!(view_stem(7), "v007");
    assert_eq!(view_stem(1234), "v1234");
}
