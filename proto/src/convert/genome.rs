//! Genomes on the wire: NEAT and HyperNEAT CPPNs, GA offsets and morphologies to score,
//! validated on arrival.

use std::collections::HashSet;

use bha_eval::TaskGenome;
use bha_evo::{Activation, Aggregation, ConnectionGene, Genome, NodeGene};

use super::context::{morphology_from_wire, morphology_to_wire};
use super::{finite, invalid, WireError, WireLimits};
use crate::v1 as pb;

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
        TaskGenome::Morphology(m) => pb::genome::Kind::Morphology(morphology_to_wire(m)),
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
        TaskGenome::Morphology(m) if m.cells.len() > limits.max_cells => Err(invalid(
            "genome.morphology.cells",
            format!(
                "{} cells, more than the limit of {}",
                m.cells.len(),
                limits.max_cells
            ),
        )),
        TaskGenome::Morphology(_) => Ok(()),
    }
}

/// A genome from the wire, validated against `limits`.
pub fn genome_from_wire(genome: pb::Genome, limits: &WireLimits) -> Result<TaskGenome, WireError> {
    match genome.kind {
        None => Err(invalid("genome.kind", "missing: no genome kind set")),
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
        Some(pb::genome::Kind::Morphology(m)) => {
            morphology_from_wire("genome.morphology", m, limits)
                .map(|m| TaskGenome::Morphology(Box::new(m)))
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
