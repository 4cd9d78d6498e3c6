//! The properties every fuzz target checks, one function per target taking the raw input.
//!
//! This file is compiled twice: by the fuzz crate (`fuzz/`, its targets call these functions)
//! and by the ordinary test suite (`tests/tests/fuzz_regressions.rs` includes it with `#[path]`
//! and replays every committed corpus entry and crashing input through it). It depends only on
//! the workspace's crates, `prost`, `serde_json` and `tempfile`.
//!
//! Beyond "no panic", each check asserts:
//! * an accepted morphology simulates without a panic (a horizon of a step or two, so an
//!   execution stays fast);
//! * an accepted config round-trips through its writer to an equal value;
//! * an accepted wire message converts back to the same meaning (domain → wire → domain gives
//!   an equal value, and a context keeps its content hash);
//! * a rejected input's error names a field or a position ([`locates`]).

#![allow(dead_code)]

use std::path::Path;

use bha_eval::{EvalContext, TaskGenome};
use bha_lab::experiment::spec::Spec;
use bha_lab::run::checkpoint::Checkpoint;
use bha_lab::run::config::{RunConfig, RunFlags};
use bha_lab::run::designer::DesignerState;
use bha_lab::run::dir::RunDir;
use bha_lab::run::session::Session;
use bha_proto::convert as wire;
use bha_proto::v1 as pb;
use bha_proto::WireLimits;
use bha_sim::formats::{offsets, paper_json, vxa};
use bha_sim::{Horizon, Morphology, SimSettings};
use prost::Message;

/// Whether an error message points at where the input is wrong: it names a field, key,
/// section, element, line/column or value position, or — for a file that contradicts another —
/// the file. Every parser's errors must do so.
pub fn locates(message: &str) -> bool {
    const MARKERS: [&str; 23] = [
        "line",
        "element",
        "column",
        "layer",
        "morpholog",
        "cell",
        "material",
        "voxel",
        "value",
        "boundary",
        "palette",
        "lattice",
        "key",
        "section",
        "field",
        "[",
        "VXA",
        "format",
        "missing",
        "expected",
        "setting",
        ".json",
        ".toml",
    ];
    !message.trim().is_empty()
        && (MARKERS.iter().any(|m| message.contains(m)) || names_a_field_path(message))
}

/// Whether `message` names a field by its dotted path, as the wire's errors do
/// (`genome.hyperneat.cppn: …`, `result.evaluated: …`): a word of identifier parts joined by
/// dots (an index such as `offsets[3]` allowed), followed by a colon.
fn names_a_field_path(message: &str) -> bool {
    message.split_whitespace().any(|word| {
        let Some(path) = word.strip_suffix(':') else {
            return false;
        };
        let parts: Vec<&str> = path.split('.').collect();
        parts.len() >= 2
            && parts.iter().all(|p| {
                p.chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                    && p.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_[]".contains(c))
            })
    })
}

fn assert_locates(target: &str, message: &str) {
    assert!(
        locates(message),
        "{target}: the error does not say where the input is wrong: {message:?}"
    );
}

/// Largest lattice an accepted morphology is simulated on in a check (cells); larger ones are
/// only parsed, to keep an execution in the millisecond range.
const SIMULATED_CELLS: usize = 4096;

/// `settings` with a horizon of one step (stop time 0), so a check simulates in microseconds.
fn one_step(settings: &SimSettings) -> SimSettings {
    SimSettings {
        horizon: Horizon::StopTime { seconds: 0.0 },
        ..settings.clone()
    }
}

/// Simulates an accepted morphology briefly: it must not panic. A diverged or refused run is
/// fine (its settings may be hostile); a refusal must name the field.
fn simulates(
    target: &str,
    morphology: &Morphology,
    offsets: Option<&[f64]>,
    settings: &SimSettings,
) {
    if morphology.cell_count() > SIMULATED_CELLS {
        return;
    }
    let zeros = vec![0.0; morphology.cell_count()];
    let offsets = offsets.unwrap_or(&zeros);
    match bha_sim::simulate(morphology, offsets, &one_step(settings)) {
        Ok(outcome) => assert!(
            outcome.diverged || outcome.tip_dz_voxels.is_finite() || outcome.tip_dz_voxels.is_nan(),
            "{target}: a simulation returned an infinite tip displacement without diverging"
        ),
        Err(e) => assert_locates(target, &e.to_string()),
    }
}

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// The paper's JSON morphology reader.
pub fn paper_json(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match paper_json::parse(text) {
        Ok(m) => {
            let back = paper_json::parse(&paper_json::write(&m)).expect("written JSON reads back");
            assert_eq!(back, m, "paper JSON does not round-trip");
            simulates("paper_json", &m, None, &SimSettings::paper());
        }
        Err(e) => assert_locates("paper_json", &e.to_string()),
    }
}

/// The `.vxa` importer (a world, and a settings template).
pub fn vxa(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match vxa::import_vxa(text, "fuzz") {
        Ok(world) => {
            let exported = vxa::export_vxa(
                &world.morphology,
                world.phase_offsets.as_deref(),
                &world.settings,
            );
            match exported {
                Ok(out) => {
                    let back = vxa::import_vxa(&out, "fuzz").expect("exported .vxa imports");
                    assert_eq!(back, world, ".vxa does not round-trip");
                }
                Err(e) => assert_locates("vxa export", &e.to_string()),
            }
            let settings = world.settings.apply_to(&SimSettings::paper());
            simulates(
                "vxa",
                &world.morphology,
                world.phase_offsets.as_deref(),
                &settings,
            );
        }
        Err(e) => assert_locates("vxa", &e.to_string()),
    }
    match vxa::import_template(text) {
        Ok(template) => {
            let _ = template.settings.apply_to(&SimSettings::paper()).validate();
        }
        Err(e) => assert_locates("vxa template", &e.to_string()),
    }
}

/// The phase-offset reader. The first two bytes choose the lattice (1-16 × 1-16 × 1-8 cells).
pub fn offsets(data: &[u8]) {
    let [a, b, rest @ ..] = data else { return };
    let dims = [
        usize::from(a & 15) + 1,
        usize::from(a >> 4) + 1,
        usize::from(b & 7) + 1,
    ];
    let Some(text) = text(rest) else { return };
    match offsets::parse_offsets(text, dims) {
        Ok(values) => {
            assert!(
                values.iter().all(|v| v.is_finite()),
                "a non-finite offset accepted"
            );
            let back = offsets::parse_offsets(&offsets::write_offsets(&values, dims), dims)
                .expect("written offsets read back");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&back), bits(&values), "offsets do not round-trip");
        }
        Err(e) => assert_locates("offsets", &e.to_string()),
    }
}

/// Both writers of an accepted NEAT config read back to the same config.
fn neat_round_trips(config: &bha_evo::NeatConfig) {
    let ini = config.to_neat_python_ini();
    let from_ini = bha_evo::NeatConfig::from_neat_python_ini(&ini)
        .unwrap_or_else(|e| panic!("written INI does not read back: {e}\n{ini}"));
    assert_eq!(
        &from_ini, config,
        "NEAT config does not round-trip through INI:\n{ini}"
    );
    let toml = config.to_toml();
    let from_toml = bha_evo::NeatConfig::from_toml(&toml)
        .unwrap_or_else(|e| panic!("written TOML does not read back: {e}\n{toml}"));
    assert_eq!(
        &from_toml, config,
        "NEAT config does not round-trip through TOML:\n{toml}"
    );
}

/// The neat-python INI config reader.
pub fn neat_ini(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match bha_evo::NeatConfig::from_neat_python_ini(text) {
        Ok(config) => neat_round_trips(&config),
        Err(e) => assert_locates("neat_ini", &e.to_string()),
    }
}

/// The TOML form of the NEAT config.
pub fn neat_toml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match bha_evo::NeatConfig::from_toml(text) {
        Ok(config) => neat_round_trips(&config),
        Err(e) => assert_locates("neat_toml", &e.to_string()),
    }
}

/// A directory with the files a fuzzed spec may name: `m.json` (a paper morphology), `m.vxa`,
/// `n.ini` and `n.toml` (NEAT configs). Made once per process.
fn spec_dir() -> &'static Path {
    use std::sync::OnceLock;
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let bender = bha_sim::builtin::builtin("bender").expect("builtin bender");
        let write = |name: &str, text: &str| {
            std::fs::write(dir.path().join(name), text).expect("write a spec input");
        };
        let layer = format!("\"{}\"", "1".repeat(160));
        write(
            "m.json",
            &format!("{{\"m\": [{}]}}", vec![layer; 8].join(",")),
        );
        write(
            "m.vxa",
            &vxa::export_vxa(&bender, None, &vxa::VxaSettings::paper()).expect("export bender"),
        );
        write("n.ini", &bha_evo::NeatConfig::paper().to_neat_python_ini());
        write("n.toml", &bha_evo::NeatConfig::paper().to_toml());
        dir
    })
    .path()
}

/// Whether every path a spec text could name stays inside the spec's directory: no absolute
/// path, no `..`, no `~` (a fuzzed spec must not make the check read `/dev/zero`).
fn names_only_local_files(text: &str) -> bool {
    !text.contains("..") && !text.contains('/') && !text.contains('\\') && !text.contains('~')
}

/// The experiment spec (TOML), with its morphology and NEAT config files.
pub fn experiment_spec(data: &[u8]) {
    let Some(text) = text(data) else { return };
    if !names_only_local_files(text) {
        return;
    }
    let path = spec_dir().join("spec.toml");
    match Spec::parse(text, &path) {
        Ok(spec) => {
            assert!(!spec.algorithms.is_empty() && !spec.scenarios.is_empty());
            assert!(spec.population >= 2 && spec.trials >= 1 && spec.generations >= 1);
        }
        Err(e) => {
            let message = format!("{e:#}");
            assert!(
                message.contains("spec.toml"),
                "experiment spec: the error does not name the file: {message}"
            );
            assert_locates("experiment_spec", &message);
        }
    }
}

/// The three files of a run directory that `--resume` reads, split from one input at NUL bytes:
/// `config.toml`, `checkpoint.json`, `morphologies.json`.
pub fn resume(data: &[u8]) {
    let mut parts = data.splitn(3, |&b| b == 0);
    let (Some(config), Some(checkpoint), Some(morphologies)) =
        (parts.next(), parts.next(), parts.next())
    else {
        return;
    };
    let (Some(config_text), Some(checkpoint_text)) = (text(config), text(checkpoint)) else {
        return;
    };
    let config_path = Path::new("run/config.toml");
    match RunConfig::from_toml(config_text, config_path) {
        Ok(c) => {
            let written = c.to_toml().expect("an accepted config serialises");
            let back = RunConfig::from_toml(&written, config_path).unwrap_or_else(|e| {
                panic!("written config.toml does not read back: {e}\n{written}")
            });
            assert_eq!(back, c, "config.toml does not round-trip:\n{written}");
        }
        Err(e) => assert_locates("config.toml", &e.to_string()),
    }
    let checkpoint_path = Path::new("run/checkpoint.json");
    match Checkpoint::<DesignerState>::parse(checkpoint_text, checkpoint_path) {
        Ok(c) => {
            let _ = c.designer.genomes();
        }
        Err(e) => assert_locates("checkpoint.json", &e.to_string()),
    }
    // The whole of `--resume`: the three files together.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let root = dir.path();
    for (name, bytes) in [
        ("config.toml", config),
        ("checkpoint.json", checkpoint),
        ("morphologies.json", morphologies),
    ] {
        std::fs::write(root.join(name), bytes).expect("write a run file");
    }
    let Ok(run_dir) = RunDir::open(root) else {
        return;
    };
    match Session::open(run_dir, &RunFlags::default()) {
        Ok(session) => {
            let _ = session.is_complete();
            let _ = session.checkpoint.designer.genomes();
            let _ = session.summary();
        }
        Err(e) => assert_locates("resume", &format!("{e:#}")),
    }
}

/// The contexts a fuzzed result is checked against: a probe, and simulation contexts with one
/// and three morphologies (so the per-morphology count is exercised both ways).
fn result_contexts() -> &'static [(EvalContext, TaskGenome)] {
    use std::sync::OnceLock;
    static CONTEXTS: OnceLock<Vec<(EvalContext, TaskGenome)>> = OnceLock::new();
    CONTEXTS.get_or_init(|| {
        let bender = bha_sim::builtin::builtin("bender").expect("builtin bender");
        let cells = bender.cell_count();
        let sim = |n: usize| {
            EvalContext::simulation(
                vec![bender.clone(); n],
                SimSettings::paper(),
                bha_eval::ControllerSpec::Ga,
            )
        };
        let ga = TaskGenome::Ga((0..cells).map(|i| i as f64 / cells as f64).collect());
        vec![
            (EvalContext::Probe, ga.clone()),
            (sim(1), ga.clone()),
            (sim(3), ga),
        ]
    })
}

/// Checks one result as the server does, against each context; an accepted one must convert
/// back to the same outcome.
fn check_result_everywhere(result: &pb::TaskResult) {
    for (context, genome) in result_contexts() {
        let n = context.morphologies_per_task();
        match bha_server::coordinator::check_result(context, genome, n, result.clone()) {
            Ok(outcome) => {
                assert!(
                    outcome.morphologies.len() <= n,
                    "more per-morphology entries than the context has"
                );
                if let bha_evo::Evaluation::Fitness(f) = outcome.evaluation {
                    assert!(f.is_finite(), "a non-finite fitness accepted");
                }
                let again = wire::outcome_to_wire(result.task_id, &outcome);
                let back = bha_server::coordinator::check_result(context, genome, n, again.clone())
                    .expect("a re-encoded accepted result is accepted");
                // Compared as encoded bytes, which hold every float's bits: a failed outcome may
                // carry a NaN tip displacement, which `==` never finds equal to itself.
                assert_eq!(
                    wire::outcome_to_wire(result.task_id, &back).encode_to_vec(),
                    again.encode_to_vec(),
                    "a result does not round-trip: {outcome:?} came back as {back:?}"
                );
            }
            Err(e) => assert_locates("result", &e.to_string()),
        }
    }
}

/// Every message a worker sends the server, decoded and validated as the server does: a hello
/// (protocol and capacity), results (against their task's context), a release.
pub fn wire_results(data: &[u8]) {
    let Ok(message) = pb::WorkerMessage::decode(data) else {
        return;
    };
    match message.kind {
        Some(pb::worker_message::Kind::Results(batch)) => {
            for result in &batch.results {
                check_result_everywhere(result);
            }
        }
        Some(pb::worker_message::Kind::Hello(hello)) => {
            let _: String = hello.worker_name.chars().take(128).collect();
        }
        Some(pb::worker_message::Kind::Release(_) | pb::worker_message::Kind::Heartbeat(_))
        | None => {}
    }
}

/// Lattice cells of a context above which a check does not evaluate (only validates) it.
const EVALUATED_CELLS: usize = 4096;

/// Evaluates an accepted genome in an accepted context as a worker would (one simulation step),
/// and checks that the server accepts the honest worker's result.
fn evaluates(context: &EvalContext, genome: &TaskGenome) {
    let context = match context {
        EvalContext::Simulation(sim) => {
            if sim
                .morphologies
                .iter()
                .map(Morphology::cell_count)
                .sum::<usize>()
                > EVALUATED_CELLS
            {
                return;
            }
            EvalContext::simulation(
                sim.morphologies.clone(),
                one_step(&sim.settings),
                sim.controller.clone(),
            )
        }
        EvalContext::Morphology(m) => {
            if let TaskGenome::Morphology(g) = genome {
                if g.cell_count() > EVALUATED_CELLS {
                    return;
                }
            }
            EvalContext::Morphology(Box::new(bha_eval::MorphologyContext {
                settings: one_step(&m.settings),
                phase: m.phase,
            }))
        }
        // A timed probe sleeps: evaluate it as the probe it is.
        EvalContext::TimedProbe { .. } | EvalContext::Probe => EvalContext::Probe,
    };
    let outcome = bha_eval::evaluate(&context, genome);
    let n = context.morphologies_per_task();
    let result = wire::outcome_to_wire(1, &outcome);
    if let Err(e) = bha_server::coordinator::check_result(&context, genome, n, result) {
        panic!("the server refuses an honest worker's result ({outcome:?}): {e}");
    }
}

/// A genome that the worker accepted converts back to the same genome.
fn genome_round_trips(genome: &TaskGenome, limits: &WireLimits) {
    let back = wire::genome_from_wire(wire::genome_to_wire(genome), limits)
        .expect("a re-encoded accepted genome is accepted");
    assert_eq!(&back, genome, "a genome does not round-trip");
}

/// A context that the worker accepted converts back to the same context and content hash.
fn context_round_trips(context: &EvalContext, limits: &WireLimits) {
    let again = wire::context_to_wire(context);
    let back = wire::context_from_wire(again.clone(), limits)
        .expect("a re-encoded accepted context is accepted");
    assert_eq!(&back, context, "a context does not round-trip");
    assert_eq!(
        wire::context_id(&back),
        again.context_id,
        "the content hash moved"
    );
}

/// Every message the server sends a worker, decoded and validated as the worker does: task
/// batches (each genome), a welcome, a goodbye.
pub fn wire_tasks(data: &[u8]) {
    let Ok(message) = pb::ServerMessage::decode(data) else {
        return;
    };
    let limits = WireLimits::default();
    if let Some(pb::server_message::Kind::Tasks(batch)) = message.kind {
        for task in batch.tasks {
            let Some(genome) = task.genome else { continue };
            match wire::genome_from_wire(genome, &limits) {
                Ok(genome) => {
                    genome_round_trips(&genome, &limits);
                    evaluates(&EvalContext::Probe, &genome);
                }
                Err(e) => assert_locates("task genome", &e.to_string()),
            }
        }
    }
}

/// A context as a worker fetches it, then a genome evaluated in it. The input is a 4-byte
/// little-endian length, that many bytes of an encoded `EvalContext`, and an encoded `Genome`.
/// The context's id is recomputed from its body after checking that a wrong id is refused
/// (otherwise a fuzzer would never get past the hash).
pub fn wire_context(data: &[u8]) {
    let [a, b, c, d, rest @ ..] = data else {
        return;
    };
    let len = (u32::from_le_bytes([*a, *b, *c, *d]) as usize).min(rest.len());
    let (context_bytes, genome_bytes) = rest.split_at(len);
    let Ok(mut context) = pb::EvalContext::decode(context_bytes) else {
        return;
    };
    let limits = WireLimits::default();
    // A wrong id is refused, and says so.
    if let Some(body) = &context.body {
        let actual = bha_eval::sha256_hex(&body.encode_to_vec());
        if context.context_id != actual {
            let e = wire::context_from_wire(context.clone(), &limits)
                .expect_err("a context whose id is not its hash");
            assert_locates("context", &e.to_string());
            context.context_id = actual;
        }
    }
    let context = match wire::context_from_wire(context, &limits) {
        Ok(c) => c,
        Err(e) => {
            assert_locates("context", &e.to_string());
            return;
        }
    };
    context_round_trips(&context, &limits);
    let Ok(genome) = pb::Genome::decode(genome_bytes) else {
        return;
    };
    match wire::genome_from_wire(genome, &limits) {
        Ok(genome) => {
            genome_round_trips(&genome, &limits);
            evaluates(&context, &genome);
        }
        Err(e) => assert_locates("genome", &e.to_string()),
    }
}
