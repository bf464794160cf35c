//! A real server on a loopback port, and a protocol client for it.

#![allow(dead_code)] // each test file uses its own part of these helpers

pub mod process;

use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use pawlink::BackendConfig;
use pawlink_server::{RunningServer, ServerConfig};
use serde_json::{Value, json};
use tokio::net::TcpStream;
use tokio::sync::mpsc;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream, connect_async};

/// Wall-clock bound on any wait in these tests; the checks themselves use robot time.
pub const PATIENCE: Duration = Duration::from_secs(60);

pub async fn server() -> RunningServer {
    server_with(ServerConfig::default()).await
}

/// A server with `config` over the simulated Go1.
pub async fn server_with(config: ServerConfig) -> RunningServer {
    server_on(config, &BackendConfig::default()).await
}

/// A server with `config` over the backend `backend` asks for.
pub async fn server_on(mut config: ServerConfig, backend: &BackendConfig) -> RunningServer {
    config.bind = "127.0.0.1:0".parse().unwrap();
    config.operator_token = Some("operator-secret-of-the-server-tests".into());
    pawlink::serve(config, backend).await.expect("server starts")
}

/// `GET /healthz` on a connection of its own.
pub async fn healthz(server: std::net::SocketAddr) -> Value {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut stream = TcpStream::connect(server).await.unwrap();
    let request = format!("GET /healthz HTTP/1.1\r\nHost: {server}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).await.unwrap();
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    serde_json::from_str(answer.split("\r\n\r\n").nth(1).unwrap()).unwrap()
}

/// A protocol client. A background task keeps reading the socket (so pings are answered
/// however slowly the test reads) and forwards what arrives.
pub struct Client {
    outgoing: mpsc::UnboundedSender<Message>,
    incoming: mpsc::UnboundedReceiver<Message>,
    /// Messages taken off the channel but not yet read.
    held: std::collections::VecDeque<Message>,
    next_id: u64,
    /// The latest state seen while reading.
    pub last_state: Option<Value>,
    /// Events seen while reading.
    pub events: Vec<Value>,
    /// The close frame's code and reason, once the server closed.
    pub close_frame: Option<(u16, String)>,
}

async fn pump(
    mut ws: WebSocketStream<MaybeTlsStream<TcpStream>>,
    mut outgoing: mpsc::UnboundedReceiver<Message>,
    incoming: mpsc::UnboundedSender<Message>,
) {
    loop {
        tokio::select! {
            frame = ws.next() => match frame {
                Some(Ok(message)) => {
                    if incoming.send(message).is_err() {
                        break;
                    }
                }
                _ => break,
            },
            message = outgoing.recv() => match message {
                Some(message) => {
                    let _ = ws.send(message).await;
                }
                None => {
                    let _ = ws.close(None).await;
                    break;
                }
            },
        }
    }
}

impl Client {
    /// Connect without saying hello.
    pub async fn raw(server: &RunningServer) -> Client {
        let (ws, _) = connect_async(format!("ws://{}/ws", server.addr)).await.expect("websocket connects");
        let (out_tx, out_rx) = mpsc::unbounded_channel();
        let (in_tx, in_rx) = mpsc::unbounded_channel();
        tokio::spawn(pump(ws, out_rx, in_tx));
        Client {
            outgoing: out_tx,
            incoming: in_rx,
            held: Default::default(),
            next_id: 1,
            last_state: None,
            events: Vec::new(),
            close_frame: None,
        }
    }

    /// Send a raw frame.
    pub fn send_frame(&mut self, message: Message) {
        let _ = self.outgoing.send(message);
    }

    /// Connect and say hello; returns the client and the server's first answer.
    pub async fn hello(server: &RunningServer, role: &str, token: Option<&str>) -> (Client, Value) {
        let mut hello = json!({"type": "hello", "role": role});
        if let Some(token) = token {
            hello["token"] = json!(token);
        }
        Client::hello_with(server, &hello).await
    }

    /// Connect and send `hello` as it is; returns the client and the server's first answer.
    pub async fn hello_with(server: &RunningServer, hello: &Value) -> (Client, Value) {
        let mut client = Client::raw(server).await;
        client.send_json(hello).await;
        let answer = client.next_non_state().await.expect("an answer to hello");
        (client, answer)
    }

    /// A sender of frames on this connection, for a task of its own (a heartbeat).
    pub fn sender(&self) -> mpsc::UnboundedSender<Message> {
        self.outgoing.clone()
    }

    pub async fn operator(server: &RunningServer) -> Client {
        let (client, welcome) = Client::hello(server, "operator", Some("operator-secret-of-the-server-tests")).await;
        assert_eq!(welcome["type"], "welcome", "{welcome}");
        assert_eq!(welcome["role"], "operator");
        client
    }

    pub async fn viewer(server: &RunningServer) -> Client {
        let (client, welcome) = Client::hello(server, "viewer", None).await;
        assert_eq!(welcome["type"], "welcome", "{welcome}");
        client
    }

    pub async fn send_json(&mut self, value: &Value) {
        self.send_frame(Message::Text(value.to_string().into()));
    }

    pub async fn send_text(&mut self, text: &str) {
        self.send_frame(Message::Text(text.to_owned().into()));
    }

    /// The next message, or `None` when the connection closed. Pings are answered by the library.
    pub async fn next(&mut self) -> Option<Value> {
        loop {
            let frame = match self.held.pop_front() {
                Some(message) => Some(message),
                None => tokio::time::timeout(PATIENCE, self.incoming.recv()).await.expect("server keeps talking"),
            };
            match frame {
                None => return None,
                Some(Message::Text(text)) => {
                    let value: Value = serde_json::from_str(text.as_str()).expect("server sends JSON");
                    match value["type"].as_str() {
                        Some("state") => self.last_state = Some(value.clone()),
                        Some("event") => self.events.push(value.clone()),
                        _ => {}
                    }
                    return Some(value);
                }
                Some(Message::Close(frame)) => {
                    self.close_frame = frame.map(|f| (u16::from(f.code), f.reason.to_string()));
                    return None;
                }
                Some(_) => {}
            }
        }
    }

    /// The next message that is not a state or an event.
    pub async fn next_non_state(&mut self) -> Option<Value> {
        loop {
            let value = self.next().await?;
            if !matches!(value["type"].as_str(), Some("state" | "event")) {
                return Some(value);
            }
        }
    }

    /// Send a command and return its ack (and any error before it).
    pub async fn command(&mut self, command: &str) -> (Value, Option<Value>) {
        let id = self.next_id;
        self.next_id += 1;
        self.send_json(&json!({"type": "command", "id": id, "command": command})).await;
        let mut error = None;
        loop {
            let value = self.next_non_state().await.expect("an ack");
            match value["type"].as_str() {
                Some("ack") => {
                    assert_eq!(value["id"], id, "ack for the right command");
                    return (value, error);
                }
                Some("error") => error = Some(value),
                other => panic!("unexpected {other:?}: {value}"),
            }
        }
    }

    /// Send a command that must be accepted.
    pub async fn accepted(&mut self, command: &str) {
        let (ack, _) = self.command(command).await;
        assert_eq!(ack["status"], "accepted", "{command}: {ack}");
    }

    /// The next state message.
    pub async fn state(&mut self) -> Value {
        loop {
            let value = self.next().await.expect("states keep coming");
            if value["type"] == "state" {
                return value;
            }
        }
    }

    /// Read states until the robot's link is up (a Go1's first second of states is
    /// "connecting", and motion waits until then); returns that state.
    pub async fn link_up(&mut self) -> Value {
        let wait = async {
            loop {
                let state = self.state().await;
                if state["robot_link"] == "up" {
                    return state;
                }
            }
        };
        tokio::time::timeout(PATIENCE, wait).await.expect("the robot's link comes up")
    }

    /// Skip the states already received, keeping everything else for later reads.
    fn catch_up(&mut self) {
        while let Ok(message) = self.incoming.try_recv() {
            let is_update = matches!(&message, Message::Text(t) if t.as_str().starts_with(r#"{"type":"state""#));
            if is_update {
                continue;
            }
            self.held.push_back(message);
        }
    }

    /// Read states until `done` holds or `seconds` of robot time pass (counted from the newest
    /// state already received); returns the last state and whether `done` held.
    pub async fn until(&mut self, seconds: f64, mut done: impl FnMut(&Value) -> bool) -> (Value, bool) {
        self.catch_up();
        let start = self.state().await["t"].as_f64().unwrap();
        loop {
            let state = self.state().await;
            if done(&state) {
                return (state, true);
            }
            if state["t"].as_f64().unwrap() - start > seconds {
                return (state, false);
            }
        }
    }
}

pub fn height(state: &Value) -> f64 {
    state["base"]["pos"][2].as_f64().unwrap()
}

/// The shipped policies, loaded for the simulated Go1 as the server loads them.
pub fn shipped_library() -> pawlink_policies::PolicyLibrary {
    pawlink_policies::PolicyLibrary::load_dir(
        &pawlink_policies::library::shipped_models_dir(),
        &pawlink_policies::RobotSpec::go1(Some(pawlink_sim::GO1_MJCF)),
    )
    .expect("the shipped policies load")
}
