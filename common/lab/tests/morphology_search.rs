//! The morphology search (issue 13): a shortened search is deterministic (bit-identical outputs
//! for the same seed, also across an interruption and `resume`), and every design it outputs
//! satisfies the constraints and the distinctness measure. The constraints themselves are
//! checked against the paper's three published BHAs, which share them (when the paper's data is
//! there); the search runs against one of the project's own designs.

mod evaluator_support;

use std::path::Path;

use bha_lab::morphology_search::constraints::{drop_floating, paper_morphology};
use bha_lab::morphology_search::distinct::{difference, Reference};
use bha_lab::morphology_search::files::{read_checkpoint, SearchDirError};
use bha_lab::morphology_search::{driver, Constraints, SearchConfig};
use bha_lab::{Evaluator, InlineEvaluator};
use bha_sim::formats::paper_json;
use evaluator_support::StopsAfter;

fn published(k: usize) -> bha_sim::Morphology {
    let path = bha_paper_data::path(&format!("morphologies/catheter_{k}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    paper_json::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The project's BHA 4 (`data/morphologies/bha_4.json`), which satisfies the constraints.
fn bha_4() -> bha_sim::Morphology {
    paper_json::parse(include_str!("../../../data/morphologies/bha_4.json")).unwrap()
}

fn short_config() -> SearchConfig {
    let mut config = SearchConfig::new(7);
    config.generations = 3;
    config.neat = bha_lab::morphology_search::config::design_neat(8);
    config.keep = 4;
    config.references = vec![Reference {
        name: "bha_4".into(),
        source: "bha_4.json".into(),
        cells: bha_4().cells,
    }];
    config
}

fn run_to_end(dir: &Path, config: SearchConfig, evaluator: &dyn Evaluator) {
    let mut state = driver::start(dir, config).unwrap();
    let progress = driver::progress_for(&state);
    driver::run(dir, &mut state, evaluator, &progress).unwrap();
}

/// Every file of the search directory whose content is a pure function of the config: all but
/// `generations.csv`, whose last column is wall time (compared without it).
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for name in ["designs.csv", "references.csv"] {
        files.push((name.to_string(), std::fs::read(dir.join(name)).unwrap()));
    }
    let mut designs: Vec<_> = std::fs::read_dir(dir.join("designs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    designs.sort();
    for path in designs {
        files.push((
            path.file_name().unwrap().to_string_lossy().into_owned(),
            std::fs::read(&path).unwrap(),
        ));
    }
    let csv = std::fs::read_to_string(dir.join("generations.csv")).unwrap();
    let without_seconds: String = csv
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string() + "\n")
        .collect();
    files.push(("generations.csv".into(), without_seconds.into_bytes()));
    let state = read_checkpoint(dir).unwrap();
    files.push((
        "neat".into(),
        serde_json::to_vec(&(&state.neat, &state.archive)).unwrap(),
    ));
    files
}

#[test]
fn the_same_seed_gives_bit_identical_designs_that_satisfy_the_constraints() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run_to_end(&a, short_config(), &InlineEvaluator::default());
    run_to_end(&b, short_config(), &InlineEvaluator::default());
    let (out_a, out_b) = (outputs(&a), outputs(&b));
    assert_eq!(out_a, out_b);

    let config = short_config();
    let mut cells = Vec::new();
    for rank in 0..config.keep {
        let name = config.design_name(rank);
        let Ok(text) = std::fs::read_to_string(a.join("designs").join(format!("{name}.json")))
        else {
            continue;
        };
        let m = paper_json::parse(&text).unwrap();
        assert_eq!(m.name, name);
        config.constraints.check(&m).unwrap();
        let vxa = std::fs::read_to_string(a.join("designs").join(format!("{name}.vxa"))).unwrap();
        let world = bha_sim::formats::vxa::import_vxa(&vxa, &name).unwrap();
        assert_eq!(world.morphology.cells, m.cells);
        cells.push(m.cells);
    }
    assert!(!cells.is_empty(), "the short search kept no design");
    for (i, x) in cells.iter().enumerate() {
        assert!(difference(x, &config.references[0].cells) >= config.min_difference);
        for y in &cells[i + 1..] {
            assert!(difference(x, y) >= config.min_difference);
        }
    }
    // Another seed searches elsewhere.
    let c = tmp.path().join("c");
    let mut other = short_config();
    other.seed = 8;
    run_to_end(&c, other, &InlineEvaluator::default());
    assert_ne!(outputs(&c), out_a);
}

#[test]
fn an_interrupted_search_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let (straight, stopped) = (tmp.path().join("straight"), tmp.path().join("stopped"));
    run_to_end(&straight, short_config(), &InlineEvaluator::default());

    let mut state = driver::start(&stopped, short_config()).unwrap();
    // The references' batch and generation 0, then the interruption.
    let stopper = StopsAfter::interrupting(2);
    let progress = driver::progress_for(&state);
    let err = driver::run(&stopped, &mut state, &stopper, &progress).unwrap_err();
    assert!(err.to_string().contains("interrupted"), "{err}");
    let mut resumed = driver::resume(&stopped).unwrap();
    assert_eq!(resumed.history.len(), 1);
    let progress = driver::progress_for(&resumed);
    driver::run(
        &stopped,
        &mut resumed,
        &InlineEvaluator::default(),
        &progress,
    )
    .unwrap();
    assert_eq!(outputs(&stopped), outputs(&straight));
}

#[test]
fn a_directory_that_is_not_empty_or_holds_no_search_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("notes.txt"), "mine").unwrap();
    let err = driver::start(tmp.path(), short_config()).unwrap_err();
    assert!(
        matches!(err, SearchDirError::NotEmpty { .. }) && err.to_string().contains("not empty"),
        "{err}"
    );
    assert!(
        !err.to_string().contains("--"),
        "no flag in a library error: {err}"
    );
    assert!(!tmp.path().join("checkpoint.json").exists());
    let err = driver::resume(tmp.path()).unwrap_err();
    assert!(
        err.to_string().contains("no morphology search here"),
        "{err}"
    );
    std::fs::write(tmp.path().join("checkpoint.json"), "{\"config\": 3}").unwrap();
    let err = driver::resume(tmp.path()).unwrap_err();
    assert!(err.to_string().contains("checkpoint.json"), "{err}");
}

#[test]
fn the_published_bhas_satisfy_the_constraints() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    // The constraints are the properties the paper's three published morphologies share.
    for k in 1..=3 {
        Constraints::default().check(&published(k)).unwrap();
    }
}

#[test]
fn broken_constraints_are_named() {
    let m = bha_4();
    let c = Constraints::default();
    // A hole in the shell.
    let mut holed = m.clone();
    let at = holed.index(5, 0, 3);
    holed.cells[at] = 0;
    let err = c.check(&holed).unwrap_err().to_string();
    assert!(err.contains("shell cell (5, 0, 3)"), "{err}");
    // Too few voxels: the bare shell (632 cells).
    let shell = paper_morphology(
        "shell",
        (0..m.cell_count())
            .map(|i| {
                let [x, y, z] = m.coords(i);
                u8::from(bha_lab::morphology_search::constraints::on_shell([x, y, z]))
            })
            .collect(),
    );
    let err = c.check(&shell).unwrap_err().to_string();
    assert!(
        err.contains("632 voxels, outside the allowed 800 ..= 1260"),
        "{err}"
    );
}

#[test]
fn floating_voxels_are_dropped_and_connected_ones_kept() {
    // A shell with an empty interior, one voxel touching the shell and one floating in the middle.
    let base = bha_sim::builtin::builtin("bender").unwrap();
    let mut cells: Vec<u8> = (0..base.cell_count())
        .map(|i| {
            let [x, y, z] = base.coords(i);
            u8::from(bha_lab::morphology_search::constraints::on_shell([x, y, z]))
        })
        .collect();
    let touching = base.index(1, 1, 1);
    let floating = base.index(9, 3, 3);
    cells[touching] = 3;
    cells[floating] = 3;
    assert_eq!(drop_floating(&mut cells), 1);
    assert_eq!((cells[touching], cells[floating]), (3, 0));
}
