//! CPU time for the benches (Linux `/proc`; `None` elsewhere, and the benches fall back to wall
//! time): unlike wall time it is not inflated when other processes share the cores.

use std::time::{Duration, Instant};

/// This thread's CPU time, from `/proc/thread-self/schedstat` (ns resolution).
pub fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// User plus system CPU time of process `pid` (`self` for this one) and all its threads, those
/// that ended included, from `/proc/PID/stat` (10 ms resolution).
pub fn process_cpu_seconds(pid: &str) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line, 12 and 13 after the name.
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // The kernel's USER_HZ is 100 on every Linux configuration in practice.
    Some(ticks / 100.0)
}

/// A stopwatch of thread CPU time, or of wall time where CPU time is unavailable.
pub struct Stopwatch {
    wall: Instant,
    cpu: Option<Duration>,
}

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Stopwatch {
        Stopwatch {
            wall: Instant::now(),
            cpu: thread_cpu_time(),
        }
    }

    /// CPU time since the start (wall time if CPU time is unavailable).
    pub fn elapsed(&self) -> Duration {
        match (self.cpu, thread_cpu_time()) {
            (Some(start), Some(now)) => now.saturating_sub(start),
            _ => self.wall.elapsed(),
        }
    }

    /// Wall time since the start.
    pub fn wall(&self) -> Duration {
        self.wall.elapsed()
    }

    /// Whether the figures are CPU time.
    pub fn is_cpu_time(&self) -> bool {
        self.cpu.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work_and_a_process_has_some() {
        let Some(_) = thread_cpu_time() else {
            eprintln!("SKIPPED: no /proc/thread-self/schedstat here");
            return;
        };
        let clock = Stopwatch::start();
        let mut x = 0u64;
        while clock.wall() < Duration::from_millis(30) {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        assert!(clock.is_cpu_time());
        assert!(
            clock.elapsed() > Duration::from_millis(5),
            "{:?}",
            clock.elapsed()
        );
        assert!(process_cpu_seconds("self").is_some_and(|s| s >= 0.0));
        assert_eq!(process_cpu_seconds("no-such-process"), None);
    }
}
