//! Connection admission and the accept loop: what keeps idle, slow and numerous sockets from
//! using up the server, so that the operator can always connect.
//!
//! - A connection that has sent no complete request head within [`REQUEST_TIMEOUT`] — the
//!   first request, the next one on a kept-alive connection, or the TLS handshake before it — is
//!   closed (hyper's header-read timeout, started whenever the connection waits for a request).
//! - Connections are capped per address ([`PER_ADDRESS`]) and in all ([`TOTAL`], lower where
//!   the descriptor limit is low). At a cap the new connection takes the place of the one (of
//!   that address, or of all) that has been quiet longest and is not a protocol session; a
//!   websocket session past its `hello` is never replaced.
//! - Sessions are capped too ([`SESSIONS_PER_ADDRESS`], [`SESSIONS_TOTAL`]), below the
//!   connection caps, so there is always a place to take: a viewer over a cap is refused with
//!   `too_many_sessions`; the operator (one at a time, by token) never is.
//! - The descriptor limit is raised to the hard limit at start ([`raise_descriptor_limit`]).

use std::collections::HashMap;
use std::convert::Infallible;
use std::net::{IpAddr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::Router;
use axum::extract::ConnectInfo;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::net::TcpListener;
use tokio::sync::Notify;
use tokio_rustls::TlsAcceptor;
use tower_service::Service;

/// How long a connection may take to send a complete request head (or finish its TLS
/// handshake) once it waits for one.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(10);
/// Open connections from one address.
pub const PER_ADDRESS: usize = 96;
/// Open connections in all (at most half the descriptor limit).
pub const TOTAL: usize = 512;
/// Protocol sessions (websockets past `hello`) from one address: the soak test's 50 viewers
/// and an operator fit, and a third of [`PER_ADDRESS`] stays free to take.
pub const SESSIONS_PER_ADDRESS: usize = 64;
/// Protocol sessions in all.
pub const SESSIONS_TOTAL: usize = 256;

/// One open connection, as the table sees it.
struct Open {
    ip: IpAddr,
    /// When it last began a request (or opened): the quietest is replaced first.
    active: Instant,
    /// A protocol session past `hello`: never replaced.
    session: bool,
    /// Told when it is replaced.
    close: Arc<Notify>,
}

/// Every open connection.
struct Table {
    next: u64,
    open: HashMap<u64, Open>,
}

/// The caps in force and the table of open connections.
pub struct Connections {
    total: usize,
    table: Mutex<Table>,
}

impl Connections {
    /// Caps of [`TOTAL`], or half of `descriptor_limit` where that is lower.
    pub fn new(descriptor_limit: u64) -> Arc<Connections> {
        let half = usize::try_from(descriptor_limit / 2).unwrap_or(usize::MAX);
        Arc::new(Connections {
            total: TOTAL.min(half).max(1),
            table: Mutex::new(Table { next: 0, open: HashMap::new() }),
        })
    }

    /// The cap on all connections in force.
    pub fn total_cap(&self) -> usize {
        self.total
    }

    fn table(&self) -> std::sync::MutexGuard<'_, Table> {
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Give a new connection from `ip` its place, replacing the quietest non-session where a
    /// cap is reached; `None` when every place is a session's.
    pub fn admit(self: &Arc<Self>, ip: IpAddr) -> Option<Slot> {
        let mut table = self.table();
        if table.open.values().filter(|o| o.ip == ip).count() >= PER_ADDRESS && !table.replace_quietest(Some(ip)) {
            return None;
        }
        if table.open.len() >= self.total && !table.replace_quietest(None) {
            return None;
        }
        let id = table.next;
        table.next += 1;
        let close = Arc::new(Notify::new());
        table.open.insert(id, Open { ip, active: Instant::now(), session: false, close: close.clone() });
        Some(Slot(Arc::new(SlotInner { id, connections: self.clone(), close })))
    }

    /// How many connections are open (for `/healthz`).
    pub fn open(&self) -> usize {
        self.table().open.len()
    }
}

impl Table {
    /// Close the non-session connection (of `ip`, or of anyone) that began a request longest
    /// ago; `false` when there is none.
    fn replace_quietest(&mut self, ip: Option<IpAddr>) -> bool {
        let quietest = self
            .open
            .iter()
            .filter(|(_, o)| !o.session && ip.is_none_or(|ip| o.ip == ip))
            .min_by_key(|(_, o)| o.active)
            .map(|(id, _)| *id);
        match quietest.and_then(|id| self.open.remove(&id)) {
            Some(open) => {
                open.close.notify_one();
                true
            }
            None => false,
        }
    }
}

/// A connection's place in the table, freed when the last clone is dropped. Requests carry
/// it in their extensions, so that a websocket session can hold it for its life.
#[derive(Clone)]
pub struct Slot(Arc<SlotInner>);

struct SlotInner {
    id: u64,
    connections: Arc<Connections>,
    close: Arc<Notify>,
}

impl Drop for SlotInner {
    fn drop(&mut self) {
        self.connections.table().open.remove(&self.id);
    }
}

impl Slot {
    /// A request began: the connection is not idle.
    fn touch(&self) {
        if let Some(open) = self.0.connections.table().open.get_mut(&self.0.id) {
            open.active = Instant::now();
        }
    }

    /// Mark the connection a protocol session (never replaced). `false`, and nothing marked,
    /// when a session cap is reached, unless `always` (the operator).
    pub fn become_session(&self, always: bool) -> bool {
        let mut table = self.0.connections.table();
        let Some(ip) = table.open.get(&self.0.id).map(|o| o.ip) else { return false };
        let sessions = || table.open.values().filter(|o| o.session);
        let full =
            sessions().count() >= SESSIONS_TOTAL || sessions().filter(|o| o.ip == ip).count() >= SESSIONS_PER_ADDRESS;
        if full && !always {
            return false;
        }
        if let Some(open) = table.open.get_mut(&self.0.id) {
            open.session = true;
        }
        true
    }

    /// Resolves when the connection was replaced by a newer one.
    pub async fn replaced(&self) {
        self.0.close.notified().await;
    }
}

/// Raise this process's soft limit on open descriptors to its hard limit; the limit in force
/// afterwards (the soft one as it was, where it cannot be raised).
pub fn raise_descriptor_limit() -> u64 {
    let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit and setrlimit only read and write the struct passed.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) != 0 {
            return 1024;
        }
        let before = limit.rlim_cur;
        limit.rlim_cur = limit.rlim_max;
        if libc::setrlimit(libc::RLIMIT_NOFILE, &limit) != 0 {
            return before;
        }
    }
    limit.rlim_cur
}

/// Accept connections on `listener` and serve `router` on each (over TLS with `tls`), within
/// the caps of `connections`. Runs until the task is dropped.
pub async fn serve(listener: TcpListener, router: Router, tls: Option<TlsAcceptor>, connections: Arc<Connections>) {
    loop {
        let (mut tcp, peer) = match listener.accept().await {
            Ok(accepted) => accepted,
            Err(e) => {
                // Out of descriptors, mostly: wait for some to close.
                tracing::warn!("accept: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let Some(slot) = connections.admit(peer.ip()) else {
            // Debug only: a flood of these must not flood the log.
            tracing::debug!(%peer, "connection refused: every place is a session's");
            continue;
        };
        crate::app::tune_accepted(&mut tcp);
        let (router, tls) = (router.clone(), tls.clone());
        tokio::spawn(async move {
            let serving = async {
                match tls {
                    None => serve_http(tcp, peer, slot.clone(), router).await,
                    Some(acceptor) => match tokio::time::timeout(REQUEST_TIMEOUT, acceptor.accept(tcp)).await {
                        Ok(Ok(stream)) => serve_http(stream, peer, slot.clone(), router).await,
                        Ok(Err(e)) => tracing::info!(%peer, "TLS handshake failed: {e}"),
                        Err(_) => tracing::info!(%peer, "TLS handshake timed out"),
                    },
                }
            };
            tokio::select! {
                () = serving => {}
                () = slot.replaced() => tracing::debug!(%peer, "connection replaced by a newer one"),
            }
        });
    }
}

/// Serve HTTP/1.1 (and websocket upgrades) on one connection.
async fn serve_http<I>(io: I, peer: SocketAddr, slot: Slot, router: Router)
where
    I: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let service = hyper::service::service_fn(move |mut request: hyper::Request<Incoming>| {
        slot.touch();
        request.extensions_mut().insert(ConnectInfo(peer));
        request.extensions_mut().insert(slot.clone());
        let mut router = router.clone();
        async move { Ok::<_, Infallible>(router.call(request).await.unwrap_or_else(|never| match never {})) }
    });
    let connection = hyper::server::conn::http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(REQUEST_TIMEOUT)
        .serve_connection(TokioIo::new(io), service)
        .with_upgrades();
    if let Err(e) = connection.await {
        tracing::debug!(%peer, "connection ended: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ip(last: u8) -> IpAddr {
        IpAddr::from([127, 0, 0, last])
    }

    #[test]
    fn at_the_address_cap_the_quietest_non_session_is_replaced() {
        let connections = Connections::new(1 << 20);
        let slots: Vec<Slot> = (0..PER_ADDRESS).map(|_| connections.admit(ip(2)).unwrap()).collect();
        slots[0].become_session(false);
        slots[2].touch();
        let newest = connections.admit(ip(2)).unwrap();
        assert_eq!(connections.open(), PER_ADDRESS, "one replaced, not one more");
        let table = connections.table();
        assert!(table.open.contains_key(&slots[0].0.id), "the session stays");
        assert!(!table.open.contains_key(&slots[1].0.id), "the quietest went");
        assert!(table.open.contains_key(&slots[2].0.id) && table.open.contains_key(&newest.0.id));
        drop(table);
        assert!(connections.admit(ip(3)).is_some(), "another address has its own places");
    }

    #[test]
    fn sessions_are_capped_below_the_connections_but_the_operator_always_gets_in() {
        let connections = Connections::new(1 << 20);
        let slots: Vec<Slot> = (0..SESSIONS_PER_ADDRESS + 1).map(|_| connections.admit(ip(4)).unwrap()).collect();
        assert!(slots[..SESSIONS_PER_ADDRESS].iter().all(|s| s.become_session(false)));
        assert!(!slots[SESSIONS_PER_ADDRESS].become_session(false), "a viewer over the cap");
        assert!(slots[SESSIONS_PER_ADDRESS].become_session(true), "the operator");
        let later: Vec<Slot> = (0..2 * PER_ADDRESS).map(|_| connections.admit(ip(4)).unwrap()).collect();
        assert_eq!(connections.open(), PER_ADDRESS, "still capped, by replacing non-sessions");
        drop(later);
        drop(slots);
        assert_eq!(connections.open(), 0, "places are freed with their connections");
    }

    #[test]
    fn the_total_cap_follows_a_low_descriptor_limit() {
        let connections = Connections::new(64);
        assert_eq!(connections.total_cap(), 32);
        let slots: Vec<Slot> = (0..40u8).filter_map(|i| connections.admit(ip(10 + i))).collect();
        assert_eq!(slots.len(), 40, "every new one is admitted, replacing the quietest");
        assert_eq!(connections.open(), 32);
    }

    #[test]
    fn the_descriptor_limit_is_raised_to_the_hard_limit() {
        let limit = raise_descriptor_limit();
        let mut now = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: getrlimit only writes the struct passed.
        assert_eq!(unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut now) }, 0);
        assert_eq!(now.rlim_cur, limit);
        assert_eq!(now.rlim_cur, now.rlim_max);
    }
}
