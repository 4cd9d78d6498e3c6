//! The paper profile reproduces `reference/conformance.json` (issue 2, point 1): all six cases
//! within the file's tolerance, with matching step count, dt, voxel/bond/fixed/surface counts and
//! collision-pair min/max.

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
            "{label}: tip dz {:.12} expected {:.12} (diff {:.3e}); pairs {:?}; face {:.9} vs {:.9}",
            out.tip_dz_m,
            expected,
            out.tip_dz_m - expected,
            out.collision_pairs_min_max,
            out.free_end_face_mean_dz_m,
            case["free_end_face_mean_dz_m"].as_f64().unwrap_or(f64::NAN),
        ));
        assert!(!out.diverged, "{label} diverged");
        assert_eq!(out.steps, case["steps"].as_u64().unwrap(), "{label} steps");
        assert!(
            (out.dt_s - case["dt_s"].as_f64().unwrap()).abs() < 1e-12,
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
            for (a, key) in ["x", "y", "z"].iter().enumerate() {
                let want = theirs[key].as_f64().unwrap();
                assert!(
                    (mine.position_m[a] - want).abs() < tolerance,
                    "{label} trace step {} {key}: {} vs {want}",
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
        assert!(
            (out.tip_dz_m - expected).abs() < tolerance,
            "{label}: tip dz {} expected {expected}\n{}",
            out.tip_dz_m,
            report.join("\n")
        );
    }
    println!("{}", report.join("\n"));
}
