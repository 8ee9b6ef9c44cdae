//! Fuzz target: arbitrary bytes parsed as PLY ([`linedraw_core::io::Format::Ply`]).
#![no_main]

use libfuzzer_sys::fuzz_target;
use linedraw_core::io::Format;

fuzz_target!(|data: &[u8]| linedraw_fuzz::check(data, Format::Ply));
