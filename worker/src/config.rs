//! The settings of a remote worker.

use std::time::Duration;

use bha_proto::WireLimits;

use crate::error::WorkerError;

/// Settings of a remote worker.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// The server's URL, `http://HOST:PORT` (or `https://` with [`WorkerConfig::tls_ca_pem`]).
    pub server: String,
    /// The shared token, sent as `authorization: Bearer <token>`.
    pub token: Option<String>,
    /// Evaluation threads, at least 1.
    pub threads: usize,
    /// Tasks one thread takes at once, at least 1: those of one context are simulated together,
    /// one per SIMD lane of the batch engine (1: one at a time). The results are the same bits.
    pub batch: usize,
    /// Tasks held at once (running plus queued here); more than `threads × batch` hides the
    /// round trip.
    pub capacity: usize,
    /// PEM of the certificate authority that signed the server's certificate (turns TLS on).
    pub tls_ca_pem: Option<Vec<u8>>,
    /// Name the server's certificate must carry (default: the URL's host).
    pub tls_domain: Option<String>,
    /// Name shown in the server's logs.
    pub name: String,
    /// Limits on incoming genomes and contexts.
    pub limits: WireLimits,
    /// Largest message accepted or sent, in bytes.
    pub max_message_bytes: usize,
    /// First delay between connection attempts; doubles up to `max_backoff`.
    pub initial_backoff: Duration,
    /// Longest delay between connection attempts.
    pub max_backoff: Duration,
}

impl WorkerConfig {
    /// Defaults for a server URL: one thread per core, batches of the CPU's SIMD lanes
    /// ([`bha_sim::World::batch_lanes`]), capacity twice what the threads take at once, no token.
    pub fn new(server: impl Into<String>) -> Self {
        let threads = std::thread::available_parallelism().map_or(1, usize::from);
        let batch = bha_sim::World::batch_lanes();
        WorkerConfig {
            server: server.into(),
            token: None,
            threads,
            batch,
            capacity: WorkerConfig::default_capacity(threads, batch),
            tls_ca_pem: None,
            tls_domain: None,
            name: "bha-worker".into(),
            limits: WireLimits::default(),
            max_message_bytes: 64 << 20,
            initial_backoff: Duration::from_millis(100),
            max_backoff: Duration::from_secs(2),
        }
    }
}

impl WorkerConfig {
    /// Checks the settings that [`crate::run_worker`] needs.
    pub fn validate(&self) -> Result<(), WorkerError> {
        if self.threads == 0 {
            return Err(WorkerError::config("threads", "must be at least 1"));
        }
        if self.batch == 0 {
            return Err(WorkerError::config("batch", "must be at least 1"));
        }
        if self.capacity < self.threads {
            return Err(WorkerError::config(
                "capacity",
                format!(
                    "{} is below the thread count {}",
                    self.capacity, self.threads
                ),
            ));
        }
        Ok(())
    }

    /// The default capacity for `threads` threads taking `batch` tasks each: twice that, so a
    /// thread finds its next batch waiting while results travel.
    pub fn default_capacity(threads: usize, batch: usize) -> usize {
        2 * threads * batch
    }
}
