#![no_main]
//! `cargo fuzz run wire_genome_structured`: a real context with some hostile settings and a
//! hostile but well-formed genome ([`bha_fuzz::hostile::context_and_genome`]) through
//! [`bha_fuzz::checks::wire_context`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    if let Ok(bytes) = bha_fuzz::hostile::context_and_genome(&mut u) {
        bha_fuzz::checks::wire_context(&bytes);
    }
});
