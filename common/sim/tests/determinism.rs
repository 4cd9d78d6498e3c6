//! Bit-identical results on rerun, from two threads at once, through `run_batch`, and between
//! the baseline and AVX2 variants of the step loop (issue 2, points 2 and 5).

mod common;

use bha_sim::{Morphology, SimOutcome, SimSettings, World};
use proptest::prelude::*;

/// The bits of every floating-point output (the others are compared with `==`).
fn bits(out: &SimOutcome) -> Vec<u64> {
    let mut v = vec![
        out.tip_dz_m.to_bits(),
        out.tip_dz_voxels.to_bits(),
        out.free_end_face_mean_dz_m.to_bits(),
        out.dt_s.to_bits(),
        out.t_end_s.to_bits(),
    ];
    v.extend(out.tip_start.iter().map(|x| x.to_bits()));
    v.extend(out.tip_final.iter().map(|x| x.to_bits()));
    for e in &out.trace {
        v.push(e.t_s.to_bits());
        v.extend(e.position_m.iter().map(|x| x.to_bits()));
    }
    v
}

fn field(cells: usize, seed: usize) -> Vec<f64> {
    (0..cells)
        .map(|i| (((i + 1) * (seed + 7) * 7919) % 2000) as f64 / 1000.0 - 1.0)
        .collect()
}

#[test]
fn rerun_and_two_threads_are_bit_identical() {
    let morphology = common::project_bha(4);
    let world = World::new(&morphology, &SimSettings::paper()).unwrap();
    let phases = field(morphology.cell_count(), 3);
    let first = world.run(&phases).unwrap();
    let second = world.run(&phases).unwrap();
    assert_eq!(bits(&first), bits(&second));
    assert_eq!(first, second);

    let (a, b) = std::thread::scope(|s| {
        let ha = s.spawn(|| world.run(&phases).unwrap());
        let hb = s.spawn(|| world.run(&phases).unwrap());
        (ha.join().unwrap(), hb.join().unwrap())
    });
    assert_eq!(bits(&a), bits(&first));
    assert_eq!(bits(&b), bits(&first));

    // A fresh world (topology rebuilt) gives the same bits too.
    let fresh = bha_sim::simulate(&morphology, &phases, &SimSettings::paper()).unwrap();
    assert_eq!(bits(&fresh), bits(&first));
}

/// The AVX2 variant that `run` picks on a CPU with AVX2 and the baseline variant give the same
/// bits: in both profiles, and with gravity and a floor (the general voxel pass).
fn check_instruction_set_variants(morphology: &Morphology) {
    let general = SimSettings {
        gravity: true,
        floor: true,
        ..SimSettings::paper()
    };
    for settings in [SimSettings::paper(), SimSettings::physical(), general] {
        let world = World::new(morphology, &settings).unwrap();
        for seed in [0, 5] {
            let phases = field(morphology.cell_count(), seed);
            let detected = world.run(&phases).unwrap();
            let baseline = world.run_baseline(&phases).unwrap();
            let label = format!("{} seed {seed}", morphology.name);
            assert_eq!(bits(&detected), bits(&baseline), "{label}");
            assert_eq!(detected, baseline, "{label}");
            assert!(detected.steps > 0 && !detected.trace.is_empty());
        }
    }
}

#[test]
fn instruction_set_variants_are_bit_identical() {
    // A full lattice and a design with holes.
    check_instruction_set_variants(&bha_sim::builtin::builtin("bender").unwrap());
    check_instruction_set_variants(&common::project_bha(8));
}

#[test]
fn instruction_set_variants_are_bit_identical_on_the_papers_catheters() {
    let Some(_) = bha_paper_data::test_files(bha_paper_data::MORPHOLOGIES) else {
        return;
    };
    for n in 1..=3 {
        check_instruction_set_variants(&common::catheter(n));
    }
}

#[test]
fn physical_profile_is_deterministic() {
    let morphology = common::beam([8, 2, 2], |x, _, z| if x > 0 && z == 0 { 3 } else { 1 });
    let world = World::new(&morphology, &SimSettings::physical()).unwrap();
    let phases = field(morphology.cell_count(), 1);
    let a = world.run(&phases).unwrap();
    let b = world.run(&phases).unwrap();
    assert_eq!(bits(&a), bits(&b));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// `run_batch` is `run` field by field, whatever the fields.
    #[test]
    fn batch_equals_single_runs(seeds in proptest::collection::vec(0usize..1000, 1..4)) {
        let morphology = common::beam([6, 3, 3], |x, y, z| if x > 0 && y == 1 && z < 2 { 3 } else { 1 });
        let world = World::new(&morphology, &SimSettings::paper()).unwrap();
        let fields: Vec<Vec<f64>> = seeds.iter().map(|&s| field(morphology.cell_count(), s)).collect();
        let refs: Vec<&[f64]> = fields.iter().map(|f| f.as_slice()).collect();
        let batch = world.run_batch(&refs);
        for (f, out) in fields.iter().zip(batch) {
            let single = world.run(f).unwrap();
            prop_assert_eq!(bits(&out.unwrap()), bits(&single));
        }
    }
}
