//! `pawlink serve --fleet NAME`: this dog's part in a fleet (see `pawlink-fleet`). It forwards
//! the control actor's states and events to the fleet network — a 10 Hz status for the hub's
//! tiles, every state to whoever subscribes to them, every event — and carries out the fleet's
//! E-STOP requests through the arbiter, exactly as a viewer's E-STOP, logged with the hub and
//! its user. Nothing else from the fleet reaches the robot.

use std::sync::Arc;
use std::time::{Duration, Instant};

use pawlink_fleet::member::{EstopCall, Member};
use pawlink_fleet::wire::STATUS_RATE_HZ;
use pawlink_fleet::{DogName, DogStatus, EstopAnswer, FleetNetwork, NetworkError};
use pawlink_protocol::{AckStatus, Command, Role, ServerMessage, StateMessage};
use tokio::sync::broadcast::error::RecvError;
use tokio::task::JoinHandle;

use crate::control::{ControlHandle, UpdateKind};
use crate::event_log::{Category, Entry, EventLog};

/// How this server joins a fleet.
#[derive(Debug, Clone)]
pub struct FleetConfig {
    /// The dog's name in the fleet.
    pub name: DogName,
    /// Where to find the hub or the other members.
    pub network: FleetNetwork,
}

/// Join the fleet and start forwarding; the task ends (and the dog leaves) when it is aborted
/// or the control actor is gone. `page` is where this dog's own page is, for the hub's links.
pub async fn start(
    config: FleetConfig,
    control: ControlHandle,
    log: Option<Arc<EventLog>>,
    page: String,
) -> Result<JoinHandle<()>, NetworkError> {
    let member = Member::join(config.name, &config.network).await?;
    tracing::info!(dog = %member.name(), "joined the fleet");
    Ok(tokio::spawn(forward(member, control, log, page)))
}

async fn forward(member: Member, control: ControlHandle, log: Option<Arc<EventLog>>, page: String) {
    let period = Duration::from_secs_f64(1.0 / STATUS_RATE_HZ);
    let mut updates = control.subscribe();
    let mut last_status: Option<Instant> = None;
    loop {
        tokio::select! {
            update = updates.recv() => match update {
                Ok(update) => match update.kind {
                    UpdateKind::State => {
                        if member.state_wanted().await {
                            member.publish_state(&update.text).await;
                        }
                        if last_status.is_none_or(|at| at.elapsed() >= period)
                            && let Some(status) = status_of(&update.text, &page)
                        {
                            member.publish_status(&status).await;
                            last_status = Some(Instant::now());
                        }
                    }
                    UpdateKind::Event => member.publish_event(&update.text).await,
                    UpdateKind::Gesture => {}
                },
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => break,
            },
            call = member.next_estop() => match call {
                Some(call) => {
                    if !estop(call, member.name(), &control, log.as_deref()).await {
                        break;
                    }
                }
                None => break,
            },
        }
    }
    member.leave().await;
}

/// Carry out one E-STOP request; `false` once the control actor is gone.
async fn estop(call: EstopCall, dog: &DogName, control: &ControlHandle, log: Option<&EventLog>) -> bool {
    let request = match &call.request {
        Ok(request) => request.clone(),
        Err(why) => {
            tracing::warn!(dog = %dog, "fleet: refused a request that is not an E-STOP: {why}");
            if let Some(log) = log {
                let entry = Entry { kind: "fleet_request".into(), detail: Some(why.clone()), ..Entry::default() };
                log.write(Category::Refusal, entry);
            }
            let why = why.clone();
            call.refuse(&why).await;
            return true;
        }
    };
    let Ok(verdict) = control.command(Command::Estop, Role::Viewer, Instant::now()).await else { return false };
    let accepted = verdict.status == AckStatus::Accepted;
    tracing::warn!(dog = %dog, hub = %request.hub, user = %request.user, accepted, "E-STOP from the fleet");
    if let Some(log) = log {
        let entry = Entry {
            robot_t: Some(verdict.robot_t),
            kind: Command::Estop.to_string(),
            role: Some("fleet".into()),
            status: Some(if accepted { "accepted" } else { "rejected" }.into()),
            detail: Some(format!("from the fleet hub {:?}, user {:?}", request.hub, request.user)),
            ..Entry::default()
        };
        // Committed before the answer, as a page's command is before its ack.
        if let Err(why) = log.commit(Category::Command, entry).await {
            tracing::error!("the fleet's E-STOP could not be logged: {why}");
        }
    }
    let answer = EstopAnswer { dog: dog.to_string(), accepted, reason: verdict.reason, t: verdict.robot_t };
    call.answer(&answer).await;
    true
}

/// The fleet's summary of one state message.
fn status_of(text: &str, page: &str) -> Option<DogStatus> {
    let Ok(ServerMessage::State(state)) = serde_json::from_str::<ServerMessage>(text) else { return None };
    let StateMessage { t, mode, motion, robot, robot_link, health, operator_connected, base, joints, .. } = *state;
    Some(DogStatus {
        t,
        mode,
        motion,
        robot,
        robot_link,
        health,
        operator_connected,
        base_pos: base.pos,
        base_quat: base.quat,
        q: joints.q,
        page: Some(page.to_owned()),
    })
}
