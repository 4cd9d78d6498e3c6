//! Evaluation contexts on the wire: morphologies, simulation settings and the controller, named
//! by the hash of their content.

use std::collections::BTreeMap;

use bha_eval::{sha256_hex, EvalContext, MorphologyContext};
use bha_sim::{BoundaryRegion, Material, Morphology};
use prost::Message;

use super::settings;
use super::{finite, invalid, WireError, WireLimits};
use crate::v1 as pb;

/// The longest wait a timed probe may ask of a worker per evaluation: 10 s, in µs.
pub const MAX_PROBE_WAIT_US: u64 = 10_000_000;

/// The wire form of a context, with its content hash as id.
pub fn context_to_wire(context: &EvalContext) -> pb::EvalContext {
    let body = context_body(context);
    pb::EvalContext {
        context_id: hash_body(&body),
        body: Some(body),
    }
}

/// The content hash of a context: lower-case hex SHA-256 of the prost encoding of its body.
pub fn context_id(context: &EvalContext) -> String {
    hash_body(&context_body(context))
}

fn hash_body(body: &pb::EvalContextBody) -> String {
    sha256_hex(&body.encode_to_vec())
}

fn context_body(context: &EvalContext) -> pb::EvalContextBody {
    let kind = match context {
        EvalContext::Probe => pb::eval_context_body::Kind::Probe(pb::ProbeContext { wait_us: 0 }),
        EvalContext::TimedProbe { wait_us } => {
            pb::eval_context_body::Kind::Probe(pb::ProbeContext { wait_us: *wait_us })
        }
        EvalContext::Simulation(sim) => {
            pb::eval_context_body::Kind::Simulation(pb::SimulationContext {
                morphologies: sim.morphologies.iter().map(morphology_to_wire).collect(),
                settings: Some(settings::sim_settings_to_wire(&sim.settings)),
                controller: Some(settings::controller_to_wire(&sim.controller)),
            })
        }
        EvalContext::Morphology(m) => {
            pb::eval_context_body::Kind::Morphology(pb::MorphologyContext {
                settings: Some(settings::sim_settings_to_wire(&m.settings)),
                phase: m.phase,
            })
        }
    };
    pb::EvalContextBody { kind: Some(kind) }
}

/// A context from the wire: its hash must match its id, and its content must be valid.
pub fn context_from_wire(
    context: pb::EvalContext,
    limits: &WireLimits,
) -> Result<EvalContext, WireError> {
    let body = context
        .body
        .ok_or_else(|| invalid("context.body", "missing"))?;
    let actual = hash_body(&body);
    if actual != context.context_id {
        return Err(WireError::ContextHash {
            claimed: context.context_id,
            actual,
        });
    }
    match body.kind {
        None => Err(invalid("context.body", "missing: no context kind set")),
        Some(pb::eval_context_body::Kind::Probe(probe)) => match probe.wait_us {
            0 => Ok(EvalContext::Probe),
            wait_us if wait_us > MAX_PROBE_WAIT_US => Err(invalid(
                "context.probe.wait_us",
                format!("{wait_us} µs, more than the limit of {MAX_PROBE_WAIT_US}"),
            )),
            wait_us => Ok(EvalContext::TimedProbe { wait_us }),
        },
        Some(pb::eval_context_body::Kind::Morphology(m)) => {
            Ok(EvalContext::Morphology(Box::new(MorphologyContext {
                settings: settings::sim_settings_from_wire(m.settings)?,
                phase: finite("context.morphology.phase", m.phase)?,
            })))
        }
        Some(pb::eval_context_body::Kind::Simulation(sim)) => {
            if sim.morphologies.is_empty() {
                return Err(invalid("context.morphologies", "empty"));
            }
            if sim.morphologies.len() > limits.max_morphologies {
                return Err(invalid(
                    "context.morphologies",
                    format!(
                        "{} morphologies, more than the limit of {}",
                        sim.morphologies.len(),
                        limits.max_morphologies
                    ),
                ));
            }
            let morphologies = sim
                .morphologies
                .into_iter()
                .enumerate()
                .map(|(i, m)| {
                    morphology_from_wire(&format!("context.morphologies[{i}]"), m, limits)
                })
                .collect::<Result<Vec<_>, _>>()?;
            let settings = settings::sim_settings_from_wire(sim.settings)?;
            let controller = settings::controller_from_wire(sim.controller)?;
            Ok(EvalContext::simulation(morphologies, settings, controller))
        }
    }
}

/// The wire form of a morphology (in a simulation context, or a morphology task's genome).
pub(super) fn morphology_to_wire(m: &Morphology) -> pb::Morphology {
    let [nx, ny, nz] = m.dims;
    pb::Morphology {
        name: m.name.clone(),
        nx: u32::try_from(nx).unwrap_or(u32::MAX),
        ny: u32::try_from(ny).unwrap_or(u32::MAX),
        nz: u32::try_from(nz).unwrap_or(u32::MAX),
        voxel_size_m: m.voxel_size_m,
        cells: m.cells.clone(),
        palette: m
            .palette
            .iter()
            .map(|(&id, mat)| pb::Material {
                id: u32::from(id),
                name: mat.name.clone(),
                youngs_modulus_pa: mat.youngs_modulus_pa,
                density_kg_m3: mat.density_kg_m3,
                poisson_ratio: mat.poisson_ratio,
                cte_per_k: mat.cte_per_k,
                static_friction: mat.static_friction,
                dynamic_friction: mat.dynamic_friction,
            })
            .collect(),
        boundary: m
            .boundary
            .iter()
            .map(|b| pb::BoundaryRegion {
                corner: b.corner.to_vec(),
                size: b.size.to_vec(),
                dof_fixed: u32::from(b.dof_fixed),
                force_n: b.force_n.to_vec(),
                torque_nm: b.torque_nm.to_vec(),
            })
            .collect(),
    }
}

fn vec3(field: &str, v: &[f64]) -> Result<[f64; 3], WireError> {
    let arr: [f64; 3] = v
        .try_into()
        .map_err(|_| invalid(field, format!("{} values, expected 3", v.len())))?;
    for (i, &x) in arr.iter().enumerate() {
        finite(&format!("{field}[{i}]"), x)?;
    }
    Ok(arr)
}

/// A morphology from the wire, checked field by field (`field` names it in errors, e.g.
/// `context.morphologies[0]`): lattice within the cell limit, one cell per lattice cell, a
/// positive voxel size, a palette entry for every material used, finite boundary regions.
pub(super) fn morphology_from_wire(
    field: &str,
    m: pb::Morphology,
    limits: &WireLimits,
) -> Result<Morphology, WireError> {
    let f = |name: &str| format!("{field}.{name}");
    let dims = [m.nx as usize, m.ny as usize, m.nz as usize];
    let cells = dims
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .filter(|&c| c <= limits.max_cells)
        .ok_or_else(|| {
            invalid(
                f("nx/ny/nz"),
                format!("{dims:?} exceeds the limit of {} cells", limits.max_cells),
            )
        })?;
    if m.cells.len() != cells {
        return Err(invalid(
            f("cells"),
            format!("{} cells, the lattice {dims:?} has {cells}", m.cells.len()),
        ));
    }
    let voxel_size_m = finite(&f("voxel_size_m"), m.voxel_size_m)?;
    if voxel_size_m <= 0.0 {
        return Err(invalid(f("voxel_size_m"), "must be positive"));
    }
    let mut palette = BTreeMap::new();
    for (i, mat) in m.palette.into_iter().enumerate() {
        let g = |name: &str| f(&format!("palette[{i}].{name}"));
        let id = u8::try_from(mat.id)
            .ok()
            .filter(|&id| id >= 1)
            .ok_or_else(|| invalid(g("id"), format!("{} is not in 1..=255", mat.id)))?;
        let material = Material {
            name: mat.name,
            youngs_modulus_pa: finite(&g("youngs_modulus_pa"), mat.youngs_modulus_pa)?,
            density_kg_m3: finite(&g("density_kg_m3"), mat.density_kg_m3)?,
            poisson_ratio: finite(&g("poisson_ratio"), mat.poisson_ratio)?,
            cte_per_k: finite(&g("cte_per_k"), mat.cte_per_k)?,
            static_friction: finite(&g("static_friction"), mat.static_friction)?,
            dynamic_friction: finite(&g("dynamic_friction"), mat.dynamic_friction)?,
        };
        if palette.insert(id, material).is_some() {
            return Err(invalid(g("id"), format!("material {id} appears twice")));
        }
    }
    if let Some(c) = m
        .cells
        .iter()
        .find(|&&c| c != 0 && !palette.contains_key(&c))
    {
        return Err(invalid(
            f("cells"),
            format!("material {c} is not in the palette"),
        ));
    }
    let boundary = m
        .boundary
        .into_iter()
        .enumerate()
        .map(|(i, b)| {
            let g = |name: &str| f(&format!("boundary[{i}].{name}"));
            Ok(BoundaryRegion {
                corner: vec3(&g("corner"), &b.corner)?,
                size: vec3(&g("size"), &b.size)?,
                dof_fixed: u8::try_from(b.dof_fixed)
                    .ok()
                    .filter(|&d| d <= 63)
                    .ok_or_else(|| {
                        invalid(g("dof_fixed"), format!("{} is not in 0..=63", b.dof_fixed))
                    })?,
                force_n: vec3(&g("force_n"), &b.force_n)?,
                torque_nm: vec3(&g("torque_nm"), &b.torque_nm)?,
            })
        })
        .collect::<Result<Vec<_>, WireError>>()?;
    Ok(Morphology {
        name: m.name,
        dims,
        voxel_size_m,
        cells: m.cells,
        palette,
        boundary,
    })
}
