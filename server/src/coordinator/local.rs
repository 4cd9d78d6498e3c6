//! Embedded local workers: tasks of the server's own runtime that lease tasks from the same
//! scheduler as remote workers — same queue, same leases, same deadlines — and run
//! [`bha_eval::evaluate_caught`] on the blocking thread pool, one evaluation each at a time.

use std::sync::Arc;
use std::time::Instant;

use bha_eval::evaluate_caught;
use tokio::task::JoinHandle;

use super::hub::Hub;
use super::scheduler::Completion;

/// Starts `count` embedded workers.
pub(crate) fn start(hub: &Arc<Hub>, count: usize) -> Vec<JoinHandle<()>> {
    (0..count)
        .map(|_| {
            let id = hub.with(|st| {
                let id = st.sched.add_worker();
                st.local.push(id);
                id
            });
            let hub = Arc::clone(hub);
            tokio::spawn(async move { run(hub, id).await })
        })
        .collect()
}

async fn run(hub: Arc<Hub>, id: u64) {
    loop {
        if hub.is_stopping() {
            break;
        }
        let notified = hub.work_ready.notified();
        tokio::pin!(notified);
        notified.as_mut().enable();
        let lease = hub.with(|st| st.sched.lease(id, 1, Instant::now()).pop());
        let Some(lease) = lease else {
            tokio::select! {
                _ = &mut notified => continue,
                _ = hub.stopped() => break,
            }
        };
        let payload = Arc::clone(&lease.payload);
        let job =
            tokio::task::spawn_blocking(move || evaluate_caught(&payload.context, &payload.genome));
        let outcome = tokio::select! {
            r = job => r,
            _ = hub.stopped() => break,
        };
        match outcome
            .map_err(|e| e.to_string())
            .and_then(|r| r.map_err(|e| e.to_string()))
        {
            Ok(outcome) => {
                let c = hub.with(|st| st.sched.complete(id, lease.task, outcome));
                if c != Completion::Accepted {
                    tracing::debug!(task = lease.task, "embedded worker result dropped: {c:?}");
                }
            }
            Err(err) => {
                // The evaluation panicked: a bug, reported as this attempt's failure.
                tracing::error!(task = lease.task, "embedded worker: {err}");
                hub.with(|st| st.sched.report_error(id, lease.task, &err));
            }
        }
    }
    hub.with(|st| {
        st.sched.remove_worker(id);
        st.local.retain(|&w| w != id);
    });
}
