//! What every fuzz target runs: the loader's contract ([`check`]), shared with the stable replay
//! test (`crates/linedraw-core/tests/io_fuzz_corpus.rs`), which includes the same file.

mod check;

pub use check::check;
