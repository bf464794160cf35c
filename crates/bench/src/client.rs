//! A minimal protocol client for the benchmarks: a reader task keeps the socket answered.

use std::time::Instant;

use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::sync::mpsc;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::Message;

/// A connected client.
pub struct Client {
    outgoing: mpsc::UnboundedSender<Message>,
    /// Each message with the time it was read off the socket.
    incoming: mpsc::UnboundedReceiver<(Instant, Value)>,
    next_id: u64,
}

impl Client {
    /// Connect to `addr` and say hello with `role` (and `token`).
    /// Like a browser, the client sets `TCP_NODELAY` (without it, Nagle's algorithm on the client
    /// side holds a command back until the server acknowledges the previous frame: ≈ 20 ms).
    pub async fn connect(addr: &str, role: &str, token: Option<&str>) -> Result<Client, String> {
        let (ws, _) = tokio_tungstenite::connect_async_with_config(format!("ws://{addr}/ws"), None, true)
            .await
            .map_err(|e| e.to_string())?;
        Client::over(ws, role, token).await
    }

    /// Say hello with `role` (and `token`) over an open websocket (plain or TLS).
    pub async fn over<S>(ws: WebSocketStream<S>, role: &str, token: Option<&str>) -> Result<Client, String>
    where
        S: AsyncRead + AsyncWrite + Unpin + Send + 'static,
    {
        let (mut sink, mut stream) = ws.split();
        let (out_tx, mut out_rx) = mpsc::unbounded_channel::<Message>();
        let (in_tx, in_rx) = mpsc::unbounded_channel();
        tokio::spawn(async move {
            while let Some(message) = out_rx.recv().await {
                if sink.send(message).await.is_err() {
                    break;
                }
            }
        });
        tokio::spawn(async move {
            while let Some(Ok(frame)) = stream.next().await {
                let at = Instant::now();
                if let Message::Text(text) = frame
                    && let Ok(value) = serde_json::from_str::<Value>(text.as_str())
                    && in_tx.send((at, value)).is_err()
                {
                    break;
                }
            }
        });
        let mut client = Client { outgoing: out_tx, incoming: in_rx, next_id: 1 };
        let mut hello = json!({"type": "hello", "role": role});
        if let Some(token) = token {
            hello["token"] = json!(token);
        }
        client.send(&hello);
        let welcome = client.next_of("welcome").await?;
        if welcome["role"] != role {
            return Err(format!("unexpected welcome: {welcome}"));
        }
        Ok(client)
    }

    /// Send a message.
    pub fn send(&self, value: &Value) {
        let _ = self.outgoing.send(Message::Text(value.to_string().into()));
    }

    /// The next message and when it arrived.
    pub async fn next_timed(&mut self) -> Result<(Instant, Value), String> {
        tokio::time::timeout(std::time::Duration::from_secs(30), self.incoming.recv())
            .await
            .map_err(|_| "no message within 30 s".to_owned())?
            .ok_or_else(|| "connection closed".to_owned())
    }

    /// The next message of type `kind`, skipping others.
    pub async fn next_of(&mut self, kind: &str) -> Result<Value, String> {
        loop {
            let (_, value) = self.next_timed().await?;
            if value["type"] == kind {
                return Ok(value);
            }
        }
    }

    /// Send a command and wait for its ack.
    pub async fn command(&mut self, command: &str) -> Result<Value, String> {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({"type": "command", "id": id, "command": command}));
        loop {
            let ack = self.next_of("ack").await?;
            if ack["id"] == id {
                return Ok(ack);
            }
        }
    }

    /// Read states until `done` holds.
    pub async fn until(&mut self, mut done: impl FnMut(&Value) -> bool) -> Result<Value, String> {
        loop {
            let state = self.next_of("state").await?;
            if done(&state) {
                return Ok(state);
            }
        }
    }
}
