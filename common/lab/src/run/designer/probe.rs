//! A test-only sixth designer, to show that a designer is one module and one line of the
//! table: it tries uniform phase fields (every cell the same offset), `population` of them per
//! generation, evenly spread over a period and shifted a little each generation.

use bha_eval::{ControllerSpec, TaskGenome};
use bha_evo::{fitness_rank, Evaluation, GenerationReport};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::{
    shared_lattice, AlgorithmKind, Budget, Design, DesignerError, Preset, StateView, Told,
};

/// The probe's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Uniform fields per generation.
    pub population: usize,
    /// Cells of the lattice (derived from the morphologies when planned).
    pub cells: usize,
}

/// The probe's state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    /// The generation to evaluate next.
    pub generation: u32,
    /// The fields' offsets of that generation.
    pub offsets: Vec<f64>,
    /// Cells of the lattice.
    pub cells: usize,
    /// The best offset so far and its fitness.
    pub best: Option<(f64, f64)>,
}

impl Settings {
    fn offsets(&self, generation: u32) -> Vec<f64> {
        let n = self.population as f64;
        (0..self.population)
            .map(|k| (k as f64 + 1.0 / f64::from(generation + 2)) / n)
            .collect()
    }
}

impl Preset for Settings {
    type Plan = Self;
    fn paper() -> Self {
        Settings {
            population: 4,
            cells: 0,
        }
    }
    fn plan(mut self, budget: &Budget<'_>) -> Result<Self, DesignerError> {
        self.cells = shared_lattice(AlgorithmKind::Probe, budget.morphologies)?;
        Ok(self)
    }
    fn population_mut(&mut self) -> &mut usize {
        &mut self.population
    }
}

impl Design for Settings {
    type Preset = Self;
    type State = State;
    fn population(&self) -> usize {
        self.population
    }
    fn start(&self, _seed: u64) -> Result<State, DesignerError> {
        Ok(State {
            generation: 0,
            offsets: self.offsets(0),
            cells: self.cells,
            best: None,
        })
    }
    fn tell(
        &self,
        state: &mut State,
        evaluations: &[Evaluation],
        _morphologies: &[Morphology],
        _seed: u64,
    ) -> Result<Told, DesignerError> {
        let ranks: Vec<Option<f64>> = evaluations.iter().map(fitness_rank).collect();
        for (&offset, rank) in state.offsets.iter().zip(&ranks) {
            if let Some(f) = *rank {
                if state.best.is_none_or(|(_, b)| f > b) {
                    state.best = Some((offset, f));
                }
            }
        }
        let report = GenerationReport::from_ranks(state.generation, &ranks, 1);
        state.generation += 1;
        state.offsets = self.offsets(state.generation);
        Ok(Told::bred(report))
    }
    fn controller_spec(&self, _state: &State) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn final_controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Ga
    }
    fn controller_spec_for(&self, _genome: &TaskGenome) -> ControllerSpec {
        ControllerSpec::Ga
    }
}

impl StateView for State {
    fn generation(&self) -> u32 {
        self.generation
    }
    fn genomes(&self) -> Vec<TaskGenome> {
        let field = |x: f64| TaskGenome::Ga(vec![x; self.cells]);
        self.offsets.iter().map(|&x| field(x)).collect()
    }
    fn best(&self) -> Option<(TaskGenome, f64)> {
        self.best
            .map(|(x, f)| (TaskGenome::Ga(vec![x; self.cells]), f))
    }
}

#[cfg(test)]
mod tests {
    use crate::evaluator::InlineEvaluator;
    use crate::input::load_morphology;
    use crate::run::designer::{AlgorithmKind, StateView};
    use crate::run::dir::RunDir;
    use crate::run::plan::{plan_run, RunParams};
    use crate::run::progress::Progress;
    use crate::run::session::{Ending, Session};
    use bha_eval::TaskGenome;
    use bha_sim::Profile;

    #[test]
    fn the_sixth_designer_runs_through_a_session_and_resumes() {
        let spec = "builtin:bender";
        let morphology = load_morphology(spec).unwrap().morphology;
        let params = RunParams {
            algorithm: AlgorithmKind::Probe,
            seed: 3,
            generations: 3,
            population: Some(4),
            profile: Profile::Paper,
            environment: bha_sim::Environment::none(),
            options: Default::default(),
        };
        let config = plan_run(&params, &[spec.into()], std::slice::from_ref(&morphology)).unwrap();
        assert!(config.to_toml().unwrap().contains("algorithm = \"probe\""));
        let tmp = tempfile::tempdir().unwrap();
        let designer = config.designer.start(config.run.seed).unwrap();
        let mut session = Session::create(
            RunDir::create(tmp.path()).unwrap(),
            config,
            vec![morphology.clone()],
            designer,
        )
        .unwrap();
        let Ending::Complete(summary) = session
            .run(&InlineEvaluator::default(), &Progress::new(3, 0))
            .unwrap()
        else {
            panic!("the run completes");
        };
        assert_eq!(
            (summary.algorithm.as_str(), summary.generations),
            ("probe", 3)
        );
        // The best is a uniform field, and the fittest of the twelve evaluated.
        let fittest = session
            .checkpoint
            .history
            .iter()
            .filter_map(|row| row.best)
            .fold(f64::NEG_INFINITY, f64::max);
        let (genome, fitness) = session.checkpoint.designer.best().unwrap();
        assert_eq!(fitness.to_bits(), fittest.to_bits());
        let TaskGenome::Ga(field) = genome else {
            panic!("a phase field");
        };
        assert_eq!(field.len(), morphology.cell_count());
        assert!(field.iter().all(|&x| x == field[0]));
        // The checkpoint reads back into the same designer.
        let reopened =
            Session::open(RunDir::open(tmp.path()).unwrap(), &Default::default()).unwrap();
        assert!(reopened.is_complete());
        assert_eq!(reopened.checkpoint.designer.generation(), 3);
        let crate::run::designer::Designer::Probe(running) = &reopened.checkpoint.designer else {
            panic!("a probe designer");
        };
        assert_eq!(running.state().generation(), 3);
    }
}
