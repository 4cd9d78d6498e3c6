#![no_main]
//! `cargo fuzz run wire_genome_structured`: see [`bha_fuzz::hostile::wire_genome_structured`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| bha_fuzz::hostile::wire_genome_structured(data));
