//! Who holds control, and handing it from the operator's page to another page with the operator
//! link, confirmed by the page that holds it. The control actor owns the one [`OperatorSeat`];
//! sessions reach it only through the actor's requests (claim, release, ask, answer), so the
//! seat and the robot's stop on a change of hands cannot drift apart.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::SystemTime;

use tokio::sync::mpsc;

/// What the seat tells a session.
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

/// The client holding control.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Holder {
    client: u64,
    peer: SocketAddr,
    since: SystemTime,
}

/// What became of a request for control.
#[derive(Debug, Clone, PartialEq)]
pub enum Asked {
    /// Nobody held control: the requester holds it now.
    Granted,
    /// The operator's page was asked; its answer comes as a [`Directive`].
    Forwarded {
        /// The client holding control.
        holder: u64,
    },
}

/// Why a handover did not happen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HandoverError {
    /// The client answering does not hold control.
    #[error("only the operator hands control over")]
    NotOperator,
    /// Nobody of that id is waiting for an answer.
    #[error("client {0} has not asked for control")]
    NotAsked(u64),
    /// The requester left before it could take over; control stays.
    #[error("client {0} left before taking over")]
    Left(u64),
    /// The operator's page cannot be reached to ask it.
    #[error("the operator's page cannot be asked right now")]
    Unreachable,
}

/// The operator seat: its holder, the one pending request for it, and each session's inbox
/// for directives.
#[derive(Debug, Default)]
pub struct OperatorSeat {
    holder: Option<Holder>,
    pending: Option<(u64, SocketAddr)>,
    inboxes: HashMap<u64, mpsc::UnboundedSender<Directive>>,
}

impl OperatorSeat {
    /// A session's inbox for directives.
    pub fn register(&mut self, client: u64) -> mpsc::UnboundedReceiver<Directive> {
        let (tx, rx) = mpsc::unbounded_channel();
        self.inboxes.insert(client, tx);
        rx
    }

    /// A session ended: forget its inbox and a request it made; `true` if it held control (the
    /// caller stops the robot).
    pub fn unregister(&mut self, client: u64) -> bool {
        self.inboxes.remove(&client);
        if self.pending.is_some_and(|(from, _)| from == client) {
            self.pending = None;
        }
        let held = self.holder_client() == Some(client);
        if held {
            self.holder = None;
        }
        held
    }

    /// The client holding control.
    pub fn holder_client(&self) -> Option<u64> {
        self.holder.map(|h| h.client)
    }

    /// Take control for `client`, or say who holds it.
    pub fn claim(&mut self, client: u64, peer: SocketAddr) -> Result<(), String> {
        if let Some(holder) = self.holder {
            let held_for = holder.since.elapsed().map(|d| d.as_secs()).unwrap_or(0);
            return Err(format!(
                "control is held by client {} from {} for {held_for} s; watch as a viewer or ask them to close their page",
                holder.client,
                holder.peer.ip()
            ));
        }
        self.holder = Some(Holder { client, peer, since: SystemTime::now() });
        Ok(())
    }

    /// `client` asks for control: granted if nobody holds it, else the holder's page is asked
    /// (a newer request replaces an older one).
    pub fn ask(&mut self, client: u64, peer: SocketAddr) -> Result<Asked, HandoverError> {
        let Some(holder) = self.holder_client() else {
            self.holder = Some(Holder { client, peer, since: SystemTime::now() });
            return Ok(Asked::Granted);
        };
        self.pending = Some((client, peer));
        if !self.tell(holder, Directive::Asked { from: client, peer }) {
            self.pending = None;
            return Err(HandoverError::Unreachable);
        }
        Ok(Asked::Forwarded { holder })
    }

    /// Turn `to`'s request down (the holder keeps control). Whoever a request reached may turn
    /// it down, so that a session that was asked and then lost control answers it too.
    pub fn refuse(&mut self, to: u64) -> Result<(), HandoverError> {
        self.take_request(to)?;
        self.tell(to, Directive::Refused);
        Ok(())
    }

    /// Whether `from` may hand control to `to` now (it holds it, `to` asked and is still here);
    /// nothing changes. The caller stops the robot and then calls [`OperatorSeat::hand_over`].
    pub fn check_hand_over(&self, from: u64, to: u64) -> Result<(), HandoverError> {
        if self.holder_client() != Some(from) {
            return Err(HandoverError::NotOperator);
        }
        if self.pending.is_none_or(|(asker, _)| asker != to) {
            return Err(HandoverError::NotAsked(to));
        }
        if !self.inboxes.contains_key(&to) {
            return Err(HandoverError::Left(to));
        }
        Ok(())
    }

    /// Move control from `from` to `to`, who asked for it, and tell `to`.
    pub fn hand_over(&mut self, from: u64, to: u64) -> Result<(), HandoverError> {
        self.check_hand_over(from, to)?;
        let (_, peer) = self.take_request(to)?;
        if !self.tell(to, Directive::BecomeOperator) {
            return Err(HandoverError::Left(to));
        }
        self.holder = Some(Holder { client: to, peer, since: SystemTime::now() });
        Ok(())
    }

    fn take_request(&mut self, from: u64) -> Result<(u64, SocketAddr), HandoverError> {
        match self.pending {
            Some(request) if request.0 == from => {
                self.pending = None;
                Ok(request)
            }
            _ => Err(HandoverError::NotAsked(from)),
        }
    }

    fn tell(&self, client: u64, directive: Directive) -> bool {
        self.inboxes.get(&client).is_some_and(|tx| tx.send(directive).is_ok())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peer(last: u8) -> SocketAddr {
        SocketAddr::from(([127, 0, 0, last], 9))
    }

    #[test]
    fn one_holder_at_a_time_and_a_request_is_answered_once() {
        let mut seat = OperatorSeat::default();
        let mut operator = seat.register(1);
        let mut requester = seat.register(2);
        assert_eq!(seat.claim(1, peer(1)), Ok(()));
        let held = seat.claim(2, peer(2)).unwrap_err();
        assert!(held.contains("held by client 1 from 127.0.0.1"), "{held}");
        assert_eq!(seat.ask(2, peer(2)), Ok(Asked::Forwarded { holder: 1 }));
        assert_eq!(operator.try_recv().unwrap(), Directive::Asked { from: 2, peer: peer(2) });
        assert_eq!(seat.hand_over(2, 1), Err(HandoverError::NotOperator), "only the holder hands over");
        assert_eq!(seat.hand_over(1, 3), Err(HandoverError::NotAsked(3)), "only the pending requester");
        assert_eq!(seat.hand_over(1, 2), Ok(()));
        assert_eq!(requester.try_recv().unwrap(), Directive::BecomeOperator);
        assert_eq!(seat.holder_client(), Some(2));
        assert_eq!(seat.hand_over(1, 2), Err(HandoverError::NotOperator), "answered once");
    }

    #[test]
    fn a_refused_request_is_told_and_forgotten() {
        let mut seat = OperatorSeat::default();
        let _operator = seat.register(1);
        let mut requester = seat.register(2);
        seat.claim(1, peer(1)).unwrap();
        seat.ask(2, peer(2)).unwrap();
        assert_eq!(seat.refuse(2), Ok(()));
        assert_eq!(requester.try_recv().unwrap(), Directive::Refused);
        assert_eq!(seat.refuse(2), Err(HandoverError::NotAsked(2)));
        assert_eq!(seat.holder_client(), Some(1), "the operator kept control");
    }

    #[test]
    fn leaving_frees_the_seat_and_forgets_the_request() {
        let mut seat = OperatorSeat::default();
        let _operator = seat.register(1);
        let _requester = seat.register(2);
        assert_eq!(seat.ask(1, peer(1)), Ok(Asked::Granted), "nobody held control");
        seat.ask(2, peer(2)).unwrap();
        assert!(!seat.unregister(2), "the requester held nothing");
        assert_eq!(seat.check_hand_over(1, 2), Err(HandoverError::NotAsked(2)));
        assert!(seat.unregister(1), "the holder left: the caller stops the robot");
        assert_eq!(seat.holder_client(), None);
        let _third = seat.register(3);
        assert_eq!(seat.claim(3, peer(3)), Ok(()));
    }

    #[test]
    fn a_requester_that_left_is_no_handover_and_an_unreachable_holder_is_said() {
        let mut seat = OperatorSeat::default();
        let _operator = seat.register(1);
        let requester = seat.register(2);
        seat.claim(1, peer(1)).unwrap();
        seat.ask(2, peer(2)).unwrap();
        drop(requester);
        seat.inboxes.remove(&2);
        assert_eq!(seat.check_hand_over(1, 2), Err(HandoverError::Left(2)));
        assert_eq!(seat.holder_client(), Some(1));
        let mut lonely = OperatorSeat::default();
        lonely.claim(7, peer(7)).unwrap();
        let _asker = lonely.register(8);
        assert_eq!(lonely.ask(8, peer(8)), Err(HandoverError::Unreachable), "the holder has no inbox");
    }
}
