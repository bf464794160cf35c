//! The writing half of a websocket session: its own task, so that the half that reads (and
//! carries out an E-STOP) never waits for a slow client to take a frame.
//!
//! The reader hands replies (acks, errors, pings, role changes) to an [`Outbox`]; the writer
//! sends them first, then the state stream. States that pile up while the client is slow are
//! coalesced: only the newest waiting state is sent, and events keep their order. A client that
//! reads nothing keeps at most [`REPLY_BACKLOG`] replies and one state waiting; replies beyond
//! that are dropped (a burst of 200 commands, each rate-limited one answered twice, still fits),
//! and the reader's liveness check decides when the connection ends.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use axum::extract::ws::{Message, WebSocket};
use futures_util::SinkExt;
use futures_util::stream::SplitSink;
use tokio::sync::broadcast::{self, error::TryRecvError};
use tokio::sync::mpsc;

use crate::control::{Update, UpdateKind};

/// Replies that may wait for a client that is not reading (about 100 KiB of acks and errors).
pub const REPLY_BACKLOG: usize = 1024;

/// What the reader hands the writer.
#[derive(Debug)]
enum Outgoing {
    /// A frame to send.
    Frame(Message),
    /// From now on, also send these updates (once the client has been welcomed).
    Updates(broadcast::Receiver<Update>),
}

/// Where the reader puts what the client should be told.
#[derive(Debug)]
pub struct Outbox {
    queue: mpsc::Sender<Outgoing>,
    /// Replies are being dropped (logged once per overflow, not per reply).
    overflowing: AtomicBool,
}

impl Outbox {
    /// Start the writer task on `sink`.
    pub fn start(sink: SplitSink<WebSocket, Message>) -> (Outbox, tokio::task::JoinHandle<()>) {
        let (queue, queued) = mpsc::channel(REPLY_BACKLOG);
        let writer = tokio::spawn(write(sink, queued));
        (Outbox { queue, overflowing: AtomicBool::new(false) }, writer)
    }

    /// Queue `message` for the client without waiting; `false` once the writer has ended (the
    /// connection is gone). A reply that does not fit in the backlog is dropped.
    pub fn push(&self, message: Message) -> bool {
        self.hand_over(Outgoing::Frame(message))
    }

    /// Send the state stream and events from `updates` after the frames queued so far.
    pub fn follow(&self, updates: broadcast::Receiver<Update>) -> bool {
        self.hand_over(Outgoing::Updates(updates))
    }

    fn hand_over(&self, item: Outgoing) -> bool {
        match self.queue.try_send(item) {
            Ok(()) => {
                self.overflowing.store(false, Ordering::Relaxed);
                true
            }
            Err(mpsc::error::TrySendError::Full(_)) => {
                if !self.overflowing.swap(true, Ordering::Relaxed) {
                    tracing::warn!("replies dropped: the client has not read the last {REPLY_BACKLOG}");
                }
                true
            }
            Err(mpsc::error::TrySendError::Closed(_)) => false,
        }
    }
}

/// Add an update to the waiting ones, replacing a waiting state by a newer one. Gestures seen
/// are not for the pages (the page that sent one knows it): they are left out.
fn enqueue(waiting: &mut VecDeque<Update>, update: Update) {
    if update.kind == UpdateKind::Gesture {
        return;
    }
    if update.kind == UpdateKind::State
        && let Some(last) = waiting.back_mut()
        && last.kind == UpdateKind::State
    {
        *last = update;
    } else {
        waiting.push_back(update);
    }
}

/// The next update, or never while there is no stream to follow.
async fn next_update(updates: &mut Option<broadcast::Receiver<Update>>) -> Result<Update, broadcast::error::RecvError> {
    match updates {
        Some(updates) => updates.recv().await,
        None => std::future::pending().await,
    }
}

/// The writer: queued frames first, then waiting updates, until the reader drops its
/// [`Outbox`], the stream of updates ends, or the connection fails. A close frame is the last
/// thing sent.
async fn write(mut sink: SplitSink<WebSocket, Message>, mut queued: mpsc::Receiver<Outgoing>) {
    let mut updates: Option<broadcast::Receiver<Update>> = None;
    let mut waiting: VecDeque<Update> = VecDeque::new();
    loop {
        while let Some(stream) = &mut updates {
            match stream.try_recv() {
                Ok(update) => enqueue(&mut waiting, update),
                Err(TryRecvError::Lagged(_)) => {}
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Closed) => return,
            }
        }
        let item = match queued.try_recv() {
            Ok(item) => item,
            Err(mpsc::error::TryRecvError::Disconnected) => return,
            Err(mpsc::error::TryRecvError::Empty) => match waiting.pop_front() {
                Some(update) => Outgoing::Frame(Message::Text(update.text)),
                None => tokio::select! {
                    item = queued.recv() => match item {
                        Some(item) => item,
                        None => return,
                    },
                    update = next_update(&mut updates) => {
                        match update {
                            Ok(update) => enqueue(&mut waiting, update),
                            Err(broadcast::error::RecvError::Lagged(_)) => {}
                            Err(broadcast::error::RecvError::Closed) => return,
                        }
                        continue;
                    }
                },
            },
        };
        let message = match item {
            Outgoing::Frame(message) => message,
            Outgoing::Updates(stream) => {
                updates = Some(stream);
                continue;
            }
        };
        let closing = matches!(message, Message::Close(_));
        if sink.send(message).await.is_err() || closing {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(t: u32) -> Update {
        Update { kind: UpdateKind::State, t: f64::from(t), text: format!(r#"{{"type":"state","t":{t}}}"#).into() }
    }

    fn event(name: &str) -> Update {
        Update { kind: UpdateKind::Event, t: 0.0, text: format!(r#"{{"type":"event","event":"{name}"}}"#).into() }
    }

    #[test]
    fn waiting_states_are_coalesced_and_events_keep_their_order_and_gestures_seen_stay_away() {
        let mut waiting = VecDeque::new();
        let seen = Update { kind: UpdateKind::Gesture, t: 0.0, text: r#"{"gesture":"NOD"}"#.into() };
        for update in [state(1), state(2), event("a"), seen, state(3), state(4), event("b"), event("c"), state(5)] {
            enqueue(&mut waiting, update);
        }
        let texts: Vec<&str> = waiting.iter().map(|u| u.text.as_str()).collect();
        assert_eq!(
            texts,
            [
                r#"{"type":"state","t":2}"#,
                r#"{"type":"event","event":"a"}"#,
                r#"{"type":"state","t":4}"#,
                r#"{"type":"event","event":"b"}"#,
                r#"{"type":"event","event":"c"}"#,
                r#"{"type":"state","t":5}"#,
            ]
        );
    }
}
