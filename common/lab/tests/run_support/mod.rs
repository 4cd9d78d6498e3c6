//! What the run tests share: a new session of a planned run on one morphology.

use std::path::Path;

use bha_lab::input::load_morphology;
use bha_lab::run::designer::Designer;
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, RunParams};
use bha_lab::run::session::Session;

/// A new session in `dir` of the run `params` plans on the morphology `spec`.
pub fn planned_session(dir: &Path, spec: &str, params: &RunParams) -> Session {
    let morphology = load_morphology(spec).unwrap().morphology;
    let config = plan_run(
        params,
        &[spec.to_string()],
        std::slice::from_ref(&morphology),
    )
    .unwrap();
    let designer = Designer::new(&config.designer, config.run.seed).unwrap();
    Session::create(
        RunDir::create(dir).unwrap(),
        config,
        vec![morphology],
        designer,
    )
    .unwrap()
}
