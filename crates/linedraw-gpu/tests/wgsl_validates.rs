//! Every shader parses and validates with naga (no GPU needed).

fn validate(name: &str, src: &str) {
    validate_entries(name, src, &["main"]);
}

fn validate_entries(name: &str, src: &str, entries: &[&str]) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: parse error:\n{}", e.emit_to_string(src)));
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    );
    v.validate(&module)
        .unwrap_or_else(|e| panic!("{name}: validation error:\n{}", e.emit_to_string(src)));
    for entry in entries {
        assert!(
            module.entry_points.iter().any(|e| e.name == *entry),
            "{name}: no entry point `{entry}`"
        );
    }
}

#[test]
fn wgsl_validates() {
    // The prelude alone: constants and helpers, no entry point.
    validate_entries("prelude.wgsl", linedraw_gpu::PRELUDE_WGSL, &[]);
    validate("view_fields.wgsl", linedraw_gpu::FIELDS_WGSL);
    validate("extract.wgsl", linedraw_gpu::EXTRACT_WGSL);
    validate("args.wgsl", linedraw_gpu::ARGS_WGSL);
    validate_entries(
        "feature_fields.wgsl",
        linedraw_gpu::FEATURE_FIELDS_WGSL,
        &["main", "dt1q1_main"],
    );
    validate_entries(
        "features.wgsl",
        linedraw_gpu::FEATURES_WGSL,
        &["main", "features_main"],
    );
}
