//! Tests of the .vxa importer and exporter.

use proptest::prelude::*;

use super::*;
use crate::builtin::{self, ACTIVE_ID, PASSIVE_ID};

/// The paper's `reference/base_controller.vxa`, for a test gated on it.
fn base_controller() -> String {
    let path = bha_paper_data::path("reference/base_controller.vxa");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The built-in bender with a phase field that varies per cell.
fn bender_world() -> (Morphology, Vec<f64>) {
    let m = builtin::builtin("bender").unwrap();
    let phases = (0..m.cell_count())
        .map(|i| (i as f64 * 0.37).sin() * 6.0)
        .collect();
    (m, phases)
}

fn bender_vxa() -> String {
    let (m, phases) = bender_world();
    export_vxa(&m, Some(&phases), &VxaSettings::paper()).unwrap()
}

fn import_err(text: &str) -> VxaError {
    import_vxa(text, "t").unwrap_err()
}

#[test]
fn base_controller_is_a_template_with_the_paper_settings() {
    let Some(_) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
        return;
    };
    let template = import_template(&base_controller()).unwrap();
    assert_eq!(template.settings, VxaSettings::paper());
    assert_eq!(template.voxel_size_m, 0.05);
    assert_eq!(template.palette.len(), 9);
    assert_eq!(template.palette[&PASSIVE_ID], Material::paper_passive());
    assert_eq!(template.palette[&ACTIVE_ID], Material::paper_active());
    assert_eq!(template.palette[&5].youngs_modulus_pa, 5e7);
    assert_eq!(template.boundary.len(), 2);
    assert_eq!(template.boundary[0], BoundaryRegion::fixed_x0_face());
    assert_eq!(template.boundary[1].dof_fixed, 0);
}

#[test]
fn base_controller_as_a_world_says_it_has_no_structure() {
    let Some(_) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
        return;
    };
    let err = import_err(&base_controller());
    assert!(matches!(err, VxaError::NoStructure { .. }), "{err}");
    assert!(err.to_string().contains("template"), "{err}");
}

#[test]
fn template_builds_a_valid_morphology() {
    let Some(_) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
        return;
    };
    let template = import_template(&base_controller()).unwrap();
    let bender = builtin::builtin("bender").unwrap();
    let m = template
        .morphology("b", bender.dims, bender.cells.clone())
        .unwrap();
    assert_eq!(m.cells, bender.cells);
    assert!(template.morphology("empty", [2, 2, 2], vec![0; 8]).is_err());
}

#[test]
fn export_then_import_gives_the_same_world() {
    let (m, phases) = bender_world();
    let text = export_vxa(&m, Some(&phases), &VxaSettings::paper()).unwrap();
    let world = import_vxa(&text, &m.name).unwrap();
    assert_eq!(world.morphology, m);
    assert_eq!(world.settings, VxaSettings::paper());
    let back = world.phase_offsets.unwrap();
    assert!(back
        .iter()
        .zip(&phases)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn a_world_without_phase_offsets_imports_with_none() {
    let (m, _) = bender_world();
    let text = export_vxa(&m, None, &VxaSettings::paper()).unwrap();
    assert_eq!(import_vxa(&text, "b").unwrap().phase_offsets, None);
}

#[test]
fn export_rejects_bad_phase_fields_and_ids_beyond_nine() {
    let (mut m, phases) = bender_world();
    let err = export_vxa(&m, Some(&phases[1..]), &VxaSettings::paper()).unwrap_err();
    assert!(
        matches!(
            err,
            VxaError::Morphology(MorphologyError::PhaseCount { .. })
        ),
        "{err}"
    );
    let mut nan = phases.clone();
    nan[7] = f64::NAN;
    let err = export_vxa(&m, Some(&nan), &VxaSettings::paper()).unwrap_err();
    assert!(
        matches!(
            err,
            VxaError::Morphology(MorphologyError::PhaseValue { position: 7, .. })
        ),
        "{err}"
    );
    m.palette.insert(12, Material::paper_passive());
    m.cells[5] = 12;
    assert_eq!(
        export_vxa(&m, None, &VxaSettings::paper()).unwrap_err(),
        VxaError::UnwritableMaterialId(12)
    );
}

/// Replaces the first occurrence of `from` (which must exist) in the exported bender.
fn bender_with(from: &str, to: &str) -> String {
    let text = bender_vxa();
    assert!(text.contains(from), "{from:?} not in the exported text");
    text.replacen(from, to, 1)
}

#[test]
fn wrong_layer_count() {
    let text = bender_vxa();
    let start = text.find("      <Data>\n").unwrap() + "      <Data>\n".len();
    let end = start + text[start..].find('\n').unwrap() + 1;
    let one_layer_less = format!("{}{}", &text[..start], &text[end..]);
    let err = import_err(&one_layer_less);
    assert_eq!(
        err,
        VxaError::LayerCount {
            section: "Data",
            expected: 8,
            found: 7
        }
    );
    assert!(err.to_string().contains("expected 8 <Layer>"), "{err}");
    let extra = bender_with("</Data>", "  <Layer><![CDATA[1]]></Layer>\n      </Data>");
    assert_eq!(
        import_err(&extra),
        VxaError::LayerCount {
            section: "Data",
            expected: 8,
            found: 9
        }
    );
}

#[test]
fn wrong_layer_length() {
    let err = import_err(&bender_with("<Layer><![CDATA[1111", "<Layer><![CDATA[111"));
    assert_eq!(
        err,
        VxaError::LayerLength {
            section: "Data",
            z: 0,
            expected: 160,
            found: 159,
            unit: "characters"
        }
    );
    let err = import_err(&bender_with(
        "<PhaseOffset>\n        <Layer><![CDATA[",
        "<PhaseOffset>\n        <Layer><![CDATA[1.5, ",
    ));
    assert!(
        matches!(
            err,
            VxaError::LayerLength {
                section: "PhaseOffset",
                z: 0,
                found: 161,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn unknown_material_character() {
    let err = import_err(&bender_with("<Layer><![CDATA[1111", "<Layer><![CDATA[1x11"));
    assert!(
        matches!(
            err,
            VxaError::UnknownMaterialChar {
                z: 0,
                index: 1,
                x: 1,
                y: 0,
                found: 'x',
                ..
            }
        ),
        "{err}"
    );
    // A digit whose material the palette lacks.
    let err = import_err(&bender_with("<Layer><![CDATA[1111", "<Layer><![CDATA[1711"));
    assert!(
        err.to_string().contains("'7'") && err.to_string().contains("palette ids: 1, 3"),
        "{err}"
    );
}

#[test]
fn no_voxel_and_no_fixed_voxel() {
    let (m, _) = bender_world();
    let empty = Morphology {
        cells: vec![0; m.cell_count()],
        ..m.clone()
    };
    assert_eq!(empty.validate(), Err(MorphologyError::NoVoxel));
    // The exporter refuses an invalid morphology, so empty the Data layers of a valid export.
    let text = export_vxa(&m, None, &VxaSettings::paper()).unwrap();
    let zeros = "0".repeat(160);
    let all_empty: String = text
        .lines()
        .map(|line| match line.strip_prefix("        <Layer><![CDATA[") {
            Some(rest) if rest.len() == 160 + "]]></Layer>".len() => {
                format!("        <Layer><![CDATA[{zeros}]]></Layer>")
            }
            _ => line.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let err = import_err(&all_empty);
    assert!(
        matches!(err, VxaError::Morphology(MorphologyError::NoVoxel)),
        "{err}"
    );
    let err = import_err(&bender_with(
        "<DofFixed>63</DofFixed>",
        "<DofFixed>7</DofFixed>",
    ));
    assert!(
        matches!(err, VxaError::Morphology(MorphologyError::NoFixedVoxel)),
        "{err}"
    );
}

#[test]
fn phase_values_must_be_finite_numbers() {
    let err = import_err(&bender_with(
        "<PhaseOffset>\n        <Layer><![CDATA[",
        "<PhaseOffset>\n        <Layer><![CDATA[NaN",
    ));
    assert!(
        matches!(err, VxaError::PhaseValue { z: 0, index: 0, .. }),
        "{err}"
    );
    let err = import_err(&bender_with(
        "<PhaseOffset>\n        <Layer><![CDATA[",
        "<PhaseOffset>\n        <Layer><![CDATA[abc",
    ));
    assert!(err.to_string().contains("\"abc"), "{err}");
}

#[test]
fn settings_must_be_finite() {
    let err = import_err(&bender_with(
        "<Elastic_Mod>5000000.0</Elastic_Mod>",
        "<Elastic_Mod>inf</Elastic_Mod>",
    ));
    assert!(matches!(err, VxaError::NotFinite { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("Material[ID=1]/Mechanical/Elastic_Mod"),
        "{err}"
    );
    let err = import_err(&bender_with(
        "<DtFrac>0.9</DtFrac>",
        "<DtFrac>fast</DtFrac>",
    ));
    assert!(
        matches!(err, VxaError::NotANumber { ref path, .. } if path == "VXA/Simulator/Integration/DtFrac"),
        "{err}"
    );
    let err = import_err(&bender_with(
        "<Lattice_Dim>0.05</Lattice_Dim>",
        "<Lattice_Dim>-0.05</Lattice_Dim>",
    ));
    assert!(matches!(err, VxaError::OutOfRange { .. }), "{err}");
}

#[test]
fn unknown_settings_are_named_with_their_line() {
    let err = import_err(&bender_with(
        "<MinTempFact>",
        "<WarpDrive>1</WarpDrive>\n    <MinTempFact>",
    ));
    match err {
        VxaError::Unknown { ref path, line } => {
            assert_eq!(path, "VXA/Simulator/WarpDrive");
            assert!(line > 1);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn unmodelled_features_must_be_off() {
    let cases = [
        (
            "<MatModel>0</MatModel>",
            "<MatModel>1</MatModel>",
            "MatModel",
        ),
        (
            "<FluidDampEnabled>0</FluidDampEnabled>",
            "<FluidDampEnabled>1</FluidDampEnabled>",
            "FluidDampEnabled",
        ),
        (
            "<FloorEnabled>0</FloorEnabled>",
            "<FloorEnabled>1</FloorEnabled>",
            "FloorEnabled",
        ),
        (
            "<Integrator>0</Integrator>",
            "<Integrator>1</Integrator>",
            "Integrator",
        ),
        (
            "<ColSystem>3</ColSystem>",
            "<ColSystem>1</ColSystem>",
            "ColSystem",
        ),
        (
            "<DisplaceX>0</DisplaceX>",
            "<DisplaceX>0.1</DisplaceX>",
            "DisplaceX",
        ),
        (
            "<TempEnabled>1</TempEnabled>",
            "<TempEnabled>0</TempEnabled>",
            "TempEnabled",
        ),
        (
            "<Vox_Name>BOX</Vox_Name>",
            "<Vox_Name>SPHERE</Vox_Name>",
            "Vox_Name",
        ),
        (
            "<X_Dim_Adj>1</X_Dim_Adj>",
            "<X_Dim_Adj>0.8</X_Dim_Adj>",
            "X_Dim_Adj",
        ),
        (
            "<VolumeEffectsEnabled>0</VolumeEffectsEnabled>",
            "<VolumeEffectsEnabled>1</VolumeEffectsEnabled>",
            "VolumeEffectsEnabled",
        ),
        (
            "<MaxVelLimitEnabled>0</MaxVelLimitEnabled>",
            "<MaxVelLimitEnabled>1</MaxVelLimitEnabled>",
            "MaxVelLimitEnabled",
        ),
        (
            "<BlendingEnabled>0</BlendingEnabled>",
            "<BlendingEnabled>1</BlendingEnabled>",
            "BlendingEnabled",
        ),
        (
            "<ControllerUpdatesPerTempCycle>0</ControllerUpdatesPerTempCycle>",
            "<ControllerUpdatesPerTempCycle>4</ControllerUpdatesPerTempCycle>",
            "ControllerUpdatesPerTempCycle",
        ),
        (
            "<SignalingUpdatesPerTempCycle>0</SignalingUpdatesPerTempCycle>",
            "<SignalingUpdatesPerTempCycle>1</SignalingUpdatesPerTempCycle>",
            "SignalingUpdatesPerTempCycle",
        ),
        (
            "<numControllerSynapses>0</numControllerSynapses>",
            "<numControllerSynapses>2</numControllerSynapses>",
            "numControllerSynapses",
        ),
        (
            "<GrowthAmplitude>0</GrowthAmplitude>",
            "<GrowthAmplitude>0.5</GrowthAmplitude>",
            "GrowthAmplitude",
        ),
        (
            "<FluidEnvironment>0</FluidEnvironment>",
            "<FluidEnvironment>1</FluidEnvironment>",
            "FluidEnvironment",
        ),
        (
            "Compression=\"ASCII_READABLE\"",
            "Compression=\"ZLIB\"",
            "Compression",
        ),
    ];
    for (from, to, name) in cases {
        let err = import_err(&bender_with(from, to));
        assert!(matches!(err, VxaError::Unsupported { .. }), "{name}: {err}");
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
}

#[test]
fn contradictory_settings() {
    let err = import_err(&bender_with("<NumBCs>1</NumBCs>", "<NumBCs>2</NumBCs>"));
    assert!(
        matches!(err, VxaError::Contradictory(ref m) if m.contains("NumBCs")),
        "{err}"
    );
    let err = import_err(&bender_with(
        "<InitCmTime>0.0</InitCmTime>",
        "<InitCmTime>0.5</InitCmTime>",
    ));
    assert!(
        matches!(err, VxaError::Contradictory(ref m) if m.contains("InitCmTime")),
        "{err}"
    );
    let text = bender_vxa();
    let material = &text[text.find("      <Material ID=\"3\">").unwrap()..];
    let material = &material[..material.find("</Material>").unwrap() + "</Material>".len()];
    let twice = text.replacen(material, &format!("{material}\n{material}"), 1);
    assert!(matches!(import_err(&twice), VxaError::Contradictory(ref m) if m.contains("ID 3")));
}

#[test]
fn missing_settings_and_bad_xml() {
    let err = import_err(&bender_with("<SlowDampingZ>0.01</SlowDampingZ>", ""));
    assert_eq!(
        err,
        VxaError::Missing {
            path: "VXA/Simulator/Damping/SlowDampingZ".into()
        }
    );
    assert!(matches!(
        import_err("<VXA><Simulator>"),
        VxaError::Xml { .. }
    ));
    assert!(matches!(import_err("<NotVxa/>"), VxaError::NotVxa(_)));
    assert!(matches!(import_err(""), VxaError::Xml { .. }));
}

fn material() -> impl Strategy<Value = Material> {
    (
        "[A-Za-z_+<&> -]{0,12}",
        1e3..1e9f64,
        1e2..1e7f64,
        0.0..0.49f64,
        -0.05..0.05f64,
        0.0..2.0f64,
        0.0..2.0f64,
    )
        .prop_map(|(name, e, rho, nu, cte, mu_s, mu_d)| Material {
            name: name.trim().to_owned(),
            youngs_modulus_pa: e,
            density_kg_m3: rho,
            poisson_ratio: nu,
            cte_per_k: cte,
            static_friction: mu_s,
            dynamic_friction: mu_d,
        })
}

fn settings() -> impl Strategy<Value = VxaSettings> {
    (
        (
            0.01..=1.0f64,
            0.0..2.0f64,
            0.0..2.0f64,
            0.0..1.0f64,
            any::<bool>(),
            0.5..4.0f64,
        ),
        (
            0.01..1.0f64,
            0.0..1.0f64,
            0.01..=1.0f64,
            any::<bool>(),
            0.1..20.0f64,
            0.0..1.0f64,
        ),
        (
            -100.0..100.0f64,
            -100.0..100.0f64,
            0.01..2.0f64,
            0.001..0.1f64,
        ),
    )
        .prop_map(
            |(
                (dt, bond, col, slow, self_col, horizon),
                (stop, init_frac, min_tf, grav, g, start),
                (amp, base, period, traces),
            )| {
                VxaSettings {
                    dt_frac: dt,
                    bond_damping_z: bond,
                    col_damping_z: col,
                    slow_damping_z: slow,
                    self_collisions: self_col,
                    collision_horizon: horizon,
                    stop_time_s: stop,
                    init_cm_time_s: init_frac * stop,
                    actuation_start_s: start,
                    min_temp_fact: min_tf,
                    gravity: grav,
                    grav_acc_m_s2: -g,
                    temp_amp: amp,
                    temp_base: base,
                    temp_period_s: period,
                    time_between_traces_s: traces,
                }
            },
        )
}

/// A random valid world: small lattice, materials from a random palette, the x = 0 face fixed,
/// an optional phase field.
fn world() -> impl Strategy<Value = (Morphology, Option<Vec<f64>>, VxaSettings)> {
    (
        1usize..6,
        1usize..5,
        1usize..5,
        proptest::collection::btree_map(1u8..=9, material(), 1..4),
        1e-3..1.0f64,
        settings(),
    )
        .prop_flat_map(|(nx, ny, nz, palette, size, settings)| {
            let ids: Vec<u8> = palette.keys().copied().collect();
            let n = nx * ny * nz;
            let cell = prop_oneof![Just(0u8), proptest::sample::select(ids)];
            let phases = proptest::option::of(proptest::collection::vec(
                any::<f64>().prop_filter("finite", |v| v.is_finite()),
                n,
            ));
            (
                proptest::collection::vec(cell, n),
                phases,
                Just((nx, ny, nz, palette, size, settings)),
            )
        })
        .prop_map(
            |(mut cells, phases, (nx, ny, nz, palette, size, settings))| {
                let first_id = *palette.keys().next().unwrap();
                cells[0] = first_id;
                let mut boundary = vec![BoundaryRegion::fixed_x0_face()];
                boundary[0].size[0] = 0.5 / nx as f64;
                boundary[0].force_n = [0.5, -1.25, 3.0];
                let m = Morphology {
                    name: "p".into(),
                    dims: [nx, ny, nz],
                    voxel_size_m: size,
                    cells,
                    palette,
                    boundary,
                };
                (m, phases, settings)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn export_import_round_trip_is_lossless((m, phases, settings) in world()) {
        m.validate().unwrap();
        let text = export_vxa(&m, phases.as_deref(), &settings).unwrap();
        let world = import_vxa(&text, &m.name).unwrap();
        prop_assert_eq!(&world.morphology, &m);
        prop_assert_eq!(&world.settings, &settings);
        let bits = |v: &Option<Vec<f64>>| v.as_ref().map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        prop_assert_eq!(bits(&world.phase_offsets), bits(&phases));
    }
}

#[test]
fn palette_gaps_are_written_as_placeholders_and_dropped_on_import() {
    // The paper's palette is {1, 3}; the engine reads the n-th <Material> as material n.
    let text = bender_vxa();
    let names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("<Name>")?.strip_suffix("</Name>"))
        .collect();
    assert_eq!(names, ["Passive_Soft", PALETTE_GAP_NAME, "Active_+"]);
    assert_eq!(text.matches("<Material ID=\"2\">").count(), 1);
    let world = import_vxa(&text, "b").unwrap();
    assert_eq!(
        world.morphology.palette.keys().copied().collect::<Vec<_>>(),
        [1, 3]
    );
    // A placeholder that a voxel uses is a material of the world like any other.
    let used = bender_with("<Layer><![CDATA[1111", "<Layer><![CDATA[1211");
    assert!(import_vxa(&used, "b")
        .unwrap()
        .morphology
        .palette
        .contains_key(&2));
}

/// Issue 18: an exported world has every element of the authors' `base_controller.vxa` (the
/// file the paper's engine runs), with a value compatible with the template's, and reads back
/// exactly. The engine reads some sections without checking that they exist and crashed on a
/// file without them.
mod issue_18_engine_template {
    use super::*;
    use crate::formats::paper_json;
    use crate::settings::SimSettings;
    use tree::Element;

    /// Elements the export writes beyond the template: switches the engine (and VoxCAD's save)
    /// know, written off.
    const EXTRAS: &[&str] = &[
        "VXA/Simulator/Features/MaxVelLimitEnabled",
        "VXA/Simulator/Features/BlendingEnabled",
        "VXA/Simulator/Features/VolumeEffectsEnabled",
    ];

    fn catheter(n: usize) -> Morphology {
        let path = bha_paper_data::path(&format!("morphologies/catheter_{n}.json"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        paper_json::parse(&text).unwrap()
    }

    /// The template's tree. Its `<PhaseOffset>` CDATA is never closed, so reading stops there.
    fn template_tree() -> Element {
        let text = base_controller();
        assert!(text.contains("<PhaseOffset>"));
        tree::parse(&text, Some(&["VXA", "VXC", "Structure", "PhaseOffset"])).unwrap()
    }

    fn is_number(text: &str) -> bool {
        text.trim().parse::<f64>().is_ok()
    }

    /// Checks that `ours` (at `path`) has every attribute and child of `template` with a
    /// compatible value: the same number (or text), except the values that describe the world
    /// (its dimensions, layers, number of regions: the morphology's) and the result file's name.
    fn check(template: &Element, ours: &Element, path: &str, m: &Morphology) {
        for (key, value) in &template.attrs {
            assert_eq!(ours.attr(key), Some(value.as_str()), "{path}/@{key}");
        }
        if template.children.is_empty() {
            check_leaf(&template.text, &ours.text, path, m);
            return;
        }
        let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
        for child in &template.children {
            let name = child.name.as_str();
            let index = seen.entry(name).or_default();
            *index += 1;
            let child_path = format!("{path}/{name}");
            let mine = match name {
                // A palette lists the world's own materials, matched by ID; an id the world
                // lacks is absent or a placeholder that no voxel uses.
                "Material" => {
                    let id = child.attr("ID").unwrap();
                    let mine = ours.children_named(name).find(|c| c.attr("ID") == Some(id));
                    let placeholder = mine.is_some_and(|e| {
                        e.children_named("Name").next().map(|n| n.text.as_str())
                            == Some(PALETTE_GAP_NAME)
                    });
                    match mine {
                        Some(mine) if !placeholder => mine,
                        _ => {
                            let id: u8 = id.parse().unwrap();
                            assert!(!m.palette.contains_key(&id), "{child_path}[ID={id}]");
                            continue;
                        }
                    }
                }
                // The layers are the world's (checked against the morphology below).
                "Layer" => continue,
                _ => match ours.children_named(name).nth(*index - 1) {
                    Some(mine) => mine,
                    // The template's second region fixes nothing and applies no load.
                    None if name == "FRegion" => {
                        for leaf in &child.children {
                            if leaf.name.starts_with("Force")
                                || leaf.name.starts_with("Torque")
                                || leaf.name == "DofFixed"
                            {
                                assert_eq!(leaf.text.parse::<f64>().unwrap(), 0.0, "{child_path}");
                            }
                        }
                        continue;
                    }
                    None => panic!("{child_path} (occurrence {index}) is missing"),
                },
            };
            check(child, mine, &child_path, m);
        }
    }

    fn check_leaf(template: &str, ours: &str, path: &str, m: &Morphology) {
        let structure = "VXA/VXC/Structure/";
        match path {
            "VXA/Simulator/GA/FitnessFileName" => assert_eq!(ours, ENGINE_FITNESS_FILE),
            "VXA/Environment/Boundary_Conditions/NumBCs" => {
                assert_eq!(ours.parse::<usize>().unwrap(), m.boundary.len(), "{path}");
            }
            _ if path.starts_with(structure) && path.ends_with("_Voxels") => {
                let axis = ["X", "Y", "Z"]
                    .iter()
                    .position(|a| path[structure.len()..].starts_with(a))
                    .unwrap();
                assert_eq!(ours.parse::<usize>().unwrap(), m.dims[axis], "{path}");
            }
            _ if is_number(template) => assert_eq!(
                ours.trim().parse::<f64>().ok(),
                template.trim().parse::<f64>().ok(),
                "{path}: ours {ours:?}, template {template:?}"
            ),
            _ => assert_eq!(ours, template, "{path}"),
        }
    }

    /// Every element path of ours must be the template's or one of [`EXTRAS`].
    fn paths(e: &Element, path: &str, out: &mut Vec<String>) {
        out.push(path.to_owned());
        for child in &e.children {
            paths(child, &format!("{path}/{}", child.name), out);
        }
    }

    #[test]
    fn export_has_every_template_element_and_reads_back_exactly() {
        let Some(_) = bha_paper_data::test_files([
            "reference/base_controller.vxa",
            "morphologies/catheter_1.json",
            "morphologies/catheter_2.json",
            "morphologies/catheter_3.json",
        ]) else {
            return;
        };
        let template = template_tree();
        let mut template_paths = Vec::new();
        paths(&template, "VXA", &mut template_paths);
        let settings = VxaSettings::from_sim(&SimSettings::paper());
        for n in 1..=3 {
            let m = catheter(n);
            let phases: Vec<f64> = (0..m.cell_count())
                .map(|i| (i as f64 * 0.37 + n as f64).sin() * 2.0 * std::f64::consts::PI)
                .collect();
            let text = export_vxa(&m, Some(&phases), &settings).unwrap();
            let ours = tree::parse(&text, None).unwrap();
            check(&template, &ours, "VXA", &m);

            let mut our_paths = Vec::new();
            paths(&ours, "VXA", &mut our_paths);
            for path in &our_paths {
                assert!(
                    template_paths.contains(path)
                        || EXTRAS.contains(&path.as_str())
                        || path.starts_with("VXA/VXC/Structure/PhaseOffset"),
                    "catheter_{n}: {path} is not in the template"
                );
            }

            // The engine takes the k-th <Material> as material k: the ids must run 1, 2, 3, ….
            let vxc = ours.children_named("VXC").next().unwrap();
            let ids: Vec<String> = vxc
                .children_named("Palette")
                .next()
                .unwrap()
                .children_named("Material")
                .map(|e| e.attr("ID").unwrap().to_owned())
                .collect();
            let largest = *m.palette.keys().next_back().unwrap();
            let expected: Vec<String> = (1..=largest).map(|id| id.to_string()).collect();
            assert_eq!(ids, expected, "catheter_{n}: palette ids in document order");

            // The layers: one per z, as the engine reads them.
            let structure = vxc.children_named("Structure").next().unwrap();
            let [nx, ny, nz] = m.dims;
            for section in ["Data", "PhaseOffset"] {
                let layers: Vec<&Element> = structure
                    .children_named(section)
                    .next()
                    .unwrap()
                    .children_named("Layer")
                    .collect();
                assert_eq!(layers.len(), nz, "catheter_{n} {section}");
                for layer in layers {
                    let count = match section {
                        "Data" => layer.text.chars().count(),
                        _ => layer.text.split(',').count(),
                    };
                    assert_eq!(count, nx * ny, "catheter_{n} {section}");
                }
            }

            let world = import_vxa(&text, &m.name).unwrap();
            assert_eq!(world.morphology, m, "catheter_{n}");
            assert_eq!(world.settings, settings, "catheter_{n}");
            let back = world.phase_offsets.unwrap();
            assert_eq!(back.len(), phases.len());
            assert!(
                back.iter()
                    .zip(&phases)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "catheter_{n}: phase offsets changed"
            );
        }
    }

    #[test]
    fn the_template_itself_still_reads_as_the_paper_settings() {
        let Some(_) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
            return;
        };
        // The elements the export now writes are the template's: the importer accepts them.
        let template = import_template(&base_controller()).unwrap();
        assert_eq!(
            template.settings,
            VxaSettings::from_sim(&SimSettings::paper())
        );
    }
}
