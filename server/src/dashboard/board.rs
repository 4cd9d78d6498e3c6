//! The dashboard's model of the run: what it is (algorithm, morphologies, profile, seed, sizes),
//! every trial with its curve and fittest controller, and the algorithm × scenario cells. The
//! runs tell it what happens ([`RunWatch`], on their own threads: it only records, under a short
//! lock); the web handlers read snapshots of it. It changes nothing in the run, and it grows only
//! with the run itself (one curve point per generation, one controller per trial).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use bha_eval::TaskGenome;
use bha_lab::experiment::CellId;
use bha_lab::figures::FitnessPoint;
use bha_lab::run::designer::AlgorithmKind;
use bha_lab::run::watch::GenerationProgress;
use bha_lab::run::watch::{BestController, RunWatch, TrialStart, TrialState};
use bha_lab::stats::describe;
use bha_sim::{Morphology, Profile};
use serde::Serialize;

use crate::coordinator::telemetry::unix_ms;

/// What the run is, as the page's header shows it.
#[derive(Clone, Debug, Serialize)]
pub struct RunInfo {
    /// `evolve` or `experiment`.
    pub command: String,
    /// The run directory's or the experiment's name.
    pub name: String,
    /// The algorithms (one for `evolve`).
    pub algorithms: Vec<AlgorithmKind>,
    /// The morphologies, by the names a user gave them (files or `builtin:` names).
    pub morphologies: Vec<String>,
    /// The simulation profile.
    pub profile: Profile,
    /// The seed (`evolve`) or the base seed of the trial seeds (`experiment`).
    pub seed: u64,
    /// Genomes per generation.
    pub population: usize,
}

/// One trial (the one run of `evolve`, or a trial of an experiment), before it runs.
#[derive(Clone, Debug)]
pub struct TrialPlan {
    /// `ALGORITHM/SCENARIO/trial-NN`, or the run's name.
    pub label: String,
    /// Its algorithm and scenario (the run's morphology names for `evolve`).
    pub cell: CellId,
    /// Its seed.
    pub seed: u64,
    /// Generations it will have.
    pub generations: u32,
    /// Simulations per genome (its morphologies): the weight of one of its generations in the
    /// estimate of the time left (a set-of-nine generation costs nine single-morphology ones).
    pub simulations_per_genome: u64,
    /// The morphology its controller is drawn on (its first).
    pub morphology: Arc<Morphology>,
}

/// A trial's fittest controller so far.
#[derive(Clone, Debug)]
pub struct Best {
    /// The controller.
    pub controller: BestController,
    /// Changes whenever the controller does (for caching its pictures).
    pub version: u64,
}

struct Trial {
    plan: TrialPlan,
    /// `None`: not started in this invocation.
    state: Option<TrialState>,
    curve: Vec<FitnessPoint>,
    best: Option<Best>,
}

/// A curve point of some trial, in the order they arrived (what the event stream sends on).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TrialPoint {
    /// Index of the trial in [`Snapshot::trials`].
    pub trial: usize,
    /// The point.
    #[serde(flatten)]
    pub point: FitnessPoint,
}

struct State {
    trials: Vec<Trial>,
    by_label: HashMap<String, usize>,
    /// Every curve point in arrival order (resumed history first).
    points: Vec<TrialPoint>,
    /// Generations and evaluations of this invocation, with when each generation ended (the
    /// last few, for the rate).
    recent: std::collections::VecDeque<(Instant, u64)>,
    evaluations: u64,
    /// Work of this invocation's generations: each weighs its trial's simulations per genome.
    session_work: u64,
    /// The trial whose fittest controller is the best of all.
    leader: Option<usize>,
    next_version: u64,
}

/// The model. See the module documentation.
pub struct Board {
    info: RunInfo,
    state: Mutex<State>,
    started: Instant,
    started_ms: u64,
}

/// Generations over which the evaluation rate is measured.
const RATE_GENERATIONS: usize = 64;

/// The run as the page shows it at one moment (curves aside: [`Board::curve`],
/// [`Board::points_after`]).
#[derive(Clone, Debug, Serialize)]
pub struct Snapshot {
    /// What the run is.
    pub run: RunInfo,
    /// When the dashboard started, ms since the Unix epoch.
    pub started_ms: u64,
    /// Seconds since then.
    pub elapsed_s: f64,
    /// Generations done, over all trials (resumed ones included).
    pub generations_done: u64,
    /// Generations the run will have in all.
    pub generations_total: u64,
    /// Evaluations in this invocation.
    pub evaluations: u64,
    /// Over the last generations.
    pub evaluations_per_second: f64,
    /// Estimated seconds left, from this invocation's pace in simulations (`None` until a
    /// generation finished).
    pub eta_s: Option<f64>,
    /// Trials complete, running, in all.
    pub trials_done: usize,
    /// Trials running now.
    pub trials_running: usize,
    /// Trials in all.
    pub trials_total: usize,
    /// Every trial.
    pub trials: Vec<TrialSummary>,
    /// Algorithm × scenario.
    pub cells: Vec<CellProgress>,
    /// The best controller of all trials.
    pub best: Option<BestSummary>,
    /// Curve points so far (the event stream's cursor).
    pub points: usize,
}

/// One trial in a snapshot.
#[derive(Clone, Debug, Serialize)]
pub struct TrialSummary {
    /// Its label.
    pub label: String,
    /// Its algorithm and scenario.
    #[serde(flatten)]
    pub cell: CellId,
    /// Its seed.
    pub seed: u64,
    /// `queued`, `running`, `complete`, `stopped`, `failed`.
    pub state: &'static str,
    /// Generations done.
    pub generations_done: u32,
    /// Generations in all.
    pub generations: u32,
    /// The best fitness so far.
    pub best_so_far: Option<f64>,
    /// Its fittest controller's version (`None` before one).
    pub best_version: Option<u64>,
}

/// The progress of one algorithm × scenario cell.
#[derive(Clone, Debug, Serialize)]
pub struct CellProgress {
    /// The cell.
    #[serde(flatten)]
    pub cell: CellId,
    /// Trials in the cell.
    pub trials: usize,
    /// Of which complete.
    pub done: usize,
    /// Of which running.
    pub running: usize,
    /// Mean best fitness of the complete trials.
    pub mean: Option<f64>,
    /// Its 95 % confidence interval (Student t; two complete trials at least).
    pub ci95: Option<(f64, f64)>,
}

/// The best controller of all trials.
#[derive(Clone, Debug, Serialize)]
pub struct BestSummary {
    /// Its trial.
    pub trial: String,
    /// Its algorithm.
    pub algorithm: AlgorithmKind,
    /// Its fitness, voxel lengths.
    pub fitness: f64,
    /// The generation it was evaluated in (from 0).
    pub generation: u32,
    /// Changes with the controller.
    pub version: u64,
    /// Whether it is a CPPN (NEAT, HyperNEAT) that can be drawn as a graph.
    pub has_cppn: bool,
}

fn state_name(s: Option<TrialState>) -> &'static str {
    s.map_or("queued", TrialState::name)
}

impl Board {
    /// A board for a run of these trials.
    pub fn new(info: RunInfo, plans: Vec<TrialPlan>) -> Board {
        let by_label = plans
            .iter()
            .enumerate()
            .map(|(i, p)| (p.label.clone(), i))
            .collect();
        let trials = plans
            .into_iter()
            .map(|plan| Trial {
                plan,
                state: None,
                curve: Vec::new(),
                best: None,
            })
            .collect();
        Board {
            info,
            state: Mutex::new(State {
                trials,
                by_label,
                points: Vec::new(),
                recent: Default::default(),
                evaluations: 0,
                session_work: 0,
                leader: None,
                next_version: 1,
            }),
            started: Instant::now(),
            started_ms: unix_ms(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The run as it stands.
    pub fn snapshot(&self) -> Snapshot {
        let st = self.lock();
        let generations_done: u64 = st.trials.iter().map(|t| t.curve.len() as u64).sum();
        // A complete trial may have stopped early (the NEAT threshold).
        let planned = |t: &Trial| match t.state {
            Some(TrialState::Complete) => t.curve.len() as u64,
            _ => u64::from(t.plan.generations),
        };
        let generations_total: u64 = st.trials.iter().map(planned).sum();
        let work_left: u64 = st
            .trials
            .iter()
            .map(|t| {
                planned(t).saturating_sub(t.curve.len() as u64) * t.plan.simulations_per_genome
            })
            .sum();
        let elapsed_s = self.started.elapsed().as_secs_f64();
        let evaluations_per_second = match (st.recent.front(), st.recent.back()) {
            (Some(&(t0, e0)), Some(&(t1, e1))) if t1 > t0 => {
                (e1 - e0) as f64 / (t1 - t0).as_secs_f64()
            }
            _ => 0.0,
        };
        // Extrapolated from this invocation's pace in simulations, not generations.
        let eta_s =
            (st.session_work > 0).then(|| work_left as f64 * elapsed_s / st.session_work as f64);
        let trials: Vec<TrialSummary> = st
            .trials
            .iter()
            .map(|t| TrialSummary {
                label: t.plan.label.clone(),
                cell: t.plan.cell.clone(),
                seed: t.plan.seed,
                state: state_name(t.state),
                generations_done: t.curve.len() as u32,
                generations: t.plan.generations,
                best_so_far: t.curve.last().and_then(|p| p.best_so_far),
                best_version: t.best.as_ref().map(|b| b.version),
            })
            .collect();
        let best = st.leader.and_then(|i| {
            let t = &st.trials[i];
            t.best.as_ref().map(|b| BestSummary {
                trial: t.plan.label.clone(),
                algorithm: t.plan.cell.algorithm,
                fitness: b.controller.fitness,
                generation: b.controller.generation,
                version: b.version,
                has_cppn: cppn_of(&b.controller.genome).is_some(),
            })
        });
        Snapshot {
            run: self.info.clone(),
            started_ms: self.started_ms,
            elapsed_s,
            generations_done,
            generations_total,
            evaluations: st.evaluations,
            evaluations_per_second,
            eta_s,
            trials_done: count(&st.trials, TrialState::Complete),
            trials_running: count(&st.trials, TrialState::Running),
            trials_total: st.trials.len(),
            cells: cells(&st.trials),
            trials,
            best,
            points: st.points.len(),
        }
    }

    /// The curve of one trial.
    pub fn curve(&self, label: &str) -> Option<Vec<FitnessPoint>> {
        let st = self.lock();
        st.by_label.get(label).map(|&i| st.trials[i].curve.clone())
    }

    /// The curve points after the first `after`, at most `max` (the event stream's increments).
    pub fn points_after(&self, after: usize, max: usize) -> Vec<TrialPoint> {
        let st = self.lock();
        st.points.iter().skip(after).take(max).copied().collect()
    }

    /// How many curve points came after the first `after`.
    pub fn points_after_count(&self, after: usize) -> usize {
        self.lock().points.len().saturating_sub(after)
    }

    /// The fittest controller of `label` (of the leading trial when `None`), with the
    /// morphology it is drawn on.
    pub fn best(&self, label: Option<&str>) -> Option<(String, Best, Arc<Morphology>)> {
        let st = self.lock();
        let i = match label {
            Some(l) => *st.by_label.get(l)?,
            None => st.leader?,
        };
        let t = &st.trials[i];
        t.best
            .clone()
            .map(|b| (t.plan.label.clone(), b, Arc::clone(&t.plan.morphology)))
    }

    fn with_trial(&self, label: &str, f: impl FnOnce(&mut State, usize)) {
        let mut st = self.lock();
        if let Some(&i) = st.by_label.get(label) {
            f(&mut st, i);
        }
    }
}

fn count(trials: &[Trial], state: TrialState) -> usize {
    trials.iter().filter(|t| t.state == Some(state)).count()
}

/// The cells in the order their first trial appears.
fn cells(trials: &[Trial]) -> Vec<CellProgress> {
    let mut order: Vec<&CellId> = Vec::new();
    for t in trials {
        if !order.contains(&&t.plan.cell) {
            order.push(&t.plan.cell);
        }
    }
    order
        .into_iter()
        .map(|cell| {
            let of: Vec<&Trial> = trials.iter().filter(|t| t.plan.cell == *cell).collect();
            let finals: Vec<f64> = of
                .iter()
                .filter(|t| t.state == Some(TrialState::Complete))
                .filter_map(|t| t.curve.last().and_then(|p| p.best_so_far))
                .collect();
            let described = describe(&finals).ok();
            CellProgress {
                cell: cell.clone(),
                done: of
                    .iter()
                    .filter(|t| t.state == Some(TrialState::Complete))
                    .count(),
                running: of
                    .iter()
                    .filter(|t| t.state == Some(TrialState::Running))
                    .count(),
                trials: of.len(),
                mean: described
                    .as_ref()
                    .map(|d| d.mean)
                    .or_else(|| finals.first().copied()),
                ci95: described.map(|d| d.ci95),
            }
        })
        .collect()
}

/// The CPPN of a genome, if it has one.
pub fn cppn_of(genome: &TaskGenome) -> Option<&bha_evo::Genome> {
    match genome {
        TaskGenome::Neat(g) => Some(g),
        TaskGenome::HyperNeat { cppn, .. } => Some(cppn),
        _ => None,
    }
}

impl State {
    /// Takes `controller` as trial `i`'s fittest, and as the leader's if it beats it.
    fn set_best(&mut self, i: usize, controller: BestController) {
        let version = self.next_version;
        self.next_version += 1;
        let fitness = controller.fitness;
        self.trials[i].best = Some(Best {
            controller,
            version,
        });
        let leads = match self.leader.and_then(|l| self.trials[l].best.as_ref()) {
            None => true,
            Some(b) => self.leader == Some(i) || fitness > b.controller.fitness,
        };
        if leads {
            self.leader = Some(i);
        }
    }
}

impl RunWatch for Board {
    fn trial_started(&self, label: &str, start: TrialStart<'_>) {
        self.with_trial(label, |st, i| {
            let curve: Vec<FitnessPoint> = start.history.iter().map(FitnessPoint::from).collect();
            st.points
                .extend(curve.iter().map(|&point| TrialPoint { trial: i, point }));
            let t = &mut st.trials[i];
            t.curve = curve;
            t.state = Some(start.state);
            t.plan.generations = start.total_generations;
            if let Some(best) = start.best {
                st.set_best(i, best);
            }
        });
    }

    fn generation(&self, label: &str, p: &GenerationProgress<'_>) {
        self.with_trial(label, |st, i| {
            let point = FitnessPoint::from(p.row);
            st.trials[i].curve.push(point);
            st.points.push(TrialPoint { trial: i, point });
            st.evaluations += p.row.evaluations as u64;
            st.session_work += st.trials[i].plan.simulations_per_genome;
            let evaluations = st.evaluations;
            if st.recent.len() == RATE_GENERATIONS {
                st.recent.pop_front();
            }
            st.recent.push_back((Instant::now(), evaluations));
            if let Some(best) = p.best {
                st.set_best(i, best.clone());
            }
        });
    }

    fn trial_ended(&self, label: &str, state: TrialState) {
        self.with_trial(label, |st, i| st.trials[i].state = Some(state));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bha_lab::run::history::GenerationRow;

    fn plan(label: &str, algorithm: AlgorithmKind) -> TrialPlan {
        TrialPlan {
            label: label.into(),
            cell: CellId::new(algorithm, "bha2"),
            seed: 1,
            generations: 3,
            simulations_per_genome: 1,
            morphology: Arc::new(bha_sim::builtin::builtin("bender").unwrap()),
        }
    }

    fn info() -> RunInfo {
        RunInfo {
            command: "experiment".into(),
            name: "t".into(),
            algorithms: vec![AlgorithmKind::Ga],
            morphologies: vec![],
            profile: Profile::Paper,
            seed: 0,
            population: 10,
        }
    }

    fn row(generation: u32, best: f64) -> GenerationRow {
        GenerationRow {
            generation,
            best: Some(best),
            mean: Some(best / 2.0),
            median: None,
            std: None,
            best_so_far: Some(best),
            species: 1,
            evaluations: 10,
            failed: 0,
            seconds: 0.1,
        }
    }

    fn best(fitness: f64) -> BestController {
        BestController {
            genome: TaskGenome::Ga(vec![0.0; 4]),
            fitness,
            generation: 0,
            offsets: vec![0.0; 4],
        }
    }

    fn progress<'a>(
        row: &'a GenerationRow,
        b: Option<&'a BestController>,
    ) -> GenerationProgress<'a> {
        GenerationProgress {
            row,
            total_generations: 3,
            evaluations_per_second: 1.0,
            workers: 1,
            best: b,
        }
    }

    #[test]
    fn generations_grow_the_curves_and_the_best_leads() {
        let board = Board::new(
            info(),
            vec![
                plan("ga/bha2/trial-00", AlgorithmKind::Ga),
                plan("ga/bha2/trial-01", AlgorithmKind::Ga),
            ],
        );
        let start = |label: &str| {
            board.trial_started(
                label,
                TrialStart {
                    history: &[],
                    total_generations: 3,
                    best: None,
                    state: TrialState::Running,
                },
            )
        };
        start("ga/bha2/trial-00");
        start("ga/bha2/trial-01");
        let (r0, b0) = (row(0, 0.1), best(0.1));
        board.generation("ga/bha2/trial-00", &progress(&r0, Some(&b0)));
        let (r1, b1) = (row(0, 0.3), best(0.3));
        board.generation("ga/bha2/trial-01", &progress(&r1, Some(&b1)));
        board.generation("nobody", &progress(&r1, None));
        let s = board.snapshot();
        assert_eq!(s.generations_done, 2);
        assert_eq!(s.generations_total, 6);
        assert_eq!(s.trials_running, 2);
        assert_eq!(s.points, 2);
        assert_eq!(s.best.as_ref().unwrap().trial, "ga/bha2/trial-01");
        assert_eq!(s.best.unwrap().fitness, 0.3);
        assert_eq!(board.points_after(1, 10)[0].trial, 1);
        assert_eq!(board.curve("ga/bha2/trial-00").unwrap().len(), 1);

        for label in ["ga/bha2/trial-00", "ga/bha2/trial-01"] {
            board.trial_ended(label, TrialState::Complete);
        }
        let cell = &board.snapshot().cells[0];
        assert_eq!((cell.trials, cell.done, cell.running), (2, 2, 0));
        assert!((cell.mean.unwrap() - 0.2).abs() < 1e-15);
        let (lo, hi) = cell.ci95.unwrap();
        assert!(lo < 0.2 && 0.2 < hi);
    }

    #[test]
    fn the_time_left_weighs_each_generation_by_its_simulations() {
        let set9 = TrialPlan {
            simulations_per_genome: 9,
            ..plan("ga/set9/trial-00", AlgorithmKind::Ga)
        };
        let board = Board::new(
            info(),
            vec![plan("ga/bha2/trial-00", AlgorithmKind::Ga), set9],
        );
        assert_eq!(board.snapshot().eta_s, None);
        let r = row(0, 0.1);
        board.generation("ga/bha2/trial-00", &progress(&r, None));
        let s = board.snapshot();
        // Left: 2 generations of weight 1 and 3 of weight 9, at the pace of one of weight 1.
        let ratio = s.eta_s.unwrap() / s.elapsed_s;
        assert!(
            (ratio - 29.0).abs() < 1e-9 * 29.0,
            "eta / elapsed = {ratio}"
        );
    }
}
