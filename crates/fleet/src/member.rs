//! A dog's side of the fleet: it publishes its status, states and events under `pawlink/NAME/`,
//! holds a liveliness token while it runs, and answers E-STOP requests — the only thing it
//! takes from the fleet.

use zenoh::handlers::FifoChannelHandler;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Publisher;
use zenoh::query::{Query, Queryable};

use crate::keys::DogName;
use crate::network::{FleetNetwork, NetworkError};
use crate::wire::{DogStatus, EstopAnswer, EstopRequest};

/// A dog joined to the fleet. Dropping it (or [`Member::leave`]) takes it off: its token goes,
/// and the hub shows it lost at once.
pub struct Member {
    name: DogName,
    session: zenoh::Session,
    status: Publisher<'static>,
    state: Publisher<'static>,
    events: Publisher<'static>,
    estops: Queryable<FifoChannelHandler<Query>>,
    _alive: LivelinessToken,
}

/// An E-STOP request from the fleet, to be carried out and answered.
pub struct EstopCall {
    query: Query,
    /// The dog's own E-STOP key: the answer's key even when the hub asked every dog at once.
    key: String,
    /// The request, or why it is not one.
    pub request: Result<EstopRequest, String>,
}

impl Member {
    /// Join the fleet as `name` on `network`.
    pub async fn join(name: DogName, network: &FleetNetwork) -> Result<Self, NetworkError> {
        let session = network.open().await?;
        let open = |e: zenoh::Error| NetworkError::Open(e.to_string());
        let status = session.declare_publisher(name.status_key()).await.map_err(open)?;
        let state = session.declare_publisher(name.state_key()).await.map_err(open)?;
        let events = session.declare_publisher(name.events_key()).await.map_err(open)?;
        let estops = session.declare_queryable(name.estop_key()).await.map_err(open)?;
        let alive = session.liveliness().declare_token(name.alive_key()).await.map_err(open)?;
        Ok(Self { name, session, status, state, events, estops, _alive: alive })
    }

    /// The dog's name.
    pub fn name(&self) -> &DogName {
        &self.name
    }

    /// Publish the fleet view's summary.
    pub async fn publish_status(&self, status: &DogStatus) {
        let json = serde_json::to_string(status).expect("a status serialises");
        if let Err(e) = self.status.put(json).await {
            tracing::warn!("fleet: the status was not sent: {e}");
        }
    }

    /// Whether anyone subscribes to the full-rate states.
    pub async fn state_wanted(&self) -> bool {
        self.state.matching_status().await.is_ok_and(|m| m.matching())
    }

    /// Publish one state (protocol v1 JSON).
    pub async fn publish_state(&self, json: &str) {
        if let Err(e) = self.state.put(json.to_owned()).await {
            tracing::warn!("fleet: a state was not sent: {e}");
        }
    }

    /// Publish one event (protocol v1 JSON).
    pub async fn publish_event(&self, json: &str) {
        if let Err(e) = self.events.put(json.to_owned()).await {
            tracing::warn!("fleet: an event was not sent: {e}");
        }
    }

    /// The next E-STOP request; `None` once the session is closed.
    pub async fn next_estop(&self) -> Option<EstopCall> {
        let query = self.estops.recv_async().await.ok()?;
        let request = match query.payload() {
            None => Err("the request has no body".to_owned()),
            Some(body) => EstopRequest::parse(&body.to_bytes())
                .ok_or_else(|| "the request is not {\"hub\": …, \"user\": …} of at most 64 characters each".to_owned()),
        };
        Some(EstopCall { query, request, key: self.name.estop_key() })
    }

    /// Leave the fleet: the token and the declarations go before the session closes.
    pub async fn leave(self) {
        if let Err(e) = self.session.close().await {
            tracing::warn!("fleet: leaving: {e}");
        }
    }
}

impl EstopCall {
    /// Answer with what the arbiter decided.
    pub async fn answer(self, answer: &EstopAnswer) {
        let json = serde_json::to_string(answer).expect("an answer serialises");
        if let Err(e) = self.query.reply(self.key, json).await {
            tracing::warn!("fleet: an E-STOP answer was not sent: {e}");
        }
    }

    /// Refuse a request that is not one (nothing was done).
    pub async fn refuse(self, why: &str) {
        if let Err(e) = self.query.reply_err(why.to_owned()).await {
            tracing::warn!("fleet: a refusal was not sent: {e}");
        }
    }
}
