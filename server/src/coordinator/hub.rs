//! The state every part of the coordinator shares: the scheduler under one short-held lock, the
//! registered evaluation contexts, the progress watchers of open generations, and the signals
//! that wake dispatchers ("work is queued") and stop everything ("shutting down").

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, MutexGuard};

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_proto::v1 as pb;
use tokio::sync::{watch, Notify};

use super::scheduler::{BatchId, BatchProgress, Scheduler, WorkerId};
use super::telemetry::Telemetry;

/// What one task carries: the genome and the context it is evaluated in.
#[derive(Debug)]
pub(crate) struct Payload {
    pub context_id: Arc<str>,
    pub context: Arc<EvalContext>,
    pub genome: TaskGenome,
    /// Morphologies of the context: the length a result must have.
    pub morphologies: usize,
}

pub(crate) type TaskScheduler = Scheduler<Arc<Payload>, TaskOutcome>;

/// A registered context, domain and wire forms.
struct ContextEntry {
    wire: Arc<pb::EvalContext>,
    /// Open generations that use it.
    users: usize,
    /// Registration order, to drop the oldest unused ones.
    stamp: u64,
}

/// A connected remote worker.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RemoteWorker {
    /// The server-assigned id (also in the logs).
    pub id: WorkerId,
    /// The name the worker gave.
    pub name: String,
    /// Its address.
    pub peer: Option<SocketAddr>,
    /// Tasks it holds at most.
    pub capacity: usize,
}

pub(crate) struct State {
    pub sched: TaskScheduler,
    contexts: HashMap<Arc<str>, ContextEntry>,
    stamp: u64,
    watchers: HashMap<BatchId, watch::Sender<BatchProgress>>,
    pub remote: HashMap<WorkerId, RemoteWorker>,
    pub local: Vec<WorkerId>,
    /// What the dashboard and `/metrics` show.
    pub telemetry: Telemetry,
}

/// Unused contexts kept for workers that join late.
const KEEP_UNUSED_CONTEXTS: usize = 4;

impl State {
    pub fn new(sched: TaskScheduler) -> Self {
        State {
            sched,
            contexts: HashMap::new(),
            stamp: 0,
            watchers: HashMap::new(),
            remote: HashMap::new(),
            local: Vec::new(),
            telemetry: Telemetry::new(),
        }
    }

    /// Registers (or reuses) a context for one more open generation.
    pub fn use_context(&mut self, id: &Arc<str>, wire: pb::EvalContext) {
        self.stamp += 1;
        let stamp = self.stamp;
        self.contexts
            .entry(Arc::clone(id))
            .and_modify(|e| {
                e.users += 1;
                e.stamp = stamp;
            })
            .or_insert_with(|| ContextEntry {
                wire: Arc::new(wire),
                users: 1,
                stamp,
            });
    }

    /// One generation no longer uses the context; old unused contexts are dropped.
    pub fn unuse_context(&mut self, id: &str) {
        if let Some(e) = self.contexts.get_mut(id) {
            e.users = e.users.saturating_sub(1);
        }
        let mut unused: Vec<(u64, Arc<str>)> = self
            .contexts
            .iter()
            .filter(|(_, e)| e.users == 0)
            .map(|(k, e)| (e.stamp, Arc::clone(k)))
            .collect();
        if unused.len() > KEEP_UNUSED_CONTEXTS {
            unused.sort_unstable();
            for (_, k) in &unused[..unused.len() - KEEP_UNUSED_CONTEXTS] {
                self.contexts.remove(k);
            }
        }
    }

    pub fn context(&self, id: &str) -> Option<Arc<pb::EvalContext>> {
        self.contexts.get(id).map(|e| Arc::clone(&e.wire))
    }

    pub fn watch(&mut self, batch: BatchId, tx: watch::Sender<BatchProgress>) {
        self.watchers.insert(batch, tx);
    }

    pub fn unwatch(&mut self, batch: BatchId) {
        self.watchers.remove(&batch);
    }

    /// Tells the watchers of every batch that progressed. Call after each scheduler operation.
    pub fn publish(&mut self) {
        for batch in self.sched.take_progressed() {
            if let (Some(p), Some(tx)) = (self.sched.progress(batch), self.watchers.get(&batch)) {
                tx.send_replace(p);
            }
        }
    }
}

pub(crate) struct Hub {
    state: Mutex<State>,
    /// Woken whenever tasks are queued (submitted or re-queued).
    pub work_ready: Notify,
    /// `true` once the coordinator is shutting down.
    pub stopping: watch::Sender<bool>,
}

impl Hub {
    pub fn new(sched: TaskScheduler) -> Self {
        Hub {
            state: Mutex::new(State::new(sched)),
            work_ready: Notify::new(),
            stopping: watch::Sender::new(false),
        }
    }

    /// The state, under the lock. Hold it briefly and never across an `.await`. A panic while
    /// holding it cannot leave the scheduler half-updated in a way that matters more than
    /// stopping would, so a poisoned lock is taken over.
    pub fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Runs `f` on the state, then publishes progress; wakes the dispatchers if `f` queued work.
    pub fn with<T>(&self, f: impl FnOnce(&mut State) -> T) -> T {
        let (out, queued) = {
            let mut st = self.lock();
            let before = st.sched.queued();
            let out = f(&mut st);
            st.publish();
            (out, st.sched.queued() > before)
        };
        if queued {
            self.work_ready.notify_waiters();
        }
        out
    }

    pub fn is_stopping(&self) -> bool {
        *self.stopping.borrow()
    }

    /// Completes once the coordinator is shutting down.
    pub async fn stopped(&self) {
        let mut rx = self.stopping.subscribe();
        let _ = rx.wait_for(|s| *s).await;
    }
}
