//! Why an evaluation could not produce a fitness. Every failure of a task is one of these; its
//! message is what the run reports (`Evaluation::Failed { reason }`).

/// A failed evaluation, or a genome that cannot be decoded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The genome kind does not match the context's controller.
    #[error("a {genome} genome cannot be decoded by a {controller} controller")]
    KindMismatch {
        /// The genome's kind.
        genome: &'static str,
        /// The controller's kind.
        controller: &'static str,
    },
    /// A HyperNEAT genome names another substrate than the context's.
    #[error(
        "HyperNEAT genome {key} was evolved for substrate {genome}, the context's substrate is \
         {context}"
    )]
    SubstrateMismatch {
        /// The genome key.
        key: u64,
        /// The substrate id the genome names.
        genome: String,
        /// The context's substrate id.
        context: String,
    },
    /// A CPPN genome could not be compiled (malformed, or a cycle in a feed-forward CPPN).
    #[error("{kind} genome {key}: {problem}")]
    Genome {
        /// `NEAT` or `HyperNEAT`.
        kind: &'static str,
        /// The genome key.
        key: u64,
        /// What the compiler said.
        problem: String,
    },
    /// A GA genome holds a non-finite offset.
    #[error("GA genome offset {index} is not finite")]
    NonFiniteOffset {
        /// The offset's index.
        index: usize,
    },
    /// A GA genome's length differs from the lattice's cell count.
    #[error("GA genome has {offsets} offsets, the lattice {dims:?} has {cells} cells")]
    Length {
        /// Offsets in the genome.
        offsets: usize,
        /// The lattice size.
        dims: [usize; 3],
        /// Cells of the lattice.
        cells: usize,
    },
    /// The context holds no morphology.
    #[error("the evaluation context has no morphology")]
    NoMorphology,
    /// The morphology cannot be simulated under the context's settings.
    #[error("{morphology}: {problem}")]
    Simulation {
        /// The morphology's name.
        morphology: String,
        /// What the simulator said.
        problem: String,
    },
    /// The simulation diverged.
    #[error("{morphology}: the simulation diverged after {steps} steps")]
    Diverged {
        /// The morphology's name.
        morphology: String,
        /// Steps taken before it diverged.
        steps: u64,
    },
    /// The tip displacement is not a finite number.
    #[error("{morphology}: the tip displacement is not finite")]
    NonFiniteTip {
        /// The morphology's name.
        morphology: String,
    },
    /// Serialising a value for its content hash failed.
    #[error("cannot serialise {what} for its content hash: {problem}")]
    Serialise {
        /// What was serialised.
        what: &'static str,
        /// The serialiser's message.
        problem: String,
    },
    /// The evaluation panicked (a defect; the message is the panic's).
    #[error("the evaluation panicked: {0}")]
    Panicked(String),
}

impl EvalError {
    /// The error prefixed with the morphology it happened on, for a decoding error on one of
    /// several morphologies.
    pub fn on(self, morphology: &str) -> EvalError {
        match self {
            e @ (EvalError::Simulation { .. }
            | EvalError::Diverged { .. }
            | EvalError::NonFiniteTip { .. }) => e,
            other => EvalError::Simulation {
                morphology: morphology.to_string(),
                problem: other.to_string(),
            },
        }
    }
}
