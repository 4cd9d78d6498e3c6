use super::*;
use proptest::prelude::*;

fn settings(max_attempts: u32) -> SchedulerSettings {
    SchedulerSettings {
        lease_timeout: Duration::from_secs(10),
        max_task_time: Duration::from_secs(100),
        max_attempts,
    }
}

/// The result a worker computes for a payload: a pure function of it.
fn eval(p: u32) -> u64 {
    u64::from(p) * 7 + 1
}

#[test]
fn tasks_are_leased_in_order_and_results_kept_in_order() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
    let w = s.add_worker();
    let b = s.submit(vec![10, 20, 30]);
    let leases = s.lease(w, 2, t0);
    assert_eq!(
        leases.iter().map(|l| l.payload).collect::<Vec<_>>(),
        [10, 20]
    );
    assert_eq!(leases[0].attempt, 1);
    assert_eq!(leases[0].deadline, t0 + Duration::from_secs(10));
    // Complete out of order.
    assert_eq!(
        s.complete(w, leases[1].task, eval(20)),
        Completion::Accepted
    );
    let third = s.lease(w, 5, t0);
    assert_eq!(third.len(), 1);
    assert_eq!(s.complete(w, third[0].task, eval(30)), Completion::Accepted);
    assert!(s.take_results(b).is_none(), "unfinished batch");
    assert_eq!(
        s.complete(w, leases[0].task, eval(10)),
        Completion::Accepted
    );
    assert_eq!(
        s.take_results(b).unwrap(),
        vec![
            TaskResult::Done(eval(10)),
            TaskResult::Done(eval(20)),
            TaskResult::Done(eval(30))
        ]
    );
}

#[test]
fn duplicates_and_strangers_are_dropped() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
    let (w1, w2) = (s.add_worker(), s.add_worker());
    let b = s.submit(vec![1]);
    let l = s.lease(w1, 1, t0).pop().unwrap();
    assert_eq!(s.complete(w2, l.task, 99), Completion::NotLeasedToWorker);
    assert_eq!(s.complete(w1, l.task, eval(1)), Completion::Accepted);
    assert_eq!(s.complete(w1, l.task, eval(1)), Completion::Duplicate);
    assert_eq!(
        s.complete(w1, TaskId::from_wire(12345), 0),
        Completion::UnknownTask
    );
    assert_eq!(s.take_results(b).unwrap(), vec![TaskResult::Done(eval(1))]);
}

#[test]
fn an_expired_lease_is_redispatched_and_the_late_result_still_counts_once() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
    let (slow, fast) = (s.add_worker(), s.add_worker());
    let b = s.submit(vec![5]);
    let l1 = s.lease(slow, 1, t0).pop().unwrap();
    assert!(s.expire(t0 + Duration::from_secs(9)).is_empty());
    let lost = s.expire(t0 + Duration::from_secs(10));
    assert_eq!(
        lost,
        vec![LostLease {
            task: l1.task,
            worker: slow,
            requeued: true
        }]
    );
    // The slow worker is suspect now: it gets nothing until it shows a sign of life.
    assert!(s.lease(slow, 1, t0 + Duration::from_secs(10)).is_empty());
    let l2 = s
        .lease(fast, 1, t0 + Duration::from_secs(10))
        .pop()
        .unwrap();
    assert_eq!((l2.task, l2.attempt), (l1.task, 2));
    // The slow worker's late result wins; the fast one's is a duplicate.
    assert_eq!(s.complete(slow, l1.task, eval(5)), Completion::Accepted);
    assert_eq!(s.complete(fast, l2.task, eval(5)), Completion::Duplicate);
    assert_eq!(s.outstanding(fast), 0);
    assert_eq!(s.take_results(b).unwrap(), vec![TaskResult::Done(eval(5))]);
}

#[test]
fn heartbeats_renew_leases_up_to_the_task_time_limit() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
    let w = s.add_worker();
    s.submit(vec![1]);
    s.lease(w, 1, t0);
    for k in 1..=9 {
        let now = t0 + Duration::from_secs(9 * k);
        s.heartbeat(w, now);
        assert!(s.expire(now).is_empty(), "renewed at {k}");
    }
    // Renewals stop at max_task_time (100 s).
    s.heartbeat(w, t0 + Duration::from_secs(95));
    assert_eq!(s.next_deadline(), Some(t0 + Duration::from_secs(100)));
    assert_eq!(s.expire(t0 + Duration::from_secs(100)).len(), 1);
}

#[test]
fn the_retry_limit_fails_a_task_with_its_reason() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(2));
    let b = s.submit(vec![1]);
    let w1 = s.add_worker();
    s.lease(w1, 1, t0);
    assert!(s.remove_worker(w1)[0].requeued);
    let w2 = s.add_worker();
    let l = s.lease(w2, 1, t0).pop().unwrap();
    assert_eq!(l.attempt, 2);
    let lost = s.report_error(w2, l.task, "context missing").unwrap();
    assert!(!lost.requeued);
    match &s.take_results(b).unwrap()[0] {
        TaskResult::Failed { reason } => {
            assert!(reason.contains("2 attempts"), "{reason}");
            assert!(reason.contains("context missing"), "{reason}");
        }
        other => panic!("expected a failure, got {other:?}"),
    }
}

#[test]
fn released_leases_do_not_count_as_attempts() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(1));
    let b = s.submit(vec![1, 2]);
    let w = s.add_worker();
    let leases = s.lease(w, 2, t0);
    let ids: Vec<TaskId> = leases.iter().map(|l| l.task).collect();
    assert_eq!(s.release(w, &ids), 2);
    assert_eq!(s.release(w, &ids), 0, "no longer held");
    let again = s.lease(w, 2, t0);
    assert_eq!(again.iter().map(|l| l.attempt).collect::<Vec<_>>(), [1, 1]);
    assert_eq!(
        again.iter().map(|l| l.payload).collect::<Vec<_>>(),
        [1, 2],
        "order kept"
    );
    for l in again {
        s.complete(w, l.task, eval(l.payload));
    }
    assert_eq!(s.progress(b).unwrap().finished, 2);
}

#[test]
fn a_cancelled_batch_leaves_nothing_behind() {
    let t0 = Instant::now();
    let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
    let w = s.add_worker();
    let b = s.submit(vec![1, 2, 3]);
    let l = s.lease(w, 1, t0).pop().unwrap();
    s.cancel(b);
    assert_eq!(s.queued(), 0);
    assert_eq!(s.outstanding(w), 0);
    assert_eq!(s.complete(w, l.task, 0), Completion::Duplicate);
    assert!(s.progress(b).is_none());
    let b2 = s.submit(vec![]);
    assert_eq!(s.take_results(b2), Some(vec![]));
}

/// One step of a random interleaving.
#[derive(Clone, Debug)]
enum Op {
    Submit(Vec<u32>),
    AddWorker,
    Lease {
        worker: usize,
        max: usize,
    },
    /// Complete the `nth` lease ever handed out (possibly again: a duplicate), from the
    /// worker it went to or from another.
    Complete {
        nth: usize,
        from_other: bool,
    },
    Error {
        nth: usize,
    },
    Release {
        worker: usize,
    },
    Disconnect {
        worker: usize,
    },
    Heartbeat {
        worker: usize,
    },
    Advance {
        secs: u64,
    },
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => prop::collection::vec(0u32..1000, 0..6).prop_map(Op::Submit),
        1 => Just(Op::AddWorker),
        4 => (0usize..8, 1usize..4).prop_map(|(worker, max)| Op::Lease { worker, max }),
        4 => (0usize..64, any::<bool>()).prop_map(|(nth, from_other)| Op::Complete { nth, from_other }),
        1 => (0usize..64).prop_map(|nth| Op::Error { nth }),
        1 => (0usize..8).prop_map(|worker| Op::Release { worker }),
        1 => (0usize..8).prop_map(|worker| Op::Disconnect { worker }),
        1 => (0usize..8).prop_map(|worker| Op::Heartbeat { worker }),
        1 => (1u64..15).prop_map(|secs| Op::Advance { secs }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Whatever the interleaving of leases, expiries, duplicates, errors, releases and
    /// disconnects, every task of every batch ends with exactly one result: the value its
    /// payload evaluates to, or a failure only once its attempts were used up.
    #[test]
    fn every_task_gets_exactly_one_result(ops in prop::collection::vec(op(), 1..120), max_attempts in 1u32..4) {
        let t0 = Instant::now();
        let mut now = t0;
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(max_attempts));
        let mut workers: Vec<WorkerId> = vec![s.add_worker()];
        let mut batches: Vec<(BatchId, Vec<u32>)> = Vec::new();
        let mut handed: Vec<(WorkerId, Lease<u32>)> = Vec::new();
        let mut accepted: HashMap<TaskId, usize> = HashMap::new();
        let pick = |ws: &Vec<WorkerId>, i: usize| ws.get(i % ws.len().max(1)).copied();
        for op in ops {
            match op {
                Op::Submit(p) => { let b = s.submit(p.clone()); batches.push((b, p)); }
                Op::AddWorker => workers.push(s.add_worker()),
                Op::Lease { worker, max } => if let Some(w) = pick(&workers, worker) {
                    for l in s.lease(w, max, now) {
                        prop_assert!(l.attempt <= max_attempts);
                        handed.push((w, l));
                    }
                },
                Op::Complete { nth, from_other } => if !handed.is_empty() {
                    let (w, l) = handed[nth % handed.len()].clone();
                    let from = if from_other { workers.iter().copied().find(|&x| x != w).unwrap_or(w) } else { w };
                    if s.complete(from, l.task, eval(l.payload)) == Completion::Accepted {
                        *accepted.entry(l.task).or_default() += 1;
                    }
                },
                Op::Error { nth } => if !handed.is_empty() {
                    let (w, l) = handed[nth % handed.len()].clone();
                    s.report_error(w, l.task, "boom");
                },
                Op::Release { worker } => if let Some(w) = pick(&workers, worker) {
                    let held: Vec<TaskId> = handed.iter().filter(|(x, _)| *x == w).map(|(_, l)| l.task).collect();
                    s.release(w, &held);
                },
                Op::Disconnect { worker } => if workers.len() > 1 {
                    let w = workers.remove(worker % workers.len());
                    s.remove_worker(w);
                },
                Op::Heartbeat { worker } => if let Some(w) = pick(&workers, worker) { s.heartbeat(w, now); },
                Op::Advance { secs } => { now += Duration::from_secs(secs); s.expire(now); }
            }
        }
        // Drain: a fresh, reliable worker finishes whatever is left, while the leases still
        // held by the others run out.
        let closer = s.add_worker();
        loop {
            let leases = s.lease(closer, 16, now);
            if leases.is_empty() {
                match s.next_deadline() {
                    Some(d) => { now = now.max(d); s.expire(now); s.heartbeat(closer, now); continue; }
                    None => break,
                }
            }
            for l in leases {
                if s.complete(closer, l.task, eval(l.payload)) == Completion::Accepted {
                    *accepted.entry(l.task).or_default() += 1;
                }
            }
        }
        prop_assert_eq!(s.queued(), 0);
        prop_assert!(accepted.values().all(|&n| n == 1), "a task accepted twice");
        for (b, payloads) in batches {
            let results = s.take_results(b);
            prop_assert!(results.is_some(), "batch {} unfinished", b);
            let results = results.unwrap();
            prop_assert_eq!(results.len(), payloads.len());
            for (r, p) in results.iter().zip(&payloads) {
                match r {
                    TaskResult::Done(v) => prop_assert_eq!(*v, eval(*p)),
                    TaskResult::Failed { reason } => prop_assert!(
                        reason.contains(&format!("after {max_attempts} attempts")), "{}", reason),
                }
            }
        }
    }
}
