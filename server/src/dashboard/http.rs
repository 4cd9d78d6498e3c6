//! The dashboard's routes: the page, the JSON API, the event stream, the pictures, `/metrics`.

use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::extract::{Query, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use bha_lab::figures::actuator;
use bha_lab::run::pictures::phase_field_options;
use futures_util::stream::{self, Stream};
use serde::{Deserialize, Serialize};

use super::board::{cppn_of, Snapshot, TrialPoint};
use super::graph::cppn_svg;
use super::Shared;
use crate::coordinator::auth::constant_time_eq;
use crate::coordinator::telemetry::{Event as LogEvent, WorkerView};

/// Event streams open at once; more are refused with 503.
pub const MAX_STREAMS: usize = 32;
/// Other requests in flight at once; more are refused with 503.
pub const MAX_REQUESTS: usize = 64;
/// Most curve points and most log events one stream message carries (the rest follow).
const MAX_POINTS_PER_MESSAGE: usize = 2000;
const MAX_EVENTS_PER_MESSAGE: usize = 200;
/// Events in `/api/state`.
const EVENTS_IN_STATE: usize = 100;
/// How often a stream looks for news, and the longest it stays silent.
const STREAM_TICK: Duration = Duration::from_millis(250);
const STREAM_HEARTBEAT: Duration = Duration::from_secs(1);
/// Pictures kept rendered.
const PICTURES_KEPT: usize = 16;

const PAGE: &str = include_str!("page.html");

/// The caps on what clients may hold at once.
#[derive(Default)]
pub(crate) struct Limits {
    streams: Arc<AtomicUsize>,
    requests: Arc<AtomicUsize>,
}

/// Holds one of a counter's places until dropped.
struct Place(Arc<AtomicUsize>);

impl Place {
    fn take(count: &Arc<AtomicUsize>, max: usize) -> Option<Place> {
        count
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < max).then_some(n + 1)
            })
            .ok()
            .map(|_| Place(Arc::clone(count)))
    }
}

impl Drop for Place {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Which picture: its trial, the controller's version, and the kind (`phase`, `cppn`).
type PictureKey = (String, u64, &'static str);

/// Rendered pictures by [`PictureKey`].
#[derive(Default)]
pub(crate) struct PictureCache(Mutex<HashMap<PictureKey, Arc<String>>>);

impl PictureCache {
    fn get(&self, key: &PictureKey) -> Option<Arc<String>> {
        self.0
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(key)
            .cloned()
    }

    fn put(&self, key: PictureKey, svg: Arc<String>) {
        let mut map = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if map.len() >= PICTURES_KEPT {
            map.clear();
        }
        map.insert(key, svg);
    }
}

pub(crate) fn router(shared: Arc<Shared>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/api/state", get(state))
        .route("/api/curve", get(curve))
        .route("/api/events", get(events))
        .route("/api/best.svg", get(best_svg))
        .route("/api/cppn.svg", get(cppn))
        .route("/metrics", get(metrics))
        .layer(middleware::from_fn_with_state(Arc::clone(&shared), guard))
        .with_state(shared)
}

fn refuse(status: StatusCode, why: &str) -> Response {
    (status, format!("{why}\n")).into_response()
}

/// The token check and the cap on requests in flight (event streams have their own cap).
async fn guard(State(shared): State<Arc<Shared>>, request: Request, next: Next) -> Response {
    if let Some(expected) = &shared.token {
        let bearer = request
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .map(str::to_string);
        let query = request.uri().query().and_then(|q| {
            q.split('&')
                .find_map(|kv| kv.strip_prefix("token="))
                .map(percent_decode)
        });
        let presented = bearer.or(query);
        let ok = presented.is_some_and(|t| constant_time_eq(t.as_bytes(), expected.as_bytes()));
        if !ok {
            return refuse(
                StatusCode::UNAUTHORIZED,
                "this dashboard needs its token: Authorization: Bearer T, or ?token=T",
            );
        }
    }
    if request.uri().path() == "/api/events" {
        return next.run(request).await;
    }
    let Some(_place) = Place::take(&shared.limits.requests, MAX_REQUESTS) else {
        return refuse(StatusCode::SERVICE_UNAVAILABLE, "too many requests at once");
    };
    next.run(request).await
}

/// `%XX` and `+` decoding of a query value (a malformed escape is kept as it is).
fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let escaped = (bytes[i] == b'%')
            .then(|| text.get(i + 1..i + 3))
            .flatten()
            .and_then(|hex| u8::from_str_radix(hex, 16).ok());
        match (bytes[i], escaped) {
            (_, Some(b)) => {
                out.push(b);
                i += 3;
            }
            (b'+', None) => {
                out.push(b' ');
                i += 1;
            }
            (b, None) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The page, with the run as it stands now inlined (so that it shows the run at once, before
/// its event stream delivers the first update).
async fn page(State(shared): State<Arc<Shared>>) -> Response {
    let initial = first_update(&shared);
    let json = serde_json::to_string(&initial)
        .unwrap_or_else(|_| "null".into())
        // Inside a <script> element, "</" would end it.
        .replace("</", "<\\/");
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        PAGE.replacen(INITIAL_MARK, &json, 1),
    )
        .into_response()
}

/// Where the page takes its inlined first update.
const INITIAL_MARK: &str = "/*INITIAL_UPDATE*/null";

/// What a new event stream would send first: the state, the last events, the first points.
fn first_update(shared: &Shared) -> Update {
    let last = shared.telemetry.last_event();
    Update {
        state: state_body(
            shared,
            last.saturating_sub(EVENTS_IN_STATE as u64),
            EVENTS_IN_STATE,
        ),
        new_points: shared.board.points_after(0, MAX_POINTS_PER_MESSAGE),
        first_point: 0,
    }
}

/// `/api/state`: the run, the workers and the last events.
#[derive(Serialize)]
struct StateBody {
    #[serde(flatten)]
    snapshot: Snapshot,
    workers: Vec<WorkerView>,
    events: Vec<LogEvent>,
}

fn state_body(shared: &Shared, events_after: u64, max_events: usize) -> StateBody {
    StateBody {
        snapshot: shared.board.snapshot(),
        workers: shared.telemetry.workers(),
        events: shared.telemetry.events_after(events_after, max_events),
    }
}

async fn state(State(shared): State<Arc<Shared>>) -> Json<StateBody> {
    let last = shared.telemetry.last_event();
    Json(state_body(
        &shared,
        last.saturating_sub(EVENTS_IN_STATE as u64),
        EVENTS_IN_STATE,
    ))
}

#[derive(Deserialize)]
struct TrialQuery {
    trial: Option<String>,
}

async fn curve(State(shared): State<Arc<Shared>>, Query(q): Query<TrialQuery>) -> Response {
    let Some(label) = q.trial else {
        return refuse(StatusCode::BAD_REQUEST, "?trial=LABEL is required");
    };
    match shared.board.curve(&label) {
        Some(points) => Json(points).into_response(),
        None => refuse(StatusCode::NOT_FOUND, &format!("no trial {label:?}")),
    }
}

/// One message of the event stream.
#[derive(Serialize)]
struct Update {
    #[serde(flatten)]
    state: StateBody,
    /// Curve points after the client's cursor, with the index of the first.
    new_points: Vec<TrialPoint>,
    first_point: usize,
}

/// Where one stream's client stands: what it was sent, not a queue of what it was not.
struct Cursor {
    shared: Arc<Shared>,
    points: usize,
    events: u64,
    last_sent: Option<Instant>,
    _place: Place,
}

async fn events(State(shared): State<Arc<Shared>>) -> Response {
    let Some(place) = Place::take(&shared.limits.streams, MAX_STREAMS) else {
        return refuse(
            StatusCode::SERVICE_UNAVAILABLE,
            "too many dashboard streams are open",
        );
    };
    let cursor = Cursor {
        shared,
        points: 0,
        events: 0,
        last_sent: None,
        _place: place,
    };
    let mut response = Sse::new(updates(cursor))
        .keep_alive(KeepAlive::new().interval(Duration::from_secs(15)))
        .into_response();
    response
        .headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    response
}

/// The stream of one client: an `update` as soon as there are new curve points or events (at
/// most every [`STREAM_TICK`]), and at least every [`STREAM_HEARTBEAT`]. It is polled only as
/// fast as the client reads, so a client that never reads holds one message, not a backlog.
fn updates(cursor: Cursor) -> impl Stream<Item = Result<Event, Infallible>> {
    stream::unfold(cursor, |mut c| async move {
        loop {
            if let Some(at) = c.last_sent {
                tokio::select! {
                    _ = tokio::time::sleep(STREAM_TICK) => {}
                    _ = c.shared.telemetry.stopped() => return None,
                }
                let news = c.shared.board.points_after_count(c.points) > 0
                    || c.shared.telemetry.last_event() > c.events;
                if !news && at.elapsed() < STREAM_HEARTBEAT {
                    continue;
                }
            }
            let body = state_body(&c.shared, c.events, MAX_EVENTS_PER_MESSAGE);
            if let Some(last) = body.events.last() {
                c.events = last.seq;
            }
            let new_points = c
                .shared
                .board
                .points_after(c.points, MAX_POINTS_PER_MESSAGE);
            let first_point = c.points;
            c.points += new_points.len();
            c.last_sent = Some(Instant::now());
            let update = Update {
                state: body,
                new_points,
                first_point,
            };
            let event = Event::default()
                .event("update")
                .json_data(&update)
                .unwrap_or_else(|e| Event::default().event("error").data(e.to_string()));
            return Some((Ok(event), c));
        }
    })
}

/// A rendered picture (SVG), from the cache or drawn on a blocking thread.
async fn picture(
    shared: &Arc<Shared>,
    trial: Option<String>,
    kind: &'static str,
) -> Result<Arc<String>, Response> {
    let Some((label, best, morphology)) = shared.board.best(trial.as_deref()) else {
        return Err(refuse(
            StatusCode::NOT_FOUND,
            "no fittest controller yet (or no such trial)",
        ));
    };
    let key = (label, best.version, kind);
    if let Some(svg) = shared.pictures.get(&key) {
        return Ok(svg);
    }
    let simulation = shared.simulation.clone();
    let drawn = tokio::task::spawn_blocking(move || -> Result<String, String> {
        let c = &best.controller;
        match kind {
            "cppn" => {
                let genome = cppn_of(&c.genome).ok_or("this controller has no CPPN (GA)")?;
                let (inputs, outputs): (&[&str], &[&str]) = match &c.genome {
                    bha_eval::TaskGenome::HyperNeat { .. } => {
                        (&["x_src", "y_src", "x_dst", "y_dst"], &["weight"])
                    }
                    _ => (&["x", "y", "z", "material"], &["phase"]),
                };
                Ok(cppn_svg(genome, inputs, outputs))
            }
            _ => {
                let options = phase_field_options(
                    &morphology,
                    &simulation,
                    (800, 450, 14.0),
                    &morphology.name,
                );
                actuator::render(&morphology, &c.offsets, &options)
                    .and_then(|f| f.svg())
                    .map_err(|e| e.to_string())
            }
        }
    })
    .await;
    match drawn {
        Ok(Ok(svg)) => {
            let svg = Arc::new(svg);
            shared.pictures.put(key, Arc::clone(&svg));
            Ok(svg)
        }
        Ok(Err(why)) => Err(refuse(StatusCode::NOT_FOUND, &why)),
        Err(e) => Err(refuse(StatusCode::INTERNAL_SERVER_ERROR, &e.to_string())),
    }
}

fn svg_response(svg: Arc<String>) -> Response {
    (
        [
            (header::CONTENT_TYPE, "image/svg+xml"),
            (header::CACHE_CONTROL, "max-age=3600"),
        ],
        svg.as_str().to_string(),
    )
        .into_response()
}

async fn best_svg(State(shared): State<Arc<Shared>>, Query(q): Query<TrialQuery>) -> Response {
    match picture(&shared, q.trial, "phase").await {
        Ok(svg) => svg_response(svg),
        Err(r) => r,
    }
}

async fn cppn(State(shared): State<Arc<Shared>>, Query(q): Query<TrialQuery>) -> Response {
    match picture(&shared, q.trial, "cppn").await {
        Ok(svg) => svg_response(svg),
        Err(r) => r,
    }
}

/// `/metrics`: the counters and the histogram as they are, the gauges set now.
async fn metrics(State(shared): State<Arc<Shared>>, _headers: HeaderMap) -> Response {
    let m = shared.telemetry.metrics();
    let workers = shared.telemetry.workers();
    let connected: Vec<&WorkerView> = workers.iter().filter(|w| w.left.is_none()).collect();
    m.workers_connected.set(connected.len() as i64);
    m.leases_in_flight
        .set(connected.iter().map(|w| w.leases_in_flight as i64).sum());
    let snapshot = shared.board.snapshot();
    m.generations.set(snapshot.generations_done as i64);
    if let Some(best) = &snapshot.best {
        m.best_fitness.set(best.fitness);
    }
    let mut text = String::new();
    if let Err(e) = prometheus_client::encoding::text::encode(&mut text, &m.registry()) {
        return refuse(StatusCode::INTERNAL_SERVER_ERROR, &e.to_string());
    }
    (
        [(
            header::CONTENT_TYPE,
            "application/openmetrics-text; version=1.0.0; charset=utf-8",
        )],
        text,
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_values_are_percent_decoded() {
        assert_eq!(percent_decode("a%20b+c"), "a b c");
        assert_eq!(percent_decode("s3%2Fcret"), "s3/cret");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("%zz"), "%zz");
    }

    #[test]
    fn places_are_capped_and_given_back() {
        let count = Arc::new(AtomicUsize::new(0));
        let a = Place::take(&count, 2).unwrap();
        let _b = Place::take(&count, 2).unwrap();
        assert!(Place::take(&count, 2).is_none());
        drop(a);
        assert!(Place::take(&count, 2).is_some());
    }
}
