//! Structure-aware inputs: well-formed but hostile wire messages built from the fuzzer's bytes
//! with `arbitrary`, so the validators see messages that decode (right field types, plausible
//! ids, means computed as a worker would) with the values an attacker would choose: NaN and
//! infinities, sizes at and past the limits, dangling and duplicated keys, wrong counts.
//!
//! Each generator returns the encoded message, which goes through the same byte-level check as
//! the unstructured targets ([`crate::checks`]). A crash found here is committed as the
//! fuzzer's bytes (`fuzz/regressions/wire_*_structured/`): the ordinary test suite compiles
//! this file too (`tests/tests/fuzz_regressions.rs`) and replays them through the same
//! generator.

use arbitrary::{Result, Unstructured};
use bha_proto::v1 as pb;
use prost::Message;

/// The `wire_results_structured` target: the fuzzer's bytes made into a hostile but well-formed
/// worker message ([`worker_message`]), checked by [`crate::checks::wire_results`].
pub fn wire_results_structured(data: &[u8]) {
    if let Ok(bytes) = worker_message(&mut Unstructured::new(data)) {
        crate::checks::wire_results(&bytes);
    }
}

/// The `wire_genome_structured` target: the fuzzer's bytes made into a real context with some
/// hostile settings and a hostile genome ([`context_and_genome`]), checked by
/// [`crate::checks::wire_context`].
pub fn wire_genome_structured(data: &[u8]) {
    if let Ok(bytes) = context_and_genome(&mut Unstructured::new(data)) {
        crate::checks::wire_context(&bytes);
    }
}

/// A float an attacker would pick, or any float.
fn float(u: &mut Unstructured) -> Result<f64> {
    const HOSTILE: [f64; 14] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        f64::EPSILON,
        1e300,
        -1e-300,
    ];
    if u.ratio(3, 4)? {
        Ok(*u.choose(&HOSTILE)?)
    } else {
        Ok(f64::from_bits(u.arbitrary()?))
    }
}

/// A result for one of the task ids a check knows (or another), with 0-4 per-morphology
/// entries and a fitness that is, by the fuzzer's choice, absent, the mean the server expects,
/// or anything.
fn task_result(u: &mut Unstructured) -> Result<pb::TaskResult> {
    let n = u.int_in_range(0..=4)?;
    let mut morphologies = Vec::with_capacity(n);
    for _ in 0..n {
        morphologies.push(pb::MorphologyResult {
            tip_dz_voxels: float(u)?,
            diverged: u.ratio(1, 8)?,
            steps: u.arbitrary()?,
            nan_outputs: u.arbitrary()?,
        });
    }
    let mean = || {
        let domain: Vec<bha_eval::MorphologyOutcome> = morphologies
            .iter()
            .map(|m| bha_eval::MorphologyOutcome {
                tip_dz_voxels: m.tip_dz_voxels,
                diverged: m.diverged,
                steps: m.steps,
                nan_outputs: m.nan_outputs,
            })
            .collect();
        bha_eval::mean_fitness(&domain)
    };
    let fitness_voxels = match u.int_in_range(0..=3)? {
        0 => None,
        1 | 2 => Some(mean()),
        _ => Some(float(u)?),
    };
    let failure = if fitness_voxels.is_none() || u.ratio(1, 8)? {
        u.arbitrary::<String>()?
    } else {
        String::new()
    };
    let outcome = match u.int_in_range(0..=9)? {
        0 => None,
        1 => Some(pb::task_result::Outcome::Error(u.arbitrary()?)),
        _ => Some(pb::task_result::Outcome::Evaluated(pb::Evaluated {
            morphologies,
            fitness_voxels,
            failure,
        })),
    };
    Ok(pb::TaskResult {
        task_id: u.arbitrary()?,
        outcome,
        timings: if u.arbitrary()? {
            Some(pb::Timings {
                decode_us: u.arbitrary()?,
                simulate_us: u.arbitrary()?,
            })
        } else {
            None
        },
    })
}

/// An encoded `WorkerMessage` carrying a batch of hostile results (or a hostile hello or
/// release).
pub fn worker_message(u: &mut Unstructured) -> Result<Vec<u8>> {
    let kind = match u.int_in_range(0..=7)? {
        0 => pb::worker_message::Kind::Hello(pb::Hello {
            protocol: u.arbitrary()?,
            worker_name: u.arbitrary()?,
            capacity: u.arbitrary()?,
            engine_version: u.arbitrary()?,
            build: u.arbitrary()?,
        }),
        1 => pb::worker_message::Kind::Release(pb::Release {
            task_ids: u.arbitrary()?,
        }),
        _ => {
            let n = u.int_in_range(0..=8)?;
            let mut results = Vec::with_capacity(n);
            for _ in 0..n {
                results.push(task_result(u)?);
            }
            pb::worker_message::Kind::Results(pb::ResultBatch { results })
        }
    };
    Ok(pb::WorkerMessage { kind: Some(kind) }.encode_to_vec())
}

const ACTIVATIONS: [&str; 8] = [
    "sigmoid",
    "sin",
    "gauss",
    "tanh",
    "relu",
    "identity",
    "abs",
    "no_such_fn",
];
const AGGREGATIONS: [&str; 4] = ["sum", "product", "max", "median_of_nothing"];

fn name(u: &mut Unstructured, known: &[&str]) -> Result<String> {
    if u.ratio(7, 8)? {
        Ok((*u.choose(known)?).to_owned())
    } else {
        u.arbitrary()
    }
}

/// A CPPN with node and connection keys from a small range around the inputs (-4..-1) and
/// outputs (0..), so keys collide, dangle, loop and point at inputs.
fn cppn(u: &mut Unstructured) -> Result<pb::CppnGenome> {
    let key = |u: &mut Unstructured| -> Result<i64> {
        if u.ratio(1, 16)? {
            u.arbitrary()
        } else {
            u.int_in_range(-6..=12)
        }
    };
    let n = u.int_in_range(0..=12)?;
    let mut nodes = Vec::with_capacity(n);
    for _ in 0..n {
        nodes.push(pb::NodeGene {
            key: key(u)?,
            bias: float(u)?,
            response: float(u)?,
            activation: name(u, &ACTIVATIONS)?,
            aggregation: name(u, &AGGREGATIONS)?,
        });
    }
    let c = u.int_in_range(0..=24)?;
    let mut connections = Vec::with_capacity(c);
    for _ in 0..c {
        connections.push(pb::ConnectionGene {
            in_key: key(u)?,
            out_key: key(u)?,
            weight: float(u)?,
            enabled: u.arbitrary()?,
        });
    }
    Ok(pb::CppnGenome {
        key: u.arbitrary()?,
        nodes,
        connections,
    })
}

/// A small morphology with a hostile lattice, palette and boundary.
fn morphology(u: &mut Unstructured) -> Result<pb::Morphology> {
    let (nx, ny, nz) = (
        u.int_in_range(0..=6)?,
        u.int_in_range(0..=4)?,
        u.int_in_range(0..=4)?,
    );
    let cells_len = if u.ratio(7, 8)? {
        (nx * ny * nz) as usize
    } else {
        u.int_in_range(0..=200)?
    };
    let mut cells = Vec::with_capacity(cells_len);
    for _ in 0..cells_len {
        cells.push(*u.choose(&[0u8, 1, 1, 3, 3, 2, 9, 255])?);
    }
    let p = u.int_in_range(0..=3)?;
    let mut palette = Vec::with_capacity(p);
    let passive = bha_sim::Material::paper_passive();
    for _ in 0..p {
        palette.push(pb::Material {
            id: *u.choose(&[0u32, 1, 3, 256, u32::MAX])?,
            name: name(u, &["passive", "active", ""])?,
            youngs_modulus_pa: if u.ratio(3, 4)? {
                passive.youngs_modulus_pa
            } else {
                float(u)?
            },
            density_kg_m3: if u.ratio(3, 4)? {
                passive.density_kg_m3
            } else {
                float(u)?
            },
            poisson_ratio: if u.ratio(3, 4)? {
                passive.poisson_ratio
            } else {
                float(u)?
            },
            cte_per_k: if u.ratio(3, 4)? {
                passive.cte_per_k
            } else {
                float(u)?
            },
            static_friction: float(u)?,
            dynamic_friction: float(u)?,
        });
    }
    let b = u.int_in_range(0..=2)?;
    let mut boundary = Vec::with_capacity(b);
    for _ in 0..b {
        let triple = |u: &mut Unstructured| -> Result<Vec<f64>> {
            let n = *u.choose(&[3usize, 3, 3, 0, 2, 4])?;
            (0..n)
                .map(|_| if u.ratio(3, 4)? { Ok(0.0) } else { float(u) })
                .collect()
        };
        boundary.push(pb::BoundaryRegion {
            corner: triple(u)?,
            size: triple(u)?,
            dof_fixed: *u.choose(&[63u32, 0, 7, 64, u32::MAX])?,
            force_n: triple(u)?,
            torque_nm: triple(u)?,
        });
    }
    Ok(pb::Morphology {
        name: name(u, &["m", "", "a/b"])?,
        nx,
        ny,
        nz,
        voxel_size_m: if u.ratio(3, 4)? { 0.05 } else { float(u)? },
        cells,
        palette,
        boundary,
    })
}

/// A hostile genome of any kind.
fn genome(u: &mut Unstructured) -> Result<pb::Genome> {
    let kind = match u.int_in_range(0..=4)? {
        0 | 1 => pb::genome::Kind::Neat(cppn(u)?),
        2 => pb::genome::Kind::Hyperneat(pb::HyperNeatGenome {
            cppn: if u.ratio(7, 8)? { Some(cppn(u)?) } else { None },
            substrate_id: u.arbitrary()?,
        }),
        3 => {
            let n = *u.choose(&[0usize, 1, 60, 61, 1280])?;
            pb::genome::Kind::Ga(pb::GaGenome {
                offsets: (0..n).map(|_| float(u)).collect::<Result<_>>()?,
            })
        }
        _ => pb::genome::Kind::Morphology(morphology(u)?),
    };
    Ok(pb::Genome { kind: Some(kind) })
}

/// The input of [`crate::checks::wire_context`]: a context the server would really send (a
/// simulation of the built-in bender with a GA, NEAT or HyperNEAT controller, or a morphology
/// search context), with some settings made hostile, and a hostile genome.
pub fn context_and_genome(u: &mut Unstructured) -> Result<Vec<u8>> {
    use bha_eval::{ControllerSpec, EvalContext, MorphologyContext};
    let bender = bha_sim::builtin::builtin("bender").expect("builtin bender");
    let mut settings = bha_sim::SimSettings::paper();
    // A few settings the fuzzer may break.
    if u.ratio(1, 4)? {
        settings.dt_frac = float(u)?;
    }
    if u.ratio(1, 4)? {
        settings.collision_horizon = float(u)?;
    }
    if u.ratio(1, 4)? {
        settings.max_strain = float(u)?;
    }
    if u.ratio(1, 4)? {
        settings.temp_period_s = float(u)?;
    }
    let controller = match u.int_in_range(0..=2)? {
        0 => ControllerSpec::Ga,
        1 => ControllerSpec::Neat(bha_evo::ControllerSettings::paper()),
        _ => ControllerSpec::HyperNeat(Box::new(bha_evo::hyperneat::HyperNeatSettings::paper())),
    };
    let context = if u.ratio(1, 4)? {
        EvalContext::Morphology(Box::new(MorphologyContext {
            settings,
            phase: float(u)?,
        }))
    } else {
        EvalContext::simulation(vec![bender; u.int_in_range(1..=2)?], settings, controller)
    };
    let mut wire_context = bha_proto::convert::context_to_wire(&context);
    // Sometimes a wrong id.
    if u.ratio(1, 16)? {
        wire_context.context_id = u.arbitrary()?;
    }
    let context_bytes = wire_context.encode_to_vec();
    let mut out = (context_bytes.len() as u32).to_le_bytes().to_vec();
    out.extend_from_slice(&context_bytes);
    out.extend_from_slice(&genome(u)?.encode_to_vec());
    Ok(out)
}
