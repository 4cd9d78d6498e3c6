//! The batch evaluation of a network (a whole lattice at once) gives the same values as
//! evaluating the queries one by one, bit for bit, for any genome: every activation, every
//! aggregation, both feed-forward modes; and the controller's batch decoding matches its
//! per-cell queries.

use bha_evo::activation::Aggregation;
use bha_evo::config::InitialConnection;
use bha_evo::network::BatchBuffer;
use bha_evo::{
    ControllerSettings, FeedForwardMode, FeedForwardNetwork, Genome, Lattice, NeatConfig,
    NeatController, NetworkKind, NodeKeyCounter,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random feed-forward CPPN: an initial paper genome mutated `steps` times with every
/// structural mutation likely, and (if `mixed`) random aggregations.
fn random_cppn(seed: u64, steps: usize, mixed: bool) -> Genome {
    let mut config = NeatConfig::paper();
    let g = &mut config.genome;
    g.node_add_prob = 0.6;
    g.conn_add_prob = 0.8;
    g.conn_delete_prob = 0.1;
    g.node_delete_prob = 0.1;
    g.initial_connection = InitialConnection::FullDirect;
    g.num_hidden = 2;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut counter = NodeKeyCounter::new();
    let mut genome = Genome::new_initial(1, &config.genome, &mut counter, &mut rng);
    for _ in 0..steps {
        genome.mutate(&config.genome, &mut counter, &mut rng);
    }
    if mixed {
        for n in genome.nodes.iter_mut() {
            n.aggregation = Aggregation::ALL[rng.random_range(0..Aggregation::ALL.len())];
        }
    }
    genome
}

fn lattice() -> Lattice {
    let dims = [7, 3, 2];
    let materials = (0..42).map(|i| [0, 1, 3][i % 3]).collect();
    Lattice { dims, materials }
}

/// The lattice's inputs plus extreme ones (zeros, huge and tiny magnitudes).
fn queries() -> Vec<[f64; 4]> {
    let mut q: Vec<[f64; 4]> = lattice().inputs().collect();
    q.extend([
        [0.0; 4],
        [-0.0, 1e300, -1e300, 3.0],
        [1e-310, -1e-310, 60.0, -60.0],
        [f64::MAX, 0.5, -0.5, 1.0],
    ]);
    q
}

/// The bits of every value, with every NaN as one pattern: the sign and payload of a NaN that
/// arithmetic produces are unspecified in Rust (the compiler may swap commutative operands), and
/// no consumer tells NaNs apart (a controller maps any NaN to offset 0).
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter()
        .map(|x| {
            if x.is_nan() {
                f64::NAN.to_bits()
            } else {
                x.to_bits()
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn batch_matches_single_queries_bit_for_bit(
        seed in any::<u64>(),
        steps in 0usize..25,
        mixed in any::<bool>(),
        paper_mode in any::<bool>(),
    ) {
        let genome = random_cppn(seed, steps, mixed);
        let mode = if paper_mode { FeedForwardMode::PaperCompat } else { FeedForwardMode::Correct };
        let mut net = FeedForwardNetwork::compile(&genome, 4, 1, mode).unwrap();
        let queries = queries();
        let single: Vec<f64> = queries.iter().map(|q| net.activate(q)[0]).collect();
        let mut batch = BatchBuffer::new();
        // Twice through the same buffer, with a smaller batch of another network in between:
        // nothing leaks from one batch into the next.
        net.activate_batch(queries.iter(), &mut batch);
        prop_assert_eq!(bits(net.batch_output(&batch, 0)), bits(&single));
        let other = random_cppn(seed ^ 1, steps + 3, mixed);
        let mut other = FeedForwardNetwork::compile(&other, 4, 1, mode).unwrap();
        other.activate_batch(queries[..3].iter(), &mut batch);
        prop_assert_eq!(batch.len(), 3);
        let expected: Vec<f64> = queries[..3].iter().map(|q| other.activate(q)[0]).collect();
        prop_assert_eq!(bits(other.batch_output(&batch, 0)), bits(&expected));
        net.activate_batch(queries.iter(), &mut batch);
        prop_assert_eq!(bits(net.batch_output(&batch, 0)), bits(&single));
    }

    #[test]
    fn controller_lattice_matches_cell_queries(seed in any::<u64>(), steps in 0usize..25) {
        let genome = random_cppn(seed, steps, false);
        let lattice = lattice();
        for network in [NetworkKind::FeedForward, NetworkKind::PaperFeedForward] {
            let settings = ControllerSettings { network, ..ControllerSettings::paper() };
            let mut c = NeatController::compile(&genome, &settings).unwrap();
            let cells: Vec<f64> = lattice.inputs().map(|i| c.query(i)).collect();
            prop_assert_eq!(bits(&c.phase_offsets(&lattice)), bits(&cells));
        }
    }
}

#[test]
fn an_empty_batch_gives_no_outputs() {
    let genome = random_cppn(3, 5, false);
    let mut net = FeedForwardNetwork::compile(&genome, 4, 1, FeedForwardMode::Correct).unwrap();
    let mut batch = BatchBuffer::new();
    net.activate_batch(std::iter::empty::<[f64; 4]>(), &mut batch);
    assert!(batch.is_empty());
    assert!(net.batch_output(&batch, 0).is_empty());
}
