//! `evolve --neat-config`: a neat-python INI file drives the run, and its fitness threshold ends
//! the run as neat-python's does (before breeding); such a run is complete for `--resume`. A bad
//! config or one given to the GA is refused before anything is written, and so is the paper's
//! own file (its `feed_forward = False`).

use std::path::Path;

use bha_evo::NeatConfig;
use bha_tests::{algorithm_run_args, binary, summary, Proc, TIMEOUT};

/// The paper's NEAT settings (`NeatConfig::paper()`, feed-forward genomes) with another
/// `fitness_threshold` and `pop_size`, written as a neat-python INI file.
fn paper_cfg_with(dir: &Path, threshold: f64, pop_size: usize) -> String {
    let mut config = NeatConfig::paper();
    config.fitness_threshold = threshold;
    config.pop_size = pop_size;
    let path = dir.join(format!("neat-{threshold}.cfg"));
    std::fs::write(&path, config.to_neat_python_ini()).unwrap();
    path.display().to_string()
}

fn with_config(mut args: Vec<String>, cfg: &str) -> Vec<String> {
    // `--population` would override the file's pop_size: drop it.
    if let Some(i) = args.iter().position(|a| a == "--population") {
        args.drain(i..i + 2);
    }
    args.extend([
        "--neat-config".into(),
        cfg.into(),
        "--local-workers".into(),
        "2".into(),
    ]);
    args
}

#[test]
fn the_fitness_threshold_of_the_neat_config_ends_the_run_before_breeding() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = paper_cfg_with(tmp.path(), -1000.0, 8);
    let out = tmp.path().join("solved");
    let args = with_config(algorithm_run_args(&out, "neat", 5, 20), &cfg);
    let mut server = Proc::spawn("threshold", &binary("bha-server"), &args);
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["generations"], 1, "{s}");
    assert_eq!(s["population"], 8, "{s}");
    assert_eq!(s["evaluations"], 8, "{s}");
    assert_eq!(s["reached_threshold"], true, "{s}");
    assert!(server.stderr_text().contains("fitness threshold"));
    let csv = std::fs::read_to_string(out.join("generations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    assert!(out.join("best_genome.json").is_file());

    // The run is complete: a resume reports it and evaluates nothing more.
    let resume = vec![
        "evolve".to_string(),
        "--resume".into(),
        out.display().to_string(),
        "--format".into(),
        "json".into(),
    ];
    let mut again = Proc::spawn("resume", &binary("bha-server"), &resume);
    let s2 = summary(&again.wait_success(TIMEOUT));
    assert_eq!(s2["generations"], 1, "{s2}");
    assert_eq!(s2["evaluations"], 8, "{s2}");
    assert!(again.stderr_text().contains("already complete"));

    // The paper's own threshold (0.5 voxel lengths) is far above what 2 generations reach:
    // the run goes on to its last generation.
    let cfg = paper_cfg_with(tmp.path(), 0.5, 8);
    let out = tmp.path().join("unsolved");
    let args = with_config(algorithm_run_args(&out, "hyperneat", 2, 20), &cfg);
    let mut server = Proc::spawn("paper-threshold", &binary("bha-server"), &args);
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["generations"], 2, "{s}");
    assert_eq!(s["reached_threshold"], false, "{s}");
}

#[test]
fn a_bad_neat_config_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let good = paper_cfg_with(tmp.path(), 0.5, 8);
    let misspelled = tmp.path().join("misspelled.cfg");
    let text = std::fs::read_to_string(&good)
        .unwrap()
        .replace("[NEAT]", "[NEAT]\npop_sise = 8");
    std::fs::write(&misspelled, text).unwrap();
    let misspelled = misspelled.display().to_string();
    // The paper's settings as its file has them: feed_forward = False.
    let recurrent = tmp.path().join("recurrent.cfg");
    let mut config = NeatConfig::paper();
    config.genome.feed_forward = false;
    std::fs::write(&recurrent, config.to_neat_python_ini()).unwrap();
    let recurrent = recurrent.display().to_string();
    for (algorithm, cfg, expected) in [
        ("neat", recurrent.as_str(), "feed_forward"),
        ("neat", misspelled.as_str(), "pop_sise"),
        ("ga", good.as_str(), "--neat-config"),
        ("neat", "/nonexistent/neat.cfg", "/nonexistent/neat.cfg"),
    ] {
        assert_refused(tmp.path(), algorithm, cfg, expected);
    }
}

#[test]
fn the_papers_own_neat_config_is_refused_for_its_feed_forward() {
    let Some([paper]) = bha_paper_data::test_files(["reference/paper_controller_NEAT.cfg"]) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    assert_refused(tmp.path(), "neat", paper.to_str().unwrap(), "feed_forward");
}

/// Runs `evolve --algorithm ALGORITHM --neat-config CFG` and checks that it fails with
/// `expected` on stderr before writing a run directory.
fn assert_refused(tmp: &Path, algorithm: &str, cfg: &str, expected: &str) {
    let out = tmp.join("run");
    let args = with_config(algorithm_run_args(&out, algorithm, 2, 4), cfg);
    let mut server = Proc::spawn("bad-config", &binary("bha-server"), &args);
    let status = server.wait(TIMEOUT);
    assert!(!status.success(), "{cfg}: the run started");
    let stderr = server.stderr_text();
    assert!(stderr.contains(expected), "{cfg}: {stderr}");
    assert!(!out.exists(), "{cfg}: a run directory was written");
}
