#![no_main]
//! `cargo fuzz run wire_context`: see [`bha_fuzz::checks::wire_context`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::wire_context(data));
