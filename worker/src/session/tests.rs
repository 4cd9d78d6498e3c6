use super::*;
use proptest::prelude::*;

fn state() -> WorkerState {
    WorkerState::new(
        WireLimits::default(),
        Backoff::new(Duration::from_millis(100), Duration::from_millis(1000)),
    )
}

fn probe_context() -> pb::EvalContext {
    wire::context_to_wire(&EvalContext::Probe)
}

fn task(task_id: u64) -> pb::Task {
    pb::Task {
        task_id,
        context_id: probe_context().context_id,
        genome: Some(wire::genome_to_wire(&TaskGenome::Ga(vec![
            task_id as f64,
            0.5,
        ]))),
        ..pb::Task::default()
    }
}

/// Admits `task`, answering a context request with the probe context.
fn admit_fetching(state: &mut WorkerState, session: &mut Session, task: pb::Task) -> Prepared {
    match state.admit(session, task) {
        Admission::Ready(prepared) => prepared,
        Admission::NeedsContext(pending) => {
            state.context_fetched(session, pending, Ok(probe_context()))
        }
        Admission::Duplicate => panic!("not a duplicate"),
    }
}

fn run(prepared: Prepared) -> Job {
    match prepared {
        Prepared::Run(job) => job,
        Prepared::Reject { why, .. } => panic!("rejected: {why}"),
    }
}

fn done(job: &Job) -> Done {
    Done {
        epoch: job.epoch,
        result: pb::TaskResult {
            task_id: job.task_id,
            ..pb::TaskResult::default()
        },
    }
}

#[test]
fn a_context_is_asked_for_once_then_cached() {
    let mut state = state();
    let mut session = state.begin();
    let pending = match state.admit(&mut session, task(1)) {
        Admission::NeedsContext(pending) => pending,
        other => panic!("expected a context request, got {other:?}"),
    };
    assert_eq!(pending.context_id(), probe_context().context_id);
    let job = run(state.context_fetched(&mut session, pending, Ok(probe_context())));
    assert_eq!((job.task_id, job.epoch), (1, session.epoch()));
    assert_eq!(*job.context, EvalContext::Probe);
    assert_eq!(job.genome, TaskGenome::Ga(vec![1.0, 0.5]));
    // The next task of the same context runs at once, in this session and the next.
    assert!(matches!(
        state.admit(&mut session, task(2)),
        Admission::Ready(Prepared::Run(_))
    ));
    state.end(&session);
    let mut next = state.begin();
    assert!(matches!(
        state.admit(&mut next, task(3)),
        Admission::Ready(Prepared::Run(_))
    ));
}

#[test]
fn a_task_sent_twice_is_held_once() {
    let mut state = state();
    let mut session = state.begin();
    run(admit_fetching(&mut state, &mut session, task(7)));
    assert!(matches!(
        state.admit(&mut session, task(7)),
        Admission::Duplicate
    ));
    assert_eq!(session.held(), 1);
}

#[test]
fn unusable_tasks_are_answered_and_no_longer_held() {
    let mut state = state();
    let mut session = state.begin();
    let no_genome = pb::Task {
        genome: None,
        ..task(1)
    };
    match state.admit(&mut session, no_genome) {
        Admission::Ready(Prepared::Reject { task_id: 1, why }) => {
            assert_eq!(why, "task without a genome");
        }
        other => panic!("expected a rejection, got {other:?}"),
    }
    let pending = match state.admit(&mut session, task(2)) {
        Admission::NeedsContext(pending) => pending,
        other => panic!("expected a context request, got {other:?}"),
    };
    let refused = Status::not_found("no such context");
    match state.context_fetched(&mut session, pending, Err(refused)) {
        Prepared::Reject { task_id: 2, why } => {
            assert!(why.starts_with("fetching context "), "{why}");
            assert!(why.ends_with(": no such context"), "{why}");
        }
        other => panic!("expected a rejection, got {other:?}"),
    }
    assert_eq!(session.held(), 0);
    assert!(session.release().is_empty(), "nothing to hand back");
    // Nothing was cached: the next task asks again.
    assert!(matches!(
        state.admit(&mut session, task(3)),
        Admission::NeedsContext(_)
    ));
}

#[test]
fn a_context_whose_id_does_not_match_its_content_is_refused() {
    let mut state = state();
    let mut session = state.begin();
    let Admission::NeedsContext(pending) = state.admit(&mut session, task(1)) else {
        panic!("expected a context request");
    };
    let forged = pb::EvalContext {
        context_id: "0".repeat(64),
        ..probe_context()
    };
    let mut forged_pending = pending;
    forged_pending.context_id = forged.context_id.clone();
    assert!(matches!(
        state.context_fetched(&mut session, forged_pending, Ok(forged)),
        Prepared::Reject { task_id: 1, .. }
    ));
}

#[test]
fn only_results_of_held_tasks_of_this_session_go_out() {
    let mut state = state();
    let mut old = state.begin();
    let stale = run(admit_fetching(&mut state, &mut old, task(1)));
    state.end(&old);
    let mut session = state.begin();
    assert_ne!(session.epoch(), stale.epoch);
    let job = run(admit_fetching(&mut state, &mut session, task(1)));
    assert!(
        session.finished(done(&stale)).is_none(),
        "an older session's"
    );
    assert_eq!(session.finished(done(&job)).map(|r| r.task_id), Some(1));
    assert!(session.finished(done(&job)).is_none(), "answered already");
    let stranger = Done {
        epoch: session.epoch(),
        result: pb::TaskResult {
            task_id: 99,
            ..pb::TaskResult::default()
        },
    };
    assert!(session.finished(stranger).is_none(), "never held");
}

#[test]
fn ending_a_session_counts_its_work_and_hands_back_the_rest_in_order() {
    let mut state = state();
    let mut session = state.begin();
    for id in [5, 3, 9] {
        run(admit_fetching(&mut state, &mut session, task(id)));
    }
    session.sent(2);
    let epoch = session.epoch();
    assert_eq!(state.end(&session), epoch + 1, "queued jobs become stale");
    assert_eq!(session.release(), [3, 5, 9]);
    assert!(session.release().is_empty());
    state.released(3);
    let second = state.begin();
    assert!(second.epoch() > epoch + 1);
    assert_eq!(
        state.summary(),
        WorkerSummary {
            results_sent: 2,
            sessions: 2,
            released: 3,
        }
    );
}

#[test]
fn redial_delays_double_and_start_again_after_a_healthy_session() {
    let mut state = state();
    let ms = Duration::from_millis;
    let delays: Vec<_> = (0..6).map(|_| state.unreachable()).collect();
    assert_eq!(
        delays,
        [ms(100), ms(200), ms(400), ms(800), ms(1000), ms(1000)]
    );
    // A session that failed at once keeps backing off.
    let session = state.begin();
    state.end(&session);
    assert_eq!(state.redial_after(ms(5)), ms(1000));
    // One that did work starts again from the first delay...
    let mut session = state.begin();
    session.sent(1);
    state.end(&session);
    assert_eq!(state.redial_after(ms(5)), ms(100));
    // ...and so does one that lasted at least the longest delay.
    let session = state.begin();
    state.end(&session);
    assert_eq!(state.redial_after(ms(5)), ms(200));
    let session = state.begin();
    state.end(&session);
    assert_eq!(state.redial_after(ms(1000)), ms(100));
}

#[test]
fn a_refused_token_or_worker_is_fatal_and_anything_else_redials() {
    assert!(matches!(
        failed("joining", &Status::unauthenticated("bad token")),
        Err(WorkerError::Unauthenticated(m)) if m == "bad token"
    ));
    assert!(matches!(
        failed("joining", &Status::permission_denied("no")),
        Err(WorkerError::Unauthenticated(_))
    ));
    assert!(matches!(
        failed("joining", &Status::failed_precondition("protocol 2")),
        Err(WorkerError::Refused(m)) if m == "protocol 2"
    ));
    match failed("opening the stream", &Status::unavailable("down")) {
        Ok(SessionEnd::Reconnect(why)) => assert!(why.starts_with("opening the stream: ")),
        other => panic!("expected a reconnect, got {other:?}"),
    }
}

#[test]
fn the_first_message_must_be_a_welcome() {
    let welcome = pb::Welcome {
        worker_id: 4,
        heartbeat_interval_ms: 3,
        ..pb::Welcome::default()
    };
    let message = pb::ServerMessage {
        kind: Some(pb::server_message::Kind::Welcome(welcome.clone())),
    };
    let joined = join(Ok(Some(message))).unwrap().unwrap();
    assert_eq!(joined, welcome);
    assert_eq!(
        heartbeat_interval(&joined),
        MIN_HEARTBEAT,
        "raised to the floor"
    );
    assert!(matches!(
        join(Ok(None)),
        Ok(Err(SessionEnd::Reconnect(why))) if why.starts_with("expected a welcome")
    ));
    assert!(join(Err(Status::unauthenticated("no"))).is_err());
}

#[test]
fn inbound_messages_are_tasks_an_end_or_ignored() {
    use pb::server_message::Kind;
    let tasks = pb::ServerMessage {
        kind: Some(Kind::Tasks(pb::TaskBatch {
            tasks: vec![task(1), task(2)],
        })),
    };
    assert!(matches!(receive(Ok(Some(tasks))), Ok(Received::Tasks(t)) if t.len() == 2));
    let goodbye = pb::ServerMessage {
        kind: Some(Kind::Goodbye(pb::Goodbye {
            reason: "shutting down".into(),
        })),
    };
    assert!(matches!(
        receive(Ok(Some(goodbye))),
        Ok(Received::Ended(SessionEnd::Reconnect(why))) if why.ends_with("shutting down")
    ));
    assert!(matches!(
        receive(Ok(Some(pb::ServerMessage { kind: None }))),
        Ok(Received::Ignored(_))
    ));
    assert!(matches!(receive(Ok(None)), Ok(Received::Ended(_))));
    assert!(matches!(
        receive(Err(Status::internal("reset"))),
        Ok(Received::Ended(SessionEnd::Reconnect(_)))
    ));
    assert!(receive(Err(Status::permission_denied("no"))).is_err());
}

#[test]
fn hello_announces_the_protocol_name_and_capacity() {
    match hello("w", usize::MAX).kind {
        Some(pb::worker_message::Kind::Hello(h)) => {
            assert_eq!((h.protocol, h.worker_name.as_str()), (pb::PROTOCOL, "w"));
            assert_eq!(h.capacity, u32::MAX, "saturated");
        }
        other => panic!("expected a hello, got {other:?}"),
    }
}

/// One event of a random session.
#[derive(Clone, Debug)]
enum Event {
    /// The server sends task `id` (possibly again).
    Task { id: u64, genome: bool },
    /// The `nth` job handed to the threads finishes (possibly again).
    Finish { nth: usize },
    /// The connection ends and a new session begins.
    Reconnect,
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        4 => (0u64..12, prop::bool::weighted(0.9)).prop_map(|(id, genome)| Event::Task { id, genome }),
        4 => (0usize..64).prop_map(|nth| Event::Finish { nth }),
        1 => Just(Event::Reconnect),
    ]
}

proptest! {
    /// Whatever the order of tasks, duplicates, results and reconnections, each task a
    /// session takes is answered exactly once, by a result, an error or a release; a task
    /// sent twice runs once; and the counters add up.
    #[test]
    fn every_task_taken_is_answered_exactly_once(events in prop::collection::vec(event(), 1..80)) {
        let mut state = state();
        let mut session = state.begin();
        let mut jobs: Vec<Job> = Vec::new();
        // The model, per session: the tasks taken (once per admission), those held, and
        // how each was answered (by a result, an error or a release).
        let mut taken: Vec<u64> = Vec::new();
        let mut held: HashSet<u64> = HashSet::new();
        let mut answered: Vec<u64> = Vec::new();
        let (mut sent, mut released, mut sessions) = (0u64, 0u64, 1u64);
        let mut events = events;
        events.push(Event::Reconnect);
        for event in events {
            match event {
                Event::Task { id, genome } => {
                    let t = pb::Task { genome: if genome { task(id).genome } else { None }, ..task(id) };
                    let admission = state.admit(&mut session, t);
                    prop_assert_eq!(held.contains(&id), matches!(admission, Admission::Duplicate));
                    let prepared = match admission {
                        Admission::Duplicate => continue,
                        Admission::Ready(p) => p,
                        Admission::NeedsContext(p) => state.context_fetched(&mut session, p, Ok(probe_context())),
                    };
                    taken.push(id);
                    match prepared {
                        Prepared::Run(job) => {
                            held.insert(id);
                            jobs.push(job);
                        }
                        Prepared::Reject { task_id, .. } => answered.push(task_id),
                    }
                }
                Event::Finish { nth } => if !jobs.is_empty() {
                    let job = &jobs[nth % jobs.len()];
                    if let Some(result) = session.finished(done(job)) {
                        prop_assert_eq!(job.epoch, session.epoch());
                        prop_assert!(held.remove(&result.task_id));
                        answered.push(result.task_id);
                        session.sent(1);
                        sent += 1;
                    }
                },
                Event::Reconnect => {
                    state.end(&session);
                    let handed_back = session.release();
                    prop_assert_eq!(handed_back.len(), held.len());
                    released += handed_back.len() as u64;
                    answered.extend(handed_back);
                    answered.sort_unstable();
                    taken.sort_unstable();
                    prop_assert_eq!(&answered, &taken);
                    answered.clear();
                    taken.clear();
                    held.clear();
                    session = state.begin();
                    sessions += 1;
                }
            }
        }
        state.released(released);
        prop_assert_eq!(state.summary(), WorkerSummary { results_sent: sent, sessions, released });
    }
}
