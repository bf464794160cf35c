//! The hub's side of the fleet: it follows every dog's status, events and liveliness, tells a
//! live dog from a lost one, and asks dogs for E-STOPs.

use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;
use zenoh::query::ConsolidationMode;
use zenoh::sample::SampleKind;

use crate::keys::{self, DogName};
use crate::network::{FleetNetwork, NetworkError};
use crate::wire::{DogStatus, EstopAnswer, EstopRequest};

/// A dog whose status has not come for this long is lost (its status comes at 10 Hz).
pub const LOST_AFTER: Duration = Duration::from_millis(500);

/// How long the hub waits for a dog's answer to an E-STOP.
pub const ESTOP_PATIENCE: Duration = Duration::from_secs(2);

/// How many recent events a tile shows.
pub const RECENT_EVENTS: usize = 6;

/// What the hub knows of one dog, as `/fleet.json` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DogView {
    /// The dog's name.
    pub name: String,
    /// `live` or `lost`.
    pub status: &'static str,
    /// Its control mode (`estop`, `standing`, …), from the latest status.
    pub mode: Option<pawlink_protocol::Mode>,
    /// Robot time of the latest status, s.
    pub t: Option<f64>,
    /// Seconds since the hub last heard the dog.
    pub silent_s: f64,
    /// The latest status.
    pub latest: Option<DogStatus>,
    /// The latest events, oldest first (protocol v1 event objects).
    pub events: Vec<serde_json::Value>,
}

#[derive(Default)]
struct Dog {
    latest: Option<DogStatus>,
    heard: Option<Instant>,
    alive: bool,
    events: VecDeque<serde_json::Value>,
}

impl Dog {
    fn live(&self, now: Instant) -> bool {
        self.alive && self.heard.is_some_and(|heard| now.duration_since(heard) < LOST_AFTER)
    }
}

type Table = Arc<Mutex<BTreeMap<DogName, Dog>>>;

/// Why a dog did not confirm an E-STOP.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EstopFailure {
    /// The name is not a dog name.
    #[error("{0}")]
    BadName(String),
    /// Nobody answered in time: the dog may not have stopped.
    #[error("{0} did not answer within {1:?}: it may not have stopped")]
    NoAnswer(String, Duration),
    /// The dog refused the request (it was not one).
    #[error("{0} refused: {1}")]
    Refused(String, String),
    /// The query could not be sent.
    #[error("the fleet network: {0}")]
    Network(String),
}

/// The hub's view of the fleet, kept up to date by Zenoh subscribers.
pub struct Roster {
    session: zenoh::Session,
    hub: String,
    dogs: Table,
}

impl Roster {
    /// Join `network` as hub `hub` and follow every dog.
    pub async fn follow(hub: &str, network: &FleetNetwork) -> Result<Self, NetworkError> {
        let session = network.open().await?;
        let open = |e: zenoh::Error| NetworkError::Open(e.to_string());
        let dogs = Table::default();
        let statuses = session.declare_subscriber(keys::ALL_STATUS).await.map_err(open)?;
        let table = dogs.clone();
        tokio::spawn(async move {
            while let Ok(sample) = statuses.recv_async().await {
                let (Some(name), Ok(status)) =
                    (keys::dog_of(sample.key_expr()), serde_json::from_slice(&sample.payload().to_bytes()))
                else {
                    tracing::warn!("fleet: a status on {} is not one: ignored", sample.key_expr());
                    continue;
                };
                let mut table = table.lock().expect("the roster lock");
                let dog = table.entry(name).or_default();
                dog.latest = Some(status);
                dog.heard = Some(Instant::now());
            }
        });
        let events = session.declare_subscriber(keys::ALL_EVENTS).await.map_err(open)?;
        let table = dogs.clone();
        tokio::spawn(async move {
            while let Ok(sample) = events.recv_async().await {
                let (Some(name), Ok(event)) = (
                    keys::dog_of(sample.key_expr()),
                    serde_json::from_slice::<serde_json::Value>(&sample.payload().to_bytes()),
                ) else {
                    continue;
                };
                let mut table = table.lock().expect("the roster lock");
                let recent = &mut table.entry(name).or_default().events;
                recent.push_back(event);
                while recent.len() > RECENT_EVENTS {
                    recent.pop_front();
                }
            }
        });
        let tokens = session.liveliness().declare_subscriber(keys::ALL_ALIVE).history(true).await.map_err(open)?;
        let table = dogs.clone();
        tokio::spawn(async move {
            while let Ok(sample) = tokens.recv_async().await {
                let Some(name) = keys::dog_of(sample.key_expr()) else { continue };
                let alive = sample.kind() == SampleKind::Put;
                tracing::info!(dog = %name, alive, "fleet: liveliness");
                table.lock().expect("the roster lock").entry(name).or_default().alive = alive;
            }
        });
        Ok(Self { session, hub: hub.to_owned(), dogs })
    }

    /// Every dog heard of since the hub started, by name.
    pub fn dogs(&self) -> Vec<DogView> {
        let now = Instant::now();
        let table = self.dogs.lock().expect("the roster lock");
        table
            .iter()
            .map(|(name, dog)| DogView {
                name: name.to_string(),
                status: if dog.live(now) { "live" } else { "lost" },
                mode: dog.latest.as_ref().map(|s| s.mode),
                t: dog.latest.as_ref().map(|s| s.t),
                silent_s: dog.heard.map_or(f64::INFINITY, |heard| now.duration_since(heard).as_secs_f64()),
                latest: dog.latest.clone(),
                events: dog.events.iter().cloned().collect(),
            })
            .collect()
    }

    /// Ask dog `name` for an E-STOP on behalf of `user`.
    pub async fn estop(&self, name: &str, user: &str) -> Result<EstopAnswer, EstopFailure> {
        let dog = DogName::new(name).map_err(|e| EstopFailure::BadName(e.to_string()))?;
        let mut answers = self.ask(&dog.estop_key(), user).await?;
        answers.remove(dog.as_str()).unwrap_or_else(|| Err(EstopFailure::NoAnswer(dog.to_string(), ESTOP_PATIENCE)))
    }

    /// Ask every dog at once; dogs the roster knows that did not answer are listed as such.
    pub async fn estop_all(&self, user: &str) -> BTreeMap<String, Result<EstopAnswer, EstopFailure>> {
        let mut answers = match self.ask("pawlink/*/estop", user).await {
            Ok(answers) => answers,
            Err(e) => return self.dogs().into_iter().map(|d| (d.name, Err(e.clone()))).collect(),
        };
        for dog in self.dogs() {
            answers
                .entry(dog.name.clone())
                .or_insert_with(|| Err(EstopFailure::NoAnswer(dog.name.clone(), ESTOP_PATIENCE)));
        }
        answers
    }

    async fn ask(
        &self,
        selector: &str,
        user: &str,
    ) -> Result<BTreeMap<String, Result<EstopAnswer, EstopFailure>>, EstopFailure> {
        let request = EstopRequest { hub: self.hub.clone(), user: user.to_owned() };
        let body = serde_json::to_string(&request).expect("a request serialises");
        let replies = self
            .session
            .get(selector)
            .payload(body)
            .consolidation(ConsolidationMode::None)
            .timeout(ESTOP_PATIENCE)
            .await
            .map_err(|e| EstopFailure::Network(e.to_string()))?;
        let mut answers = BTreeMap::new();
        while let Ok(reply) = replies.recv_async().await {
            match reply.result() {
                Ok(sample) => {
                    let Some(dog) = keys::dog_of(sample.key_expr()) else { continue };
                    let answer = serde_json::from_slice::<EstopAnswer>(&sample.payload().to_bytes())
                        .map_err(|e| EstopFailure::Refused(dog.to_string(), format!("an answer that is not one: {e}")));
                    answers.insert(dog.to_string(), answer);
                }
                Err(error) => {
                    let why =
                        error.payload().try_to_string().map_or_else(|_| "(not text)".to_owned(), |s| s.into_owned());
                    tracing::warn!("fleet: an E-STOP was refused: {why}");
                }
            }
        }
        Ok(answers)
    }

    /// Leave the fleet network.
    pub async fn leave(self) {
        let _ = self.session.close().await;
    }
}
