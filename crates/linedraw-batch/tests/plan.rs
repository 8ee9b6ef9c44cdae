//! Plans: directories, globs and manifests (JSONL and CSV) to items in a deterministic order,
//! bad manifest rows as error items naming the manifest and line, items through JSON, shards
//! covering the plan once.

use linedraw_batch::plan::{Item, PlanError, expand, shard};
use linedraw_batch::views::ViewSpec;
use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("linedraw-batch-plan-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

#[test]
fn directories_and_globs_in_sorted_order() {
    let d = tmpdir("dir");
    std::fs::create_dir_all(d.join("sub/deeper")).unwrap();
    for f in [
        "b.ply",
        "a.OBJ",
        "sub/c.off",
        "sub/deeper/d.stl",
        ".hidden.ply",
        "notes.txt",
    ] {
        std::fs::write(d.join(f), b"x").unwrap();
    }
    let items = expand(&[s(&d)]).unwrap();
    let specs: Vec<String> = items.iter().map(|i| i.spec.clone()).collect();
    let want: Vec<String> = ["a.OBJ", "b.ply", "sub/c.off", "sub/deeper/d.stl"]
        .iter()
        .map(|f| s(&d.join(f)))
        .collect();
    assert_eq!(specs, want);
    let names: Vec<&str> = items.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "c", "d"]);
    assert_eq!(
        items.iter().map(|i| i.index).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    let g = expand(&[format!("{}/*.ply", d.display()), "builtin:torus".into()]).unwrap();
    assert_eq!(g.len(), 2, "{g:?}");
    assert_eq!(g[0].spec, s(&d.join("b.ply")));
    assert_eq!(g[1].spec, "builtin:torus");
    assert!(matches!(
        expand(&[format!("{}/*.nothing", d.display())]),
        Err(PlanError::NoMatch { .. })
    ));
    assert!(matches!(expand(&[]), Err(PlanError::NoInputs)));
    // A missing file is still an item: loading it is what fails, as an error row.
    let m = expand(&[s(&d.join("missing.ply"))]).unwrap();
    assert_eq!(m[0].error, None);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn jsonl_manifest_rows_and_bad_rows() {
    let d = tmpdir("jsonl");
    std::fs::create_dir_all(d.join("m")).unwrap();
    let text = r#"{"path": "bunny.ply"}
# a comment, then a blank line

{"path": "../x/../../etc/passwd.ply", "name": "../../evil", "views": [{"azimuth": 90, "elevation": 10, "distance": 6}, {"eye": [0, 0, 5], "up": [0, 1, 0]}]}
{"path": "builtin:sphere", "views": [{"elevation": 120}]}
not json
{"name": "no path"}
{"path": "a.ply", "views": [{"eye": [0, 0, 1], "azimuth": 3}]}
{"path": "a.ply", "colour": "red"}
"#;
    let mf = d.join("m/list.jsonl");
    std::fs::write(&mf, text).unwrap();
    let items = expand(&[s(&mf)]).unwrap();
    assert_eq!(items.len(), 7);
    assert_eq!(
        items[0].spec,
        s(&d.join("m/bunny.ply")),
        "relative to the manifest"
    );
    assert_eq!(items[0].views, None);
    assert_eq!(items[0].error, None);
    assert_eq!(
        items[0].source.as_deref(),
        Some(&*format!("{} line 1", mf.display()))
    );
    let evil = &items[1];
    assert!(
        !evil.name.contains('/') && !evil.name.starts_with('.'),
        "{}",
        evil.name
    );
    let views = evil.views.as_ref().unwrap();
    match &views[0] {
        ViewSpec::Around {
            view,
            distance_radii,
        } => {
            assert_eq!((view.azimuth_deg, view.elevation_deg), (90.0, 10.0));
            assert_eq!(*distance_radii, Some(6.0));
        }
        v => panic!("{v:?}"),
    }
    assert_eq!(
        views[1],
        ViewSpec::Eye {
            eye: [0.0, 0.0, 5.0],
            target: None,
            up: Some([0.0, 1.0, 0.0])
        }
    );
    // Bad rows: each an error item naming the manifest and its line.
    for (i, line, what) in [
        (2, 5, "elevation"),
        (3, 6, "not JSON"),
        (4, 7, "path"),
        (5, 8, "either eye"),
        (6, 9, "colour"),
    ] {
        let e = items[i]
            .error
            .as_deref()
            .unwrap_or_else(|| panic!("row {i}: {:?}", items[i]));
        assert!(
            e.starts_with(&format!("{} line {line}: ", mf.display())) && e.contains(what),
            "{e}"
        );
    }
    // An item crosses to a remote worker as JSON and back unchanged.
    for it in &items {
        assert_eq!(&Item::from_json(&it.to_json()).unwrap(), it);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn csv_manifest_groups_views_and_reports_bad_rows() {
    let d = tmpdir("csv");
    let text = "path,name,azimuth,elevation,distance,eye\n\
                bunny.ply,,0,0,,\n\
                bunny.ply,,90,0,4,\n\
                \"with, comma.ply\",named,,,,\n\
                builtin:torus,,,,,0 0 9\n\
                cow.ply,,abc,,,\n\
                cow.ply,,1,2\n\
                \"open,,,,,\n";
    let mf = d.join("views.csv");
    std::fs::write(&mf, text).unwrap();
    let items = expand(&[s(&mf)]).unwrap();
    assert_eq!(items.len(), 6, "{items:#?}");
    let v = items[0].views.as_ref().unwrap();
    assert_eq!(v.len(), 2, "consecutive rows of one model are one item");
    match &v[1] {
        ViewSpec::Around {
            view,
            distance_radii,
        } => {
            assert_eq!(view.azimuth_deg, 90.0);
            assert_eq!(*distance_radii, Some(4.0));
        }
        v => panic!("{v:?}"),
    }
    assert_eq!(items[1].spec, s(&d.join("with, comma.ply")));
    assert_eq!(items[1].name, "named");
    assert_eq!(items[1].views, None);
    assert_eq!(
        items[2].views.as_ref().unwrap()[0],
        ViewSpec::Eye {
            eye: [0.0, 0.0, 9.0],
            target: None,
            up: None
        }
    );
    for (i, line) in [(3, 6), (4, 7), (5, 8)] {
        let e = items[i].error.as_deref().unwrap();
        assert!(
            e.starts_with(&format!("{} line {line}: ", mf.display())),
            "{e}"
        );
    }
    // A header with an unknown column is one error row naming line 1.
    std::fs::write(&mf, "path,colour\na.ply,red\n").unwrap();
    let bad = expand(&[s(&mf)]).unwrap();
    assert_eq!(bad.len(), 1);
    assert!(
        bad[0]
            .error
            .as_deref()
            .unwrap()
            .contains("line 1: header: unknown column 'colour'")
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn shards_cover_the_plan_exactly_once() {
    let inputs: Vec<String> = (0..11).map(|i| format!("builtin:m{i}")).collect();
    let plan = expand(&inputs).unwrap();
    for n in 1..5u32 {
        let mut seen: Vec<usize> = (0..n)
            .flat_map(|k| shard(&plan, k, n))
            .map(|it| it.index)
            .collect();
        seen.sort();
        assert_eq!(seen, (0..11).collect::<Vec<_>>(), "{n} shards");
        // Shard K holds the items at K, K + N, K + 2N, ...
        assert!(
            shard(&plan, 1, n.max(2))
                .iter()
                .all(|it| it.index % n.max(2) as usize == 1)
        );
    }
}
