//! How a fault test makes its faults land, whatever the machine's speed (copy it into every new
//! fault test; `tests/tests/compose.rs` and `tests/tests/faults.rs` do):
//!
//! 1. The run is open-ended: [`OPEN_ENDED_GENERATIONS`] is far more than any test lets finish,
//!    so however fast the machine, the run is still going when each fault comes.
//! 2. Each fault is set off by a line the run printed (`generation N/…`), and the test then waits
//!    for the line that shows the fault took effect (`worker left`, `lease expired:
//!    re-dispatched`, `resuming … after generation N`) — never a sleep, a CPU limit or a guess
//!    of how long a run takes. Timeouts are safety nets only.
//! 3. With its checks done, the test ends the run itself (SIGTERM: the run keeps its last
//!    checkpoint and exits 130, resumable) and checks it bit for bit against an embedded run of
//!    the same command line ([`Reference`]), ended the same way once it has completed at least as
//!    many generations, on the generations both completed ([`assert_same_prefix`]).

use std::path::{Path, PathBuf};

use crate::{binary, drop_column, Proc, Signal, TIMEOUT};

/// The generation count of a fault test's run and of its [`Reference`]: far beyond anything a
/// test waits for (the test ends both runs itself).
pub const OPEN_ENDED_GENERATIONS: u32 = 1_000_000;

/// The exit status of a run stopped by SIGINT/SIGTERM after its last checkpoint.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Ends a running `bha-server evolve` with SIGTERM and checks that it stopped cleanly: exit
/// status 130 and the `interrupted after N complete generations` line.
///
/// # Panics
/// If it exits otherwise, with its stderr.
pub fn end_run(server: &mut Proc) {
    server.signal(Signal::Term);
    let status = server.wait(TIMEOUT);
    let stderr = server.stderr_text();
    assert_eq!(
        status.code(),
        Some(EXIT_INTERRUPTED),
        "the run did not stop cleanly:\n{stderr}"
    );
    assert!(stderr.contains("interrupted after"), "{stderr}");
}

/// An embedded run of the same command line as the faulted one (its workers: one per core),
/// started at once and running beside it until [`Reference::end_after`].
pub struct Reference {
    proc: Proc,
    dir: PathBuf,
}

impl Reference {
    /// Starts `bha-server` with `evolve_args` (an `evolve` command line of an open-ended run
    /// whose `--out` is `dir`).
    pub fn start(evolve_args: &[String], dir: &Path) -> Reference {
        Reference {
            proc: Proc::spawn("reference", &binary("bha-server"), evolve_args),
            dir: dir.to_path_buf(),
        }
    }

    /// Waits until the reference has completed `generations` generations, ends it
    /// ([`end_run`]) and returns its run directory.
    pub fn end_after(mut self, generations: usize) -> PathBuf {
        self.proc
            .wait_for_stderr(&format!("generation {generations}/"), TIMEOUT);
        end_run(&mut self.proc);
        self.dir
    }
}

/// The completed generations of a run directory: the rows of `generations.csv` without the
/// wall-time column (every value is printed so that it parses back to the same bits).
pub fn completed_generations(dir: &Path) -> Vec<String> {
    let csv = std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap_or_else(|e| panic!("{}/generations.csv: {e}", dir.display()));
    drop_column(&csv, "seconds")
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

/// Asserts that the ended run in `run` is the run in `reference` so far, bit for bit: the same
/// `config.toml`, its completed generations equal to the reference's first ones, and the same
/// best genome unless the reference found a better one later. Returns the generations compared.
///
/// # Panics
/// If `run` completed no generation, the reference fewer, or anything differs.
pub fn assert_same_prefix(run: &Path, reference: &Path) -> usize {
    let read = |dir: &Path, name: &str| {
        std::fs::read_to_string(dir.join(name))
            .unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()))
    };
    assert_eq!(
        crate::without_provenance(&read(run, "config.toml")),
        crate::without_provenance(&read(reference, "config.toml"))
    );
    let ran = completed_generations(run);
    let expected = completed_generations(reference);
    let n = ran.len();
    assert!(n > 0, "{} completed no generation", run.display());
    assert!(
        expected.len() >= n,
        "the reference completed {} generations, fewer than the {n} to compare",
        expected.len()
    );
    assert_eq!(
        ran,
        expected[..n],
        "the run differs from the reference in its first {n} generations"
    );
    let best = |dir: &Path| {
        let text = read(dir, "best_genome.json");
        let json: serde_json::Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{}/best_genome.json: {e}", dir.display()));
        (json["generation"].as_u64(), text)
    };
    let ((run_gen, run_best), (ref_gen, ref_best)) = (best(run), best(reference));
    if ref_gen == run_gen {
        assert_eq!(run_best, ref_best, "the best genomes differ");
    } else {
        // 0-based: the reference's best came after the compared generations.
        assert!(
            ref_gen.is_some_and(|g| g >= n as u64),
            "best genome of generation {run_gen:?} here, {ref_gen:?} in the reference"
        );
    }
    n
}

/// Whether a line of the server's log contains `pattern` and is about the worker the server
/// calls `id` (its `worker=ID` field): how a test confirms that a fault hit the worker it hit.
pub fn about_worker(line: &str, pattern: &str, id: &str) -> bool {
    line.contains(pattern) && worker_field(line) == Some(id)
}

/// The `worker=ID` field of a line of the server's log (`worker joined worker=3 name=…`).
pub fn worker_field(line: &str) -> Option<&str> {
    line.split_whitespace()
        .find_map(|t| t.strip_prefix("worker="))
}
