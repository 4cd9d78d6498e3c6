//! Issue 16 on the command line: `evolve --algorithm cmaes | neat-cmaes` run as the built binary
//! (the JSON summary within the budget, `--neat-share` and `--sigma0` in the config), and
//! `--neat-share` refused outside (0, 1), `--sigma0` at or below 0, or either for another
//! designer, with a message naming the flag, a non-zero exit and nothing written.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn bha(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bha-server"))
        .args(args)
        .output()
        .expect("run bha-server")
}

fn evolve(out: &Path, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "evolve",
        "--generations",
        "3",
        "--population",
        "6",
        "--local-workers",
        "1",
        "--format",
        "json",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    bha(&args)
}

#[test]
fn cmaes_designers_run_within_the_budget() {
    let tmp = tempfile::tempdir().unwrap();
    for (algorithm, extra) in [
        ("cmaes", &["--sigma0", "0.125"][..]),
        (
            "neat-cmaes",
            &["--neat-share", "0.5", "--sigma0", "0.0625"][..],
        ),
    ] {
        let out = tmp.path().join(algorithm);
        let mut args = vec!["--algorithm", algorithm];
        args.extend_from_slice(extra);
        let output = evolve(&out, &args);
        assert!(
            output.status.success(),
            "{algorithm}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let s: Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(s["algorithm"], algorithm, "{s}");
        assert_eq!(s["evaluations"], 18, "{s}");
        assert!(s["best_fitness_voxels"].is_f64(), "{s}");
        let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
        assert!(
            config.contains(&format!("algorithm = \"{algorithm}\"")),
            "{config}"
        );
    }
    let config = std::fs::read_to_string(tmp.path().join("neat-cmaes/config.toml")).unwrap();
    assert!(config.contains("neat_share = 0.5"), "{config}");
    assert!(config.contains("sigma0_periods = 0.0625"), "{config}");
    let config = std::fs::read_to_string(tmp.path().join("cmaes/config.toml")).unwrap();
    assert!(config.contains("sigma0_periods = 0.125"), "{config}");
}

#[test]
fn a_bad_neat_share_is_refused_naming_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    for (extra, expected) in [
        (
            &["--algorithm", "neat-cmaes", "--neat-share", "1.5"][..],
            "--neat-share 1.5",
        ),
        (
            &["--algorithm", "neat-cmaes", "--neat-share", "0"][..],
            "--neat-share 0",
        ),
        (
            &["--algorithm", "cmaes", "--neat-share", "0.5"][..],
            "--neat-share is not a setting of the cmaes designer",
        ),
        (
            &["--algorithm", "cmaes", "--sigma0", "0"][..],
            "--sigma0 0: CMA-ES's initial step size must be finite and above 0",
        ),
        (
            &["--algorithm", "ga", "--sigma0", "0.1"][..],
            "--sigma0 is not a setting of the ga designer (only of cmaes and neat-cmaes)",
        ),
    ] {
        let output = evolve(&out, extra);
        assert!(!output.status.success(), "{extra:?} was accepted");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(expected), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?}: the run directory was created");
    }
}

/// A new run pointed at a directory in use is refused in the flags' names (the library's error
/// names no flag): `--out` that holds a run says `--resume`, one with other files says to choose
/// another; nothing in it is touched.
#[test]
fn an_out_directory_in_use_is_refused_naming_the_flags() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let first = evolve(&run, &["--algorithm", "ga"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let config = std::fs::read(run.join("config.toml")).unwrap();
    let again = evolve(&run, &["--algorithm", "ga"]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success());
    assert!(
        err.contains("--out") && err.contains("already holds a run") && err.contains("--resume"),
        "{err}"
    );
    assert_eq!(std::fs::read(run.join("config.toml")).unwrap(), config);

    let other = tmp.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let refused = evolve(&other, &["--algorithm", "ga"]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        err.contains("--out") && err.contains("is not empty"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
}
