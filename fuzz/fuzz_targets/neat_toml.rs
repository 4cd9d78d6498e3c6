#![no_main]
//! `cargo fuzz run neat_toml`: see [`bha_fuzz::checks::neat_toml`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::neat_toml(data));
