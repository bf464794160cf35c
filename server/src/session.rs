//! One websocket connection: the `hello` handshake, roles, the operator slot, commands and
//! acks, the state stream, and liveness by ping/pong.
//!
//! A connection runs as two tasks: this module's reader, which reads, decides and carries out
//! (an E-STOP included) without ever waiting for the client to take a frame, and the writer of
//! [`crate::outbox`], which sends replies and the state stream as fast as the client reads.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::{CloseFrame, Message, Utf8Bytes, WebSocket, WebSocketUpgrade, close_code};
use axum::extract::{ConnectInfo, Extension, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;
use futures_util::stream::SplitStream;
use pawlink_protocol::{
    AckStatus, ClientMessage, Command, CommandSource, ErrorCode, MAX_FRAME_BYTES, PROTOCOL_VERSION, Role,
    ServerMessage, SourceKind, Welcome, decode_client,
};

use crate::AppState;
use crate::arbiter::{Rejection, SPEED_LEVELS};
use crate::connections::Slot;
use crate::control::ControlGone;
use crate::event_log::{Category, Entry};
use crate::handover::{Asked, Directive, HandoverError};
use crate::limits::{CLOSE_REASON_BYTES, DETAIL_BYTES, RateLimit, clip, origin_allowed};
use crate::outbox::Outbox;

/// How long a new connection may take to say `hello`.
const HELLO_TIMEOUT: Duration = Duration::from_secs(5);
/// Interval of the server's pings (also how often silence is checked).
const PING_INTERVAL: Duration = Duration::from_millis(100);
/// The deadman: an operator whose connection answers nothing for this long is dropped, which
/// stops the robot (a walk ends in a stand, a gesture returns to the stand).
pub const OPERATOR_LIVENESS: Duration = Duration::from_millis(500);
/// A viewer that answers nothing for this long is closed (it moves nothing: more patience).
pub const VIEWER_LIVENESS: Duration = Duration::from_millis(1000);
/// How long the writer may go on sending (the last replies, a close frame) once the reader
/// has ended.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(1);

/// `GET /ws`: upgrade to a protocol session.
pub async fn upgrade(
    ws: WebSocketUpgrade,
    State(app): State<Arc<AppState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    Extension(slot): Extension<Slot>,
    headers: HeaderMap,
) -> Response {
    if !origin_allowed(&headers) {
        let origin = headers.get(axum::http::header::ORIGIN).and_then(|o| o.to_str().ok()).unwrap_or("?");
        tracing::warn!(%peer, origin = %clip(origin, DETAIL_BYTES), "websocket from a foreign origin refused");
        app.refusal("foreign_origin", None, Some(peer), format!("Origin {origin}"));
        return (StatusCode::FORBIDDEN, "websocket connections are accepted from this server's own page only")
            .into_response();
    }
    ws.max_frame_size(MAX_FRAME_BYTES).max_message_size(MAX_FRAME_BYTES).on_upgrade(move |socket| async move {
        let (sink, stream) = socket.split();
        let (out, writer) = Outbox::start(sink);
        let session = Session {
            stream,
            out,
            app,
            peer,
            slot,
            client: 0,
            role: Role::Viewer,
            heartbeat: false,
            rate: RateLimit::default(),
            stop_rate: RateLimit::default(),
            beat_rate: RateLimit::default(),
            last_flood_row: None,
        };
        session.run().await;
        // The last replies and the close frame, if the client takes them soon.
        let _ = tokio::time::timeout(FLUSH_TIMEOUT, writer).await;
    })
}

/// The reading half of a connection.
struct Session {
    stream: SplitStream<WebSocket>,
    /// What the writer task is to send.
    out: Outbox,
    app: Arc<AppState>,
    peer: SocketAddr,
    /// This connection's place among the server's connections.
    slot: Slot,
    client: u64,
    role: Role,
    /// The hello declared a heartbeat (the page's script beats every 100 ms).
    heartbeat: bool,
    rate: RateLimit,
    /// STOP and E-STOP have a bucket of their own: no flood of other messages can crowd them out,
    /// and a flood of stops (the first of which already stopped the robot) is still bounded.
    stop_rate: RateLimit,
    /// Heartbeats have theirs too (10 a second fit the common bucket's 20 poorly).
    beat_rate: RateLimit,
    /// When this connection's last rate-limit refusal was written (a flood writes one a second).
    last_flood_row: Option<Instant>,
}

fn role_name(role: Role) -> &'static str {
    match role {
        Role::Operator => "operator",
        Role::Viewer => "viewer",
    }
}

fn to_text(message: &ServerMessage) -> Message {
    Message::Text(serde_json::to_string(message).expect("server messages serialise").into())
}

impl Session {
    /// Queue a frame for the client; `false` once the connection is gone.
    fn send(&self, message: Message) -> bool {
        self.out.push(message)
    }

    fn send_error(&self, code: ErrorCode, message: impl Into<String>) -> bool {
        self.send(to_text(&ServerMessage::Error { code, message: message.into() }))
    }

    fn close(&self, code: u16, reason: &str) {
        let frame = CloseFrame { code, reason: Utf8Bytes::from(clip(reason, CLOSE_REASON_BYTES).into_owned()) };
        self.send(Message::Close(Some(frame)));
    }

    /// Refuse the handshake: an error message, then a close frame with the same reason.
    fn refuse(&self, code: ErrorCode, reason: &str) {
        let reason: &str = &clip(reason, DETAIL_BYTES);
        tracing::info!(client = self.client, peer = %self.peer, reason, "connection refused");
        self.app.refusal(code.as_str(), Some(self.client), Some(self.peer), reason);
        self.send_error(code, reason);
        self.close(close_code::POLICY, reason);
    }

    async fn run(mut self) {
        self.client = self.app.next_client_id();
        // The inbox exists before the seat can be claimed, so the operator can always be asked.
        let Ok(mut directives) = self.app.control.register(self.client).await else { return };
        if let Some(role) = self.handshake().await {
            self.role = role;
            self.serve_logged(&mut directives).await;
        }
        // Control held by this session is released, and the robot stops.
        self.app.control.unregister(self.client).await;
    }

    /// Serve a connection past its hello, with its rows in the event log.
    async fn serve_logged(&mut self, directives: &mut tokio::sync::mpsc::UnboundedReceiver<Directive>) {
        let (client, role, peer) = (self.client, self.role, self.peer.to_string());
        let connection = move |kind: &str| Entry {
            kind: kind.to_owned(),
            client: Some(client),
            role: Some(role_name(role).to_owned()),
            peer: Some(peer.clone()),
            ..Entry::default()
        };
        self.app.log(Category::Client, connection("connected"));
        self.serve(directives).await;
        self.app.log(Category::Client, connection("disconnected"));
        if self.role == Role::Operator {
            tracing::info!(client = self.client, "operator disconnected");
        }
    }

    /// A frame the websocket layer refused ends the connection: with its close code and a logged
    /// refusal where the client broke a rule (too large, not UTF-8, the protocol). The close frame
    /// is best effort: a client still sending a huge frame usually sees the connection reset first.
    fn on_broken_frame(&self, e: &axum::Error) {
        let text = e.to_string();
        if text.contains("limit exceeded") {
            self.app.refusal("frame_too_large", Some(self.client), Some(self.peer), "a frame over 64 KiB");
            self.close(close_code::SIZE, "frame larger than 64 KiB");
        } else if text.contains("UTF-8") {
            self.app.refusal("invalid_utf8", Some(self.client), Some(self.peer), "a text frame that is not UTF-8");
            self.close(close_code::INVALID, "text frames must be UTF-8");
        } else if text.contains("protocol error") {
            self.app.refusal("protocol_violation", Some(self.client), Some(self.peer), text.as_str());
            self.close(close_code::PROTOCOL, "websocket protocol error");
        }
        tracing::info!(client = self.client, error = %e, "connection error");
    }

    /// Wait for `hello`, check it, claim the operator slot; `None` if the connection was refused.
    async fn handshake(&mut self) -> Option<Role> {
        // Until its hello a connection may be replaced by a newer one (see `connections`).
        let slot = self.slot.clone();
        let first = tokio::select! {
            first = tokio::time::timeout(HELLO_TIMEOUT, self.stream.next()) => first,
            () = slot.replaced() => return None,
        };
        let first = match first {
            Err(_) => {
                self.refuse(ErrorCode::HelloRequired, "no hello within 5 s");
                return None;
            }
            Ok(None) => return None,
            Ok(Some(Err(e))) => {
                self.on_broken_frame(&e);
                return None;
            }
            Ok(Some(Ok(Message::Text(text)))) => text,
            Ok(Some(Ok(_))) => {
                self.refuse(ErrorCode::HelloRequired, "the first message must be a text hello");
                return None;
            }
        };
        let (role, token) = match decode_client(first.as_str()) {
            Ok(ClientMessage::Hello { role, token, heartbeat }) => {
                self.heartbeat = heartbeat;
                (role, token)
            }
            Ok(
                ClientMessage::Command { .. }
                | ClientMessage::Beat
                | ClientMessage::RequestControl { .. }
                | ClientMessage::Handover { .. },
            ) => {
                self.refuse(ErrorCode::HelloRequired, "the first message must be hello");
                return None;
            }
            Err(e) => {
                self.refuse(e.code, &format!("bad hello: {}", e.message));
                return None;
            }
        };
        let admitted = match (&self.app.pairing, role) {
            // LAN mode: a viewer needs a pairing of its own (or the operator's token).
            (Some(pairing), Role::Viewer) => token
                .as_deref()
                .is_some_and(|t| pairing.is_paired(t) || self.app.tokens.admit(Role::Operator, Some(t)).is_ok()),
            _ => self.app.tokens.admit(role, token.as_deref()).is_ok(),
        };
        if !admitted {
            let (code, reason) = match (&self.app.pairing, role) {
                (Some(_), Role::Viewer) => (
                    ErrorCode::PairingRequired,
                    "pairing required: enter the code shown on the operator's page".to_owned(),
                ),
                _ => (ErrorCode::Unauthorized, crate::auth::Refusal::BadToken(role).to_string()),
            };
            self.refuse(code, &reason);
            return None;
        }
        if !self.slot.become_session(role == Role::Operator) {
            self.refuse(ErrorCode::TooManySessions, "the server holds as many viewers as it takes");
            return None;
        }
        if role == Role::Operator {
            match self.app.control.claim(self.client, self.peer).await {
                Ok(Ok(())) => {}
                Ok(Err(holder)) => {
                    self.refuse(ErrorCode::ControlHeld, &holder);
                    return None;
                }
                Err(ControlGone) => return None,
            }
        }
        let welcome = ServerMessage::Welcome(Welcome {
            protocol: PROTOCOL_VERSION,
            client_id: self.client,
            role,
            robot: self.app.robot_name.clone(),
            speed_levels: SPEED_LEVELS.to_vec(),
            walk_timeout_s: self.app.walk_timeout,
            gestures: self.app.gestures.clone(),
        });
        if !self.send(to_text(&welcome)) || !self.out.follow(self.app.control.subscribe()) {
            return None;
        }
        tracing::info!(client = self.client, peer = %self.peer, ?role, "client connected");
        if role == Role::Operator {
            self.app.control.operator_connected(self.client).await;
        }
        Some(role)
    }

    async fn serve(&mut self, directives: &mut tokio::sync::mpsc::UnboundedReceiver<Directive>) {
        let mut ping = tokio::time::interval(PING_INTERVAL);
        let mut last_heard = Instant::now();
        // The page's script: its last message, and whether its silence already stopped the robot.
        let mut script_heard = Instant::now();
        let mut script_silence_handled = false;
        // LAN mode: the operator's page shows the pairing code, sent now and when it changes.
        let mut code_check = tokio::time::interval(Duration::from_secs(1));
        let mut code_shown = String::new();
        loop {
            tokio::select! {
                incoming = self.stream.next() => {
                    last_heard = Instant::now();
                    match incoming {
                        None | Some(Ok(Message::Close(_))) => return,
                        Some(Err(e)) => {
                            self.on_broken_frame(&e);
                            return;
                        }
                        Some(Ok(Message::Text(text))) => {
                            script_heard = last_heard;
                            script_silence_handled = false;
                            if !self.on_text(text.as_str(), last_heard).await {
                                return;
                            }
                        }
                        Some(Ok(Message::Binary(_))) => {
                            if !self.send_error(ErrorCode::BinaryNotSupported, "binary frames are not part of the protocol") {
                                return;
                            }
                        }
                        Some(Ok(Message::Ping(_) | Message::Pong(_))) => {}
                    }
                }
                Some(directive) = directives.recv() => {
                    if !self.on_directive(directive).await {
                        return;
                    }
                }
                _ = code_check.tick(), if self.role == Role::Operator && self.app.pairing.is_some() => {
                    if let Some(pairing) = &self.app.pairing {
                        let (code, left) = pairing.current(Instant::now());
                        if code != code_shown {
                            let message = ServerMessage::Pairing {
                                code: code.clone(),
                                expires_in_s: left.as_secs_f64(),
                                guessed: pairing.guessed(),
                            };
                            if !self.send(to_text(&message)) {
                                return;
                            }
                            code_shown = code;
                        }
                    }
                }
                _ = ping.tick() => {
                    let liveness = if self.role == Role::Operator { OPERATOR_LIVENESS } else { VIEWER_LIVENESS };
                    if last_heard.elapsed() > liveness {
                        tracing::info!(client = self.client, "no answer to pings: closing");
                        self.close(close_code::AWAY, "no answer to pings");
                        return;
                    }
                    if self.heartbeat && self.role == Role::Operator && !script_silence_handled
                        && script_heard.elapsed() > OPERATOR_LIVENESS
                    {
                        tracing::warn!(client = self.client, "the operator's page went quiet for 500 ms: a running walk or gesture stops");
                        self.app.control.heartbeat_lost(self.client).await;
                        script_silence_handled = true;
                    }
                    if !self.send(Message::Ping(Default::default())) {
                        return;
                    }
                }
            }
        }
    }

    /// Handle one text frame received at `received_at`; `false` when the connection should end.
    async fn on_text(&mut self, text: &str, received_at: Instant) -> bool {
        let decoded = decode_client(text);
        // "E-stop always wins": STOP and E-STOP are counted apart from everything else.
        let stops = matches!(&decoded, Ok(ClientMessage::Command { command: Command::Stop | Command::Estop, .. }));
        let beat = matches!(&decoded, Ok(ClientMessage::Beat));
        let bucket = match (stops, beat) {
            (true, _) => &mut self.stop_rate,
            (_, true) => &mut self.beat_rate,
            _ => &mut self.rate,
        };
        if !bucket.allow(received_at) {
            tracing::warn!(client = self.client, "message dropped: over the rate limit");
            if self.last_flood_row.is_none_or(|at| received_at.duration_since(at) >= Duration::from_secs(1)) {
                self.last_flood_row = Some(received_at);
                self.app.refusal("rate_limited", Some(self.client), Some(self.peer), "over 20 messages a second");
            } else if let Some(log) = &self.app.event_log {
                log.count_refusal("rate_limited");
            }
            if !self.send_error(ErrorCode::RateLimited, "too many messages: slow down") {
                return false;
            }
            return match decoded {
                Ok(ClientMessage::Command { id, .. }) => {
                    self.send_ack(id, AckStatus::Rejected, Some("rate limited: not carried out".into()))
                }
                _ => true,
            };
        }
        let (id, command, source) = match decoded {
            Ok(ClientMessage::Command { id, command, source }) => (id, command, source),
            Ok(ClientMessage::Beat) => return true,
            Ok(ClientMessage::RequestControl { token }) => return self.request_control(&token).await,
            Ok(ClientMessage::Handover { to, accept }) => return self.answer_handover(to, accept, received_at).await,
            Ok(ClientMessage::Hello { .. }) => {
                return self.send_error(ErrorCode::AlreadyGreeted, "hello was already sent on this connection");
            }
            Err(e) => {
                self.app.refusal(e.code.as_str(), Some(self.client), Some(self.peer), e.message.clone());
                if !self.send(to_text(&e.to_message())) {
                    return false;
                }
                return match e.command_id {
                    Some(id) => self.send_ack(id, AckStatus::Rejected, Some(e.message)),
                    None => true,
                };
            }
        };
        // The log cannot be written (a full disk): nothing moves that could not be recorded.
        if !stops && let Some(why) = self.app.event_log.as_ref().and_then(|log| log.failure()) {
            let reason = format!("the event log cannot be written ({why}): only STOP and E-STOP are carried out");
            return self.send_ack(id, AckStatus::Rejected, Some(clip(&reason, DETAIL_BYTES).into_owned()));
        }
        let Ok(verdict) = self.app.control.command(command, self.role, received_at).await else { return false };
        if let Some(Rejection::NotAllowed(why)) = &verdict.rejection
            && !self.send_error(ErrorCode::NotAllowed, format!("{command}: {why}"))
        {
            return false;
        }
        tracing::info!(client = self.client, %command, status = ?verdict.status, reason = verdict.reason.as_deref().unwrap_or(""), "command");
        if let Some(CommandSource { kind: SourceKind::Gesture, gesture: Some(gesture), latency_ms }) = &source {
            let seen = crate::control::GestureSeen {
                gesture: gesture.clone(),
                command: command.to_string(),
                latency_ms: *latency_ms,
                accepted: verdict.status == AckStatus::Accepted,
                reason: verdict.reason.clone(),
            };
            self.app.control.gesture_seen(seen).await;
        }
        if let Some(log) = &self.app.event_log {
            // Committed before the ack: what the client was told survives a crash.
            let status = match verdict.status {
                AckStatus::Accepted => "accepted",
                AckStatus::Rejected => "rejected",
            };
            let entry = Entry {
                robot_t: Some(verdict.robot_t),
                kind: command.to_string(),
                client: Some(self.client),
                role: Some(role_name(self.role).to_owned()),
                source,
                status: Some(status.to_owned()),
                detail: verdict.reason.clone(),
                ..Entry::default()
            };
            if let Err(why) = log.commit(Category::Command, entry).await
                && verdict.status == AckStatus::Accepted
                && !stops
            {
                // What was carried out cannot be recorded: undo it, and say so.
                let _ = self.app.control.command(Command::Stop, Role::Operator, Instant::now()).await;
                let reason = format!("the event log cannot be written ({why}): the robot was stopped");
                return self.send_ack(id, AckStatus::Rejected, Some(clip(&reason, DETAIL_BYTES).into_owned()));
            }
        }
        self.send_ack(id, verdict.status, verdict.reason)
    }

    /// Change this connection's role and tell its page; `false` if the page is gone.
    fn change_role(&mut self, role: Role, detail: &str) -> bool {
        self.role = role;
        let entry = Entry {
            kind: format!("became_{}", role_name(role)),
            client: Some(self.client),
            role: Some(role_name(role).to_owned()),
            peer: Some(self.peer.to_string()),
            detail: Some(detail.to_owned()),
            ..Entry::default()
        };
        self.app.log(Category::Client, entry);
        self.send(to_text(&ServerMessage::RoleChanged { role, detail: detail.to_owned() }))
    }

    /// A viewer with the operator link asks for control: granted at once if nobody holds it,
    /// else forwarded to the operator's page for confirmation.
    async fn request_control(&mut self, token: &str) -> bool {
        if self.role == Role::Operator {
            return self.send_error(ErrorCode::NotAllowed, "this page already has control");
        }
        if self.app.tokens.admit(Role::Operator, Some(token)).is_err() {
            self.app.refusal(
                "unauthorized",
                Some(self.client),
                Some(self.peer),
                "control asked for with a wrong token",
            );
            return self.send_error(ErrorCode::Unauthorized, "missing or wrong operator token");
        }
        match self.app.control.ask_control(self.client, self.peer).await {
            Err(ControlGone) => false,
            Ok(Ok(Asked::Granted)) => self.change_role(Role::Operator, "nobody had control: this page has it now"),
            Ok(Ok(Asked::Forwarded { holder })) => {
                tracing::info!(client = self.client, holder, "control requested");
                true
            }
            Ok(Err(e)) => self.send_handover_error(&e),
        }
    }

    /// The operator's answer to a request: hand over (the robot stops first) or keep control.
    async fn answer_handover(&mut self, to: u64, accept: bool, received_at: Instant) -> bool {
        if self.role != Role::Operator {
            return self.send_error(ErrorCode::NotAllowed, "only the operator hands control over");
        }
        match self.app.control.answer_handover(self.client, to, accept, received_at).await {
            Err(ControlGone) => false,
            Ok(Ok(())) if accept => {
                tracing::info!(from = self.client, to, "control handed over");
                self.change_role(Role::Viewer, &format!("control handed over to client {to}; this page now watches"))
            }
            Ok(Ok(())) => true,
            Ok(Err(e)) => self.send_handover_error(&e),
        }
    }

    /// Tell the page why its request for control or its answer to one went nowhere.
    fn send_handover_error(&self, e: &HandoverError) -> bool {
        let code = match e {
            HandoverError::NotOperator => ErrorCode::NotAllowed,
            HandoverError::NotAsked(_) | HandoverError::Left(_) => ErrorCode::BadMessage,
            HandoverError::Unreachable => ErrorCode::ControlHeld,
        };
        self.send_error(code, e.to_string())
    }

    /// Act on what another session told this one.
    async fn on_directive(&mut self, directive: Directive) -> bool {
        match directive {
            Directive::Asked { from, peer } if self.role == Role::Operator => {
                self.send(to_text(&ServerMessage::HandoverRequest { from, peer: peer.to_string() }))
            }
            Directive::Asked { from, .. } => {
                // No longer the operator: the request is turned down.
                self.app.control.answer_handover(self.client, from, false, Instant::now()).await.is_ok()
            }
            Directive::BecomeOperator => self.change_role(Role::Operator, "the operator handed control to this page"),
            Directive::Refused => self.send_error(ErrorCode::ControlHeld, "the operator kept control"),
        }
    }

    fn send_ack(&self, id: u64, status: AckStatus, reason: Option<String>) -> bool {
        self.send(to_text(&ServerMessage::Ack { id, status, reason }))
    }
}
