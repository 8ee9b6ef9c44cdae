//! Helpers the command-line tests share: run the binary, a fresh temporary folder, the
//! standard output of a run that must succeed.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `linedraw` binary with `args` and returns what it did.
pub fn linedraw(args: &[&str]) -> Output {
    command(args).output().expect("run linedraw")
}

/// The `linedraw` binary with `args`, to run.
fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_linedraw"));
    c.args(args);
    c
}

/// [`linedraw`] on wgpu's primary backends only (Vulkan, Metal, DX12, named in
/// `WGPU_BACKEND`), for the tests that hold the GPU's lines to the CPU's bits: where the only
/// adapter is the OpenGL fallback (Mesa's llvmpipe GL, without lavapipe installed), whose
/// results differ from the CPU's in the last bits, the run finds no GPU adapter and the test
/// skips.
pub fn linedraw_exact_gpu(args: &[&str]) -> Output {
    command(args)
        .env("WGPU_BACKEND", "vulkan,metal,dx12")
        .output()
        .expect("run linedraw")
}

/// An empty temporary folder named after the test binary, `name` and the process id.
pub fn tmpdir(name: &str) -> PathBuf {
    let exe = std::env::current_exe().ok();
    let bin = exe
        .as_ref()
        .and_then(|p| p.file_stem())
        .and_then(|s| s.to_str())
        .and_then(|s| s.split('-').next())
        .unwrap_or("cli");
    let d = std::env::temp_dir().join(format!("linedraw-{bin}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The standard output of a run, which must have succeeded (else its stderr is shown).
pub fn stdout(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}
