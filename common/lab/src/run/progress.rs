//! Progress of a run on stderr: a bar when stderr is a terminal, one plain line per generation
//! otherwise (logs, CI, and the end-to-end tests, which read these lines).

use std::io::IsTerminal;
use std::sync::Arc;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::history::GenerationRow;
use super::watch::{BestController, SharedWatch};

/// What a finished generation reports: to the progress line, to an observer, to a watch.
#[derive(Clone, Debug)]
pub struct GenerationProgress<'a> {
    /// The generation's statistics.
    pub row: &'a GenerationRow,
    /// Number of generations the run will have in total.
    pub total_generations: u32,
    /// Evaluations per second of this generation (wall time).
    pub evaluations_per_second: f64,
    /// Workers serving the run: embedded local threads plus connected remote workers.
    pub workers: usize,
    /// The run's fittest controller, when it improved in this generation and the progress is
    /// watched ([`Progress::watched`]).
    pub best: Option<&'a BestController>,
}

/// Receives every finished generation of an observed run ([`Progress::observed`]).
pub type GenerationObserver = Arc<dyn Fn(&GenerationProgress<'_>) + Send + Sync>;

/// Reports progress on stderr.
pub struct Progress {
    bar: Option<ProgressBar>,
    observed: Option<Observed>,
    /// A live view that hears every generation too, under this label.
    watch: Option<(SharedWatch, String)>,
}

/// A run that is one of several (an experiment's trial): its generations go to an observer,
/// its messages to stderr with a prefix.
struct Observed {
    prefix: String,
    observer: GenerationObserver,
}

impl Progress {
    /// A reporter for a run of `total` generations of which `done` are already complete
    /// (non-zero after `--resume`). Draws a bar only if stderr is a terminal.
    pub fn new(total: u32, done: u32) -> Self {
        let bar = terminal_bar(
            u64::from(total),
            "gen {pos}/{len} [{bar:30}] {elapsed_precise} eta {eta} | {prefix} | {msg}",
        );
        if let Some(bar) = &bar {
            bar.set_position(u64::from(done));
        }
        Self {
            bar,
            observed: None,
            watch: None,
        }
    }

    /// A reporter that draws nothing: each finished generation goes to `observer`, and messages
    /// go to `message` (e.g. an experiment's progress bar) prefixed with `prefix` (the trial).
    pub fn observed(prefix: impl Into<String>, observer: GenerationObserver) -> Self {
        Self {
            bar: None,
            observed: Some(Observed {
                prefix: prefix.into(),
                observer,
            }),
            watch: None,
        }
    }

    /// The same reporter, telling `watch` of every generation as well, as `label`.
    pub fn watched(mut self, label: impl Into<String>, watch: SharedWatch) -> Self {
        self.watch = Some((watch, label.into()));
        self
    }

    /// Whether a live view listens (the run then hands it its fittest controller when that
    /// improves).
    pub fn is_watched(&self) -> bool {
        self.watch.is_some()
    }

    /// Reports a finished generation.
    pub fn generation(&self, p: &GenerationProgress<'_>) {
        if let Some((watch, label)) = &self.watch {
            watch.generation(label, p);
        }
        if let Some(observed) = &self.observed {
            (observed.observer)(p);
            return;
        }
        match &self.bar {
            Some(bar) => {
                bar.set_position(u64::from(p.row.generation) + 1);
                bar.set_message(format!(
                    "best {} mean {} | {:.1} evals/s | {} workers",
                    fmt_fitness(p.row.best_so_far),
                    fmt_fitness(p.row.mean),
                    p.evaluations_per_second,
                    p.workers
                ));
            }
            None => eprintln!("{}", plain_line(p)),
        }
    }

    /// Reports progress inside a generation (the bar only: plain output stays one line per
    /// generation).
    pub fn tasks(&self, finished: usize, total: usize, workers: usize) {
        if let Some(bar) = &self.bar {
            bar.set_prefix(format!("{finished}/{total} genomes, {workers} workers"));
        }
    }

    /// Prints a message without disturbing the bar.
    pub fn message(&self, text: &str) {
        if let Some(observed) = &self.observed {
            eprintln!("{}: {text}", observed.prefix);
            return;
        }
        print_above(&self.bar, text);
    }

    /// Removes the bar (the final summary follows).
    pub fn finish(&self) {
        clear(&self.bar);
    }
}

/// A bar of `len` steps drawn with `template` if stderr is a terminal, else `None` (plain
/// lines).
pub(crate) fn terminal_bar(len: u64, template: &str) -> Option<ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar
    })
}

/// Prints `text` above the bar (on a terminal) or as a line on stderr (no bar).
pub(crate) fn print_above(bar: &Option<ProgressBar>, text: &str) {
    match bar {
        Some(bar) => bar.println(text),
        None => eprintln!("{text}"),
    }
}

/// Removes the bar, if there is one.
pub(crate) fn clear(bar: &Option<ProgressBar>) {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
}

/// The plain progress line of one generation, e.g.
/// `generation 3/50 best 0.1234 best_so_far 0.1402 mean 0.0581 failed 0 evals/s 41.2 workers 2`.
/// The generation number counts from 1 here (3/50 is the third of fifty).
pub fn plain_line(p: &GenerationProgress<'_>) -> String {
    format!(
        "generation {}/{} best {} best_so_far {} mean {} failed {} evals/s {:.1} workers {}",
        p.row.generation + 1,
        p.total_generations,
        fmt_fitness(p.row.best),
        fmt_fitness(p.row.best_so_far),
        fmt_fitness(p.row.mean),
        p.row.failed,
        p.evaluations_per_second,
        p.workers
    )
}

fn fmt_fitness(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.5}")).unwrap_or_else(|| "-".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::history::GenerationRow;

    #[test]
    fn plain_line_counts_generations_from_one_and_shows_missing_values() {
        let row = GenerationRow {
            generation: 2,
            best: Some(0.123456),
            mean: None,
            median: None,
            std: None,
            best_so_far: Some(0.2),
            species: 1,
            evaluations: 20,
            failed: 20,
            seconds: 1.0,
        };
        let line = plain_line(&GenerationProgress {
            row: &row,
            total_generations: 5,
            evaluations_per_second: 12.34,
            workers: 3,
            best: None,
        });
        assert_eq!(
            line,
            "generation 3/5 best 0.12346 best_so_far 0.20000 mean - failed 20 evals/s 12.3 workers 3"
        );
    }
}
