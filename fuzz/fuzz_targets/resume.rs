#![no_main]
//! `cargo fuzz run resume`: see [`bha_fuzz::checks::resume`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::resume(data));
