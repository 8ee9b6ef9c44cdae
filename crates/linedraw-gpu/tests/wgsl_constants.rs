//! The constants the shaders share with the Rust code (prelude.wgsl) equal their Rust twins:
//! line-type ids, the view fields' sign bits and `NO_EDGE`. Parsed with naga, no GPU needed.

use linedraw_core::view::sign;
use linedraw_core::{LineSet, LineType, NO_EDGE};
use std::collections::BTreeMap;

/// Every `u32` constant of `src` by name.
fn u32_constants(src: &str) -> BTreeMap<String, u32> {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("parse error:\n{}", e.emit_to_string(src)));
    module
        .constants
        .iter()
        .filter_map(|(_, c)| {
            let name = c.name.clone()?;
            match module.global_expressions[c.init] {
                naga::Expression::Literal(naga::Literal::U32(v)) => Some((name, v)),
                _ => None,
            }
        })
        .collect()
}

/// The WGSL name of a line type: its variant name in SCREAMING_SNAKE_CASE
/// (`ApparentRidge` → `APPARENT_RIDGE`, `K0` → `K0`).
fn wgsl_name(k: LineType) -> String {
    let mut out = String::new();
    for (i, ch) in format!("{k:?}").chars().enumerate() {
        if ch.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(ch.to_ascii_uppercase());
    }
    out
}

const SIGN_BITS: [(&str, u8); 5] = [
    ("NDOTV_POS", sign::NDOTV_POS),
    ("NDOTV_NEG", sign::NDOTV_NEG),
    ("KR_POS", sign::KR_POS),
    ("KR_NEG", sign::KR_NEG),
    ("SCTEST_POS", sign::SCTEST_POS),
];

#[test]
fn wgsl_names_follow_the_variants() {
    assert_eq!(wgsl_name(LineType::Contour), "CONTOUR");
    assert_eq!(wgsl_name(LineType::ApparentRidge), "APPARENT_RIDGE");
    assert_eq!(
        wgsl_name(LineType::SuggestiveHighlight),
        "SUGGESTIVE_HIGHLIGHT"
    );
    assert_eq!(wgsl_name(LineType::K0), "K0");
    assert_eq!(wgsl_name(LineType::Dwkr), "DWKR");
}

#[test]
fn every_line_type_id_in_the_prelude_is_the_rust_id() {
    let c = u32_constants(linedraw_gpu::PRELUDE_WGSL);
    for k in LineType::ALL {
        let name = wgsl_name(k);
        assert_eq!(
            c.get(&name).copied(),
            Some(k as u8 as u32),
            "prelude.wgsl's {name} must be LineType::{k:?} as u8"
        );
    }
}

#[test]
fn the_prelude_has_no_constant_without_a_rust_twin() {
    let c = u32_constants(linedraw_gpu::PRELUDE_WGSL);
    let mut known: Vec<String> = LineType::ALL.iter().map(|&k| wgsl_name(k)).collect();
    known.extend(SIGN_BITS.iter().map(|(n, _)| n.to_string()));
    known.push("NO_EDGE".into());
    for name in c.keys() {
        assert!(
            known.contains(name),
            "prelude.wgsl's {name} is checked against nothing"
        );
    }
}

#[test]
fn sign_bits_and_no_edge_in_the_prelude_are_the_rust_ones() {
    let c = u32_constants(linedraw_gpu::PRELUDE_WGSL);
    for (name, v) in SIGN_BITS {
        assert_eq!(
            c.get(name).copied(),
            Some(v as u32),
            "prelude.wgsl's {name}"
        );
    }
    assert_eq!(c.get("NO_EDGE").copied(), Some(NO_EDGE));
}

#[test]
fn every_compute_shader_takes_its_constants_from_the_prelude() {
    // The assembled shaders hold the prelude's values (a file of its own redefining one
    // would not parse: wgsl_validates.rs).
    let want = u32_constants(linedraw_gpu::PRELUDE_WGSL);
    for (name, src) in [
        ("view fields", linedraw_gpu::FIELDS_WGSL),
        ("extract", linedraw_gpu::EXTRACT_WGSL),
        ("feature fields", linedraw_gpu::FEATURE_FIELDS_WGSL),
        ("features", linedraw_gpu::FEATURES_WGSL),
    ] {
        assert!(src.starts_with(linedraw_gpu::PRELUDE_WGSL), "{name}");
        let got = u32_constants(src);
        for (k, v) in &want {
            assert_eq!(got.get(k), Some(v), "{name}: {k}");
        }
    }
}

#[test]
fn line_set_bits_are_one_bit_a_type_id() {
    // features.wgsl's `on(kind)` tests bit `kind` of LineSet::bits.
    for k in LineType::ALL {
        assert_eq!(LineSet::only(k).bits(), 1u32 << (k as u8), "{k:?}");
    }
    // (lines.wgsl clamps ids to the 32 style slots of the render uniform: a const assertion
    // in render/mod.rs keeps LineType::COUNT within them.)
}
