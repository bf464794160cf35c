//! `pawlink serve --foxglove`: a Foxglove WebSocket client (written here from the protocol's
//! spec) connects to the live server, sees `serverInfo` first and the channels advertised,
//! subscribes and receives message data at the state rate; the run's MCAP recording, read back
//! with the `mcap` crate, holds the same channels with the same schemas.

mod common;

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::time::Duration;

use common::{Client, PATIENCE, server_with};
use futures_util::{SinkExt, StreamExt};
use pawlink_server::ServerConfig;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;
use tokio_tungstenite::tungstenite::{Error as WsError, Message};

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

const TOPICS: [(&str, &str); 7] = [
    ("/pawlink/state", "pawlink.State"),
    ("/pawlink/events", "pawlink.Event"),
    ("/pawlink/gesture", "pawlink.Gesture"),
    ("/robot_description", "std_msgs/String"),
    ("/tf", "foxglove.FrameTransforms"),
    ("/pawlink/foot_forces", "foxglove.SceneUpdate"),
    ("/pawlink/support", "foxglove.SceneUpdate"),
];

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pawlink-foxglove-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

async fn connect(addr: SocketAddr, headers: &[(&str, &str)]) -> Result<Socket, WsError> {
    let mut request = format!("ws://{addr}/").into_client_request().unwrap();
    for (name, value) in headers {
        let name = tokio_tungstenite::tungstenite::http::HeaderName::from_bytes(name.as_bytes()).unwrap();
        request.headers_mut().insert(name, HeaderValue::from_str(value).unwrap());
    }
    tokio::time::timeout(PATIENCE, tokio_tungstenite::connect_async(request)).await.expect("in time").map(|(ws, _)| ws)
}

async fn next_text(ws: &mut Socket) -> Value {
    loop {
        match tokio::time::timeout(PATIENCE, ws.next()).await.expect("in time") {
            Some(Ok(Message::Text(text))) => return serde_json::from_str(&text).unwrap(),
            Some(Ok(Message::Binary(_) | Message::Ping(_) | Message::Pong(_))) => continue,
            other => panic!("the connection ended: {other:?}"),
        }
    }
}

/// The next binary frame with this opcode.
async fn next_binary(ws: &mut Socket, opcode: u8) -> Vec<u8> {
    loop {
        match tokio::time::timeout(PATIENCE, ws.next()).await.expect("in time") {
            Some(Ok(Message::Binary(frame))) if frame[0] == opcode => return frame.to_vec(),
            Some(Ok(_)) => continue,
            other => panic!("the connection ended: {other:?}"),
        }
    }
}

/// One message-data frame: subscription id, log time, payload.
fn message_data(frame: &[u8]) -> (u32, u64, Value) {
    assert_eq!(frame[0], 1, "opcode 1: message data");
    let id = u32::from_le_bytes(frame[1..5].try_into().unwrap());
    let ns = u64::from_le_bytes(frame[5..13].try_into().unwrap());
    (id, ns, serde_json::from_slice(&frame[13..]).expect("a JSON payload"))
}

#[tokio::test]
async fn a_client_sees_server_info_the_channels_and_frames_at_the_state_rate_and_the_recording_holds_them() {
    let recordings = temp_dir("rec");
    let config = ServerConfig {
        foxglove: Some("127.0.0.1:0".parse().unwrap()),
        recordings: Some(recordings.clone()),
        ..ServerConfig::default()
    };
    let server = server_with(config).await;
    let addr = server.foxglove.expect("the Foxglove server listens");
    // Lichtblick's name of the protocol.
    let mut ws = connect(addr, &[("sec-websocket-protocol", "foxglove.websocket.v1")]).await.unwrap();
    let info = next_text(&mut ws).await;
    assert_eq!(info["op"], "serverInfo", "serverInfo comes first: {info}");
    assert_eq!(info["capabilities"], json!([]), "read-only, and no meshes to fetch for the built-in model");
    let advertise = next_text(&mut ws).await;
    assert_eq!(advertise["op"], "advertise");
    let channels: BTreeMap<String, Value> = advertise["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["topic"].as_str().unwrap().to_owned(), c.clone()))
        .collect();
    for (topic, schema_name) in TOPICS {
        let channel = &channels[topic];
        assert_eq!(channel["schemaName"], schema_name, "{topic}");
        assert_eq!(
            (channel["encoding"].as_str(), channel["schemaEncoding"].as_str()),
            (Some("json"), Some("jsonschema"))
        );
        let schema: Value = serde_json::from_str(channel["schema"].as_str().unwrap()).expect("the schema is JSON");
        assert_eq!(schema["type"], "object", "{topic}");
    }
    let state_schema: Value = serde_json::from_str(channels["/pawlink/state"]["schema"].as_str().unwrap()).unwrap();
    for field in ["t", "mode", "base", "joints", "foot_force", "feet", "health"] {
        assert!(
            state_schema["properties"].get(field).is_some(),
            "the state schema, from the protocol types, has {field}"
        );
    }
    let id = |topic: &str| channels[topic]["id"].as_u64().unwrap();
    let subscriptions: Vec<Value> =
        ["/pawlink/state", "/tf", "/robot_description", "/pawlink/foot_forces", "/pawlink/support", "/pawlink/gesture"]
            .iter()
            .enumerate()
            .map(|(i, topic)| json!({ "id": 100 + i, "channelId": id(topic) }))
            .collect();
    ws.send(Message::text(json!({ "op": "subscribe", "subscriptions": subscriptions }).to_string())).await.unwrap();

    // An operator makes the dog stand up, with a gesture as the page sends it.
    let mut operator = Client::operator(&server).await;
    operator.link_up().await;
    operator
        .send_json(&json!({ "type": "command", "id": 1, "command": "STAND", "source": { "kind": "gesture", "gesture": "NOD", "latency_ms": 80.0 } }))
        .await;

    let mut by_sub: BTreeMap<u32, Vec<(u64, Value)>> = BTreeMap::new();
    let deadline = tokio::time::Instant::now() + PATIENCE;
    while by_sub.get(&100).map_or(0, Vec::len) < 150 || !by_sub.contains_key(&105) {
        assert!(tokio::time::Instant::now() < deadline, "150 states and a gesture within the patience");
        match tokio::time::timeout(PATIENCE, ws.next()).await.expect("in time") {
            Some(Ok(Message::Binary(frame))) => {
                let (sub, ns, payload) = message_data(&frame);
                by_sub.entry(sub).or_default().push((ns, payload));
            }
            Some(Ok(_)) => {}
            other => panic!("the connection ended: {other:?}"),
        }
    }
    let states = &by_sub[&100];
    let transforms = &by_sub[&101];
    let description = &by_sub[&102];
    assert_eq!(description.len(), 1, "the description, once on subscribing");
    assert!(description[0].1["data"].as_str().unwrap().contains("<robot"), "a URDF");
    // At the state rate: a frame set per state, and the states 50 Hz apart in robot time.
    assert!(
        transforms.len().abs_diff(states.len()) <= 1,
        "{} frame sets for {} states",
        transforms.len(),
        states.len()
    );
    let t = |s: &Value| s["t"].as_f64().unwrap();
    let span = t(&states.last().unwrap().1) - t(&states[0].1);
    let rate = (states.len() - 1) as f64 / span;
    assert!((40.0..=60.0).contains(&rate), "{rate:.1} states a second of robot time");
    // The frames: world → the trunk at the base pose, then one per URDF joint.
    let (last_ns, last_tf) = transforms.last().unwrap();
    let frames = last_tf["transforms"].as_array().unwrap();
    let root = &frames[0];
    assert_eq!((root["parent_frame_id"].as_str(), root["child_frame_id"].as_str()), (Some("world"), Some("trunk")));
    let children: Vec<&str> = frames.iter().map(|f| f["child_frame_id"].as_str().unwrap()).collect();
    for leg in ["FR", "FL", "RR", "RL"] {
        for link in ["hip", "thigh", "calf", "foot"] {
            assert!(children.contains(&format!("{leg}_{link}").as_str()), "{leg}_{link} in {children:?}");
        }
    }
    let stamp = &root["timestamp"];
    assert_eq!(stamp["sec"].as_u64().unwrap() * 1_000_000_000 + stamp["nsec"].as_u64().unwrap(), *last_ns);
    let stood = states.iter().map(|(_, s)| s["base"]["pos"][2].as_f64().unwrap()).fold(0.0, f64::max);
    assert!(stood > 0.2, "the dog stood up: {stood:.3} m");
    let heights: Vec<f64> =
        transforms.iter().map(|(_, tf)| tf["transforms"][0]["translation"]["z"].as_f64().unwrap()).collect();
    assert!(heights.iter().cloned().fold(0.0, f64::max) > 0.2, "the trunk frame rose with it");
    // Foot forces: one arrow per foot; the support polygon under a standing dog.
    let arrows = &by_sub[&103].last().unwrap().1["entities"][0]["arrows"];
    assert_eq!(arrows.as_array().unwrap().len(), 4);
    let support = &by_sub[&104].last().unwrap().1["entities"][0];
    assert!(support["lines"][0]["points"].as_array().unwrap().len() >= 3, "a support polygon: {support}");
    assert_eq!(support["spheres"].as_array().unwrap().len(), 1, "the centre of pressure");
    // The gesture the page saw, with the verdict.
    let gesture = &by_sub[&105][0].1;
    assert_eq!((gesture["gesture"].as_str(), gesture["command"].as_str()), (Some("NOD"), Some("STAND")), "{gesture}");
    assert_eq!(gesture["accepted"], true);

    // Unsubscribed, the states stop coming.
    ws.send(Message::text(json!({ "op": "unsubscribe", "subscriptionIds": [100, 101, 103, 104, 105] }).to_string()))
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    while let Ok(Some(_)) = tokio::time::timeout(Duration::from_millis(50), ws.next()).await {}
    let quiet = tokio::time::timeout(Duration::from_millis(500), ws.next()).await;
    assert!(quiet.is_err(), "nothing after unsubscribing: {quiet:?}");

    // The recording: the same channels and schemas, the frames in it.
    let path = std::fs::read_dir(&recordings).unwrap().next().unwrap().unwrap().path();
    let deadline = tokio::time::Instant::now() + PATIENCE;
    let (topics, counts) = loop {
        let bytes = std::fs::read(&path).unwrap();
        let mut topics = BTreeMap::new();
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        for message in mcap::MessageStream::new(&bytes).unwrap() {
            let Ok(message) = message else { break };
            let schema = message.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
            topics.insert(message.channel.topic.clone(), (schema, message.channel.message_encoding.clone()));
            *counts.entry(message.channel.topic.clone()).or_default() += 1;
        }
        if counts.get("/tf").is_some_and(|&n| n > 50) && counts.contains_key("/pawlink/gesture") {
            break (topics, counts);
        }
        assert!(tokio::time::Instant::now() < deadline, "the recording's chunks hold frames: {counts:?}");
        tokio::time::sleep(Duration::from_millis(500)).await;
    };
    for (topic, schema_name) in TOPICS {
        if topic == "/pawlink/events" && !counts.contains_key(topic) {
            continue;
        }
        assert_eq!(topics.get(topic), Some(&(schema_name.to_owned(), "json".to_owned())), "{topic} in the recording");
    }
    assert_eq!(counts["/robot_description"], 1);
    assert!(counts["/tf"].abs_diff(counts["/pawlink/state"]) <= 1, "{counts:?}");
    drop(server);
    let _ = std::fs::remove_dir_all(&recordings);
}

#[tokio::test]
async fn other_hosts_foreign_origins_other_protocols_and_writes_are_refused() {
    let config = ServerConfig {
        foxglove: Some("127.0.0.1:0".parse().unwrap()),
        foxglove_origins: vec!["http://localhost:9000".into()],
        ..ServerConfig::default()
    };
    let server = server_with(config).await;
    let addr = server.foxglove.unwrap();
    let sdk = ("sec-websocket-protocol", "foxglove.sdk.v1");
    let status = |e: WsError| match e {
        WsError::Http(response) => response.status().as_u16(),
        other => panic!("{other}"),
    };
    assert_eq!(status(connect(addr, &[sdk, ("host", "evil.example:8765")]).await.unwrap_err()), 421);
    assert_eq!(status(connect(addr, &[sdk, ("origin", "https://evil.example")]).await.unwrap_err()), 403);
    assert_eq!(status(connect(addr, &[("sec-websocket-protocol", "chat")]).await.unwrap_err()), 400);
    let mut admitted = connect(addr, &[sdk, ("origin", "http://localhost:9000")]).await.expect("an admitted origin");
    assert_eq!(next_text(&mut admitted).await["op"], "serverInfo");
    assert_eq!(next_text(&mut admitted).await["op"], "advertise");
    // A client that tries to publish or call is told no; the connection stays.
    let advertise =
        json!({ "op": "advertise", "channels": [{ "id": 1, "topic": "/cmd", "encoding": "json", "schemaName": "x" }] });
    admitted.send(Message::text(advertise.to_string())).await.unwrap();
    let refused = next_text(&mut admitted).await;
    assert_eq!((refused["op"].as_str(), refused["level"].as_u64()), (Some("status"), Some(1)), "{refused}");
    assert!(refused["message"].as_str().unwrap().contains("read-only"), "{refused}");
    admitted.send(Message::text("{ not json")).await.unwrap();
    assert_eq!(next_text(&mut admitted).await["op"], "status");
    admitted.send(Message::binary(vec![1u8, 0, 0, 0, 0])).await.unwrap();
    assert!(next_text(&mut admitted).await["message"].as_str().unwrap().contains("read-only"));
    admitted
        .send(Message::text(json!({ "op": "subscribe", "subscriptions": [{ "id": 1, "channelId": 99 }] }).to_string()))
        .await
        .unwrap();
    assert!(next_text(&mut admitted).await["message"].as_str().unwrap().contains("no channel 99"));
    drop(server);
    let lan = ServerConfig { foxglove: Some("0.0.0.0:0".parse().unwrap()), ..ServerConfig::default() };
    let refused = pawlink::serve(
        ServerConfig { bind: "127.0.0.1:0".parse().unwrap(), ..lan },
        &pawlink::BackendConfig::default(),
    )
    .await;
    assert!(
        matches!(refused, Err(pawlink::ServeError::Server(pawlink_server::app::StartError::Foxglove(_)))),
        "loopback only"
    );
}

#[tokio::test]
async fn a_description_folders_meshes_are_fetched_as_package_uris_and_nothing_else() {
    let dir = temp_dir("description");
    std::fs::create_dir_all(dir.join("urdf/meshes")).unwrap();
    let urdf = r#"<robot name="dog"><link name="trunk"><visual><geometry><mesh filename="meshes/body.stl"/></geometry></visual></link></robot>"#;
    std::fs::write(dir.join("urdf/dog.urdf"), urdf).unwrap();
    std::fs::write(dir.join("urdf/meshes/body.stl"), b"solid body\nendsolid body\n").unwrap();
    let config = ServerConfig {
        foxglove: Some("127.0.0.1:0".parse().unwrap()),
        robot_description: Some(dir.clone()),
        ..ServerConfig::default()
    };
    let server = server_with(config).await;
    let mut ws = connect(server.foxglove.unwrap(), &[("sec-websocket-protocol", "foxglove.sdk.v1")]).await.unwrap();
    assert_eq!(next_text(&mut ws).await["capabilities"], json!(["assets"]));
    let advertise = next_text(&mut ws).await;
    let description =
        advertise["channels"].as_array().unwrap().iter().find(|c| c["topic"] == "/robot_description").unwrap();
    let subscribe = json!({ "op": "subscribe", "subscriptions": [{ "id": 1, "channelId": description["id"] }] });
    ws.send(Message::text(subscribe.to_string())).await.unwrap();
    let (_, _, urdf) = message_data(&next_binary(&mut ws, 1).await);
    let uri = "package://pawlink/urdf/meshes/body.stl";
    assert!(urdf["data"].as_str().unwrap().contains(uri), "mesh names as package URIs: {urdf}");
    for (request, uri, found) in [
        (7u32, uri, true),
        (8, "package://pawlink/urdf/../../etc/passwd", false),
        (9, "package://pawlink/absent.stl", false),
    ] {
        ws.send(Message::text(json!({ "op": "fetchAsset", "uri": uri, "requestId": request }).to_string()))
            .await
            .unwrap();
        let frame = next_binary(&mut ws, 4).await;
        assert_eq!(u32::from_le_bytes(frame[1..5].try_into().unwrap()), request);
        let error_len = u32::from_le_bytes(frame[6..10].try_into().unwrap()) as usize;
        if found {
            assert_eq!((frame[5], error_len), (0, 0), "found");
            assert_eq!(&frame[10..], b"solid body\nendsolid body\n");
        } else {
            assert_eq!(frame[5], 1, "{uri}: an error");
            assert!(frame.len() == 10 + error_len, "{uri}: no data");
        }
    }
    drop(server);
    let _ = std::fs::remove_dir_all(&dir);
}
