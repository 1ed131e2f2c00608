//! The service on Zenoh: one queryable answers every key of a server (`kinecorr/<id>/**`,
//! `docs/protocol.md`), a liveliness subscriber frees the sessions of clients that are gone, a
//! liveliness token announces the server, and leases are checked on a clock.

use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use kinecorr_protocol::keys;
use zenoh::Wait;

use crate::error::{Error, Result};
use crate::service::Service;

/// How often leases are checked, busy or idle.
const LEASE_CHECK: Duration = Duration::from_millis(200);

/// References built at once on threads of their own.
const MAX_BUILDS: usize = 4;

/// Serves `service` as server `id` on `session` until `stop` is set; `ready` runs once every
/// declaration is in place (the readiness line of `kinecorr serve`).
pub fn run(
    session: &zenoh::Session,
    id: &str,
    service: Service,
    stop: &AtomicBool,
    ready: impl FnOnce(),
) -> Result<()> {
    let capacity = service.capacity();
    let service = Arc::new(Mutex::new(service));
    // Requests are handled in the queryable's callback, in arrival order, one at a time (the
    // lock), so this thread is free to check leases on a clock, busy or idle.
    let handler = service.clone();
    let builds = Arc::new(AtomicUsize::new(0));
    let queryable = session
        .declare_queryable(keys::server(id))
        .callback(move |query| {
            let bytes = query
                .payload()
                .map(|p| p.to_bytes().into_owned())
                .unwrap_or_default();
            // A first Open of a new configuration builds its reference (hundreds of ms) on a
            // thread of its own: the callback runs on Zenoh's network thread (one, by
            // `net::LOW_LATENCY_RUNTIME`), which every other client's requests need meanwhile.
            // Past `MAX_BUILDS` builds at once (a client opening many new configurations),
            // `handle` builds on the spot instead, holding everyone up as it did before.
            let job = lock(&handler).reference_job(&bytes);
            let slot = || {
                let free = |n: usize| (n < MAX_BUILDS).then_some(n + 1);
                builds
                    .fetch_update(Ordering::SeqCst, Ordering::SeqCst, free)
                    .is_ok()
            };
            match job {
                Some(job) if slot() => {
                    let (handler, builds) = (handler.clone(), builds.clone());
                    std::thread::spawn(move || {
                        // A build that panics adds nothing: `handle` then meets the same
                        // panic under its guard and answers with an internal error.
                        let built = std::panic::catch_unwind(AssertUnwindSafe(|| job.build()));
                        lock(&handler).add_references(built.unwrap_or_default());
                        builds.fetch_sub(1, Ordering::SeqCst);
                        answer(&handler, &query, &bytes);
                    });
                }
                _ => answer(&handler, &query, &bytes),
            }
        })
        .wait()
        .map_err(|e| Error::zenoh(format!("declaring the queryable of server {id}"), e))?;
    // A client's liveliness token vanishes when it closes or dies: free its sessions then,
    // rather than when their lease runs out (the lease stays the fallback).
    let dropper = service.clone();
    let clients = session
        .liveliness()
        .declare_subscriber(keys::clients(id))
        .callback(move |sample| {
            if sample.kind() != zenoh::sample::SampleKind::Delete {
                return;
            }
            let client = sample.key_expr().as_str().rsplit('/').next();
            if let Some(client) = client.and_then(|c| c.parse::<u64>().ok()) {
                lock(&dropper).drop_client(client);
            }
        })
        .wait()
        .map_err(|e| {
            Error::zenoh(
                format!("declaring the liveliness subscriber of server {id}"),
                e,
            )
        })?;
    let token = session
        .liveliness()
        .declare_token(keys::announce(id, capacity))
        .wait()
        .map_err(|e| Error::zenoh(format!("declaring the announcement of server {id}"), e))?;
    ready();
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(LEASE_CHECK);
        lock(&service).expire();
    }
    tracing::info!("shutting down");
    drop((queryable, clients, token));
    Ok(())
}

/// The service, also after a panic elsewhere: `Service::handle` contains a request's panic and
/// leaves the service consistent, so a poisoned lock is taken over, not propagated.
fn lock(service: &Mutex<Service>) -> std::sync::MutexGuard<'_, Service> {
    service.lock().unwrap_or_else(|e| e.into_inner())
}

/// Handles one request and sends its reply.
fn answer(service: &Mutex<Service>, query: &zenoh::query::Query, bytes: &[u8]) {
    let reply = lock(service).handle(bytes);
    if let Err(e) = query.reply(query.key_expr().clone(), reply).wait() {
        tracing::warn!("reply failed: {e}");
    }
}
