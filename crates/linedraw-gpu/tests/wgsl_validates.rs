//! Both shaders parse and validate with naga (no GPU needed).

fn validate(name: &str, src: &str) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: parse error:\n{}", e.emit_to_string(src)));
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    );
    v.validate(&module)
        .unwrap_or_else(|e| panic!("{name}: validation error:\n{}", e.emit_to_string(src)));
    assert!(
        module.entry_points.iter().any(|e| e.name == "main"),
        "{name}: no entry point `main`"
    );
}

#[test]
fn wgsl_validates() {
    validate("fields.wgsl", linedraw_gpu::FIELDS_WGSL);
    validate("extract.wgsl", linedraw_gpu::EXTRACT_WGSL);
    validate("args.wgsl", linedraw_gpu::ARGS_WGSL);
}
