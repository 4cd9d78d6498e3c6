//! The live dashboard of `evolve --dashboard ADDR` and `experiment --dashboard ADDR`: one web
//! page at `/` that updates itself from a server-sent event stream, the JSON API behind it, and
//! `/metrics` in the Prometheus text format. Read-only: nothing here changes the run.
//!
//! ```text
//! GET /                      the page (HTML, CSS and a small script, all in this binary)
//! GET /api/state             the run, its trials and cells, the best controller, the workers
//!                            and the last events (JSON)
//! GET /api/curve?trial=L     one trial's curve: best, best so far, mean per generation
//! GET /api/events            server-sent events: `update` with the state, the new curve
//!                            points and the new events
//! GET /api/best.svg?trial=L  the fittest controller's phase field, drawn as `render` draws it
//!                            (the leading trial's without `trial`)
//! GET /api/cppn.svg?trial=L  its CPPN as a graph (NEAT, HyperNEAT)
//! GET /metrics               Prometheus text
//! ```
//!
//! With a token (`--dashboard-token`), every request must carry it, as `Authorization: Bearer T`
//! or `?token=T` (the page passes on the one in its own address). A slow or hostile client
//! cannot slow the run or grow memory without bound: the run's threads only record into the
//! [`board::Board`] under a short lock; each event stream holds a cursor, not a queue, and is
//! written only as fast as its client reads; streams and requests in flight are capped.

pub mod board;
pub mod graph;
mod http;

use std::net::SocketAddr;
use std::sync::Arc;

use anyhow::Context;
use bha_sim::SimSettings;

pub use board::{Board, RunInfo, TrialPlan};
pub use http::{MAX_REQUESTS, MAX_STREAMS};

use crate::coordinator::TelemetryView;

/// Where and how the dashboard is served.
#[derive(Clone, Debug)]
pub struct DashboardSettings {
    /// The address to bind (port 0 picks a free one).
    pub addr: SocketAddr,
    /// The token every request must carry (required off loopback).
    pub token: Option<String>,
}

impl DashboardSettings {
    /// Reads `--dashboard` (`HOST:PORT`, or a bare port for `127.0.0.1:PORT`) and the token;
    /// a non-loopback address without a token is refused.
    pub fn parse(addr: &str, token: Option<String>) -> anyhow::Result<DashboardSettings> {
        let addr = match addr.parse::<u16>() {
            Ok(port) => SocketAddr::from(([127, 0, 0, 1], port)),
            Err(_) => {
                use std::net::ToSocketAddrs;
                addr.to_socket_addrs()
                    .ok()
                    .and_then(|mut a| a.next())
                    .with_context(|| {
                        format!(
                            "--dashboard {addr}: not a port (8080) or an address like \
                             127.0.0.1:8080"
                        )
                    })?
            }
        };
        let token = token.filter(|t| !t.trim().is_empty());
        if !addr.ip().is_loopback() && token.is_none() {
            anyhow::bail!(
                "--dashboard {addr} is not a loopback address: it needs --dashboard-token \
                 (or BHA_DASHBOARD_TOKEN), so that only those who hold it can watch the run"
            );
        }
        Ok(DashboardSettings { addr, token })
    }
}

/// What the handlers share.
pub(crate) struct Shared {
    pub board: Arc<Board>,
    pub telemetry: TelemetryView,
    pub token: Option<Arc<str>>,
    pub simulation: SimSettings,
    pub limits: http::Limits,
    pub pictures: http::PictureCache,
}

/// Serves the dashboard for `board` on `runtime` until the coordinator stops; returns the bound
/// address.
pub fn serve(
    runtime: &tokio::runtime::Handle,
    settings: &DashboardSettings,
    board: Arc<Board>,
    telemetry: TelemetryView,
    simulation: SimSettings,
) -> anyhow::Result<SocketAddr> {
    let listener = runtime
        .block_on(tokio::net::TcpListener::bind(settings.addr))
        .with_context(|| format!("--dashboard {}: cannot listen", settings.addr))?;
    let addr = listener
        .local_addr()
        .context("the dashboard's bound address")?;
    let shared = Arc::new(Shared {
        board,
        telemetry: telemetry.clone(),
        token: settings.token.as_deref().map(Arc::from),
        simulation,
        limits: http::Limits::default(),
        pictures: http::PictureCache::default(),
    });
    let app = http::router(shared);
    runtime.spawn(async move {
        let stopped = async move { telemetry.stopped().await };
        if let Err(e) = axum::serve(listener, app)
            .with_graceful_shutdown(stopped)
            .await
        {
            tracing::warn!("the dashboard stopped: {e}");
        }
    });
    Ok(addr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_port_is_loopback_and_other_addresses_need_a_token() {
        let s = DashboardSettings::parse("8080", None).unwrap();
        assert_eq!(s.addr, "127.0.0.1:8080".parse().unwrap());
        assert!(DashboardSettings::parse("127.0.0.1:0", None).is_ok());
        let e = DashboardSettings::parse("0.0.0.0:8080", None).unwrap_err();
        assert!(e.to_string().contains("--dashboard-token"), "{e}");
        assert!(DashboardSettings::parse("0.0.0.0:8080", Some("  ".into())).is_err());
        assert!(DashboardSettings::parse("0.0.0.0:8080", Some("t".into())).is_ok());
        let e = DashboardSettings::parse("nowhere:port", None).unwrap_err();
        assert!(e.to_string().contains("--dashboard nowhere:port"), "{e}");
    }
}
