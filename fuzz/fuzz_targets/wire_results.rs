#![no_main]
//! `cargo fuzz run wire_results`: see [`bha_fuzz::checks::wire_results`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::wire_results(data));
