//! The live Foxglove WebSocket server: one connection per Foxglove or Lichtblick window, each
//! told the channels and sent what it subscribes to, at the rate the control actor publishes.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use futures_util::{SinkExt, StreamExt};
use tokio::sync::broadcast::error::RecvError;

use super::channels::{ChannelSpec, Channels, Topic, channel_specs};
use super::wire::{self, ClientOp};
use crate::control::ControlHandle;
use crate::limits::{DETAIL_BYTES, clip};
use crate::robot_files::RobotDescription;

/// Largest text frame a client may send (a subscribe for every channel is a few hundred bytes).
const MAX_CLIENT_FRAME: usize = 16 * 1024;
/// Most subscriptions one connection may hold.
const MAX_SUBSCRIPTIONS: usize = 64;

/// What every connection shares.
pub struct Live {
    /// The channels' messages are made here.
    pub channels: Arc<Channels>,
    /// The control actor, whose stream is followed.
    pub control: ControlHandle,
    /// The robot description folder, whose files `fetchAsset` reads (none: the built-in model).
    pub description: Option<RobotDescription>,
    /// Origins admitted besides none at all (a desktop app or a native client sends none).
    pub origins: Vec<String>,
    /// The port, for the Host check.
    pub port: u16,
    /// This run's id (a client that reconnects to a new run clears what it had).
    pub session_id: String,
    specs: Vec<ChannelSpec>,
}

impl Live {
    /// Shared state for a server on `port`.
    pub fn new(
        channels: Arc<Channels>,
        control: ControlHandle,
        description: Option<RobotDescription>,
        origins: Vec<String>,
        port: u16,
    ) -> Live {
        let session_id = format!("{}", crate::foxglove::now_ns());
        Live { channels, control, description, origins, port, session_id, specs: channel_specs() }
    }

    fn origin_admitted(&self, headers: &HeaderMap) -> Result<(), String> {
        match headers.get(header::ORIGIN).map(|o| o.to_str().unwrap_or("?")) {
            None => Ok(()),
            Some(origin) if self.origins.iter().any(|o| o == origin) => Ok(()),
            Some(origin) => Err(origin.to_owned()),
        }
    }
}

/// `GET /`: the WebSocket upgrade, for a known Host and an admitted Origin, speaking one of the
/// protocol's names ([`wire::SUBPROTOCOLS`]).
pub async fn upgrade(
    State(live): State<Arc<Live>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    ws: WebSocketUpgrade,
) -> Response {
    let host = headers.get(header::HOST).and_then(|h| h.to_str().ok());
    if !crate::limits::host_allowed(host, live.port) {
        let host = clip(host.unwrap_or("(none)"), DETAIL_BYTES);
        tracing::warn!(%peer, %host, "Foxglove connection for another host name refused");
        return (StatusCode::MISDIRECTED_REQUEST, "this server answers to localhost and its IP addresses only")
            .into_response();
    }
    if let Err(origin) = live.origin_admitted(&headers) {
        let origin = clip(&origin, DETAIL_BYTES).into_owned();
        tracing::warn!(%peer, %origin, "Foxglove connection from an origin not admitted (see --foxglove-origin)");
        return (
            StatusCode::FORBIDDEN,
            format!("origin {origin} is not admitted: start pawlink with --foxglove-origin"),
        )
            .into_response();
    }
    let ws = ws.protocols(wire::SUBPROTOCOLS).max_message_size(MAX_CLIENT_FRAME);
    if ws.selected_protocol().is_none() {
        return (StatusCode::BAD_REQUEST, format!("offer one of the subprotocols {}", wire::SUBPROTOCOLS.join(", ")))
            .into_response();
    }
    tracing::info!(%peer, "Foxglove client connected");
    ws.on_upgrade(move |socket| connection(socket, live, peer))
}

/// A connection's subscriptions: its ids, by channel.
#[derive(Default)]
struct Subscriptions {
    by_channel: BTreeMap<Topic, Vec<u32>>,
}

impl Subscriptions {
    fn count(&self) -> usize {
        self.by_channel.values().map(Vec::len).sum()
    }

    fn remove(&mut self, id: u32) {
        for ids in self.by_channel.values_mut() {
            ids.retain(|&i| i != id);
        }
        self.by_channel.retain(|_, ids| !ids.is_empty());
    }
}

async fn connection(socket: WebSocket, live: Arc<Live>, peer: SocketAddr) {
    let (mut sink, mut frames) = socket.split();
    let capabilities: &[&str] = if live.description.is_some() { &[wire::ASSETS] } else { &[] };
    let hello = [wire::server_info(capabilities, &live.session_id), wire::advertise(&live.specs)];
    for text in hello {
        if sink.send(Message::Text(text.into())).await.is_err() {
            return;
        }
    }
    let mut updates = live.control.subscribe();
    let mut subscriptions = Subscriptions::default();
    loop {
        let outgoing = tokio::select! {
            frame = frames.next() => match frame {
                Some(Ok(Message::Text(text))) => answer(&live, &mut subscriptions, text.as_str()).await,
                Some(Ok(Message::Binary(_))) => vec![Message::Text(wire::status(1, "client publishing is not offered: this server is read-only").into())],
                Some(Ok(Message::Ping(_) | Message::Pong(_))) => Vec::new(),
                Some(Ok(Message::Close(_)) | Err(_)) | None => break,
            },
            update = updates.recv() => match update {
                Ok(update) if subscriptions.count() > 0 => {
                    let at = crate::foxglove::now_ns();
                    live.channels
                        .messages(&update, at)
                        .into_iter()
                        .flat_map(|m| {
                            let ids = subscriptions.by_channel.get(&m.topic).cloned().unwrap_or_default();
                            ids.into_iter().map(move |id| Message::Binary(wire::message_data(id, at, &m.payload).into()))
                        })
                        .collect()
                }
                Ok(_) | Err(RecvError::Lagged(_)) => Vec::new(),
                Err(RecvError::Closed) => break,
            },
        };
        for message in outgoing {
            if sink.send(message).await.is_err() {
                tracing::info!(%peer, "Foxglove client gone");
                return;
            }
        }
    }
    tracing::info!(%peer, "Foxglove client disconnected");
}

/// What a client's text frame gets back.
async fn answer(live: &Live, subscriptions: &mut Subscriptions, text: &str) -> Vec<Message> {
    let status = |level, message: &str| vec![Message::Text(wire::status(level, message).into())];
    match wire::parse(text) {
        Ok(ClientOp::Subscribe { subscriptions: wanted }) => {
            let mut out = Vec::new();
            for s in wanted {
                let topic =
                    usize::try_from(s.channel_id).ok().and_then(|id| id.checked_sub(1)).and_then(|i| Topic::ALL.get(i));
                let Some(&topic) = topic else {
                    out.extend(status(1, &format!("no channel {}", s.channel_id)));
                    continue;
                };
                if subscriptions.count() >= MAX_SUBSCRIPTIONS {
                    out.extend(status(1, &format!("at most {MAX_SUBSCRIPTIONS} subscriptions")));
                    break;
                }
                subscriptions.remove(s.id);
                subscriptions.by_channel.entry(topic).or_default().push(s.id);
                // The description does not change during a run: sent once, on subscribing.
                if topic == Topic::Description {
                    let at = crate::foxglove::now_ns();
                    let payload = live.channels.description().payload;
                    out.push(Message::Binary(wire::message_data(s.id, at, &payload).into()));
                }
            }
            out
        }
        Ok(ClientOp::Unsubscribe { subscription_ids }) => {
            subscription_ids.into_iter().for_each(|id| subscriptions.remove(id));
            Vec::new()
        }
        Ok(ClientOp::FetchAsset { uri, request_id }) => {
            let file = match &live.description {
                Some(description) => description.asset(&uri).await,
                None => None,
            };
            let frame = match &file {
                Some(bytes) => wire::asset(request_id, Ok(bytes)),
                None => wire::asset(request_id, Err("no such file in the robot description")),
            };
            vec![Message::Binary(frame.into())]
        }
        Err(e) => status(1, &clip(&e.to_string(), DETAIL_BYTES)),
    }
}
