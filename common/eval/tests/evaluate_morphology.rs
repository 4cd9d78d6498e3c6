//! Morphology tasks: a `TaskGenome::Morphology` under an `EvalContext::Morphology` scores the
//! morphology's tip displacement with every voxel at the context's phase — the same number the
//! simulator gives for that uniform field directly — and mismatches or bad input are failed
//! evaluations with their reason.

use bha_eval::{evaluate, EvalContext, MorphologyContext, TaskGenome};
use bha_evo::Evaluation;
use bha_sim::builtin::builtin;
use bha_sim::{simulate, SimSettings};

fn context(phase: f64) -> EvalContext {
    EvalContext::Morphology(Box::new(MorphologyContext {
        settings: SimSettings::paper(),
        phase,
    }))
}

#[test]
fn a_morphology_task_scores_its_uniform_phase_tip_displacement() {
    let m = builtin("bender").unwrap();
    let outcome = evaluate(&context(0.25), &TaskGenome::Morphology(Box::new(m.clone())));
    let direct = simulate(&m, &vec![0.25; m.cell_count()], &SimSettings::paper()).unwrap();
    let expected = direct.tip_dz_m / m.voxel_size_m;
    assert_eq!(outcome.evaluation, Evaluation::Fitness(expected));
    assert_eq!(outcome.morphologies.len(), 1);
    assert_eq!(outcome.morphologies[0].steps, direct.steps);
    assert_eq!(context(0.25).morphologies_per_task(), 1);
}

#[test]
fn mismatched_kinds_and_bad_input_fail_with_a_reason() {
    let reason = |e: Evaluation| match e {
        Evaluation::Failed { reason } => reason,
        other => panic!("expected a failure, got {other:?}"),
    };
    let ga = evaluate(&context(0.0), &TaskGenome::Ga(vec![0.0; 1280]));
    assert!(reason(ga.evaluation).contains("a ga genome cannot be decoded"));

    let mut broken = builtin("bender").unwrap();
    broken.cells.pop();
    let bad = evaluate(&context(0.0), &TaskGenome::Morphology(Box::new(broken)));
    assert!(reason(bad.evaluation).contains("builtin:bender"));

    let m = Box::new(builtin("bender").unwrap());
    let nan = evaluate(&context(f64::NAN), &TaskGenome::Morphology(m.clone()));
    assert!(reason(nan.evaluation).contains("not finite"));

    let sim = EvalContext::simulation(
        vec![*m.clone()],
        SimSettings::paper(),
        bha_eval::ControllerSpec::Ga,
    );
    let wrong = evaluate(&sim, &TaskGenome::Morphology(m));
    assert!(reason(wrong.evaluation).contains("morphology genome"));
}
