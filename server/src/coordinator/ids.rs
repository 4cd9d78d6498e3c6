//! The scheduler's identities: a task, a worker and a batch each have their own type, so one
//! cannot be passed where another is expected. On the wire (bha.v1) every id is a `u64`; the
//! service converts at that boundary with `from_wire`/`to_wire`.
//!
//! A worker and a task swapped is a compile error:
//!
//! ```compile_fail
//! use bha_server::coordinator::scheduler::{Scheduler, SchedulerSettings};
//! let mut s: Scheduler<u32, u64> = Scheduler::new(SchedulerSettings::default());
//! let worker = s.add_worker();
//! s.submit(vec![1]);
//! let task = s.lease(worker, 1, std::time::Instant::now())[0].task;
//! s.complete(task, worker, 7);
//! ```
//!
//! The same call with the arguments in order compiles:
//!
//! ```
//! use bha_server::coordinator::scheduler::{Completion, Scheduler, SchedulerSettings};
//! let mut s: Scheduler<u32, u64> = Scheduler::new(SchedulerSettings::default());
//! let worker = s.add_worker();
//! s.submit(vec![1]);
//! let task = s.lease(worker, 1, std::time::Instant::now())[0].task;
//! assert_eq!(s.complete(worker, task, 7), Completion::Accepted);
//! ```

use std::fmt;

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(u64);

        impl $name {
            /// The first id the scheduler hands out.
            pub(crate) const FIRST: $name = $name(1);

            /// The id as the wire carries it.
            pub fn to_wire(self) -> u64 {
                self.0
            }

            /// An id from the wire (it may name nothing: the scheduler checks).
            pub fn from_wire(id: u64) -> Self {
                $name(id)
            }

            /// The id handed out after this one.
            pub(crate) fn next(self) -> Self {
                $name(self.0 + 1)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

id_type!(
    /// Identifies a task, unique over the scheduler's lifetime.
    TaskId
);
id_type!(
    /// Identifies a worker (one connection, or one embedded worker).
    WorkerId
);
id_type!(
    /// Identifies a batch of tasks (one generation).
    BatchId
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_through_the_wire_and_print_as_numbers() {
        let task = TaskId::from_wire(42);
        assert_eq!(task.to_wire(), 42);
        assert_eq!(task.to_string(), "42");
        assert_eq!(WorkerId::FIRST.next().to_wire(), 2);
        assert!(BatchId::FIRST < BatchId::FIRST.next());
    }
}
