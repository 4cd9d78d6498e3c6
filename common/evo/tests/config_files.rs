//! The paper's neat-python config files load, round-trip through TOML and INI, and bad keys or
//! values are rejected with messages that name them.

use std::path::Path;

use bha_evo::config::InitialConnection;
use bha_evo::{Activation, NeatConfig};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The INI text of neat-python's XOR example settings as this crate writes them (the file
/// itself, `reference/xor_neat_python.cfg`, is checked to load as the same preset).
fn xor_ini() -> String {
    NeatConfig::xor_standard().to_neat_python_ini()
}

/// `ini` with the line of `key` replaced by `line`.
fn with_line(ini: &str, key: &str, line: &str) -> String {
    let mut found = false;
    let text = ini
        .lines()
        .map(|l| {
            if l.split('=').next().is_some_and(|k| k.trim() == key) {
                found = true;
                line.to_owned()
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(found, "no {key} in the INI text");
    text
}

#[test]
fn paper_neat_config_loads_with_the_papers_values() {
    let Some([file]) = bha_paper_data::test_files(["reference/paper_controller_NEAT.cfg"]) else {
        return;
    };
    let c = NeatConfig::from_neat_python_ini(&read(&file)).unwrap();
    let mut expected = NeatConfig::paper();
    // The file keeps the paper's feed_forward = False; the preset corrects it (§14).
    expected.genome.feed_forward = false;
    assert_eq!(c, expected);
    assert_eq!(c.genome.activation.options.len(), 23);
    assert_eq!(c.genome.activation.options, Activation::ALL.to_vec());
}

#[test]
fn paper_hyperneat_config_loads() {
    let Some([file]) = bha_paper_data::test_files(["reference/paper_controller_HyperNEAT.cfg"])
    else {
        return;
    };
    let c = NeatConfig::from_neat_python_ini(&read(&file)).unwrap();
    assert_eq!(c.pop_size, 50);
    assert_eq!(c.genome.initial_connection, InitialConnection::FullNoDirect);
}

#[test]
fn xor_config_matches_the_preset() {
    let Some([file]) = bha_paper_data::test_files(["reference/xor_neat_python.cfg"]) else {
        return;
    };
    let c = NeatConfig::from_neat_python_ini(&read(&file)).unwrap();
    assert_eq!(c, NeatConfig::xor_standard());
}

#[test]
fn toml_and_ini_writers_round_trip() {
    for c in [NeatConfig::paper(), NeatConfig::xor_standard()] {
        assert_eq!(NeatConfig::from_toml(&c.to_toml()).unwrap(), c);
        assert_eq!(
            NeatConfig::from_neat_python_ini(&c.to_neat_python_ini()).unwrap(),
            c
        );
    }
}

#[test]
fn misspelled_key_is_named() {
    let text = xor_ini().replace("conn_add_prob", "conn_add_prop");
    let e = NeatConfig::from_neat_python_ini(&text)
        .unwrap_err()
        .to_string();
    // The missing correct key is reported first, or the unknown one: either way it is named.
    assert!(e.contains("[DefaultGenome] conn_add_pro"), "{e}");
    let text = xor_ini().replace("[DefaultReproduction]", "[DefaultReproduction]\nelitsm = 2");
    let e = NeatConfig::from_neat_python_ini(&text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("[DefaultReproduction] elitsm") && e.contains("unknown key"),
        "{e}"
    );
}

#[test]
fn out_of_range_and_malformed_values_are_named() {
    let xor = xor_ini();
    let cases = [
        (
            "node_add_prob",
            "node_add_prob = 1.5",
            "[DefaultGenome] node_add_prob",
            "outside [0, 1]",
        ),
        (
            "pop_size",
            "pop_size = many",
            "[NEAT] pop_size",
            "not a non-negative integer",
        ),
        (
            "activation_options",
            "activation_options = sigmoid sine",
            "[DefaultGenome] activation_options",
            "sine",
        ),
        (
            "compatibility_threshold",
            "compatibility_threshold = -1",
            "[DefaultSpeciesSet] compatibility_threshold",
            "> 0",
        ),
        (
            "feed_forward",
            "feed_forward = maybe",
            "[DefaultGenome] feed_forward",
            "True or False",
        ),
        (
            "bias_min_value",
            "bias_min_value = 40",
            "[DefaultGenome] bias_min_value",
            "exceeds",
        ),
    ];
    for (key, line, field, problem) in cases {
        let e = NeatConfig::from_neat_python_ini(&with_line(&xor, key, line))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field) && e.contains(problem), "{line}: {e}");
    }
    let e = NeatConfig::from_neat_python_ini(
        &xor.replace("[DefaultStagnation]", "[DefaultStagnatoin]"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("[DefaultStagnatoin]") && e.contains("unknown section"),
        "{e}"
    );
    let e = NeatConfig::from_toml("[NEAT]\npop_size = [")
        .unwrap_err()
        .to_string();
    assert!(e.contains("TOML"), "{e}");
}

#[test]
fn toml_accepts_arrays_for_option_lists() {
    let base = NeatConfig::xor_standard().to_toml().replace(
        "activation_options = \"sigmoid\"",
        "activation_options = [\"sigmoid\", \"tanh\"]",
    );
    let c = NeatConfig::from_toml(&base).unwrap();
    assert_eq!(
        c.genome.activation.options,
        vec![Activation::Sigmoid, Activation::Tanh]
    );
}
