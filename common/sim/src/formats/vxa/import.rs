//! Reading a .vxa text into a [`VxaWorld`] or a [`VxaTemplate`].

use std::collections::BTreeMap;

use super::schema::{self, parse_number, Section};
use super::tree::{self, Element};
use super::{VxaError, VxaSettings, VxaTemplate, VxaWorld};
use crate::morphology::{BoundaryRegion, Material, Morphology};

/// The largest lattice the importer accepts, in cells (guards against absurd `X_Voxels` values).
const MAX_CELLS: usize = 1 << 24;

/// The path of the structure section, where a settings-only read stops.
const STRUCTURE_PATH: [&str; 3] = ["VXA", "VXC", "Structure"];

/// `ColSystem` value of the surface-horizon collision system, the only one modelled.
const COL_SURFACE_HORIZON: f64 = 3.0;

/// Imports a complete .vxa world; `name` becomes the morphology's name (e.g. the file name).
///
/// A file without structure (`X_Voxels` 0, as in base_controller.vxa) is a
/// [`VxaError::NoStructure`]: read it with [`import_template`].
pub fn import_vxa(text: &str, name: &str) -> Result<VxaWorld, VxaError> {
    let root = match tree::parse(text, None) {
        Ok(root) => root,
        Err(xml_error) => {
            // A template's structure may be malformed (base_controller.vxa's PhaseOffset CDATA is
            // never closed); say that it has no structure rather than where the XML breaks.
            let data_path = [
                STRUCTURE_PATH[0],
                STRUCTURE_PATH[1],
                STRUCTURE_PATH[2],
                "Data",
            ];
            if let Some(structure) = tree::parse(text, Some(&data_path))
                .ok()
                .as_ref()
                .and_then(|head| find(head, &["VXC", "Structure"]))
            {
                if let Err(err @ VxaError::NoStructure { .. }) = structure_dims(structure) {
                    return Err(err);
                }
            }
            return Err(xml_error);
        }
    };
    let template = read_template(&root)?;
    let vxc = find(&root, &["VXC"]).ok_or_else(|| VxaError::Missing {
        path: "VXA/VXC".into(),
    })?;
    let structure = find(vxc, &["Structure"]).ok_or_else(|| VxaError::Missing {
        path: "VXA/VXC/Structure".into(),
    })?;
    let (dims, cells, phase_offsets) = read_structure(structure, &template)?;
    let palette = super::without_unused_gaps(&template.palette, &cells);
    let morphology = Morphology {
        name: name.to_owned(),
        dims,
        voxel_size_m: template.voxel_size_m,
        cells,
        palette,
        boundary: template.boundary,
    };
    morphology.validate()?;
    Ok(VxaWorld {
        morphology,
        phase_offsets,
        settings: template.settings,
    })
}

/// Imports the settings, palette, boundary conditions and voxel size of a .vxa file, ignoring its
/// structure section entirely (it may be empty or malformed, as in base_controller.vxa).
pub fn import_template(text: &str) -> Result<VxaTemplate, VxaError> {
    read_template(&tree::parse(text, Some(&STRUCTURE_PATH))?)
}

/// The descendant of `element` at `path` (first match per step).
fn find<'a>(element: &'a Element, path: &[&str]) -> Option<&'a Element> {
    path.iter()
        .try_fold(element, |e, name| e.children_named(name).next())
}

/// The single child `name` of `parent` (at `parent_path`), or an error if it is missing or repeated.
fn single<'a>(parent: &'a Element, parent_path: &str, name: &str) -> Result<&'a Element, VxaError> {
    let mut matches = parent.children_named(name);
    let first = matches.next().ok_or_else(|| VxaError::Missing {
        path: format!("{parent_path}/{name}"),
    })?;
    if let Some(again) = matches.next() {
        return Err(VxaError::Duplicate {
            line: again.line,
            path: format!("{parent_path}/{name}"),
        });
    }
    Ok(first)
}

/// Checks that every child of `element` is one of `known`.
fn only_children(element: &Element, path: &str, known: &[&str]) -> Result<(), VxaError> {
    match element
        .children
        .iter()
        .find(|c| !known.contains(&c.name.as_str()))
    {
        Some(c) => Err(VxaError::Unknown {
            line: c.line,
            path: format!("{path}/{}", c.name),
        }),
        None => Ok(()),
    }
}

fn read_template(root: &Element) -> Result<VxaTemplate, VxaError> {
    if root.name != "VXA" {
        return Err(VxaError::NotVxa(root.name.clone()));
    }
    only_children(root, "VXA", &["Simulator", "Environment", "VXC"])?;
    let simulator = Section::read(
        single(root, "VXA", "Simulator")?,
        "VXA/Simulator",
        schema::SIMULATOR,
    )?;
    let environment_element = single(root, "VXA", "Environment")?;
    let environment = Section::read(environment_element, "VXA/Environment", schema::ENVIRONMENT)?;
    let settings = read_settings(&simulator, &environment)?;
    let boundary = read_boundary(environment_element)?;

    let vxc = single(root, "VXA", "VXC")?;
    only_children(
        vxc,
        "VXA/VXC",
        &["Lattice", "Voxel", "Palette", "Structure"],
    )?;
    let lattice = Section::read(
        single(vxc, "VXA/VXC", "Lattice")?,
        "VXA/VXC/Lattice",
        schema::LATTICE,
    )?;
    let voxel_size_m = lattice.number_in("Lattice_Dim", |v| v > 0.0, "must be positive")?;
    let voxel = Section::read(
        single(vxc, "VXA/VXC", "Voxel")?,
        "VXA/VXC/Voxel",
        schema::VOXEL,
    )?;
    let shape = voxel.text("Vox_Name")?;
    if shape != "BOX" {
        return Err(VxaError::Unsupported {
            line: voxel.line("Vox_Name"),
            path: voxel.path("Vox_Name"),
            value: shape.to_owned(),
            reason: "only BOX voxels are modelled".into(),
        });
    }
    let palette = read_palette(single(vxc, "VXA/VXC", "Palette")?)?;
    Ok(VxaTemplate {
        settings,
        palette,
        boundary,
        voxel_size_m,
    })
}

fn read_settings(sim: &Section, env: &Section) -> Result<VxaSettings, VxaError> {
    let positive = |v: f64| v > 0.0;
    let non_negative = |v: f64| v >= 0.0;
    let self_collisions = sim.flag("Collisions/SelfColEnabled")?;
    if self_collisions {
        if let Some(system) = sim.optional_number("Collisions/ColSystem")? {
            if system != COL_SURFACE_HORIZON {
                return Err(VxaError::Unsupported {
                    line: sim.line("Collisions/ColSystem"),
                    path: sim.path("Collisions/ColSystem"),
                    value: system.to_string(),
                    reason: "only the surface-horizon collision system (3) is modelled".into(),
                });
            }
        }
    }
    let settings = VxaSettings {
        dt_frac: sim.number_in(
            "Integration/DtFrac",
            |v| v > 0.0 && v <= 1.0,
            "must lie in (0, 1]",
        )?,
        bond_damping_z: sim.number_in(
            "Damping/BondDampingZ",
            non_negative,
            "must not be negative",
        )?,
        col_damping_z: sim.number_in(
            "Damping/ColDampingZ",
            non_negative,
            "must not be negative",
        )?,
        slow_damping_z: sim.number_in(
            "Damping/SlowDampingZ",
            non_negative,
            "must not be negative",
        )?,
        self_collisions,
        collision_horizon: sim.number_in(
            "Collisions/CollisionHorizon",
            positive,
            "must be positive",
        )?,
        stop_time_s: sim.number_in(
            "StopCondition/StopConditionValue",
            positive,
            "must be positive (s)",
        )?,
        init_cm_time_s: sim
            .optional_number("StopCondition/InitCmTime")?
            .unwrap_or(0.0),
        actuation_start_s: match sim.optional_number("StopCondition/ActuationStartTime")? {
            Some(_) => sim.number_in(
                "StopCondition/ActuationStartTime",
                non_negative,
                "must not be negative (s)",
            )?,
            None => 0.0,
        },
        min_temp_fact: sim.number_in(
            "MinTempFact",
            |v| v > 0.0 && v <= 1.0,
            "must lie in (0, 1]",
        )?,
        gravity: env.flag("Gravity/GravEnabled")?,
        grav_acc_m_s2: env.number("Gravity/GravAcc")?,
        temp_amp: env.number("Thermal/TempAmp")?,
        temp_base: env.number("Thermal/TempBase")?,
        temp_period_s: env.number_in("Thermal/TempPeriod", positive, "must be positive (s)")?,
        time_between_traces_s: env.number_in(
            "TimeBetweenTraces",
            positive,
            "must be positive (s)",
        )?,
    };
    if !(0.0..settings.stop_time_s).contains(&settings.init_cm_time_s) {
        return Err(VxaError::Contradictory(format!(
            "VXA/Simulator/StopCondition/InitCmTime = {} s must lie in [0, StopConditionValue = {} s), \
             or no tip trace is ever recorded",
            settings.init_cm_time_s, settings.stop_time_s
        )));
    }
    if settings.gravity && settings.grav_acc_m_s2 == 0.0 {
        return Err(VxaError::Contradictory(
            "VXA/Environment/Gravity/GravEnabled is 1 but GravAcc is 0".to_owned(),
        ));
    }
    Ok(settings)
}

fn read_boundary(environment: &Element) -> Result<Vec<BoundaryRegion>, VxaError> {
    const BASE: &str = "VXA/Environment/Boundary_Conditions";
    let Some(bcs) = environment.children_named("Boundary_Conditions").next() else {
        return Err(VxaError::Missing { path: BASE.into() });
    };
    only_children(bcs, BASE, &["NumBCs", "FRegion"])?;
    let mut regions = Vec::new();
    for (index, region) in bcs.children_named("FRegion").enumerate() {
        let s = Section::read(
            region,
            &format!("{BASE}/FRegion[{}]", index + 1),
            schema::FREGION,
        )?;
        let vector = |keys: [&str; 3]| -> Result<[f64; 3], VxaError> {
            Ok([s.number(keys[0])?, s.number(keys[1])?, s.number(keys[2])?])
        };
        let dof = s.number_in(
            "DofFixed",
            |v| v.fract() == 0.0 && (0.0..=63.0).contains(&v),
            "must be an integer bit mask 0-63",
        )?;
        regions.push(BoundaryRegion {
            corner: vector(["X", "Y", "Z"])?,
            size: vector(["dX", "dY", "dZ"])?,
            dof_fixed: dof as u8,
            force_n: vector(["ForceX", "ForceY", "ForceZ"])?,
            torque_nm: vector(["TorqueX", "TorqueY", "TorqueZ"])?,
        });
    }
    if let Some(num) = bcs.children_named("NumBCs").next() {
        let path = format!("{BASE}/NumBCs");
        let declared = parse_number(&num.text, &path, num.line)?;
        if declared != regions.len() as f64 {
            return Err(VxaError::Contradictory(format!(
                "{path} = {} but the file has {} FRegion elements",
                num.text,
                regions.len()
            )));
        }
    }
    Ok(regions)
}

fn read_palette(palette: &Element) -> Result<BTreeMap<u8, Material>, VxaError> {
    const BASE: &str = "VXA/VXC/Palette";
    only_children(palette, BASE, &["Material"])?;
    let mut materials = BTreeMap::new();
    for element in palette.children_named("Material") {
        let id_text = element.attr("ID").ok_or_else(|| VxaError::Missing {
            path: format!("{BASE}/Material (line {}) attribute ID", element.line),
        })?;
        let path = format!("{BASE}/Material[ID={id_text}]");
        let id = id_text
            .trim()
            .parse::<u8>()
            .ok()
            .filter(|&id| id != 0)
            .ok_or_else(|| VxaError::OutOfRange {
                line: element.line,
                path: format!("{path}/@ID"),
                value: id_text.to_owned(),
                problem: "must be an integer 1-255 (0 means empty)",
            })?;
        let s = Section::read(element, &path, schema::MATERIAL)?;
        let material = Material {
            name: s.text("Name")?.to_owned(),
            youngs_modulus_pa: s.number_in(
                "Mechanical/Elastic_Mod",
                |v| v > 0.0,
                "must be positive (Pa)",
            )?,
            density_kg_m3: s.number_in(
                "Mechanical/Density",
                |v| v > 0.0,
                "must be positive (kg/m³)",
            )?,
            poisson_ratio: s.number_in(
                "Mechanical/Poissons_Ratio",
                |v| (0.0..0.5).contains(&v),
                "must lie in [0, 0.5)",
            )?,
            cte_per_k: s.number("Mechanical/CTE")?,
            static_friction: s.number_in(
                "Mechanical/uStatic",
                |v| v >= 0.0,
                "must not be negative",
            )?,
            dynamic_friction: s.number_in(
                "Mechanical/uDynamic",
                |v| v >= 0.0,
                "must not be negative",
            )?,
        };
        if materials.insert(id, material).is_some() {
            return Err(VxaError::Contradictory(format!(
                "{BASE}: material ID {id} is defined twice (line {})",
                element.line
            )));
        }
    }
    Ok(materials)
}

/// `X_Voxels`, `Y_Voxels`, `Z_Voxels` of a structure; all must be positive integers.
fn structure_dims(structure: &Element) -> Result<[usize; 3], VxaError> {
    const BASE: &str = "VXA/VXC/Structure";
    let mut texts = [String::new(), String::new(), String::new()];
    let mut values = [0.0; 3];
    for (axis, key) in ["X_Voxels", "Y_Voxels", "Z_Voxels"].iter().enumerate() {
        let element = single(structure, BASE, key)?;
        let path = format!("{BASE}/{key}");
        let value = parse_number(&element.text, &path, element.line)?;
        if value < 0.0 || value.fract() != 0.0 {
            return Err(VxaError::OutOfRange {
                line: element.line,
                path,
                value: element.text.clone(),
                problem: "must be a whole number of voxels",
            });
        }
        texts[axis] = element.text.clone();
        values[axis] = value;
    }
    if values.contains(&0.0) {
        let [nx, ny, nz] = texts;
        return Err(VxaError::NoStructure { nx, ny, nz });
    }
    let dims = values.map(|v| v as usize);
    if dims
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .is_none_or(|n| n > MAX_CELLS)
    {
        return Err(VxaError::OutOfRange {
            line: structure.line,
            path: BASE.into(),
            value: format!("{} × {} × {}", dims[0], dims[1], dims[2]),
            problem: "is too large a lattice (at most 16 777 216 cells)",
        });
    }
    Ok(dims)
}

type Structure = ([usize; 3], Vec<u8>, Option<Vec<f64>>);

fn read_structure(structure: &Element, template: &VxaTemplate) -> Result<Structure, VxaError> {
    const BASE: &str = "VXA/VXC/Structure";
    let dims = structure_dims(structure)?;
    let compression = structure.attr("Compression").unwrap_or("");
    if compression != "ASCII_READABLE" {
        return Err(VxaError::Unsupported {
            line: structure.line,
            path: format!("{BASE}/@Compression"),
            value: format!("{compression:?}"),
            reason: "only ASCII_READABLE structures are read".into(),
        });
    }
    only_children(
        structure,
        BASE,
        &[
            "X_Voxels",
            "Y_Voxels",
            "Z_Voxels",
            "numRegenerationModelSynapses",
            "numForwardModelSynapses",
            "numControllerSynapses",
            "Data",
            "PhaseOffset",
        ],
    )?;
    for key in [
        "numRegenerationModelSynapses",
        "numForwardModelSynapses",
        "numControllerSynapses",
    ] {
        for element in structure.children_named(key) {
            let path = format!("{BASE}/{key}");
            if parse_number(&element.text, &path, element.line)? != 0.0 {
                return Err(VxaError::Unsupported {
                    line: element.line,
                    path,
                    value: element.text.clone(),
                    reason:
                        "neural controllers inside the structure are not modelled; it must be 0"
                            .into(),
                });
            }
        }
    }
    let [nx, ny, nz] = dims;
    let layer_len = nx * ny;
    let data_layers = layers(
        single(structure, BASE, "Data")?,
        &format!("{BASE}/Data"),
        "Data",
        nz,
    )?;
    let mut cells = Vec::with_capacity(layer_len * nz);
    let known = || {
        template
            .palette
            .iter()
            .filter(|(_, material)| material.name != super::PALETTE_GAP_NAME)
            .map(|(id, _)| id.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (z, layer) in data_layers.iter().enumerate() {
        let found = layer.chars().count();
        if found != layer_len {
            return Err(VxaError::LayerLength {
                section: "Data",
                z,
                expected: layer_len,
                found,
                unit: "characters",
            });
        }
        for (index, c) in layer.chars().enumerate() {
            let id = u32::from(c)
                .checked_sub(u32::from('0'))
                .and_then(|id| u8::try_from(id).ok());
            match id {
                Some(0) => cells.push(0),
                Some(id) if template.palette.contains_key(&id) => cells.push(id),
                _ => {
                    return Err(VxaError::UnknownMaterialChar {
                        z,
                        index,
                        x: index % nx,
                        y: index / nx,
                        found: c,
                        known: known(),
                    })
                }
            }
        }
    }
    let phase_offsets = match structure.children_named("PhaseOffset").next() {
        None => None,
        Some(element) => {
            if structure.children_named("PhaseOffset").nth(1).is_some() {
                return Err(VxaError::Duplicate {
                    line: element.line,
                    path: format!("{BASE}/PhaseOffset"),
                });
            }
            let phase_layers = layers(element, &format!("{BASE}/PhaseOffset"), "PhaseOffset", nz)?;
            let mut offsets = Vec::with_capacity(layer_len * nz);
            for (z, layer) in phase_layers.iter().enumerate() {
                let values = phase_layer(layer, z, nx)?;
                if values.len() != layer_len {
                    return Err(VxaError::LayerLength {
                        section: "PhaseOffset",
                        z,
                        expected: layer_len,
                        found: values.len(),
                        unit: "values",
                    });
                }
                offsets.extend(values);
            }
            Some(offsets)
        }
    };
    Ok((dims, cells, phase_offsets))
}

/// The texts of the `<Layer>` children of `section`, which must number `expected`.
fn layers<'a>(
    section: &'a Element,
    path: &str,
    name: &'static str,
    expected: usize,
) -> Result<Vec<&'a str>, VxaError> {
    only_children(section, path, &["Layer"])?;
    let texts: Vec<&str> = section
        .children_named("Layer")
        .map(|l| l.text.as_str())
        .collect();
    if texts.len() != expected {
        return Err(VxaError::LayerCount {
            section: name,
            expected,
            found: texts.len(),
        });
    }
    Ok(texts)
}

/// The comma-separated values of one PhaseOffset layer (a trailing comma is allowed).
fn phase_layer(layer: &str, z: usize, nx: usize) -> Result<Vec<f64>, VxaError> {
    let trimmed = layer.trim();
    let body = trimmed.strip_suffix(',').unwrap_or(trimmed);
    if body.trim().is_empty() {
        return Ok(Vec::new());
    }
    body.split(',')
        .enumerate()
        .map(|(index, token)| {
            let token = token.trim();
            token
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| VxaError::PhaseValue {
                    z,
                    index,
                    x: index % nx,
                    y: index / nx,
                    token: token.to_owned(),
                })
        })
        .collect()
}
