//! The control actor: the one task that owns the arbiter, the robot link and the operator seat
//! (who holds control, and handovers). Sessions send it requests; it answers each command,
//! streams the state at 50 Hz and broadcasts events, so that every client sees one ordered story.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::Utf8Bytes;
use pawlink_protocol::{
    AckStatus, Command, Event, EventKind, FootState, GestureState, LinkState, Role, STATE_RATE_HZ, ServerMessage,
    StateMessage,
};
use pawlink_robot::{RobotLink, RobotSnapshot};
use tokio::sync::{broadcast, mpsc, oneshot};

use crate::arbiter::{Arbiter, Decision, Rejection};
use crate::event_log::{Category, Entry, EventLog};
use crate::handover::{Asked, Directive, HandoverError, OperatorSeat};

/// If the robot's time stands still this long, the robot counts as lost.
const ROBOT_SILENCE: Duration = Duration::from_millis(500);

/// The answer to a command.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Accepted or rejected.
    pub status: AckStatus,
    /// Why (or a note).
    pub reason: Option<String>,
    /// The rejection, for sessions that report some kinds as errors too.
    pub rejection: Option<Rejection>,
    /// Robot time of the decision, s.
    pub robot_t: f64,
}

enum Request {
    Command {
        command: Command,
        role: Role,
        received_at: Instant,
        reply: oneshot::Sender<Verdict>,
    },
    /// A session started: its inbox for directives.
    Register {
        client: u64,
        reply: oneshot::Sender<mpsc::UnboundedReceiver<Directive>>,
    },
    /// A session ended: if it held control, the robot stops.
    Unregister {
        client: u64,
    },
    /// An operator's hello: take the seat, or say who holds it.
    Claim {
        client: u64,
        peer: SocketAddr,
        reply: oneshot::Sender<Result<(), String>>,
    },
    /// The operator's page has its welcome: announce it.
    OperatorConnected {
        client: u64,
    },
    /// A page with the operator link asks for control.
    AskControl {
        client: u64,
        peer: SocketAddr,
        reply: oneshot::Sender<Result<Asked, HandoverError>>,
    },
    /// The operator's answer to a request for control.
    AnswerHandover {
        from: u64,
        to: u64,
        accept: bool,
        received_at: Instant,
        reply: oneshot::Sender<Result<(), HandoverError>>,
    },
    /// The operator's page declared a heartbeat and it stopped.
    HeartbeatLost {
        client: u64,
    },
    /// The recording failed: tell everyone, and say so in every state from now on.
    RecordingFailed {
        why: String,
    },
    /// The operator's page sent a command for a gesture it recognised: tell the followers.
    GestureSeen {
        seen: GestureSeen,
    },
}

/// A gesture the operator's page recognised and the command it sent for it, with the verdict:
/// what the recording and the Foxglove channel `/pawlink/gesture` show.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GestureSeen {
    /// What the classifier read (`OPEN_PALM`, `NOD`, …).
    pub gesture: String,
    /// The command sent for it.
    pub command: String,
    /// Camera frame → command sent, ms, as the page measured it.
    pub latency_ms: Option<f64>,
    /// Whether the arbiter took the command.
    pub accepted: bool,
    /// Why not, if it did not.
    pub reason: Option<String>,
}

/// What the control actor broadcasts: a state or an event as the protocol's text, with what
/// its followers sort and stamp it by, so that none re-reads the text.
#[derive(Debug, Clone, PartialEq)]
pub struct Update {
    /// A state, an event or a gesture seen.
    pub kind: UpdateKind,
    /// Robot time of the state or the event, s.
    pub t: f64,
    /// The message as sent to the pages (protocol v1 JSON).
    pub text: Utf8Bytes,
}

/// The kinds of [`Update`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateKind {
    /// A state message (50 Hz): a newer one replaces an older one that has not left yet.
    State,
    /// An event: each one counts, in order.
    Event,
    /// A gesture seen by the operator's page ([`GestureSeen`] as JSON): for the recording and
    /// Foxglove, not the pages.
    Gesture,
}

/// A cheap handle to the control actor.
#[derive(Clone)]
pub struct ControlHandle {
    requests: mpsc::Sender<Request>,
    updates: broadcast::Sender<Update>,
}

/// The actor is gone (the server is shutting down).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControlGone;

impl ControlHandle {
    /// Submit a command received at `received_at` and wait for its verdict.
    pub async fn command(&self, command: Command, role: Role, received_at: Instant) -> Result<Verdict, ControlGone> {
        let (reply, answer) = oneshot::channel();
        self.requests.send(Request::Command { command, role, received_at, reply }).await.map_err(|_| ControlGone)?;
        answer.await.map_err(|_| ControlGone)
    }

    /// The operator's page sent a command for a gesture it recognised.
    pub async fn gesture_seen(&self, seen: GestureSeen) {
        let _ = self.requests.send(Request::GestureSeen { seen }).await;
    }

    /// Session `client` started: its inbox for what the operator seat tells it.
    pub async fn register(&self, client: u64) -> Result<mpsc::UnboundedReceiver<Directive>, ControlGone> {
        let (reply, answer) = oneshot::channel();
        self.requests.send(Request::Register { client, reply }).await.map_err(|_| ControlGone)?;
        answer.await.map_err(|_| ControlGone)
    }

    /// Session `client` ended: if it held control, the robot stops; a request it made is
    /// forgotten.
    pub async fn unregister(&self, client: u64) {
        let _ = self.requests.send(Request::Unregister { client }).await;
    }

    /// Take control for `client` (an operator's hello), or say who holds it.
    pub async fn claim(&self, client: u64, peer: SocketAddr) -> Result<Result<(), String>, ControlGone> {
        let (reply, answer) = oneshot::channel();
        self.requests.send(Request::Claim { client, peer, reply }).await.map_err(|_| ControlGone)?;
        answer.await.map_err(|_| ControlGone)
    }

    /// The operator `client` has its welcome: announce it to everyone.
    pub async fn operator_connected(&self, client: u64) {
        let _ = self.requests.send(Request::OperatorConnected { client }).await;
    }

    /// `client`, with the operator link, asks for control: granted if nobody holds it, else
    /// the operator's page is asked.
    pub async fn ask_control(
        &self,
        client: u64,
        peer: SocketAddr,
    ) -> Result<Result<Asked, HandoverError>, ControlGone> {
        let (reply, answer) = oneshot::channel();
        self.requests.send(Request::AskControl { client, peer, reply }).await.map_err(|_| ControlGone)?;
        answer.await.map_err(|_| ControlGone)
    }

    /// `from` answers `to`'s request for control: handed over (whatever moves stops first) or
    /// kept.
    pub async fn answer_handover(
        &self,
        from: u64,
        to: u64,
        accept: bool,
        received_at: Instant,
    ) -> Result<Result<(), HandoverError>, ControlGone> {
        let (reply, answer) = oneshot::channel();
        let request = Request::AnswerHandover { from, to, accept, received_at, reply };
        self.requests.send(request).await.map_err(|_| ControlGone)?;
        answer.await.map_err(|_| ControlGone)
    }

    /// The page of operator `client` stopped its heartbeat: stop any running motion.
    pub async fn heartbeat_lost(&self, client: u64) {
        let _ = self.requests.send(Request::HeartbeatLost { client }).await;
    }

    /// The recording failed (`why`); callable from a thread outside the runtime.
    pub fn recording_failed_blocking(&self, why: String) {
        let _ = self.requests.blocking_send(Request::RecordingFailed { why });
    }

    /// Subscribe to the state and event stream.
    pub fn subscribe(&self) -> broadcast::Receiver<Update> {
        self.updates.subscribe()
    }
}

struct Actor {
    arbiter: Arbiter,
    robot: RobotLink,
    robot_name: String,
    updates: broadcast::Sender<Update>,
    snapshot: RobotSnapshot,
    last_progress: Instant,
    seat: OperatorSeat,
    log: Option<Arc<EventLog>>,
    /// Why this run's recording stopped, once it has.
    recording_failure: Option<String>,
    /// Whether the log was told that the robot says it is another model than it was started as.
    model_warned: bool,
}

/// Start the control actor for `robot`; its events also go to `log`.
pub fn spawn(arbiter: Arbiter, robot: RobotLink, robot_name: &str, log: Option<Arc<EventLog>>) -> ControlHandle {
    let (requests, inbox) = mpsc::channel(64);
    let (updates, _) = broadcast::channel(256);
    let actor = Actor {
        arbiter,
        snapshot: robot.snapshot(),
        robot,
        robot_name: robot_name.to_owned(),
        updates: updates.clone(),
        last_progress: Instant::now(),
        seat: OperatorSeat::default(),
        log,
        recording_failure: None,
        model_warned: false,
    };
    tokio::spawn(actor.run(inbox));
    ControlHandle { requests, updates }
}

impl Actor {
    async fn run(mut self, mut inbox: mpsc::Receiver<Request>) {
        // The arbiter learns the robot's state (a link still connecting, say) before the first
        // command can reach it.
        self.tick();
        let period = Duration::from_secs_f64(1.0 / STATE_RATE_HZ);
        let mut tick = tokio::time::interval_at(tokio::time::Instant::now() + period, period);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        loop {
            tokio::select! {
                request = inbox.recv() => match request {
                    Some(request) => self.handle(request),
                    None => break,
                },
                _ = tick.tick() => self.tick(),
            }
        }
    }

    fn handle(&mut self, request: Request) {
        match request {
            Request::Command { command, role, received_at, reply } => {
                self.refresh();
                let decision = self.arbiter.command(command, role, self.snapshot.t);
                let verdict = match &decision.verdict {
                    Some(Ok(note)) => Verdict {
                        status: AckStatus::Accepted,
                        reason: note.clone(),
                        rejection: None,
                        robot_t: self.snapshot.t,
                    },
                    Some(Err(why)) => Verdict {
                        status: AckStatus::Rejected,
                        reason: Some(why.to_string()),
                        rejection: Some(why.clone()),
                        robot_t: self.snapshot.t,
                    },
                    None => unreachable!("the arbiter gives every command a verdict"),
                };
                self.carry_out(decision, received_at);
                let _ = reply.send(verdict);
            }
            Request::Register { client, reply } => {
                let _ = reply.send(self.seat.register(client));
            }
            Request::Unregister { client } => {
                if self.seat.unregister(client) {
                    let decision = self.arbiter.operator_lost();
                    self.carry_out(decision, Instant::now());
                }
            }
            Request::Claim { client, peer, reply } => {
                let _ = reply.send(self.seat.claim(client, peer));
            }
            Request::OperatorConnected { client } => {
                if self.seat.holder_client() == Some(client) {
                    self.announce_operator(client);
                }
            }
            Request::AskControl { client, peer, reply } => {
                let asked = self.seat.ask(client, peer);
                if asked == Ok(Asked::Granted) {
                    self.announce_operator(client);
                }
                let _ = reply.send(asked);
            }
            Request::AnswerHandover { from, to, accept, received_at, reply } => {
                let _ = reply.send(self.answer_handover(from, to, accept, received_at));
            }
            Request::GestureSeen { seen } => {
                let t = self.snapshot.t;
                let mut value = serde_json::to_value(&seen).expect("a gesture seen serialises");
                value["t"] = serde_json::json!(t);
                let _ = self.updates.send(Update { kind: UpdateKind::Gesture, t, text: value.to_string().into() });
            }
            Request::RecordingFailed { why } => {
                self.publish_event(EventKind::RecordingFailed, None, Some(why.clone()));
                self.recording_failure = Some(why);
            }
            Request::HeartbeatLost { client } => {
                if self.seat.holder_client() == Some(client) {
                    let decision = self.arbiter.heartbeat_lost();
                    self.carry_out(decision, Instant::now());
                }
            }
        }
    }

    fn announce_operator(&self, client: u64) {
        self.publish_event(EventKind::OperatorConnected, None, Some(format!("client {client}")));
    }

    /// A controlled change of hands: whatever moves stops first, then `to` holds control.
    fn answer_handover(&mut self, from: u64, to: u64, accept: bool, received_at: Instant) -> Result<(), HandoverError> {
        if !accept {
            return self.seat.refuse(to);
        }
        self.seat.check_hand_over(from, to)?;
        self.refresh();
        let stop = self.arbiter.command(Command::Stop, Role::Operator, self.snapshot.t);
        self.carry_out(stop, received_at);
        self.seat.hand_over(from, to)?;
        self.announce_operator(to);
        Ok(())
    }

    /// Read the robot's latest snapshot and note whether its clock moves.
    fn refresh(&mut self) {
        let snapshot = self.robot.snapshot();
        // A connecting robot's clock may stand still: that is no silence (the backend says
        // what it waits for).
        if snapshot.t != self.snapshot.t || snapshot.link == LinkState::Connecting {
            self.last_progress = Instant::now();
        }
        self.snapshot = snapshot;
    }

    fn tick(&mut self) {
        self.refresh();
        let mut observed = self.snapshot.clone();
        if observed.fault.is_none() && self.last_progress.elapsed() > ROBOT_SILENCE {
            observed.fault = Some(format!("the robot stopped answering (no new state for {ROBOT_SILENCE:?})"));
        }
        let decision = self.arbiter.observe(&observed);
        self.carry_out(decision, Instant::now());
        if let Some(percent) = self.snapshot.health.battery_percent {
            let decision = self.arbiter.battery(percent, self.snapshot.t);
            self.carry_out(decision, Instant::now());
        }
        let state = ServerMessage::State(Box::new(StateMessage {
            t: self.snapshot.t,
            mode: self.arbiter.mode(),
            motion: self.arbiter.motion(),
            speed: self.arbiter.speed(),
            base: self.snapshot.base,
            joints: self.snapshot.joints,
            foot_force: self.snapshot.foot_force,
            feet: feet(&self.snapshot),
            gesture: self.snapshot.gesture.as_ref().map(|g| GestureState {
                gesture: g.gesture.to_string(),
                policy: g.policy.clone(),
                phase: g.phase.name().to_owned(),
                foot_target_body: g.foot_target_body,
            }),
            operator_connected: self.seat.holder_client().is_some(),
            robot: self.robot_label(),
            command_latency_ms: self.snapshot.last_command_latency.map(|d| d.as_secs_f64() * 1e3),
            health: self.snapshot.health,
            robot_link: self.snapshot.link,
            robot_link_note: self.snapshot.link_note.clone(),
            recording_failure: self.recording_failure.clone(),
        }));
        self.broadcast(UpdateKind::State, self.snapshot.t, &state);
    }

    /// The backend's name as the pages show it: the name it was started as, or, where the robot
    /// says it is another model (a Go1 Air started as `--go1-model pro`), what it says, with the
    /// mismatch (and a warning in the log, once).
    fn robot_label(&mut self) -> String {
        match &self.snapshot.reported_model {
            Some(model) if !self.robot_name.starts_with(model.as_str()) => {
                if !self.model_warned {
                    self.model_warned = true;
                    tracing::warn!(
                        "the robot says it is a {model}, but pawlink was started for a {}: check --go1-model",
                        self.robot_name
                    );
                }
                format!("{model} (says the dog; started as {})", self.robot_name)
            }
            _ => self.robot_name.clone(),
        }
    }

    fn carry_out(&mut self, decision: Decision, received_at: Instant) {
        if let Some(command) = decision.robot
            && let Err(gone) = self.robot.send(command, received_at)
        {
            tracing::error!("could not send {command:?} to the robot: {gone}");
        }
        for h in decision.happenings {
            self.publish_event(h.kind, h.motion, h.detail);
        }
    }

    fn publish_event(&self, kind: EventKind, motion: Option<pawlink_protocol::Motion>, detail: Option<String>) {
        tracing::info!(event = ?kind, ?motion, detail = detail.as_deref().unwrap_or(""), "event");
        let event = Event { t: self.snapshot.t, event: kind, motion, mode: self.arbiter.mode(), detail };
        if let Some(log) = &self.log {
            let kind = event.event.as_str().to_owned();
            let motion = event.motion.map(|m| m.as_str().to_owned());
            let detail = [motion, event.detail.clone()].into_iter().flatten().collect::<Vec<_>>().join(": ");
            log.write(
                Category::Event,
                Entry {
                    robot_t: Some(event.t),
                    kind,
                    detail: (!detail.is_empty()).then_some(detail),
                    ..Entry::default()
                },
            );
        }
        let t = event.t;
        self.broadcast(UpdateKind::Event, t, &ServerMessage::Event(event));
    }

    fn broadcast(&self, kind: UpdateKind, t: f64, message: &ServerMessage) {
        let text = serde_json::to_string(message).expect("server messages serialise").into();
        // No subscriber is fine: nobody is watching.
        let _ = self.updates.send(Update { kind, t, text });
    }
}

/// Foot positions in the body frame and heights above the ground, from the joint angles and
/// the base pose (the same for every backend).
fn feet(snapshot: &RobotSnapshot) -> [FootState; 4] {
    let q = &snapshot.joints.q;
    let body = pawlink_robot::kinematics::feet_in_body(q);
    let heights = pawlink_robot::kinematics::foot_heights(snapshot.base.pos, snapshot.base.quat, q);
    std::array::from_fn(|i| FootState { pos_body: body[i], height: heights[i] })
}
