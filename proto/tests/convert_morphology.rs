//! The morphology-search kinds on the wire: a `MorphologyContext` and `Morphology` genomes round
//! trip bit for bit, and incoming ones are validated with errors that name the field.

use bha_eval::{EvalContext, MorphologyContext, TaskGenome};
use bha_proto::convert::*;
use bha_proto::v1 as pb;
use bha_proto::WireLimits;
use bha_sim::{BoundaryRegion, Morphology, SimSettings};
use proptest::prelude::*;

/// A 4 × 2 × 2 lattice with `cells` (ids 0, 1, 3), fixed at x = 0.
fn morphology(cells: Vec<u8>) -> Morphology {
    Morphology {
        name: "design".into(),
        dims: [4, 2, 2],
        voxel_size_m: 0.05,
        cells,
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}

fn context(phase: f64) -> EvalContext {
    EvalContext::Morphology(Box::new(MorphologyContext {
        settings: SimSettings::physical(),
        phase,
    }))
}

#[test]
fn morphology_contexts_round_trip_and_hash_by_content() {
    let ctx = context(0.25);
    let wire = context_to_wire(&ctx);
    assert_eq!(wire.context_id, context_id(&ctx));
    assert_eq!(
        context_from_wire(wire.clone(), &WireLimits::default()).unwrap(),
        ctx
    );
    assert_ne!(context_id(&context(0.5)), wire.context_id);
    assert_ne!(context_id(&EvalContext::Probe), wire.context_id);
}

#[test]
fn a_non_finite_phase_is_named() {
    let mut wire = context_to_wire(&context(0.0));
    if let Some(pb::eval_context_body::Kind::Morphology(m)) =
        wire.body.as_mut().and_then(|b| b.kind.as_mut())
    {
        m.phase = f64::NAN;
    }
    use prost::Message;
    wire.context_id = bha_eval::sha256_hex(&wire.body.as_ref().unwrap().encode_to_vec());
    let err = context_from_wire(wire, &WireLimits::default()).unwrap_err();
    assert!(
        err.to_string().contains("context.morphology.phase"),
        "{err}"
    );
}

#[test]
fn morphology_genomes_are_validated() {
    let limits = WireLimits::default();
    let genome = TaskGenome::Morphology(Box::new(morphology(vec![1; 16])));
    let mut wire = genome_to_wire(&genome);
    let Some(pb::genome::Kind::Morphology(m)) = wire.kind.as_mut() else {
        panic!("a morphology genome")
    };
    m.cells.pop();
    let err = genome_from_wire(wire, &limits).unwrap_err();
    assert!(err.to_string().contains("genome.morphology.cells"), "{err}");

    let mut wire = genome_to_wire(&genome);
    let Some(pb::genome::Kind::Morphology(m)) = wire.kind.as_mut() else {
        panic!("a morphology genome")
    };
    m.cells[5] = 7;
    let err = genome_from_wire(wire, &limits).unwrap_err();
    assert!(
        err.to_string()
            .contains("genome.morphology.cells: material 7 is not in the palette"),
        "{err}"
    );

    let small = WireLimits {
        max_cells: 8,
        ..WireLimits::default()
    };
    let err = check_genome(&genome, &small).unwrap_err();
    assert!(err.to_string().contains("limit of 8"), "{err}");
    let err = genome_from_wire(genome_to_wire(&genome), &small).unwrap_err();
    assert!(
        err.to_string().contains("genome.morphology.nx/ny/nz"),
        "{err}"
    );
}

proptest! {
    /// Any morphology genome survives the wire bit for bit.
    #[test]
    fn morphology_genomes_round_trip(
        cells in prop::collection::vec(prop::sample::select(vec![0u8, 1, 3]), 16),
        voxel in 0.001f64..1.0,
    ) {
        let mut m = morphology(cells);
        m.voxel_size_m = voxel;
        let g = TaskGenome::Morphology(Box::new(m));
        let back = genome_from_wire(genome_to_wire(&g), &WireLimits::default()).unwrap();
        prop_assert_eq!(back, g);
    }
}
