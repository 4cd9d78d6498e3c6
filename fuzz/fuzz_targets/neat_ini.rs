#![no_main]
//! `cargo fuzz run neat_ini`: see [`bha_fuzz::checks::neat_ini`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::neat_ini(data));
