//! Sanity of the `physical` profile (issue 2, point 3; docs/design/physics.md section 11).

mod common;

use bha_sim::{simulate, BoundaryRegion, Horizon, Morphology, SimSettings};

const L: f64 = 0.05;

fn all_zero(m: &Morphology) -> Vec<f64> {
    vec![0.0; m.cell_count()]
}

#[test]
fn passive_beam_at_rest_stays_at_rest() {
    let m = common::beam([20, 2, 2], |_, _, _| 1);
    let out = simulate(&m, &all_zero(&m), &SimSettings::physical()).unwrap();
    assert!(!out.diverged);
    for a in 0..3 {
        let drift = (out.tip_final[a] - out.tip_start[a]).abs();
        assert!(drift < 1e-9, "axis {a}: drift {drift:e} m");
    }
}

#[test]
fn catheter_without_actuation_stays_at_rest() {
    let Some(_) = bha_paper_data::test_files(["morphologies/catheter_1.json"]) else {
        return;
    };
    // The paper's morphology has edge-touching voxels that the reference rule repels at rest;
    // the physical contact model must not.
    let m = common::catheter(1);
    let mut s = SimSettings::physical();
    s.temp_amp = 0.0;
    s.horizon = Horizon::StopTime { seconds: 0.07 };
    let out = simulate(&m, &all_zero(&m), &s).unwrap();
    for a in 0..3 {
        assert!((out.tip_final[a] - out.tip_start[a]).abs() < 1e-9);
    }
}

#[test]
fn cantilever_under_tip_load_matches_euler_bernoulli() {
    let mut m = common::beam([20, 2, 2], |_, _, _| 1);
    let force = 1.0; // N, total on the free-end face
    m.boundary.push(BoundaryRegion {
        corner: [0.99, 0.0, 0.0],
        size: [0.01, 1.0, 1.0],
        dof_fixed: 0,
        force_n: [0.0, 0.0, -force],
        torque_nm: [0.0; 3],
    });
    let mut s = SimSettings::physical();
    s.temp_amp = 0.0;
    // Near-critical damping of the first bending mode (ω_axial/ω_1 ≈ 180) so it settles fast.
    s.slow_damping_z = 0.006;
    s.horizon = Horizon::StopTime { seconds: 40.0 };
    let out = simulate(&m, &all_zero(&m), &s).unwrap();
    assert!(!out.diverged);
    let e = 5.0e6;
    let span = 19.0 * L; // fixed voxel centre to tip voxel centre
    let i = (2.0 * L).powi(4) / 12.0;
    let expected = force * span.powi(3) / (3.0 * e * i);
    let deflection = -out.tip_dz_m;
    let error = (deflection - expected).abs() / expected;
    println!("tip deflection {deflection:e} m, Euler-Bernoulli {expected:e} m");
    assert!(
        error < 0.05,
        "tip deflection {deflection:e} m vs Euler-Bernoulli {expected:e} m ({:.1} %)",
        error * 100.0
    );
}

/// A short beam actuated slowly (period ≫ its first bending period) from rest to full expansion
/// (a quarter period with φ = 0), with a moderate strain amplitude (0.05).
fn actuated(material: impl Fn(usize, usize, usize) -> u8) -> f64 {
    let m = common::beam([10, 2, 2], material);
    let mut s = SimSettings::physical();
    s.temp_amp = 5.0;
    s.temp_period_s = 60.0;
    s.slow_damping_z = 0.02;
    s.horizon = Horizon::StopTime { seconds: 15.0 };
    let out = simulate(&m, &all_zero(&m), &s).unwrap();
    assert!(!out.diverged);
    assert!(
        out.tip_final[0] - out.tip_start[0] > 1e-3,
        "the active part expands: {:?} -> {:?}",
        out.tip_start,
        out.tip_final
    );
    out.tip_dz_m
}

#[test]
fn actuating_the_bottom_half_bends_up_the_top_half_down() {
    let up = actuated(|x, _, z| if x > 0 && z == 0 { 3 } else { 1 });
    let down = actuated(|x, _, z| if x > 0 && z == 1 { 3 } else { 1 });
    assert!(up > 1e-3, "bottom half active: tip dz {up:e} m");
    assert!(down < -1e-3, "top half active: tip dz {down:e} m");
}

#[test]
fn uniform_actuation_of_a_symmetric_beam_does_not_bend_it() {
    let bent = actuated(|x, _, z| if x > 0 && z == 0 { 3 } else { 1 });
    let dz = actuated(|x, _, _| if x > 0 { 3 } else { 1 });
    // Not bit-exact zero (the mirror images round differently), but no bending to speak of.
    assert!(
        dz.abs() < 1e-5 && dz.abs() < 1e-3 * bent.abs(),
        "uniform: tip dz {dz:e} m (half actuated: {bent:e} m)"
    );
}
