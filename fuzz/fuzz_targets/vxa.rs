#![no_main]
//! `cargo fuzz run vxa`: see [`bha_fuzz::checks::vxa`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::vxa(data));
