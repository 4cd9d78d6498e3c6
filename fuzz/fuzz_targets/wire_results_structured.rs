#![no_main]
//! `cargo fuzz run wire_results_structured`: hostile but well-formed worker messages
//! ([`bha_fuzz::hostile::worker_message`]) through [`bha_fuzz::checks::wire_results`].

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    if let Ok(bytes) = bha_fuzz::hostile::worker_message(&mut u) {
        bha_fuzz::checks::wire_results(&bytes);
    }
});
