//! The batch engine (issue 15): every lane of `World::run_batch` gives the bits of `World::run`
//! on its field alone, on every instruction-set path this CPU runs (`BatchPath`: AVX-512F with
//! eight lanes, AVX2 with four, the portable two-lane path), also when one lane diverges and the others go on. The oracle is the single run, itself checked against the
//! reference engine in `conformance.rs`.

mod common;

use bha_sim::{BatchPath, Morphology, SimOutcome, SimSettings, World};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;

/// Every field of an outcome; `{:?}` prints each `f64` in its shortest round-trip form, so equal
/// text means equal bits.
fn bits(out: &SimOutcome) -> String {
    format!("{out:?}")
}

/// A random phase field: offsets in [−2, 2) from a seed.
fn field(cells: usize, seed: u64) -> Vec<f64> {
    bha_sim::builtin::seeded_field(cells, seed, 2.0)
}

/// The three catheters, read once (for a test gated on their files: the paper's data).
fn catheters() -> &'static [Morphology; 3] {
    static CATHETERS: std::sync::OnceLock<[Morphology; 3]> = std::sync::OnceLock::new();
    CATHETERS.get_or_init(|| [1, 2, 3].map(common::catheter))
}

/// Every batch path this CPU runs (and `run_batch`, on the default path) against single runs of the
/// same fields.
fn check_batch(world: &World, fields: &[Vec<f64>]) -> Vec<SimOutcome> {
    let refs: Vec<&[f64]> = fields.iter().map(Vec::as_slice).collect();
    let singles: Vec<SimOutcome> = fields.iter().map(|f| world.run(f).unwrap()).collect();
    let paths = BatchPath::available();
    let runs = paths
        .iter()
        .map(|&p| (p.name(), world.run_batch_on(p, &refs)))
        .chain([("default", world.run_batch(&refs))]);
    for (path, batch) in runs {
        assert_eq!(batch.len(), fields.len());
        for (i, (b, single)) in batch.into_iter().zip(&singles).enumerate() {
            assert_eq!(bits(&b.unwrap()), bits(single), "{path} path, field {i}");
        }
    }
    singles
}

/// The paper's settings with the smallest strain limit (from a doubling series) under which some
/// of `fields` diverge on catheter_2 and some do not, with that world; `None` if no limit splits
/// them.
fn splitting_world(fields: &[Vec<f64>]) -> Option<World> {
    let morphology = &catheters()[1];
    (0..12)
        .map(|k| 0.005 * f64::from(1u32 << k))
        .find_map(|max_strain| {
            let settings = SimSettings {
                max_strain,
                ..SimSettings::paper()
            };
            let world = World::new(morphology, &settings).unwrap();
            let diverged: Vec<bool> = fields
                .iter()
                .map(|f| world.run(f).unwrap().diverged)
                .collect();
            (diverged.contains(&true) && diverged.contains(&false)).then_some(world)
        })
}

/// Random catheter, random fields (full batches and partial ones on every path).
#[test]
fn every_lane_equals_its_single_run() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    let cases = (0usize..3, proptest::collection::vec(any::<u64>(), 1..12));
    TestRunner::new(ProptestConfig::with_cases(6))
        .run(&cases, |(catheter, seeds)| {
            let morphology = &catheters()[catheter];
            let world = World::new(morphology, &SimSettings::paper()).unwrap();
            let fields: Vec<Vec<f64>> = seeds
                .iter()
                .map(|&s| field(morphology.cell_count(), s))
                .collect();
            check_batch(&world, &fields);
            Ok(())
        })
        .unwrap();
}

/// A batch where some lanes diverge and others run to the end (under the strain limit that
/// splits the fields), on every path: nine fields, so the widest path has a full batch and a
/// partial one.
#[test]
fn a_diverging_lane_does_not_disturb_the_others() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    TestRunner::new(ProptestConfig::with_cases(6))
        .run(&proptest::array::uniform8(any::<u64>()), |seeds| {
            let cells = catheters()[1].cell_count();
            // φ = 0 everywhere bends nothing; the random fields bend the catheter.
            let mut fields = vec![vec![0.0; cells]];
            fields.extend(seeds.iter().map(|&s| field(cells, s)));
            let world = splitting_world(&fields);
            prop_assert!(world.is_some(), "some strain limit splits the fields");
            let singles = check_batch(&world.unwrap(), &fields);
            prop_assert!(singles.iter().any(|o| o.diverged) && singles.iter().any(|o| !o.diverged));
            Ok(())
        })
        .unwrap();
}

/// Without the paper's data, the same on the built-in morphologies and the project's own
/// designs: every lane equals its single run, on every path.
#[test]
fn every_lane_equals_its_single_run_on_the_projects_morphologies() {
    let lacking: Vec<&str> = BatchPath::ALL
        .iter()
        .filter(|p| !p.is_available())
        .map(|p| p.name())
        .collect();
    if !lacking.is_empty() {
        eprintln!(
            "this CPU lacks the batch paths {}: their lanes are not checked here",
            lacking.join(", ")
        );
    }
    let morphologies = [
        bha_sim::builtin::builtin("bender").unwrap(),
        common::project_bha(8),
    ];
    for (i, morphology) in morphologies.iter().enumerate() {
        let world = World::new(morphology, &SimSettings::paper()).unwrap();
        let fields: Vec<Vec<f64>> = (0..10)
            .map(|s| field(morphology.cell_count(), 100 * i as u64 + s))
            .collect();
        check_batch(&world, &fields);
    }
}

/// A field that fails validation gets its error and the others still run.
#[test]
fn a_bad_field_is_an_error_in_its_place() {
    let morphology = bha_sim::builtin::builtin("bender").unwrap();
    let world = World::new(&morphology, &SimSettings::paper()).unwrap();
    let good = field(morphology.cell_count(), 9);
    let short = vec![0.0; 3];
    let out = world.run_batch(&[&good, &short, &good]);
    assert!(out[1].is_err());
    let single = bits(&world.run(&good).unwrap());
    assert_eq!(bits(out[0].as_ref().unwrap()), single);
    assert_eq!(bits(out[2].as_ref().unwrap()), single);
}
