//! Fuzz target: the C3D reader must return an error, never panic, on any bytes.
//! Run with `cargo fuzz run c3d` from the repository root (needs a nightly toolchain).
#![no_main]

use hstmm::formats::{read_bytes, Format, ReadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = read_bytes(data, Format::C3d, "fuzz", None, &ReadOptions::default());
});
