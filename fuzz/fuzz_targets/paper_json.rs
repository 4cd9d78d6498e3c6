#![no_main]
//! `cargo fuzz run paper_json`: see [`bha_fuzz::checks::paper_json`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::paper_json(data));
