//! Handing control from the operator's page to another page with the operator link, confirmed
//! by the page that holds it. Each session registers a channel here; a request is forwarded to
//! the operator's session, and its answer to the requester's.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::Mutex;

use tokio::sync::mpsc;

/// What one session tells another.
#[derive(Debug, Clone, PartialEq)]
pub enum Directive {
    /// To the operator: `from` asks for control.
    Asked {
        /// The asking client.
        from: u64,
        /// Its address.
        peer: SocketAddr,
    },
    /// To the requester: control is yours.
    BecomeOperator,
    /// To the requester: the operator kept control.
    Refused,
}

/// The sessions' channels and the one pending request.
#[derive(Debug, Default)]
pub struct Handovers {
    sessions: Mutex<HashMap<u64, mpsc::UnboundedSender<Directive>>>,
    pending: Mutex<Option<u64>>,
}

impl Handovers {
    /// A session's inbox for directives.
    pub fn register(&self, client: u64) -> mpsc::UnboundedReceiver<Directive> {
        let (tx, rx) = mpsc::unbounded_channel();
        self.sessions.lock().unwrap_or_else(|e| e.into_inner()).insert(client, tx);
        rx
    }

    /// A session ended: forget its channel and a request it made.
    pub fn unregister(&self, client: u64) {
        self.sessions.lock().unwrap_or_else(|e| e.into_inner()).remove(&client);
        let mut pending = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        if *pending == Some(client) {
            *pending = None;
        }
    }

    /// Send `directive` to `client`'s session; `false` if it is gone.
    pub fn tell(&self, client: u64, directive: Directive) -> bool {
        self.sessions
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&client)
            .is_some_and(|tx| tx.send(directive).is_ok())
    }

    /// `from` asks for control (a newer request replaces an older one).
    pub fn ask(&self, from: u64) {
        *self.pending.lock().unwrap_or_else(|e| e.into_inner()) = Some(from);
    }

    /// Take the pending request if it is `from`'s.
    pub fn take(&self, from: u64) -> bool {
        let mut pending = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        let found = *pending == Some(from);
        if found {
            *pending = None;
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_is_answered_once_and_forgotten_with_its_session() {
        let handovers = Handovers::default();
        let mut operator = handovers.register(1);
        let _requester = handovers.register(2);
        handovers.ask(2);
        let peer: SocketAddr = "127.0.0.1:9".parse().unwrap();
        assert!(handovers.tell(1, Directive::Asked { from: 2, peer }));
        assert_eq!(operator.try_recv().unwrap(), Directive::Asked { from: 2, peer });
        assert!(!handovers.take(3), "only the pending requester");
        assert!(handovers.take(2));
        assert!(!handovers.take(2), "answered once");
        handovers.ask(2);
        handovers.unregister(2);
        assert!(!handovers.take(2));
        assert!(!handovers.tell(2, Directive::Refused), "a closed session");
    }
}
