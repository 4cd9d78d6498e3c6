#![no_main]
//! `cargo fuzz run wire_tasks`: see [`bha_fuzz::checks::wire_tasks`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::checks::wire_tasks(data));
