//! This crate holds no code: its build script reports, once per `cargo test --workspace`, how
//! many tests need the paper's data and cannot run (see `build.rs`), and its test below keeps
//! that count honest.

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::path::Path;

    use bha_paper_data::{census, FILES};

    /// Every gate is the first call of exactly one `#[test]` function and names only the
    /// paper's files, so the census counts tests.
    #[test]
    fn every_gate_is_one_test_naming_the_papers_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let census = census::take(&root).unwrap();
        assert!(
            !census.uses.is_empty(),
            "no test is gated on the paper's data"
        );
        let mut tests = BTreeSet::new();
        for u in &census.uses {
            let at = format!("{}:{}", u.source.display(), u.line);
            let test = u
                .test
                .as_ref()
                .unwrap_or_else(|| panic!("{at}: the gate is not in a #[test] function"));
            assert!(
                tests.insert((u.source.clone(), test.clone())),
                "{at}: a second gate in test {test}"
            );
            assert!(!u.files.is_empty(), "{at}: the gate names no file");
            for f in &u.files {
                assert!(
                    FILES.contains(&f.as_str()),
                    "{at}: {f:?} is not a paper file"
                );
            }
        }
    }
}
