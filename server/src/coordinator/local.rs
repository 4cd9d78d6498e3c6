//! Embedded local workers: tasks of the server's own runtime that lease tasks from the same
//! scheduler as remote workers — same queue, same leases, same deadlines — and run
//! [`bha_eval::evaluate_grouped`] on the blocking thread pool: each leases up to `batch` tasks
//! at a time and simulates those of one context together in the batch engine's SIMD lanes.

use std::sync::Arc;
use std::time::Instant;

use bha_eval::evaluate_grouped;
use tokio::task::JoinHandle;

use super::hub::Hub;
use super::scheduler::{Completion, WorkerId};
use super::telemetry::{outcome_failure, outcome_seconds, WorkerKind};

/// Starts `count` embedded workers, each holding up to `batch` tasks (at least 1).
pub(crate) fn start(hub: &Arc<Hub>, count: usize, batch: usize) -> Vec<JoinHandle<()>> {
    let batch = batch.max(1);
    (0..count)
        .map(|k| {
            let id = hub.with(|st| {
                let id = st.sched.add_worker();
                st.local.push(id);
                let name = format!("embedded-{k}");
                st.telemetry
                    .joined(id, &name, WorkerKind::Embedded, None, batch);
                id
            });
            let hub = Arc::clone(hub);
            tokio::spawn(async move { run(hub, id, batch).await })
        })
        .collect()
}

async fn run(hub: Arc<Hub>, id: WorkerId, batch: usize) {
    loop {
        if hub.is_stopping() {
            break;
        }
        let notified = hub.work_ready.notified();
        tokio::pin!(notified);
        notified.as_mut().enable();
        let leases = hub.with(|st| st.sched.lease(id, batch, Instant::now()));
        if leases.is_empty() {
            tokio::select! {
                _ = &mut notified => continue,
                _ = hub.stopped() => break,
            }
        }
        let payloads: Vec<_> = leases.iter().map(|l| Arc::clone(&l.payload)).collect();
        let job = tokio::task::spawn_blocking(move || {
            let tasks: Vec<_> = payloads.iter().map(|p| (&p.context, &p.genome)).collect();
            evaluate_grouped(&tasks)
        });
        let outcomes = tokio::select! {
            r = job => r,
            _ = hub.stopped() => break,
        };
        let outcomes: Vec<Result<_, String>> = match outcomes {
            Ok(outcomes) => outcomes
                .into_iter()
                .map(|r| r.map_err(|e| e.to_string()))
                .collect(),
            Err(join) => leases.iter().map(|_| Err(join.to_string())).collect(),
        };
        for (lease, outcome) in leases.iter().zip(outcomes) {
            match outcome {
                Ok(outcome) => {
                    let failure = outcome_failure(&outcome).map(str::to_string);
                    let seconds = outcome_seconds(&outcome);
                    let c = hub.with(|st| {
                        let c = st.sched.complete(id, lease.task, outcome);
                        if c == Completion::Accepted {
                            st.telemetry.completed(id, failure.as_deref(), seconds);
                        }
                        c
                    });
                    if c != Completion::Accepted {
                        tracing::debug!(task = %lease.task, "embedded worker result dropped: {c:?}");
                    }
                }
                Err(err) => {
                    // The evaluation panicked: a bug, reported as this attempt's failure.
                    tracing::error!(task = %lease.task, "embedded worker: {err}");
                    hub.with(|st| {
                        st.telemetry.could_not_evaluate(id, &err);
                        st.sched.report_error(id, lease.task, &err)
                    });
                }
            }
        }
    }
    hub.with(|st| {
        st.sched.remove_worker(id);
        st.local.retain(|&w| w != id);
        st.telemetry.left(id, "the coordinator stopped");
    });
}
