#![no_main]
//! `cargo fuzz run experiment_spec`: see [`bha_fuzz::checks::experiment_spec`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::experiment_spec(data));
