//! What every fuzz target runs: the loader's contract ([`check`]), shared with the stable replay
//! test (`crates/linedraw-core/tests/io_fuzz_corpus.rs`), which includes the same file.

#[path = "check.rs"]
mod check_impl;

pub use check_impl::check;
