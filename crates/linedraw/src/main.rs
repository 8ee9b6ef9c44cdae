//! `linedraw`: the command-line tool. See `linedraw --help`.

//!
//! Flags ([`args`], clap) → validated settings ([`settings`], the core's parameter rules) →
//! one module per subcommand ([`cmd`]), over shared loading ([`model`]), backend choice
//! ([`backend`]) and output ([`output`]).

mod args;
mod backend;
mod cmd;
mod coherence;
mod model;
mod output;
mod settings;

use clap::Parser;
use std::process::ExitCode;

/// Large blocks on transparent huge pages: fewer page faults and TLB misses in the
/// preparation of big meshes (see `linedraw_core::alloc`).
#[global_allocator]
static ALLOC: linedraw_core::alloc::HugePages = linedraw_core::alloc::HugePages;

fn main() -> ExitCode {
    // glibc's heap keeps the blocks below the huge-page threshold for reuse (see
    // `linedraw_core::alloc::tune_heap`).
    linedraw_core::alloc::tune_heap();
    let cli = args::Cli::parse();
    if let args::Command::View(a) = cli.command {
        // The window's event loop must run on the main thread; the CPU path's parallel
        // stages use the global pool.
        if let Some(n) = cli.threads
            && let Err(e) = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build_global()
        {
            eprintln!("linedraw: cannot start the worker threads: {e}");
            return ExitCode::FAILURE;
        }
        return match cmd::view::view(a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("linedraw: {}", report(&e));
                ExitCode::FAILURE
            }
        };
    }
    // The whole command runs on a worker of the pool: each parallel stage then starts without
    // handing work to another thread and waiting for it (about 20 µs a call here, which
    // matters at a fraction of a millisecond a frame).
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = cli.threads {
        pool = pool.num_threads(n.max(1));
    }
    let pool = match pool.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("linedraw: cannot start the worker threads: {e}");
            return ExitCode::FAILURE;
        }
    };
    match pool.install(|| cmd::run(cli.command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("linedraw: {}", report(&e));
            // `batch` tells how many drawings failed (or 101: it could not start).
            match e.downcast_ref::<cmd::batch::BatchExit>() {
                Some(b) => ExitCode::from(b.code),
                None => ExitCode::FAILURE,
            }
        }
    }
}

/// An error and its causes, joined by ": ", each cause left out where the message before it
/// already ends with it (a library error that shows its source in its own message, as
/// `LoadError::Io` does, would otherwise print it twice).
fn report(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let msg = cause.to_string();
        if !out.ends_with(&msg) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&msg);
        }
    }
    out
}
