//! The one table of designer names: specs, files and messages spell a designer and a profile
//! as the table does, and a spec's bad name is refused naming the key and the valid names.

use std::path::Path;

use bha_lab::experiment::Spec;
use bha_lab::run::designer::AlgorithmKind;
use bha_sim::Profile;

const SPEC: &str = r#"
name = "t"
algorithms = ["ga", "neat"]
trials = 2
generations = 3
population = 6
profile = "paper"
base_seed = 5

[[scenarios]]
name = "a"
morphologies = ["builtin:bender"]
"#;

#[test]
fn every_designer_has_one_name_in_files_messages_and_lookups() {
    let names: Vec<&str> = AlgorithmKind::ALL.iter().map(|k| k.name()).collect();
    // The published names (the paper's three, then the two CMA-ES designers).
    assert_eq!(names, ["ga", "neat", "hyperneat", "cmaes", "neat-cmaes"]);
    for &kind in AlgorithmKind::ALL {
        assert_eq!(kind.to_string(), kind.name());
        assert_eq!(AlgorithmKind::from_name(kind.name()), Some(kind));
        let json = serde_json::to_string(&kind).unwrap();
        assert_eq!(json, format!("\"{}\"", kind.name()));
        assert_eq!(serde_json::from_str::<AlgorithmKind>(&json).unwrap(), kind);
        assert!(!kind.summary().is_empty(), "{kind}");
    }
    for &profile in Profile::ALL {
        assert_eq!(profile.name().parse::<Profile>().unwrap(), profile);
        let json = serde_json::to_string(&profile).unwrap();
        assert_eq!(json, format!("\"{}\"", profile.name()));
    }
}

#[test]
fn a_spec_with_an_unknown_name_is_refused_naming_the_key_and_the_names() {
    let path = Path::new("study.toml");
    assert!(Spec::parse(SPEC, path).is_ok());
    let bad = SPEC.replace("[\"ga\", \"neat\"]", "[\"ga\", \"sga\"]");
    let err = format!(
        "{:#}",
        anyhow::Error::from(Spec::parse(&bad, path).unwrap_err())
    );
    assert!(
        err.contains("study.toml") && err.contains("algorithms"),
        "{err}"
    );
    assert!(err.contains("sga"), "{err}");
    for name in ["ga", "neat", "hyperneat", "cmaes", "neat-cmaes"] {
        assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
    }
    let bad = SPEC.replace("profile = \"paper\"", "profile = \"real\"");
    let err = format!(
        "{:#}",
        anyhow::Error::from(Spec::parse(&bad, path).unwrap_err())
    );
    assert!(err.contains("profile") && err.contains("real"), "{err}");
    assert!(
        err.contains("`paper`") && err.contains("`physical`"),
        "{err}"
    );
    let twice = SPEC.replace("[\"ga\", \"neat\"]", "[\"neat\", \"neat\"]");
    let err = format!(
        "{:#}",
        anyhow::Error::from(Spec::parse(&twice, path).unwrap_err())
    );
    assert!(
        err.contains("algorithms[1]") && err.contains("listed twice"),
        "{err}"
    );
}
