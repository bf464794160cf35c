//! The channels pawlink offers Foxglove and Lichtblick, live and in recordings: their topics,
//! schemas, and the messages each state, event or gesture becomes.
//!
//! Every channel is JSON with a JSON Schema. The robot's own messages keep the page protocol's
//! text (their schemas are generated from the protocol types); the 3D panel's inputs use
//! Foxglove's well-known schema names (`foxglove.FrameTransforms`, `foxglove.SceneUpdate`),
//! which Foxglove and Lichtblick read in JSON as in Protobuf.

use glam::{Affine3A, Quat, Vec3};
use pawlink_protocol::StateMessage;
use pawlink_viz::balance;
use pawlink_viz::model::RobotModel;
use pawlink_viz::sample::Sample;
use pawlink_viz::scene::Scene;
use serde_json::{Value, json};

use crate::control::{Update, UpdateKind};

/// The state topic: the page protocol's `state` message as sent to the pages.
pub const STATE_TOPIC: &str = "/pawlink/state";
/// The event topic: the page protocol's `event` messages.
pub const EVENT_TOPIC: &str = "/pawlink/events";
/// The gestures the operator's page recognised and sent as commands.
pub const GESTURE_TOPIC: &str = "/pawlink/gesture";
/// The URDF the 3D panel draws (as ROS publishes it: a `std_msgs/String`).
pub const DESCRIPTION_TOPIC: &str = "/robot_description";
/// Every link's frame: world → base → each link, from the joint angles.
pub const TF_TOPIC: &str = "/tf";
/// The vertical foot forces as arrows at the feet.
pub const FOOT_FORCE_TOPIC: &str = "/pawlink/foot_forces";
/// The support polygon of the feet in contact and the centre of pressure.
pub const SUPPORT_TOPIC: &str = "/pawlink/support";

/// The world frame: the ground plane, z up.
pub const WORLD_FRAME: &str = "world";
/// Arrow length per newton of foot force, m (a standing 12 kg Go1's ≈ 30 N: 15 cm).
const ARROW_M_PER_N: f32 = 0.005;

/// One channel: what a client is told of it (`advertise`) and what the recording's channel and
/// schema records hold.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    /// Topic name.
    pub topic: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// The JSON Schema, as text.
    pub schema: String,
}

/// Which channel a message belongs to (indexes [`channel_specs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// [`STATE_TOPIC`].
    State,
    /// [`EVENT_TOPIC`].
    Events,
    /// [`GESTURE_TOPIC`].
    Gesture,
    /// [`DESCRIPTION_TOPIC`].
    Description,
    /// [`TF_TOPIC`].
    Transforms,
    /// [`FOOT_FORCE_TOPIC`].
    FootForces,
    /// [`SUPPORT_TOPIC`].
    Support,
}

impl Topic {
    /// Every topic, in channel order.
    pub const ALL: [Topic; 7] = [
        Topic::State,
        Topic::Events,
        Topic::Gesture,
        Topic::Description,
        Topic::Transforms,
        Topic::FootForces,
        Topic::Support,
    ];

    /// Position in [`Topic::ALL`] (and in [`channel_specs`]).
    pub fn index(self) -> usize {
        Topic::ALL.iter().position(|t| *t == self).unwrap_or(0)
    }
}

fn with_type_tag(mut schema: Value, tag: &str, title: &str) -> String {
    schema["title"] = json!(title);
    if let Some(properties) = schema.get_mut("properties").and_then(Value::as_object_mut) {
        properties.insert("type".into(), json!({ "const": tag, "description": "the page protocol's message type" }));
    }
    schema.to_string()
}

fn object(title: &str, properties: Value) -> String {
    json!({ "title": title, "type": "object", "properties": properties }).to_string()
}

fn time() -> Value {
    json!({ "type": "object", "properties": { "sec": { "type": "integer" }, "nsec": { "type": "integer" } } })
}

fn xyz() -> Value {
    json!({ "type": "object", "properties": { "x": { "type": "number" }, "y": { "type": "number" }, "z": { "type": "number" } } })
}

fn quaternion() -> Value {
    let n = json!({ "type": "number" });
    json!({ "type": "object", "properties": { "x": n, "y": n, "z": n, "w": n } })
}

fn pose() -> Value {
    json!({ "type": "object", "properties": { "position": xyz(), "orientation": quaternion() } })
}

fn colour() -> Value {
    let n = json!({ "type": "number" });
    json!({ "type": "object", "properties": { "r": n, "g": n, "b": n, "a": n } })
}

/// The channels, in [`Topic::ALL`] order.
pub fn channel_specs() -> Vec<ChannelSpec> {
    let state = with_type_tag(
        serde_json::to_value(schemars::schema_for!(StateMessage)).unwrap_or_default(),
        "state",
        "pawlink state (docs/protocol.md)",
    );
    let event = with_type_tag(
        serde_json::to_value(schemars::schema_for!(pawlink_protocol::Event)).unwrap_or_default(),
        "event",
        "pawlink event (docs/protocol.md)",
    );
    let gesture = object(
        "pawlink gesture seen by the operator's page",
        json!({
            "t": { "type": "number", "description": "robot time when the command arrived, s" },
            "gesture": { "type": "string", "description": "what the classifier read: OPEN_PALM, NOD, …" },
            "command": { "type": "string", "description": "the command the page sent for it" },
            "latency_ms": { "type": ["number", "null"], "description": "camera frame → command sent, ms" },
            "accepted": { "type": "boolean" },
            "reason": { "type": ["string", "null"], "description": "why the arbiter refused it" }
        }),
    );
    let transform = json!({ "type": "object", "properties": {
        "timestamp": time(), "parent_frame_id": { "type": "string" }, "child_frame_id": { "type": "string" },
        "translation": xyz(), "rotation": quaternion()
    }});
    let entity = json!({ "type": "object", "properties": {
        "timestamp": time(), "frame_id": { "type": "string" }, "id": { "type": "string" }, "lifetime": time(),
        "frame_locked": { "type": "boolean" },
        "arrows": { "type": "array", "items": { "type": "object", "properties": {
            "pose": pose(), "shaft_length": { "type": "number" }, "shaft_diameter": { "type": "number" },
            "head_length": { "type": "number" }, "head_diameter": { "type": "number" }, "color": colour() } } },
        "spheres": { "type": "array", "items": { "type": "object", "properties": { "pose": pose(), "size": xyz(), "color": colour() } } },
        "lines": { "type": "array", "items": { "type": "object", "properties": {
            "type": { "type": "integer" }, "pose": pose(), "thickness": { "type": "number" },
            "scale_invisible": { "type": "boolean" }, "points": { "type": "array", "items": xyz() }, "color": colour() } } }
    }});
    let scene = object(
        "foxglove.SceneUpdate",
        json!({ "deletions": { "type": "array" }, "entities": { "type": "array", "items": entity } }),
    );
    let spec = |topic, schema_name, schema: String| ChannelSpec { topic, schema_name, schema };
    vec![
        spec(STATE_TOPIC, "pawlink.State", state),
        spec(EVENT_TOPIC, "pawlink.Event", event),
        spec(GESTURE_TOPIC, "pawlink.Gesture", gesture),
        spec(DESCRIPTION_TOPIC, "std_msgs/String", object("std_msgs/String", json!({ "data": { "type": "string" } }))),
        spec(
            TF_TOPIC,
            "foxglove.FrameTransforms",
            object("foxglove.FrameTransforms", json!({ "transforms": { "type": "array", "items": transform } })),
        ),
        spec(FOOT_FORCE_TOPIC, "foxglove.SceneUpdate", scene.clone()),
        spec(SUPPORT_TOPIC, "foxglove.SceneUpdate", scene),
    ]
}

/// One message for one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Its channel.
    pub topic: Topic,
    /// The JSON payload.
    pub payload: Vec<u8>,
}

fn stamp(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

/// `value` to a multiple of `step`, as the short decimal JSON will print: the frames change every
/// message, and digits below what anyone can see only make the recordings larger.
fn rounded(value: f32, step: f64) -> f64 {
    (f64::from(value) / step).round() * step
}

/// A position to 0.1 mm.
fn v3(v: Vec3) -> Value {
    json!({ "x": rounded(v.x, 1e-4), "y": rounded(v.y, 1e-4), "z": rounded(v.z, 1e-4) })
}

/// A rotation's components to 1e-5 (a thousandth of a degree).
fn quat(q: Quat) -> Value {
    json!({ "x": rounded(q.x, 1e-5), "y": rounded(q.y, 1e-5), "z": rounded(q.z, 1e-5), "w": rounded(q.w, 1e-5) })
}

/// What the channels are made from: the robot description the 3D panel draws.
pub struct Channels {
    scene: Scene,
    model: RobotModel,
    /// The `/robot_description` message.
    description: Vec<u8>,
}

impl Channels {
    /// Channels for the robot of `urdf` (the URDF as the 3D panel will read it).
    pub fn new(urdf: &str) -> Result<Channels, String> {
        let model = RobotModel::from_urdf(urdf).map_err(|e| format!("the robot description: {e}"))?;
        let description = json!({ "data": urdf }).to_string().into_bytes();
        Ok(Channels { scene: Scene::new(model.clone()), model, description })
    }

    /// The `/robot_description` message.
    pub fn description(&self) -> Message {
        Message { topic: Topic::Description, payload: self.description.clone() }
    }

    /// The messages of one update, stamped `ns` (wall clock, as the messages' log time): a
    /// state gives the state, the transforms, the foot forces and the support polygon; an event
    /// or a gesture its own message. A state that does not parse gives only itself.
    pub fn messages(&self, update: &Update, ns: u64) -> Vec<Message> {
        let own = Message { topic: topic_of(update.kind), payload: update.text.as_bytes().to_vec() };
        if update.kind != UpdateKind::State {
            return vec![own];
        }
        let Ok(pawlink_protocol::ServerMessage::State(state)) = serde_json::from_str(update.text.as_str()) else {
            return vec![own];
        };
        let mut out = vec![own];
        out.extend(self.scene_messages(&state, ns));
        out
    }

    fn scene_messages(&self, state: &StateMessage, ns: u64) -> [Message; 3] {
        let sample = Sample::from_state(state);
        let poses = self.scene.link_poses(&sample);
        let message = |topic, value: Value| Message { topic, payload: value.to_string().into_bytes() };
        [
            message(Topic::Transforms, self.transforms(&poses, ns)),
            message(Topic::FootForces, self.foot_forces(&sample, &poses, ns)),
            message(Topic::Support, self.support(&sample, &poses, ns)),
        ]
    }

    fn transforms(&self, poses: &[Affine3A], ns: u64) -> Value {
        let transform = |parent: &str, child: &str, pose: Affine3A| {
            let (_, rotation, translation) = pose.to_scale_rotation_translation();
            json!({
                "timestamp": stamp(ns), "parent_frame_id": parent, "child_frame_id": child,
                "translation": v3(translation), "rotation": quat(rotation.normalize())
            })
        };
        let root = &self.model.links[self.model.root].name;
        let mut transforms = vec![transform(WORLD_FRAME, root, poses[self.model.root])];
        for joint in &self.model.joints {
            let relative = poses[joint.parent].inverse() * poses[joint.child];
            transforms.push(transform(
                &self.model.links[joint.parent].name,
                &self.model.links[joint.child].name,
                relative,
            ));
        }
        json!({ "transforms": transforms })
    }

    fn foot_forces(&self, sample: &Sample, poses: &[Affine3A], ns: u64) -> Value {
        // An arrow points along its pose's x axis: turned to point up.
        let up = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
        let arrows: Vec<Value> = self
            .scene
            .foot_loads(sample, poses)
            .into_iter()
            .map(|(_, load)| {
                let loaded = load.in_contact();
                json!({
                    "pose": { "position": v3(load.ground), "orientation": quat(up) },
                    "shaft_length": rounded((load.force.max(0.0) * ARROW_M_PER_N).max(0.001), 1e-3),
                    "shaft_diameter": 0.012, "head_length": 0.03, "head_diameter": 0.03,
                    "color": if loaded { json!({ "r": 0.1, "g": 0.7, "b": 0.3, "a": 1.0 }) }
                             else { json!({ "r": 0.6, "g": 0.6, "b": 0.6, "a": 0.6 }) }
                })
            })
            .collect();
        scene_update("foot_forces", ns, json!({ "arrows": arrows }))
    }

    fn support(&self, sample: &Sample, poses: &[Affine3A], ns: u64) -> Value {
        let loads: Vec<_> = self.scene.foot_loads(sample, poses).into_iter().map(|(_, l)| l).collect();
        let polygon = balance::support_polygon(&loads);
        let points: Vec<Value> = polygon.iter().map(|p| v3(p.extend(0.002))).collect();
        let lines = if points.len() >= 2 {
            // Line type 2: a closed loop.
            vec![json!({
                "type": 2, "pose": { "position": v3(Vec3::ZERO), "orientation": quat(Quat::IDENTITY) },
                "thickness": 0.01, "scale_invisible": false, "points": points,
                "color": { "r": 0.2, "g": 0.5, "b": 0.95, "a": 1.0 }
            })]
        } else {
            Vec::new()
        };
        let spheres: Vec<Value> = balance::centre_of_pressure(&loads)
            .map(|cop| {
                let inside = balance::inside_margin(&polygon, cop).is_some_and(|m| m > 0.0);
                json!({
                    "pose": { "position": v3(cop.extend(0.004)), "orientation": quat(Quat::IDENTITY) },
                    "size": { "x": 0.03, "y": 0.03, "z": 0.03 },
                    "color": if inside { json!({ "r": 0.95, "g": 0.8, "b": 0.1, "a": 1.0 }) }
                             else { json!({ "r": 0.9, "g": 0.15, "b": 0.1, "a": 1.0 }) }
                })
            })
            .into_iter()
            .collect();
        scene_update("support", ns, json!({ "lines": lines, "spheres": spheres }))
    }
}

/// A scene update replacing entity `id` (in the world frame) with `shapes`.
fn scene_update(id: &str, ns: u64, shapes: Value) -> Value {
    let mut entity = json!({
        "timestamp": stamp(ns), "frame_id": WORLD_FRAME, "id": id,
        "lifetime": { "sec": 0, "nsec": 0 }, "frame_locked": false,
    });
    if let (Some(entity), Some(shapes)) = (entity.as_object_mut(), shapes.as_object()) {
        entity.extend(shapes.clone());
    }
    json!({ "deletions": [], "entities": [entity] })
}

fn topic_of(kind: UpdateKind) -> Topic {
    match kind {
        UpdateKind::State => Topic::State,
        UpdateKind::Event => Topic::Events,
        UpdateKind::Gesture => Topic::Gesture,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every topic a string of `value` starts with (`/topic.field[0]` → `/topic`).
    fn topics_named(value: &Value, out: &mut Vec<String>) {
        match value {
            Value::String(s) if s.starts_with('/') => out.push(s.split(['.', '{']).next().unwrap_or(s).to_owned()),
            Value::Array(items) => items.iter().for_each(|v| topics_named(v, out)),
            Value::Object(map) => {
                for (key, v) in map {
                    if key.starts_with('/') {
                        out.push(key.clone());
                    }
                    topics_named(v, out);
                }
            }
            _ => {}
        }
    }

    #[test]
    fn the_layout_shows_only_advertised_topics_and_the_state_fields_it_plots_exist() {
        let layout: Value = serde_json::from_str(include_str!("../../../docs/foxglove-layout.json")).unwrap();
        let mut named = Vec::new();
        topics_named(&layout, &mut named);
        let offered: Vec<&str> = channel_specs().iter().map(|c| c.topic).collect();
        assert!(named.len() >= 8, "{named:?}");
        for topic in &named {
            assert!(offered.contains(&topic.as_str()), "the layout names {topic}, which is not advertised");
        }
        let state: Value = serde_json::from_str(&channel_specs()[Topic::State.index()].schema).unwrap();
        for field in ["base", "foot_force"] {
            assert!(state["properties"].get(field).is_some(), "{field}");
        }
    }

    #[test]
    fn a_state_gives_frames_for_every_link_and_a_bad_one_only_itself() {
        let channels = Channels::new(pawlink_viz::BUILT_IN_URDF).unwrap();
        let mut state = serde_json::json!({
            "type": "state", "t": 1.0, "mode": "standing", "motion": null, "speed": 0.3,
            "base": { "pos": [0.0, 0.0, 0.3], "quat": [1.0, 0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "vel": [0.0, 0.0, 0.0], "gyro": [0.0, 0.0, 0.0] },
            "joints": { "q": [0.0, 0.7, -1.4, 0.0, 0.7, -1.4, 0.0, 0.7, -1.4, 0.0, 0.7, -1.4], "dq": vec![0.0; 12], "tau": vec![0.0; 12] },
            "foot_force": [30.0, 30.0, 30.0, 30.0],
            "feet": [{ "pos_body": [0.0, 0.0, 0.0], "height": 0.0 }, { "pos_body": [0.0, 0.0, 0.0], "height": 0.0 },
                     { "pos_body": [0.0, 0.0, 0.0], "height": 0.0 }, { "pos_body": [0.0, 0.0, 0.0], "height": 0.0 }],
            "gesture": null, "operator_connected": false, "robot": "sim", "command_latency_ms": null, "health": {}
        });
        let update = |state: &Value| Update { kind: UpdateKind::State, t: 1.0, text: state.to_string().into() };
        let messages = channels.messages(&update(&state), 1_500_000_000);
        let topics: Vec<Topic> = messages.iter().map(|m| m.topic).collect();
        assert_eq!(topics, [Topic::State, Topic::Transforms, Topic::FootForces, Topic::Support]);
        let tf: Value = serde_json::from_slice(&messages[1].payload).unwrap();
        let frames = tf["transforms"].as_array().unwrap();
        assert_eq!(frames.len(), channels.model.joints.len() + 1, "world → trunk, and one per joint");
        assert!((frames[0]["translation"]["z"].as_f64().unwrap() - 0.3).abs() < 1e-6);
        assert_eq!(frames[0]["timestamp"], serde_json::json!({ "sec": 1, "nsec": 500_000_000 }));
        let support: Value = serde_json::from_slice(&messages[3].payload).unwrap();
        assert_eq!(support["entities"][0]["lines"][0]["points"].as_array().unwrap().len(), 4, "four feet down");
        state["base"] = serde_json::json!("not a pose");
        assert_eq!(channels.messages(&update(&state), 0).len(), 1, "a state that does not parse: only itself");
        assert!(Channels::new("<robot name=\"x\"></robot>").is_err(), "a URDF without links is refused");
    }
}
