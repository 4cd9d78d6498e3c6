//! Conversions between the domain types ([`crate::eval`]) and the `bha.v1` messages, with the
//! validation of everything that arrives: every incoming message is checked (lengths, ids,
//! non-finite numbers, sizes) and turned into a [`WireError`] that names the field, never a
//! panic.

use std::collections::{BTreeMap, HashSet};

use bha_evo::{Activation, Aggregation, ConnectionGene, Evaluation, Genome, NodeGene};
use bha_proto::v1 as pb;
use bha_sim::{BoundaryRegion, Material, Morphology};
use prost::Message;
use sha2::{Digest, Sha256};

mod settings;

use crate::eval::{EvalContext, MorphologyOutcome, TaskGenome, TaskOutcome, Timings};

/// Size limits applied to incoming genomes and contexts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WireLimits {
    /// Genes (nodes plus connections) of one CPPN genome.
    pub max_genome_genes: usize,
    /// Offsets of one GA genome.
    pub max_offsets: usize,
    /// Morphologies of one context.
    pub max_morphologies: usize,
    /// Lattice cells of one morphology.
    pub max_cells: usize,
}

impl Default for WireLimits {
    /// Far above anything the paper needs (a 20 × 8 × 8 lattice has 1280 cells, the paper's
    /// genomes a few dozen genes), far below what would exhaust a worker.
    fn default() -> Self {
        WireLimits {
            max_genome_genes: 10_000,
            max_offsets: 1 << 20,
            max_morphologies: 64,
            max_cells: 1 << 20,
        }
    }
}

/// A message that does not make sense.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// A field is missing, out of range, too large or not finite.
    #[error("{field}: {problem}")]
    Invalid {
        /// The field at fault, e.g. `genome.ga.offsets[3]`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A context whose content does not hash to its id.
    #[error("context {claimed}: its content hashes to {actual}")]
    ContextHash {
        /// The id it came with.
        claimed: String,
        /// The hash of its content.
        actual: String,
    },
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> WireError {
    WireError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

fn finite(field: &str, v: f64) -> Result<f64, WireError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("{v} is not a finite number")))
    }
}

// ---------------------------------------------------------------------------------------------
// Genomes

/// The wire form of a genome.
pub fn genome_to_wire(genome: &TaskGenome) -> pb::Genome {
    let kind = match genome {
        TaskGenome::Neat(g) => pb::genome::Kind::Neat(cppn_to_wire(g)),
        TaskGenome::HyperNeat { cppn, substrate } => {
            pb::genome::Kind::Hyperneat(pb::HyperNeatGenome {
                cppn: Some(cppn_to_wire(cppn)),
                substrate_id: substrate.clone(),
            })
        }
        TaskGenome::Ga(offsets) => pb::genome::Kind::Ga(pb::GaGenome {
            offsets: offsets.clone(),
        }),
    };
    pb::Genome { kind: Some(kind) }
}

/// Checks a genome against the size limits before it is sent.
pub fn check_genome(genome: &TaskGenome, limits: &WireLimits) -> Result<(), WireError> {
    match genome {
        TaskGenome::Neat(g) => {
            check_gene_count("genome.neat", g.nodes.len() + g.connections.len(), limits)
        }
        TaskGenome::HyperNeat { cppn: g, .. } => check_gene_count(
            "genome.hyperneat.cppn",
            g.nodes.len() + g.connections.len(),
            limits,
        ),
        TaskGenome::Ga(offsets) if offsets.len() > limits.max_offsets => Err(invalid(
            "genome.ga.offsets",
            format!(
                "{} offsets, more than the limit of {}",
                offsets.len(),
                limits.max_offsets
            ),
        )),
        TaskGenome::Ga(_) => Ok(()),
    }
}

/// A genome from the wire, validated against `limits`.
pub fn genome_from_wire(genome: pb::Genome, limits: &WireLimits) -> Result<TaskGenome, WireError> {
    match genome.kind {
        None => Err(invalid("genome", "no genome kind set")),
        Some(pb::genome::Kind::Ga(ga)) => {
            if ga.offsets.len() > limits.max_offsets {
                return Err(invalid(
                    "genome.ga.offsets",
                    format!(
                        "{} offsets, more than the limit of {}",
                        ga.offsets.len(),
                        limits.max_offsets
                    ),
                ));
            }
            for (i, &v) in ga.offsets.iter().enumerate() {
                finite(&format!("genome.ga.offsets[{i}]"), v)?;
            }
            Ok(TaskGenome::Ga(ga.offsets))
        }
        Some(pb::genome::Kind::Neat(g)) => {
            cppn_from_wire("genome.neat", g, limits).map(TaskGenome::Neat)
        }
        Some(pb::genome::Kind::Hyperneat(h)) => {
            let Some(g) = h.cppn else {
                return Err(invalid("genome.hyperneat.cppn", "no CPPN genome set"));
            };
            if !is_sha256_hex(&h.substrate_id) {
                return Err(invalid(
                    "genome.hyperneat.substrate_id",
                    format!("{:?} is not a lower-case hex SHA-256", h.substrate_id),
                ));
            }
            Ok(TaskGenome::HyperNeat {
                cppn: cppn_from_wire("genome.hyperneat.cppn", g, limits)?,
                substrate: h.substrate_id,
            })
        }
    }
}

/// Whether `s` looks like a SHA-256 in lower-case hex (64 digits).
fn is_sha256_hex(s: &str) -> bool {
    s.len() == 64 && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
}

fn check_gene_count(field: &str, genes: usize, limits: &WireLimits) -> Result<(), WireError> {
    if genes > limits.max_genome_genes {
        return Err(invalid(
            field,
            format!(
                "{genes} genes, more than the limit of {}",
                limits.max_genome_genes
            ),
        ));
    }
    Ok(())
}

fn cppn_to_wire(g: &Genome) -> pb::CppnGenome {
    pb::CppnGenome {
        key: g.key,
        nodes: g
            .nodes
            .iter()
            .map(|n| pb::NodeGene {
                key: n.key,
                bias: n.bias,
                response: n.response,
                activation: n.activation.name().to_string(),
                aggregation: n.aggregation.name().to_string(),
            })
            .collect(),
        connections: g
            .connections
            .iter()
            .map(|c| pb::ConnectionGene {
                in_key: c.key.0,
                out_key: c.key.1,
                weight: c.weight,
                enabled: c.enabled,
            })
            .collect(),
    }
}

/// A CPPN genome from the wire: finite attributes, known functions, no repeated key, within
/// the gene limit. Gene order is kept (it fixes the order of summation in the network).
fn cppn_from_wire(
    field: &str,
    g: pb::CppnGenome,
    limits: &WireLimits,
) -> Result<Genome, WireError> {
    check_gene_count(field, g.nodes.len() + g.connections.len(), limits)?;
    let mut genome = Genome::empty(g.key);
    let mut node_keys = HashSet::with_capacity(g.nodes.len());
    for (i, n) in g.nodes.into_iter().enumerate() {
        let f = |name: &str| format!("{field}.nodes[{i}].{name}");
        if n.key < 0 {
            return Err(invalid(
                f("key"),
                format!("{} is an input pin, not a node gene", n.key),
            ));
        }
        if !node_keys.insert(n.key) {
            return Err(invalid(f("key"), format!("node {} appears twice", n.key)));
        }
        let activation = Activation::from_name(&n.activation).ok_or_else(|| {
            invalid(
                f("activation"),
                format!("unknown function {:?}", n.activation),
            )
        })?;
        let aggregation = Aggregation::from_name(&n.aggregation).ok_or_else(|| {
            invalid(
                f("aggregation"),
                format!("unknown function {:?}", n.aggregation),
            )
        })?;
        genome.nodes.insert(NodeGene {
            key: n.key,
            bias: finite(&f("bias"), n.bias)?,
            response: finite(&f("response"), n.response)?,
            activation,
            aggregation,
        });
    }
    let mut connection_keys = HashSet::with_capacity(g.connections.len());
    for (i, c) in g.connections.into_iter().enumerate() {
        let f = |name: &str| format!("{field}.connections[{i}].{name}");
        let key = (c.in_key, c.out_key);
        if !connection_keys.insert(key) {
            return Err(invalid(
                f("in_key/out_key"),
                format!("connection {key:?} appears twice"),
            ));
        }
        genome.connections.insert(ConnectionGene {
            key,
            weight: finite(&f("weight"), c.weight)?,
            enabled: c.enabled,
        });
    }
    Ok(genome)
}

// ---------------------------------------------------------------------------------------------
// Outcomes

/// The wire form of an outcome.
pub fn outcome_to_wire(task_id: u64, outcome: &TaskOutcome) -> pb::TaskResult {
    let (fitness_voxels, failure) = match &outcome.evaluation {
        Evaluation::Fitness(f) => (Some(*f), String::new()),
        Evaluation::Failed { reason } => (None, reason.clone()),
    };
    pb::TaskResult {
        task_id,
        outcome: Some(pb::task_result::Outcome::Evaluated(pb::Evaluated {
            morphologies: outcome
                .morphologies
                .iter()
                .map(|m| pb::MorphologyResult {
                    tip_dz_voxels: m.tip_dz_voxels,
                    diverged: m.diverged,
                    steps: m.steps,
                })
                .collect(),
            fitness_voxels,
            failure,
        })),
        timings: Some(pb::Timings {
            decode_us: outcome.timings.decode_us,
            simulate_us: outcome.timings.simulate_us,
        }),
    }
}

/// An evaluated outcome from the wire, checked against what the context implies: one entry per
/// morphology (`expected_morphologies`), finite values, and — for simulation contexts — a
/// fitness that is exactly the mean of the entries, as [`crate::eval::mean_fitness`] computes it.
pub fn outcome_from_wire(
    evaluated: pb::Evaluated,
    timings: Option<pb::Timings>,
    expected_morphologies: usize,
) -> Result<TaskOutcome, WireError> {
    let n = evaluated.morphologies.len();
    let morphologies: Vec<MorphologyOutcome> = evaluated
        .morphologies
        .into_iter()
        .map(|m| MorphologyOutcome {
            tip_dz_voxels: m.tip_dz_voxels,
            diverged: m.diverged,
            steps: m.steps,
        })
        .collect();
    let evaluation = match (evaluated.fitness_voxels, evaluated.failure.is_empty()) {
        (Some(_), false) => {
            return Err(invalid(
                "result.evaluated",
                "both a fitness and a failure reason",
            ))
        }
        (None, true) => {
            return Err(invalid(
                "result.evaluated",
                "neither a fitness nor a failure reason",
            ))
        }
        (None, false) => Evaluation::Failed {
            reason: evaluated.failure,
        },
        (Some(f), true) => {
            finite("result.evaluated.fitness_voxels", f)?;
            if n != expected_morphologies {
                return Err(invalid(
                    "result.evaluated.morphologies",
                    format!("{n} entries, the context has {expected_morphologies} morphologies"),
                ));
            }
            for (i, m) in morphologies.iter().enumerate() {
                finite(
                    &format!("result.evaluated.morphologies[{i}].tip_dz_voxels"),
                    m.tip_dz_voxels,
                )?;
                if m.diverged {
                    return Err(invalid(
                        format!("result.evaluated.morphologies[{i}].diverged"),
                        "a diverged simulation cannot have a fitness",
                    ));
                }
            }
            if n > 0 {
                let mean = crate::eval::mean_fitness(&morphologies);
                if mean.to_bits() != f.to_bits() {
                    return Err(invalid(
                        "result.evaluated.fitness_voxels",
                        format!("{f} is not the mean of the morphologies' values ({mean})"),
                    ));
                }
            }
            Evaluation::Fitness(f)
        }
    };
    if n > expected_morphologies {
        return Err(invalid(
            "result.evaluated.morphologies",
            format!("{n} entries, the context has {expected_morphologies} morphologies"),
        ));
    }
    let timings = timings.unwrap_or_default();
    Ok(TaskOutcome {
        evaluation,
        morphologies,
        timings: Timings {
            decode_us: timings.decode_us,
            simulate_us: timings.simulate_us,
        },
    })
}

// ---------------------------------------------------------------------------------------------
// Contexts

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

/// Lower-case hex SHA-256 of some bytes: how contexts, substrates and run files are identified.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn context_body(context: &EvalContext) -> pb::EvalContextBody {
    let kind = match context {
        EvalContext::Probe => pb::eval_context_body::Kind::Probe(pb::ProbeContext {}),
        EvalContext::Simulation(sim) => {
            pb::eval_context_body::Kind::Simulation(pb::SimulationContext {
                morphologies: sim.morphologies.iter().map(morphology_to_wire).collect(),
                settings: Some(settings::sim_settings_to_wire(&sim.settings)),
                controller: Some(settings::controller_to_wire(&sim.controller)),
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
        None => Err(invalid("context.body", "no context kind set")),
        Some(pb::eval_context_body::Kind::Probe(_)) => Ok(EvalContext::Probe),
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
                .map(|(i, m)| morphology_from_wire(i, m, limits))
                .collect::<Result<Vec<_>, _>>()?;
            let settings = settings::sim_settings_from_wire(sim.settings)?;
            let controller = settings::controller_from_wire(sim.controller)?;
            Ok(EvalContext::simulation(morphologies, settings, controller))
        }
    }
}

fn morphology_to_wire(m: &Morphology) -> pb::Morphology {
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

fn morphology_from_wire(
    index: usize,
    m: pb::Morphology,
    limits: &WireLimits,
) -> Result<Morphology, WireError> {
    let f = |name: &str| format!("context.morphologies[{index}].{name}");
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::ControllerSpec;
    use bha_sim::SimSettings;
    use proptest::prelude::*;

    fn morphology() -> Morphology {
        let palette = Morphology::paper_palette();
        Morphology {
            name: "tiny".into(),
            dims: [3, 2, 2],
            voxel_size_m: 0.001,
            cells: vec![1, 3, 0, 1, 1, 3, 3, 0, 1, 1, 1, 3],
            palette,
            boundary: vec![BoundaryRegion {
                corner: [0.0, 0.0, 0.0],
                size: [0.01, 1.0, 1.0],
                dof_fixed: 63,
                force_n: [0.0; 3],
                torque_nm: [0.0; 3],
            }],
        }
    }

    fn simulation_context() -> EvalContext {
        EvalContext::simulation(vec![morphology()], SimSettings::paper(), ControllerSpec::Ga)
    }

    #[test]
    fn contexts_round_trip_and_are_identified_by_content() {
        let ctx = simulation_context();
        let wire = context_to_wire(&ctx);
        assert_eq!(wire.context_id.len(), 64);
        assert_eq!(wire.context_id, context_id(&ctx));
        let back = context_from_wire(wire.clone(), &WireLimits::default()).unwrap();
        assert_eq!(back, ctx);
        assert_ne!(context_id(&EvalContext::Probe), wire.context_id);
        // The same content always has the same id; other content another.
        let mut other = morphology();
        other.cells[0] = 3;
        let ctx2 = EvalContext::simulation(vec![other], SimSettings::paper(), ControllerSpec::Ga);
        assert_ne!(context_id(&ctx2), wire.context_id);
        assert_eq!(context_id(&simulation_context()), wire.context_id);
    }

    #[test]
    fn a_context_that_does_not_match_its_id_is_rejected() {
        let mut wire = context_to_wire(&simulation_context());
        if let Some(pb::eval_context_body::Kind::Simulation(sim)) =
            wire.body.as_mut().and_then(|b| b.kind.as_mut())
        {
            sim.morphologies[0].cells[0] = 3;
        }
        let err = context_from_wire(wire, &WireLimits::default()).unwrap_err();
        assert!(matches!(err, WireError::ContextHash { .. }), "{err}");
    }

    /// Re-labels a (tampered) wire context with the hash of its content, so that validation of
    /// the content itself is reached.
    fn rehash(mut wire: pb::EvalContext) -> pb::EvalContext {
        wire.context_id = hash_body(wire.body.as_ref().unwrap());
        wire
    }

    fn tampered(f: impl FnOnce(&mut pb::SimulationContext)) -> String {
        let mut wire = context_to_wire(&simulation_context());
        if let Some(pb::eval_context_body::Kind::Simulation(sim)) =
            wire.body.as_mut().and_then(|b| b.kind.as_mut())
        {
            f(sim);
        }
        context_from_wire(rehash(wire), &WireLimits::default())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn invalid_context_content_is_named() {
        assert!(tampered(|s| {
            s.morphologies[0].cells.pop();
        })
        .contains("context.morphologies[0].cells"));
        assert!(tampered(|s| s.morphologies[0].cells[0] = 7).contains("not in the palette"));
        assert!(tampered(|s| s.morphologies[0].voxel_size_m = f64::NAN).contains("voxel_size_m"));
        assert!(tampered(|s| s.morphologies[0].nx = u32::MAX).contains("nx/ny/nz"));
        assert!(tampered(|s| s.morphologies[0].boundary[0]
            .corner
            .pop()
            .map_or((), |_| ()))
        .contains("boundary[0].corner"));
        assert!(tampered(|s| s.morphologies[0].palette[0].id = 0).contains("palette[0].id"));
        assert!(tampered(|s| s.settings = None).contains("context.settings"));
        assert!(
            tampered(|s| s.settings.as_mut().unwrap().dt_frac = f64::NAN)
                .contains("context.settings.dt_frac")
        );
        assert!(tampered(|s| s.settings.as_mut().unwrap().tip = 9).contains("context.settings.tip"));
        assert!(tampered(|s| s.settings.as_mut().unwrap().horizon = None)
            .contains("context.settings.horizon"));
        assert!(tampered(|s| s.controller = None).contains("context.controller"));
        assert!(tampered(|s| {
            s.controller = Some(pb::ControllerSpec {
                kind: Some(pb::controller_spec::Kind::Neat(pb::NeatController {
                    network: Some(pb::CppnNetwork { kind: 2, ticks: 0 }),
                    max_abs_offset: 1.0,
                })),
            })
        })
        .contains("context.controller.neat.network.ticks"));
        assert!(tampered(|s| {
            s.controller = Some(pb::ControllerSpec {
                kind: Some(pb::controller_spec::Kind::Hyperneat(
                    pb::HyperNeatController {
                        cppn: Some(pb::CppnNetwork { kind: 1, ticks: 0 }),
                        substrate: Some(pb::Substrate {
                            input_channels: vec![7],
                            layers: Vec::new(),
                        }),
                        mapping: None,
                        offset_bound: 1.0,
                    },
                )),
            })
        })
        .contains("context.controller.hyperneat.substrate"));
        assert!(tampered(|s| s.morphologies.clear()).contains("context.morphologies"));
    }

    #[test]
    fn genomes_are_validated() {
        let limits = WireLimits {
            max_offsets: 4,
            ..WireLimits::default()
        };
        let ga = |v: Vec<f64>| pb::Genome {
            kind: Some(pb::genome::Kind::Ga(pb::GaGenome { offsets: v })),
        };
        assert_eq!(
            genome_from_wire(ga(vec![1.0, 2.0]), &limits).unwrap(),
            TaskGenome::Ga(vec![1.0, 2.0])
        );
        let err = genome_from_wire(ga(vec![1.0, f64::NAN]), &limits).unwrap_err();
        assert!(err.to_string().contains("genome.ga.offsets[1]"), "{err}");
        let err = genome_from_wire(ga(vec![0.0; 5]), &limits).unwrap_err();
        assert!(err.to_string().contains("limit of 4"), "{err}");
        let err = genome_from_wire(pb::Genome { kind: None }, &limits).unwrap_err();
        assert!(err.to_string().contains("no genome kind"), "{err}");
        assert!(check_genome(&TaskGenome::Ga(vec![0.0; 5]), &limits).is_err());
        let hyperneat = |cppn| pb::Genome {
            kind: Some(pb::genome::Kind::Hyperneat(pb::HyperNeatGenome {
                cppn,
                substrate_id: "ab".repeat(32),
            })),
        };
        let err = genome_from_wire(hyperneat(None), &limits).unwrap_err();
        assert!(err.to_string().contains("genome.hyperneat.cppn"), "{err}");
        let bad_node = pb::CppnGenome {
            key: 1,
            nodes: vec![pb::NodeGene {
                key: 0,
                bias: f64::INFINITY,
                response: 1.0,
                activation: "sin".into(),
                aggregation: "sum".into(),
            }],
            connections: Vec::new(),
        };
        let err = genome_from_wire(hyperneat(Some(bad_node.clone())), &limits).unwrap_err();
        assert!(
            err.to_string()
                .contains("genome.hyperneat.cppn.nodes[0].bias"),
            "{err}"
        );
        let mut no_id = hyperneat(Some(bad_node));
        if let Some(pb::genome::Kind::Hyperneat(h)) = no_id.kind.as_mut() {
            h.substrate_id = "paper".into();
        }
        let err = genome_from_wire(no_id, &limits).unwrap_err();
        assert!(
            err.to_string().contains("genome.hyperneat.substrate_id"),
            "{err}"
        );
    }

    fn evaluated(values: &[f64], fitness: Option<f64>, failure: &str) -> pb::Evaluated {
        pb::Evaluated {
            morphologies: values
                .iter()
                .map(|&v| pb::MorphologyResult {
                    tip_dz_voxels: v,
                    diverged: false,
                    steps: 10,
                })
                .collect(),
            fitness_voxels: fitness,
            failure: failure.into(),
        }
    }

    #[test]
    fn results_are_checked_against_the_context() {
        let ok = outcome_from_wire(evaluated(&[0.1, 0.3], Some((0.1 + 0.3) / 2.0), ""), None, 2);
        assert_eq!(
            ok.unwrap().evaluation,
            Evaluation::Fitness((0.1 + 0.3) / 2.0)
        );
        let bad =
            |e: pb::Evaluated, n: usize| outcome_from_wire(e, None, n).unwrap_err().to_string();
        assert!(bad(evaluated(&[0.1], Some(0.1), ""), 2).contains("2 morphologies"));
        assert!(bad(evaluated(&[0.1, 0.3], Some(0.25), ""), 2).contains("not the mean"));
        assert!(bad(evaluated(&[0.1, f64::NAN], Some(f64::NAN), ""), 2).contains("finite"));
        assert!(bad(evaluated(&[], None, ""), 0).contains("neither"));
        assert!(bad(evaluated(&[], Some(1.0), "x"), 0).contains("both"));
        let failed = outcome_from_wire(evaluated(&[0.1], None, "diverged"), None, 2).unwrap();
        assert_eq!(
            failed.evaluation,
            Evaluation::Failed {
                reason: "diverged".into()
            }
        );
        assert!(bad(evaluated(&[0.0; 3], None, "x"), 2).contains("3 entries"));
    }

    proptest! {
        /// Wire round trips are lossless, bit for bit.
        #[test]
        fn ga_genomes_round_trip(offsets in prop::collection::vec(-10.0f64..10.0, 0..64)) {
            let g = TaskGenome::Ga(offsets);
            let back = genome_from_wire(genome_to_wire(&g), &WireLimits::default()).unwrap();
            prop_assert_eq!(back, g);
        }

        #[test]
        fn outcomes_round_trip(values in prop::collection::vec(-1.0f64..1.0, 1..9), decode_us in 0u64..1000) {
            let morphologies: Vec<MorphologyOutcome> = values.iter().map(|&v| MorphologyOutcome { tip_dz_voxels: v, diverged: false, steps: 3 }).collect();
            let outcome = TaskOutcome {
                evaluation: Evaluation::Fitness(crate::eval::mean_fitness(&morphologies)),
                morphologies,
                timings: Timings { decode_us, simulate_us: 7 },
            };
            let wire = outcome_to_wire(9, &outcome);
            prop_assert_eq!(wire.task_id, 9);
            let Some(pb::task_result::Outcome::Evaluated(e)) = wire.outcome else { panic!("evaluated") };
            let back = outcome_from_wire(e, wire.timings, values.len()).unwrap();
            prop_assert_eq!(back, outcome);
        }
    }
}
