#![no_main]
//! `cargo fuzz run offsets`: see [`bha_fuzz::checks::offsets`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::offsets(data));
