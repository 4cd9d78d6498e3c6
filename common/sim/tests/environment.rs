//! The environment of the `physical` profile (issue 36, part 1; docs/design/physics.md, section
//! 13) against closed forms: terminal velocities under drag, a block on an inclined plane with
//! Coulomb friction, a free fall's energy; no environment gives today's bits; bad settings are
//! refused with the field named.

mod common;

use std::collections::BTreeMap;

use bha_sim::environment::{CUBE_DRAG_COEFFICIENT, STOKES_PER_FACE};
use bha_sim::{
    BatchPath, BoundaryRegion, Environment, Fluid, Horizon, Material, Morphology, SimError,
    SimOutcome, SimSettings, Wall, World,
};

/// Edge of the test voxel, in m.
const L: f64 = 0.01;
/// Its material's density, in kg/m³ (twice water's, so that it sinks).
const RHO: f64 = 2000.0;
/// Its Young's modulus, in Pa (soft: a large time step).
const E: f64 = 1.0e5;
/// |g|, in m/s² (the settings' `grav_acc_m_s2` is −G).
const G: f64 = 9.81;
/// The free voxel's mass, in kg.
const M: f64 = RHO * L * L * L;

/// Three cells in a row, the middle one empty: a fixed voxel at x = 0 (a morphology needs one)
/// and a free voxel at x = 2 that shares no face with it, so all six of its faces are exposed.
fn free_voxel() -> Morphology {
    let material = Material {
        name: "test".to_string(),
        youngs_modulus_pa: E,
        density_kg_m3: RHO,
        poisson_ratio: 0.35,
        cte_per_k: 0.0,
        static_friction: 1.0,
        dynamic_friction: 0.5,
    };
    Morphology {
        name: "free voxel".to_string(),
        dims: [3, 1, 1],
        voxel_size_m: L,
        cells: vec![1, 0, 1],
        palette: BTreeMap::from([(1, material)]),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}

/// The physical profile with nothing that is not under test: no slow damping to ground, no
/// self-contact, no actuation; `seconds` of simulated time in `env`.
fn settings(env: Environment, seconds: f64) -> SimSettings {
    SimSettings {
        slow_damping_z: 0.0,
        self_collision: false,
        temp_amp: 0.0,
        horizon: Horizon::StopTime { seconds },
        environment: env,
        ..SimSettings::physical()
    }
}

/// The free voxel's centre after every step (index 0: at rest), and the time step.
fn track(s: &SimSettings) -> (Vec<[f64; 3]>, f64) {
    let m = free_voxel();
    let world = World::new(&m, s).unwrap();
    let mut path = vec![world.rest_positions_m()[1]];
    world
        .run_observed(&vec![0.0; m.cell_count()], &mut |view| {
            path.push(view.positions_m[1]);
        })
        .unwrap();
    (path, world.dt_s())
}

/// The velocity of the last step: the integrator moves by P·dt/m, so this is P/m.
fn last_velocity(path: &[[f64; 3]], dt: f64) -> [f64; 3] {
    let (a, b) = (path[path.len() - 2], path[path.len() - 1]);
    [0, 1, 2].map(|i| (b[i] - a[i]) / dt)
}

fn fluid(density_kg_m3: f64, viscosity_pa_s: f64) -> Environment {
    Environment {
        fluid: Some(Fluid {
            density_kg_m3,
            viscosity_pa_s,
        }),
        wall: None,
        gravity: true,
    }
}

/// The speed at which net weight balances c·v + q·v² (the positive root).
fn terminal_speed(weight: f64, c: f64, q: f64) -> f64 {
    if q == 0.0 {
        weight / c
    } else {
        (-c + (c * c + 4.0 * q * weight).sqrt()) / (2.0 * q)
    }
}

fn check_terminal_velocity(density: f64, viscosity: f64, seconds: f64) {
    let (path, dt) = track(&settings(fluid(density, viscosity), seconds));
    let weight = (M - density * L * L * L) * G;
    let c = STOKES_PER_FACE * 6.0 * viscosity * L;
    let q = 0.5 * density * CUBE_DRAG_COEFFICIENT * L * L;
    let expected = terminal_speed(weight, c, q);
    let v = last_velocity(&path, dt);
    println!(
        "ρ {density}, μ {viscosity}: v_z {:e} m/s, closed form −{expected:e}",
        v[2]
    );
    assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12, "{v:?}");
    let error = (-v[2] - expected).abs() / expected;
    assert!(
        error < 1e-6,
        "ρ {density}, μ {viscosity}: terminal speed {} m/s vs {expected} m/s",
        -v[2]
    );
}

#[test]
fn terminal_velocity_under_viscous_drag_alone() {
    // ρ = 0: no pressure drag, no buoyancy. τ = m/c ≈ 16 ms; 25 τ.
    check_terminal_velocity(0.0, 1.0, 0.4);
}

#[test]
fn terminal_velocity_under_pressure_drag_and_buoyancy() {
    // μ = 0: ½ρC_d L² v² balances (m − ρL³) g; relaxation time ≈ 44 ms.
    check_terminal_velocity(1000.0, 0.0, 1.5);
}

#[test]
fn terminal_velocity_under_both_drags() {
    check_terminal_velocity(1000.0, 0.05, 1.5);
}

#[test]
fn a_voxel_lighter_than_the_fluid_rises() {
    let (path, dt) = track(&settings(fluid(3.0 * RHO, 0.01), 1.0));
    let weight = (M - 3.0 * RHO * L * L * L) * G; // negative: a net lift
    let c = STOKES_PER_FACE * 6.0 * 0.01 * L;
    let q = 0.5 * 3.0 * RHO * CUBE_DRAG_COEFFICIENT * L * L;
    let expected = terminal_speed(-weight, c, q);
    let v = last_velocity(&path, dt)[2];
    assert!((v - expected).abs() / expected < 1e-6, "{v} vs {expected}");
}

/// A plane tilted by θ about y (normal (sin θ, 0, cos θ)), with the free voxel resting on it at
/// the penetration where the spring carries its weight's normal part.
fn incline(tan_theta: f64, mu_static: f64, mu_kinetic: f64) -> (Environment, [f64; 3]) {
    let theta = tan_theta.atan();
    let n = [theta.sin(), 0.0, theta.cos()];
    let stiffness = 2.0 * E * L;
    let penetration = M * G * theta.cos() / stiffness;
    let centre = free_voxel_centre();
    let reach = 0.5 * L - penetration;
    let wall = Wall {
        point_m: [0, 1, 2].map(|i| centre[i] - reach * n[i]),
        normal: n,
        mu_static,
        mu_kinetic,
    };
    let env = Environment {
        fluid: None,
        wall: Some(wall),
        gravity: true,
    };
    (env, [theta.cos(), 0.0, -theta.sin()])
}

fn free_voxel_centre() -> [f64; 3] {
    [2.5 * L, 0.5 * L, 0.5 * L]
}

/// Distance travelled down the slope `down` after each step.
fn along(path: &[[f64; 3]], down: [f64; 3]) -> Vec<f64> {
    let start = path[0];
    path.iter()
        .map(|p| (0..3).map(|i| (p[i] - start[i]) * down[i]).sum())
        .collect()
}

#[test]
fn a_block_below_the_static_limit_stays_put() {
    // tan θ = 0.3 < μs = 0.4, but above μk = 0.2: only static friction can hold it.
    let (env, down) = incline(0.3, 0.4, 0.2);
    let (path, _) = track(&settings(env, 0.5));
    let travel = along(&path, down);
    let worst = travel.iter().fold(0.0f64, |w, s| w.max(s.abs()));
    println!(
        "largest travel along the slope {worst:e} m over {} steps",
        path.len() - 1
    );
    assert!(worst < 1e-12, "the block slid {worst:e} m");
}

#[test]
fn a_block_above_the_static_limit_slides_with_the_kinetic_acceleration() {
    // tan θ = 0.6 > μs = 0.4: a = g (sin θ − μk cos θ).
    let (env, down) = incline(0.6, 0.4, 0.2);
    let (path, dt) = track(&settings(env, 0.3));
    let theta = 0.6f64.atan();
    let a = G * (theta.sin() - 0.2 * theta.cos());
    let travel = along(&path, down);
    let steps = travel.len() - 1;
    let s = travel[steps];
    // Symplectic Euler under a constant force: s_n = a dt² n (n + 1) / 2 exactly.
    let n = steps as f64;
    let discrete = a * dt * dt * n * (n + 1.0) / 2.0;
    let continuous = 0.5 * a * (n * dt).powi(2);
    println!("slid {s:e} m in {steps} steps; a·dt²·n(n+1)/2 = {discrete:e}, ½at² = {continuous:e}");
    assert!((s - discrete).abs() / discrete < 1e-6, "{s} vs {discrete}");
    assert!((s - continuous).abs() / continuous < 2.0 / n);
}

#[test]
fn a_block_dropped_on_a_gentle_slope_slides_to_a_stop_and_sticks() {
    // tan θ = 0.1 < μk = 0.3: landing gives it a velocity along the slope, kinetic friction
    // stops it, and static friction holds it there.
    let (mut env, down) = incline(0.1, 0.4, 0.3);
    let wall = env.wall.as_mut().unwrap();
    let n = wall.normal;
    wall.point_m = [0, 1, 2].map(|i| wall.point_m[i] - 0.2 * L * n[i]);
    let (path, dt) = track(&settings(env, 0.5));
    let travel = along(&path, down);
    let last = travel.len() - 1;
    let settled = last - (0.1 / dt) as usize;
    println!(
        "slid {:e} m, then {:e} m in the last 0.1 s",
        travel[settled],
        travel[last] - travel[settled]
    );
    assert!(travel[settled] > 1e-6, "the landing did not make it slide");
    assert!((travel[last] - travel[settled]).abs() < 1e-12);
}

#[test]
fn a_free_fall_conserves_energy() {
    // No fluid, no wall: gravity alone. Symplectic Euler under a constant force loses exactly
    // 1/(n + 1) of the potential energy released in n steps; the bound is 2/n.
    let env = Environment {
        gravity: true,
        ..Environment::none()
    };
    let (path, dt) = track(&settings(env, 0.3));
    let n = (path.len() - 1) as f64;
    let v = last_velocity(&path, dt);
    let drop = path[0][2] - path[path.len() - 1][2];
    let kinetic = 0.5 * M * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    let released = M * G * drop;
    let error = (kinetic - released).abs() / released;
    println!("fell {drop:e} m in {n} steps: relative energy error {error:e}");
    assert!(drop > 0.4 && error < 2.0 / n, "error {error:e}");
}

#[test]
fn a_bounce_on_an_undamped_frictionless_wall_keeps_the_energy() {
    // The penalty spring stores and returns the energy; undamped (col_damping_z = 0) and
    // frictionless, the voxel leaves the wall with its energy to within 0.1 % (the symplectic
    // integrator's error over a contact of ~150 steps).
    let wall = Wall {
        point_m: [0.0, 0.0, 0.5 * L - 0.02],
        normal: [0.0, 0.0, 1.0],
        mu_static: 0.0,
        mu_kinetic: 0.0,
    };
    let env = Environment {
        fluid: None,
        wall: Some(wall),
        gravity: true,
    };
    let s = SimSettings {
        col_damping_z: 0.0,
        ..settings(env, 0.2)
    };
    let (path, dt) = track(&s);
    let energy = |i: usize| {
        let v = (path[i][2] - path[i - 1][2]) / dt;
        0.5 * M * v * v + M * G * path[i][2]
    };
    let start = M * G * path[0][2];
    let bottom = (1..path.len())
        .min_by(|&a, &b| path[a][2].total_cmp(&path[b][2]))
        .unwrap();
    // Out of contact again: back above the height where it first touched.
    let touch = wall.point_m[2] + 0.5 * L;
    let after = (bottom..path.len())
        .find(|&i| path[i][2] > touch + 1e-3)
        .unwrap();
    let error = (energy(after) - start).abs() / (M * G * 0.02);
    println!("bounced at step {bottom}; energy error after it {error:e}");
    assert!(path[bottom][2] < touch, "it never reached the wall");
    assert!(error < 1e-3, "energy error {error:e}");
}

fn bits(out: &SimOutcome) -> String {
    format!("{out:?}")
}

#[test]
fn no_environment_gives_todays_bits_in_both_profiles() {
    let m = common::beam([8, 2, 2], |x, _, z| if x > 0 && z == 1 { 3 } else { 1 });
    let phases: Vec<f64> = (0..m.cell_count()).map(|i| (i % 5) as f64 * 0.3).collect();
    for preset in [SimSettings::paper(), SimSettings::physical()] {
        // Written with the environment named, read back: the same settings, the same bits.
        let mut value = serde_json::to_value(&preset).unwrap();
        assert!(value.get("environment").is_none(), "none is not written");
        value["environment"] = serde_json::json!("vacuum");
        let named: SimSettings = serde_json::from_value(value).unwrap();
        assert_eq!(named, preset);
        let today = bha_sim::simulate(&m, &phases, &preset).unwrap();
        let again = bha_sim::simulate(&m, &phases, &named).unwrap();
        assert_eq!(bits(&again), bits(&today), "{}", preset.profile);
    }
    // In the physical profile, a fluid without density or viscosity changes nothing, and the
    // environment's gravity is the old switch's.
    let physical = SimSettings::physical();
    let today = bha_sim::simulate(&m, &phases, &physical).unwrap();
    let still = SimSettings {
        environment: Environment {
            gravity: false,
            ..fluid(0.0, 0.0)
        },
        ..physical.clone()
    };
    let out = bha_sim::simulate(&m, &phases, &still).unwrap();
    assert_eq!(bits(&out), bits(&today));
    let old_gravity = SimSettings {
        gravity: true,
        ..physical.clone()
    };
    let new_gravity = SimSettings {
        environment: Environment {
            gravity: true,
            ..Environment::none()
        },
        ..physical
    };
    let a = bha_sim::simulate(&m, &phases, &old_gravity).unwrap();
    let b = bha_sim::simulate(&m, &phases, &new_gravity).unwrap();
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn every_batch_path_gives_the_single_runs_bits_in_an_environment() {
    // A cantilever in a blood vessel: it sags onto the wall under gravity, and actuation drags it
    // along the wall (fluid, contact, static and kinetic friction in every lane).
    let m = common::beam([8, 2, 2], |x, _, z| if x > 0 && z == 1 { 3 } else { 1 });
    let s = SimSettings {
        environment: Environment::named("blood_vessel").unwrap(),
        ..SimSettings::physical()
    };
    let world = World::new(&m, &s).unwrap();
    let fields: Vec<Vec<f64>> = (0..9)
        .map(|k| {
            (0..m.cell_count())
                .map(|i| ((i * 7 + k * 3) % 11) as f64 * 0.5 - 2.5)
                .collect()
        })
        .collect();
    let refs: Vec<&[f64]> = fields.iter().map(|f| f.as_slice()).collect();
    let singles: Vec<String> = refs.iter().map(|f| bits(&world.run(f).unwrap())).collect();
    let baseline = world.run_baseline(refs[0]).unwrap();
    assert_eq!(bits(&baseline), singles[0]);
    for path in BatchPath::available() {
        let batch = world.run_batch_on(path, &refs);
        for (k, out) in batch.into_iter().enumerate() {
            assert_eq!(bits(&out.unwrap()), singles[k], "{} lane {k}", path.name());
        }
    }
    // The environment acts: the same fields in vacuum end elsewhere.
    let vacuum = World::new(&m, &SimSettings::physical()).unwrap();
    assert_ne!(bits(&vacuum.run(refs[0]).unwrap()), singles[0]);
}

fn refusal(s: &SimSettings) -> String {
    let m = free_voxel();
    match World::new(&m, s) {
        Err(e @ SimError::InvalidSettings { .. }) => e.to_string(),
        other => panic!("expected a refused setting, got {other:?}"),
    }
}

/// A change to an environment, for the table of refused settings.
type EnvironmentChange = dyn Fn(&mut Environment);

#[test]
fn bad_environments_are_refused_before_anything_runs() {
    let vessel = Environment::named("blood_vessel").unwrap();
    let on_paper = SimSettings {
        environment: vessel,
        ..SimSettings::paper()
    };
    assert!(refusal(&on_paper).contains("`environment`"));
    let physical = |f: &dyn Fn(&mut Environment)| {
        let mut env = vessel;
        f(&mut env);
        refusal(&SimSettings {
            environment: env,
            ..SimSettings::physical()
        })
    };
    let cases: [(&str, &EnvironmentChange); 5] = [
        ("environment.fluid.viscosity_pa_s", &|e| {
            e.fluid.as_mut().unwrap().viscosity_pa_s = -1.0
        }),
        ("environment.fluid.density_kg_m3", &|e| {
            e.fluid.as_mut().unwrap().density_kg_m3 = -1060.0
        }),
        ("environment.wall.mu_kinetic", &|e| {
            e.wall.as_mut().unwrap().mu_kinetic = 0.5
        }),
        ("environment.wall.normal", &|e| {
            e.wall.as_mut().unwrap().normal = [0.0; 3]
        }),
        ("environment.wall.point_m", &|e| {
            e.wall.as_mut().unwrap().point_m = [0.0, f64::NAN, 0.0]
        }),
    ];
    for (field, change) in cases {
        let msg = physical(change);
        assert!(msg.contains(&format!("`{field}`")), "{field}: {msg}");
    }
}

#[test]
fn presets_parse_and_serialise_in_the_settings() {
    for name in Environment::NAMES {
        let mut value = serde_json::to_value(SimSettings::physical()).unwrap();
        value["environment"] = serde_json::json!(name);
        let s: SimSettings = serde_json::from_value(value).unwrap();
        assert_eq!(s.environment, name.parse().unwrap());
        s.validate().unwrap();
        let text = serde_json::to_string(&s).unwrap();
        if name == "vacuum" {
            assert!(!text.contains("environment"));
        } else {
            assert!(
                text.contains(&format!("\"environment\":\"{name}\"")),
                "{text}"
            );
        }
        assert_eq!(serde_json::from_str::<SimSettings>(&text).unwrap(), s);
    }
    let mut value = serde_json::to_value(SimSettings::physical()).unwrap();
    value["environment"] = serde_json::json!("the_moon");
    let msg = serde_json::from_value::<SimSettings>(value)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("blood_vessel") && msg.contains("water_tank"),
        "{msg}"
    );
}
