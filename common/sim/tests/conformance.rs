//! The paper profile reproduces `reference/conformance.json` bit for bit (issues 2 and 25): in
//! all six cases the tip displacement and every trace entry (time and position) have the
//! reference engine's `f64` bits, with matching step count, dt, voxel/bond/fixed/surface counts
//! and collision-pair min/max. The file's tolerance is kept only for the free-end face's mean,
//! which the file's author computed outside the engine (its summation order is not the
//! engine's).

use std::path::Path;

use bha_sim::formats::paper_json;
use bha_sim::{simulate, SimSettings};
use serde_json::Value;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

#[test]
fn paper_profile_matches_the_reference_engine() {
    let Some([conformance, ..]) = bha_paper_data::test_files([
        "reference/conformance.json",
        "morphologies/catheter_1.json",
        "morphologies/catheter_2.json",
        "morphologies/catheter_3.json",
    ]) else {
        return;
    };
    let reference: Value =
        serde_json::from_str(&read(&conformance)).expect("conformance.json is JSON");
    let tolerance = reference["tolerance_m"].as_f64().unwrap();
    let cases = reference["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let settings = SimSettings::paper();
    let mut report = Vec::new();
    for case in cases {
        let file = case["morphology"].as_str().unwrap();
        let morphology = paper_json::parse(&read(&bha_paper_data::path(file))).unwrap();
        let phase = case["phase_offset_all_voxels"].as_f64().unwrap();
        let phases = vec![phase; morphology.cell_count()];
        let out = simulate(&morphology, &phases, &settings).unwrap();
        let expected = case["expected_tip_dz_m"].as_f64().unwrap();
        let label = format!("{file} φ={phase}");
        report.push(format!(
            "{label}: tip dz {:e} expected {:e} (bits {}); pairs {:?}; face {:.9} vs {:.9}",
            out.tip_dz_m,
            expected,
            if out.tip_dz_m.to_bits() == expected.to_bits() {
                "equal"
            } else {
                "differ"
            },
            out.collision_pairs_min_max,
            out.free_end_face_mean_dz_m,
            case["free_end_face_mean_dz_m"].as_f64().unwrap_or(f64::NAN),
        ));
        assert!(!out.diverged, "{label} diverged");
        assert_eq!(out.steps, case["steps"].as_u64().unwrap(), "{label} steps");
        assert_eq!(
            out.dt_s.to_bits(),
            case["dt_s"].as_f64().unwrap().to_bits(),
            "{label} dt"
        );
        assert_eq!(
            out.voxels as u64,
            case["voxels"].as_u64().unwrap(),
            "{label} voxels"
        );
        assert_eq!(
            out.bonds as u64,
            case["bonds"].as_u64().unwrap(),
            "{label} bonds"
        );
        assert_eq!(
            out.fixed_voxels as u64,
            case["fixed_voxels"].as_u64().unwrap(),
            "{label} fixed"
        );
        assert_eq!(
            out.surface_voxels as u64,
            case["surface_voxels"].as_u64().unwrap(),
            "{label} surface"
        );
        let pairs: Vec<usize> = case["collision_pairs_min_max"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(
            out.collision_pairs_min_max.to_vec(),
            pairs,
            "{label} collision pairs"
        );
        let trace = case["trace"].as_array().unwrap();
        assert_eq!(out.trace.len(), trace.len(), "{label} trace length");
        for (mine, theirs) in out.trace.iter().zip(trace) {
            assert_eq!(
                mine.step,
                theirs["step"].as_u64().unwrap(),
                "{label} trace step"
            );
            assert_eq!(
                mine.t_s.to_bits(),
                theirs["t"].as_f64().unwrap().to_bits(),
                "{label} trace step {} t",
                mine.step
            );
            for (a, key) in ["x", "y", "z"].iter().enumerate() {
                let want = theirs[key].as_f64().unwrap();
                assert_eq!(
                    mine.position_m[a].to_bits(),
                    want.to_bits(),
                    "{label} trace step {} {key}: {:e} vs {want:e}",
                    mine.step,
                    mine.position_m[a]
                );
            }
        }
        let face = case["free_end_face_mean_dz_m"].as_f64().unwrap();
        assert!(
            (out.free_end_face_mean_dz_m - face).abs() < tolerance,
            "{label} free-end face mean dz {} vs {face}",
            out.free_end_face_mean_dz_m
        );
        assert_eq!(
            out.tip_dz_m.to_bits(),
            expected.to_bits(),
            "{label}: tip dz {:e} expected {expected:e}\n{}",
            out.tip_dz_m,
            report.join("\n")
        );
    }
    println!("{}", report.join("\n"));
}
