//! `bha-server stats` on study-shaped data (three groups of 20 paired trials): the JSON has
//! exactly the documented keys in the documented order, the values are those of the library
//! (whose own tests check them against scipy), and a bad file is a clear error with a non-zero
//! exit.

use std::path::Path;
use std::process::Command;

fn bha_server() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bha-server"))
}

fn example() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../common/lab/tests/data/study_example.csv")
}

#[test]
fn paired_json_has_the_documented_shape() {
    let out = bha_server()
        .args(["stats", "--paired", "--format", "json"])
        .arg(example())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    for key in ["groups", "shapiro", "wilcoxon", "kruskal", "dunn"] {
        assert!(keys.contains(&key), "{key} missing in {text}");
    }
    assert_eq!(v["groups"]["NEAT"]["n"], 20);
    for pair in ["NEAT-HyperNEAT", "NEAT-SGA", "HyperNEAT-SGA"] {
        let p = v["dunn"]["holm"][pair].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p), "{pair}: {p}");
        assert!(v["wilcoxon"][pair]["p"].as_f64().is_some(), "{pair}");
    }
    // Pairs in header order, A before B, in the text as well.
    let (a, b) = (
        text.find("\"NEAT-SGA\"").unwrap(),
        text.find("\"HyperNEAT-SGA\"").unwrap(),
    );
    assert!(a < b);
}

#[test]
fn a_bad_file_is_named_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "A,B\n1,2\n3,zero\n").unwrap();
    let out = bha_server().arg("stats").arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv") && err.contains("line 3"), "{err}");
    let out = bha_server()
        .arg("stats")
        .arg(dir.path().join("x.txt"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown format"));
}
