//! The committed key table `docs/guide/neat-config-keys.md` is the text the key table generates
//! (`bha_evo::config::keys_markdown()`). `BHA_WRITE_KEYS_DOC=1` rewrites the file instead.

use std::path::Path;

#[test]
fn the_committed_key_table_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide/neat-config-keys.md");
    let generated = bha_evo::config::keys_markdown();
    if std::env::var_os("BHA_WRITE_KEYS_DOC").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == generated,
        "{} is out of date: rerun with BHA_WRITE_KEYS_DOC=1",
        path.display()
    );
}

#[test]
fn the_key_table_names_every_section_and_the_papers_values() {
    let text = bha_evo::config::keys_markdown();
    for section in [
        "[NEAT]",
        "[DefaultGenome]",
        "[DefaultSpeciesSet]",
        "[DefaultStagnation]",
        "[DefaultReproduction]",
    ] {
        assert!(text.contains(&format!("## {section}")), "{section}");
    }
    // A required key, a default, the paper's value and the rule, on the key's row.
    let row = |key: &str| {
        text.lines()
            .find(|l| l.starts_with(&format!("| `{key}` |")))
            .unwrap_or_else(|| panic!("no row for {key}"))
            .to_owned()
    };
    let pop = row("pop_size");
    assert!(
        pop.contains("*required*") && pop.contains("`50`") && pop.contains("≥ 1"),
        "{pop}"
    );
    let stagnation = row("max_stagnation");
    assert!(
        stagnation.contains("`15`") && stagnation.contains("`25`"),
        "{stagnation}"
    );
    let weight = row("weight_mutate_rate");
    assert!(
        weight.contains("`0.8`") && weight.contains("in [0, 1]"),
        "{weight}"
    );
    assert!(weight.contains("Connection weight."), "{weight}");
}
