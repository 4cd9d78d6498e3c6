//! The project's six morphologies (`data/morphologies/bha_4.json` … `bha_9.json`, found by the
//! morphology search): each satisfies the search's constraints, differs in at least 10 % of its
//! cells from the others and from the paper's BHA 1–3, and simulates without divergence in both
//! profiles under the uniform-phase controller. Their paper-profile score is checked against
//! the score the search recorded (`data/morphologies/designs.csv`, the search's own output: a
//! regression check of the scoring, not an independent oracle). The search ran before the engine
//! was made bit-exact to the reference engine (issue 25), and that change moved final positions by
//! about one ulp, so the recorded scores are matched to a relative 1e-9, not bit for bit; the
//! engine's own bit-exactness is `bha-sim`'s conformance test.

use bha_lab::morphology_search::distinct::difference;
use bha_lab::morphology_search::Constraints;
use bha_sim::formats::paper_json;
use bha_sim::{Morphology, SimSettings, World};

/// How far today's score may be from the one the search recorded with the engine of commit
/// `8916ed9` (about one ulp per step apart from today's exact engine; seen: 2e-13).
const RECORDED_SCORE_TOLERANCE: f64 = 1e-9;

const SIX: [&str; 6] = ["bha_4", "bha_5", "bha_6", "bha_7", "bha_8", "bha_9"];

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn data(name: &str) -> Morphology {
    let path = format!(
        "{}/../../data/morphologies/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    paper_json::parse(&read(&path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn published(k: usize) -> Morphology {
    let path = bha_paper_data::path(&format!("morphologies/catheter_{k}.json"));
    paper_json::parse(&read(&path.display().to_string())).unwrap()
}

/// Tip displacement in voxel lengths under every voxel at phase 0, and whether it diverged.
fn uniform_phase_score(m: &Morphology, settings: &SimSettings) -> (f64, bool) {
    let world = World::new(m, settings).unwrap();
    let out = world.run(&vec![0.0; m.cell_count()]).unwrap();
    (out.tip_dz_m / m.voxel_size_m, out.diverged)
}

/// Checks that each of `these` differs from each of `others` in at least 10 % of its cells.
fn assert_distinct<'a>(these: &[Morphology], others: impl Fn(usize) -> &'a [Morphology]) {
    for (i, m) in these.iter().enumerate() {
        for other in others(i) {
            let d = difference(&m.cells, &other.cells);
            assert!(d >= 0.10, "{} and {}: {d}", m.name, other.name);
        }
    }
}

#[test]
fn the_six_satisfy_the_constraints_and_are_distinct() {
    let six: Vec<Morphology> = SIX.iter().map(|n| data(n)).collect();
    for (i, m) in six.iter().enumerate() {
        assert_eq!(m.name, SIX[i]);
        Constraints::default()
            .check(m)
            .unwrap_or_else(|e| panic!("{}: {e}", m.name));
    }
    assert_distinct(&six, |i| &six[i + 1..]);
}

#[test]
fn the_six_differ_from_the_papers_three() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    let six: Vec<Morphology> = SIX.iter().map(|n| data(n)).collect();
    let published: Vec<Morphology> = (1..=3).map(published).collect();
    assert_distinct(&six, |_| published.as_slice());
}

#[test]
fn the_six_simulate_without_divergence_in_both_profiles() {
    for name in SIX {
        let m = data(name);
        for settings in [SimSettings::paper(), SimSettings::physical()] {
            let (dz, diverged) = uniform_phase_score(&m, &settings);
            assert!(!diverged, "{name} diverged ({:?})", settings.profile);
            assert!(dz.is_finite(), "{name}: tip {dz} ({:?})", settings.profile);
        }
    }
}

#[test]
fn the_six_score_what_the_search_recorded() {
    let path = format!(
        "{}/../../data/morphologies/designs.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let csv = read(&path);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut seen = 0;
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let name = fields[col("name")];
        let recorded: f64 = fields[col("fitness_voxels")].parse().unwrap();
        let (dz, _) = uniform_phase_score(&data(name), &SimSettings::paper());
        let relative = (dz - recorded).abs() / recorded.abs();
        assert!(
            relative <= RECORDED_SCORE_TOLERANCE,
            "{name}: {dz} vs recorded {recorded} (relative difference {relative:e})"
        );
        seen += 1;
    }
    assert_eq!(seen, SIX.len());
}
