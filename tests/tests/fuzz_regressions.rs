//! The fuzz targets' properties in the ordinary test suite (stable toolchain, no cargo-fuzz):
//!
//! * every committed corpus entry (each entry of `fuzz/corpus/<target>_seed_corpus.zip`, the
//!   packed corpora) and every input that once crashed a target (`fuzz/regressions/<target>/`,
//!   files named after what they found) is replayed through the
//!   target's check ([`checks`], and for the structure-aware targets [`hostile`]: the same files
//!   the fuzz targets call);
//! * what the project's own writers produce — the seeds the corpora started from — passes every
//!   check. With `BHA_FUZZ_SEEDS=DIR` the seeds are also written to `DIR/<target>/`, which is
//!   how the corpora were started (docs/guide/development.md, "Fuzzing").

#[path = "../../fuzz/src/checks.rs"]
mod checks;
#[path = "../../fuzz/src/hostile.rs"]
mod hostile;

use std::path::{Path, PathBuf};

use bha_eval::{ControllerSpec, EvalContext, MorphologyContext, TaskGenome};
use bha_lab::run::checkpoint::{sha256_hex, Checkpoint, CHECKPOINT_FORMAT};
use bha_lab::run::config::{MorphologyRef, RunConfig, RunSection, CONFIG_FORMAT};
use bha_lab::run::designer::{AlgorithmKind, Budget, Designer, DesignerPreset};
use bha_lab::run::session::morphology_sha256;
use bha_proto::convert as wire;
use bha_proto::v1 as pb;
use bha_sim::formats::{offsets, vxa};
use bha_sim::{Profile, SimSettings};
use prost::Message;

/// A fuzz target's check of one input.
type Check = fn(&[u8]);

/// Each target that takes the raw input, and its check.
const TARGETS: [(&str, Check); 10] = [
    ("paper_json", checks::paper_json),
    ("vxa", checks::vxa),
    ("offsets", checks::offsets),
    ("neat_ini", checks::neat_ini),
    ("neat_toml", checks::neat_toml),
    ("experiment_spec", checks::experiment_spec),
    ("resume", checks::resume),
    ("wire_results", checks::wire_results),
    ("wire_tasks", checks::wire_tasks),
    ("wire_context", checks::wire_context),
];

/// The structure-aware targets (their input is the fuzzer's bytes, from which `arbitrary` builds
/// a message, so the project's writers make no seeds for them).
const STRUCTURED: [(&str, Check); 2] = [
    ("wire_results_structured", hostile::wire_results_structured),
    ("wire_genome_structured", hostile::wire_genome_structured),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz")
}

/// The files of `dir/<target>/`, sorted (none if the directory does not exist).
fn inputs(dir: &Path, target: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir.join(target)) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Replays every input of every target that `inputs(target)` gives; returns how many, per
/// target.
fn replay(inputs: impl Fn(&str) -> Vec<(String, Vec<u8>)>) -> Vec<(&'static str, usize)> {
    let mut counts = Vec::new();
    for (target, check) in TARGETS.into_iter().chain(STRUCTURED) {
        let mut replayed = 0;
        for (name, data) in inputs(target) {
            let outcome = std::panic::catch_unwind(|| check(&data));
            assert!(
                outcome.is_ok(),
                "{target}: {name} fails its check (see the panic above)"
            );
            replayed += 1;
        }
        counts.push((target, replayed));
    }
    counts
}

#[test]
fn every_committed_input_passes_its_check() {
    let corpus = replay(|t| bha_tests::seed_corpus::inputs(&fuzz_dir().join("corpus"), t));
    let regressions = replay(|t| {
        inputs(&fuzz_dir().join("regressions"), t)
            .into_iter()
            .map(|f| (f.display().to_string(), std::fs::read(&f).unwrap()))
            .collect()
    });
    let total = |c: &[(&str, usize)]| c.iter().map(|(_, n)| n).sum::<usize>();
    eprintln!(
        "replayed {} corpus inputs and {} regression inputs",
        total(&corpus),
        total(&regressions)
    );
    for (target, n) in &corpus {
        assert!(
            *n > 0,
            "{target}: no corpus inputs (fuzz/corpus/{target}{})",
            bha_tests::seed_corpus::SUFFIX
        );
    }
    assert!(total(&regressions) > 0, "no inputs under fuzz/regressions/");
}

/// The three files of a fresh run's directory (one designer of `kind`, the built-in bender),
/// separated by NUL bytes: the input of the `resume` target. `reached_threshold` sets the
/// checkpoint's flag of that name.
fn run_dir_input(kind: AlgorithmKind, reached_threshold: bool) -> Vec<u8> {
    let bender = bha_sim::builtin::builtin("bender").unwrap();
    let mut preset = DesignerPreset::paper(kind);
    preset.set_population(4);
    let designer = preset
        .plan(&Budget {
            generations: 2,
            simulation: &SimSettings::paper(),
            morphologies: std::slice::from_ref(&bender),
        })
        .unwrap();
    let config = RunConfig {
        run: RunSection {
            format: CONFIG_FORMAT,
            bha_version: "0.1.0".into(),
            algorithm: kind,
            seed: 3,
            generations: 2,
            population: 4,
            profile: Profile::Paper,
            extended_from: Vec::new(),
        },
        morphologies: vec![MorphologyRef {
            spec: "builtin:bender".into(),
            name: bender.name.clone(),
            sha256: morphology_sha256(&bender).unwrap(),
        }],
        simulation: SimSettings::paper(),
        designer: designer.clone(),
        provenance: None,
    };
    let config_text = config.to_toml().unwrap();
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT,
        config_sha256: sha256_hex(config_text.as_bytes()),
        generations_done: 0,
        history: vec![],
        best_generation: None,
        evaluations: 0,
        failed: 0,
        seconds: 0.0,
        reached_threshold,
        designer: Designer::new(&designer, 3).unwrap(),
    };
    let mut input = config_text.into_bytes();
    input.push(0);
    input.extend(serde_json::to_vec(&checkpoint).unwrap());
    input.push(0);
    input.extend(serde_json::to_vec(&vec![bender]).unwrap());
    input
}

/// A checkpoint that claims the fitness threshold was met before any generation was done made
/// `--resume` subtract 1 from 0 generations (a panic in a debug build, a wrapped count in a
/// release one); it is now refused as corrupt, naming the file.
#[test]
fn resume_refuses_a_threshold_checkpoint_with_no_generation_done() {
    let input = run_dir_input(AlgorithmKind::Ga, true);
    checks::resume(&input);
    let dir = tempfile::tempdir().unwrap();
    let mut parts = input.split(|&b| b == 0);
    for name in ["config.toml", "checkpoint.json", "morphologies.json"] {
        std::fs::write(dir.path().join(name), parts.next().unwrap()).unwrap();
    }
    let run_dir = bha_lab::run::dir::RunDir::open(dir.path()).unwrap();
    let err = bha_lab::run::session::Session::open(run_dir, &Default::default())
        .err()
        .expect("the corrupt checkpoint is refused")
        .to_string();
    assert!(
        err.contains("checkpoint.json") && err.contains("after 0 completed generations"),
        "{err}"
    );
    // The same run without the flag opens.
    let input = run_dir_input(AlgorithmKind::Ga, false);
    checks::resume(&input);
}

/// The seeds of every target: inputs made by the project's own writers.
fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let mut seeds: Vec<(&'static str, Vec<u8>)> = Vec::new();
    let bender = bha_sim::builtin::builtin("bender").unwrap();
    let cells = bender.cell_count();
    let ramp: Vec<f64> = (0..cells).map(|i| i as f64 / cells as f64 - 0.5).collect();

    // Morphologies: the committed designs (paper JSON) and .vxa exports.
    let designs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/morphologies");
    for file in ["bha_4.json", "bha_9.json"] {
        seeds.push(("paper_json", std::fs::read(designs.join(file)).unwrap()));
    }
    for phases in [None, Some(ramp.as_slice())] {
        let text = vxa::export_vxa(&bender, phases, &vxa::VxaSettings::paper()).unwrap();
        seeds.push(("vxa", text.into_bytes()));
    }

    // Phase offsets on a 3 × 2 × 2 lattice (the first two bytes choose it), plain and JSON.
    let dims = [3, 2, 2];
    let values: Vec<f64> = (0..12).map(|i| f64::from(i) * 0.1 - 0.3).collect();
    for text in [
        offsets::write_offsets(&values, dims),
        serde_json::to_string(&values).unwrap(),
    ] {
        let mut input = vec![0x12, 0x01];
        input.extend(text.into_bytes());
        seeds.push(("offsets", input));
    }

    // NEAT configs in both forms.
    for config in [
        bha_evo::NeatConfig::paper(),
        bha_evo::NeatConfig::xor_standard(),
    ] {
        seeds.push(("neat_ini", config.to_neat_python_ini().into_bytes()));
        seeds.push(("neat_toml", config.to_toml().into_bytes()));
    }

    // An experiment spec naming the files the check provides.
    seeds.push((
        "experiment_spec",
        b"name = \"fuzz\"\nalgorithms = [\"ga\", \"neat\"]\ntrials = 2\ngenerations = 3\n\
          population = 4\nprofile = \"paper\"\nbase_seed = 0\nrobustness = [\"builtin:bender\", \
          \"m.vxa\"]\n\n[settings.neat]\nneat_config = \"n.ini\"\n\n[[scenarios]]\nname = \
          \"one\"\nmorphologies = [\"m.json\"]\n"
            .to_vec(),
    ));

    // The run directory of a fresh run, per designer.
    for kind in [
        AlgorithmKind::Ga,
        AlgorithmKind::Neat,
        AlgorithmKind::HyperNeat,
    ] {
        seeds.push(("resume", run_dir_input(kind, false)));
    }

    // The wire: what a worker sends, what a server sends.
    let neat = {
        let mut s = DesignerPreset::paper(AlgorithmKind::Neat);
        s.set_population(2);
        let bender = bha_sim::builtin::builtin("bender").unwrap();
        let s = s
            .plan(&Budget {
                generations: 1,
                simulation: &SimSettings::paper(),
                morphologies: std::slice::from_ref(&bender),
            })
            .unwrap();
        Designer::new(&s, 1).unwrap().genomes()
    };
    let ga = TaskGenome::Ga(ramp.clone());
    let probe_outcome = bha_eval::evaluate(&EvalContext::Probe, &ga);
    let morph_outcome = bha_eval::TaskOutcome {
        evaluation: bha_evo::Evaluation::Fitness(0.25),
        morphologies: vec![bha_eval::MorphologyOutcome {
            tip_dz_voxels: 0.25,
            diverged: false,
            steps: 10,
            nan_outputs: 0,
        }],
        timings: bha_eval::Timings::default(),
    };
    for message in [
        pb::WorkerMessage {
            kind: Some(pb::worker_message::Kind::Hello(pb::Hello {
                protocol: pb::PROTOCOL,
                worker_name: "w".into(),
                capacity: 2,
                engine_version: bha_sim::ENGINE_VERSION,
                build: String::new(),
            })),
        },
        pb::WorkerMessage {
            kind: Some(pb::worker_message::Kind::Results(pb::ResultBatch {
                results: vec![
                    wire::outcome_to_wire(1, &probe_outcome),
                    wire::outcome_to_wire(2, &morph_outcome),
                    wire::outcome_to_wire(3, &bha_eval::TaskOutcome::failed("diverged")),
                ],
            })),
        },
    ] {
        seeds.push(("wire_results", message.encode_to_vec()));
    }
    let tasks: Vec<pb::Task> = neat
        .iter()
        .chain([&ga])
        .enumerate()
        .map(|(i, g)| pb::Task {
            task_id: i as u64,
            context_id: "0".repeat(64),
            genome: Some(wire::genome_to_wire(g)),
            lease_deadline_unix_ms: 1,
            attempt: 1,
        })
        .collect();
    seeds.push((
        "wire_tasks",
        pb::ServerMessage {
            kind: Some(pb::server_message::Kind::Tasks(pb::TaskBatch { tasks })),
        }
        .encode_to_vec(),
    ));
    let contexts = [
        (
            EvalContext::simulation(
                vec![bender.clone()],
                SimSettings::paper(),
                ControllerSpec::Ga,
            ),
            ga.clone(),
        ),
        (
            EvalContext::simulation(
                vec![bender.clone()],
                SimSettings::physical(),
                ControllerSpec::Neat(bha_evo::ControllerSettings::paper()),
            ),
            neat[0].clone(),
        ),
        (
            EvalContext::Morphology(Box::new(MorphologyContext {
                settings: SimSettings::paper(),
                phase: 0.25,
            })),
            TaskGenome::Morphology(Box::new(bender.clone())),
        ),
        (EvalContext::TimedProbe { wait_us: 5 }, ga),
    ];
    for (context, genome) in contexts {
        let body = wire::context_to_wire(&context).encode_to_vec();
        let mut input = (body.len() as u32).to_le_bytes().to_vec();
        input.extend(body);
        input.extend(wire::genome_to_wire(&genome).encode_to_vec());
        seeds.push(("wire_context", input));
    }
    seeds
}

#[test]
fn what_the_writers_produce_passes_every_check() {
    let seeds = seeds();
    let out = std::env::var_os("BHA_FUZZ_SEEDS").map(PathBuf::from);
    for (target, check) in TARGETS {
        let mine: Vec<&Vec<u8>> = seeds
            .iter()
            .filter(|(t, _)| *t == target)
            .map(|(_, d)| d)
            .collect();
        assert!(!mine.is_empty(), "no seed for {target}");
        for (i, data) in mine.into_iter().enumerate() {
            check(data);
            if let Some(dir) = &out {
                let dir = dir.join(target);
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join(format!("seed-{i}")), data).unwrap();
            }
        }
    }
}

#[test]
fn errors_that_name_nothing_are_caught() {
    // The property every rejected input is held to, on both sides of the line.
    assert!(checks::locates(
        "config [NEAT] pop_size: must be at least 2"
    ));
    assert!(checks::locates(
        "value 3 (line 1, column 5): \"x\" is not a number"
    ));
    assert!(checks::locates("genome.hyperneat.cppn: no CPPN genome set"));
    assert!(checks::locates("genome.ga.offsets[3]: not finite"));
    assert!(!checks::locates("something went wrong"));
    assert!(!checks::locates("fitness 0.5: too low"));
    assert!(!checks::locates("   "));
}
