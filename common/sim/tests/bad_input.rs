//! Bad input gets a clear error, never a panic (issue 2, point 4, library side).

mod common;

use bha_sim::formats::paper_json;
use bha_sim::{simulate, BoundaryRegion, Horizon, Morphology, SimError, SimSettings, World};

fn ok_beam() -> Morphology {
    common::beam([4, 2, 2], |_, _, _| 1)
}

#[test]
fn phase_list_of_wrong_length() {
    let m = ok_beam();
    let err = simulate(&m, &[0.0; 3], &SimSettings::paper()).unwrap_err();
    assert!(matches!(
        err,
        SimError::PhaseLength {
            expected: 16,
            got: 3
        }
    ));
    assert!(err.to_string().contains("expected 16 values"), "{err}");
}

#[test]
fn non_finite_phase_names_the_cell() {
    let m = ok_beam();
    let mut phases = vec![0.0; 16];
    phases[5] = f64::NAN;
    let err = simulate(&m, &phases, &SimSettings::paper()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("value 5") && msg.contains("x = 1, y = 1, z = 0"),
        "{msg}"
    );
    phases[5] = f64::INFINITY;
    assert!(simulate(&m, &phases, &SimSettings::paper()).is_err());
}

#[test]
fn no_voxel_and_no_fixed_voxel() {
    let empty = common::beam([4, 2, 2], |_, _, _| 0);
    let err = World::new(&empty, &SimSettings::paper()).unwrap_err();
    assert!(matches!(err, SimError::NoVoxels { .. }), "{err}");
    assert!(err.to_string().contains("no voxel"));

    let mut free = ok_beam();
    free.boundary.clear();
    let err = World::new(&free, &SimSettings::paper()).unwrap_err();
    assert!(matches!(err, SimError::NoFixedVoxel { .. }), "{err}");

    let mut floating = common::beam([4, 2, 2], |x, _, _| u8::from(x > 0));
    floating.boundary = vec![BoundaryRegion::fixed_x0_face()];
    let err = World::new(&floating, &SimSettings::paper()).unwrap_err();
    assert!(matches!(err, SimError::NoFixedVoxel { .. }), "{err}");
}

#[test]
fn invalid_settings_are_rejected_with_the_field_name() {
    let m = ok_beam();
    let mut s = SimSettings::paper();
    s.slow_damping_z = -1.0;
    let msg = World::new(&m, &s).unwrap_err().to_string();
    assert!(msg.contains("slow_damping_z"), "{msg}");
    let mut s = SimSettings::paper();
    s.horizon = Horizon::StopTime {
        seconds: f64::INFINITY,
    };
    assert!(World::new(&m, &s)
        .unwrap_err()
        .to_string()
        .contains("horizon.seconds"));
    let mut s = SimSettings::paper();
    s.horizon = Horizon::StopTime { seconds: 1e6 };
    s.max_steps = 1000;
    assert!(matches!(
        World::new(&m, &s).unwrap_err(),
        SimError::TooManySteps { .. }
    ));
}

#[test]
fn inconsistent_morphologies_are_rejected() {
    let mut m = ok_beam();
    m.cells.pop();
    assert!(World::new(&m, &SimSettings::paper())
        .unwrap_err()
        .to_string()
        .contains("15 cell values"));
    let mut m = ok_beam();
    m.cells[3] = 7;
    let msg = World::new(&m, &SimSettings::paper())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("material 7") && msg.contains("palette does not define"),
        "{msg}"
    );
    let mut m = ok_beam();
    m.palette.get_mut(&1).unwrap().youngs_modulus_pa = 0.0;
    assert!(World::new(&m, &SimSettings::paper())
        .unwrap_err()
        .to_string()
        .contains("Elastic_Mod"));
    let mut m = ok_beam();
    m.voxel_size_m = f64::NAN;
    assert!(World::new(&m, &SimSettings::paper()).is_err());
}

#[test]
fn bad_paper_json_never_panics() {
    for text in [
        "",
        "null",
        "{}",
        "{\"a\": \"b\"}",
        "{\"a\": [\"0\"]}",
        "[[[[",
    ] {
        assert!(paper_json::parse(text).is_err(), "{text:?}");
    }
}

#[test]
fn divergence_is_reported_in_the_outcome_not_as_an_error() {
    let m = bha_sim::builtin::builtin("bender").unwrap();
    let mut s = SimSettings::paper();
    s.max_strain = 1e-6; // any real strain now counts as divergence
    let out = simulate(&m, &vec![0.0; m.cell_count()], &s).unwrap();
    assert!(out.diverged);
    assert!(
        out.steps < 22,
        "the run stops at the divergent step ({} steps)",
        out.steps
    );
    assert!(out.tip_dz_m.is_finite());
}
