//! The page's handle on the viewer (wasm-bindgen): create it on a canvas, feed it states (live
//! or a recorded log), steer the camera, switch overlays, and read back what was drawn.

use glam::Vec3;
use wasm_bindgen::prelude::*;

use crate::camera::OrbitCamera;
use crate::model::RobotModel;
use crate::render::Renderer;
use crate::sample::Sample;
use crate::scene::{Overlays, Scene};
use crate::timeline::{LiveClock, ReplayClock, Timeline, parse_state_log};

/// What the viewer plays: the live stream, or a recorded log.
enum Source {
    Live { timeline: Timeline, clock: LiveClock },
    Replay { timeline: Timeline, clock: ReplayClock },
}

/// The viewer of one canvas.
#[wasm_bindgen]
pub struct Viewer {
    renderer: Renderer,
    scene: Scene,
    camera: OrbitCamera,
    overlays: Overlays,
    source: Source,
    /// What the description's reading reported: a fallback, missing meshes, rigid joints.
    messages: Vec<String>,
    frames: u32,
    last_drawn: Option<Sample>,
    /// What the canvas shows now: the sample, and whether it was stale; `None` after anything
    /// else that changes the picture (camera, overlays, size, meshes).
    shown: Option<(Sample, bool)>,
}

fn js_error(message: impl Into<String>) -> JsValue {
    JsValue::from_str(&message.into())
}

/// The model of `urdf`, or the built-in one with the reason it was not used.
fn model_or_fallback(urdf: &str, messages: &mut Vec<String>) -> RobotModel {
    match RobotModel::from_urdf(urdf) {
        Ok(model) => model,
        Err(e) => {
            messages.push(format!("{e}; showing the built-in Go1 model instead"));
            RobotModel::from_urdf(crate::BUILT_IN_URDF).expect("the built-in model is valid (tested)")
        }
    }
}

#[wasm_bindgen]
impl Viewer {
    /// A viewer drawing `urdf` on `canvas` (`None`: offscreen, WebGPU only). `gpu` is `auto`,
    /// `webgpu` or `webgl2`.
    pub async fn create(
        canvas: Option<web_sys::HtmlCanvasElement>,
        width: u32,
        height: u32,
        urdf: String,
        gpu: String,
    ) -> Result<Viewer, JsValue> {
        let (webgpu, webgl) = match gpu.as_str() {
            "auto" => (true, true),
            "webgpu" => (true, false),
            "webgl2" => (false, true),
            other => return Err(js_error(format!("unknown graphics choice {other} (auto, webgpu, webgl2)"))),
        };
        let renderer = Renderer::new(canvas, width, height, webgpu, webgl).await.map_err(js_error)?;
        let mut messages = Vec::new();
        let model = model_or_fallback(&urdf, &mut messages);
        messages.extend(model.notes.iter().cloned());
        let scene = Scene::new(model);
        let missing = scene.joint_map.missing();
        if !missing.is_empty() {
            messages.push(format!("the description has no joint {}: drawn at zero", missing.join(", ")));
        }
        Ok(Viewer {
            renderer,
            scene,
            camera: OrbitCamera::default(),
            overlays: Overlays::default(),
            source: Source::Live { timeline: Timeline::live(), clock: LiveClock::default() },
            messages,
            frames: 0,
            last_drawn: None,
            shown: None,
        })
    }

    /// `"webgpu"` or `"webgl2"`.
    #[wasm_bindgen(getter)]
    pub fn backend(&self) -> String {
        self.renderer.backend.to_owned()
    }

    /// Messages for the page about the description (fallbacks, missing meshes).
    pub fn messages(&self) -> Vec<String> {
        self.messages.clone()
    }

    /// Mesh files the description names that are not loaded yet.
    #[wasm_bindgen(js_name = awaitedMeshes)]
    pub fn awaited_meshes(&self) -> Vec<String> {
        self.scene.awaited_meshes()
    }

    /// Give the contents of mesh file `filename`; an unreadable one keeps its fallback and
    /// returns the reason.
    #[wasm_bindgen(js_name = setMesh)]
    pub fn set_mesh(&mut self, filename: &str, bytes: &[u8]) -> Result<(), JsValue> {
        self.shown = None;
        let mesh = crate::mesh_files::load(filename, bytes).map_err(|e| js_error(e.to_string()))?;
        self.scene.set_mesh(filename, mesh);
        Ok(())
    }

    /// Record that mesh file `filename` could not be fetched (it stays drawn as its fallback).
    #[wasm_bindgen(js_name = meshMissing)]
    pub fn mesh_missing(&mut self, filename: &str, reason: &str) {
        self.messages.push(format!("mesh {filename} not loaded ({reason}): drawn as its collision shapes"));
    }

    /// A live state, already parsed by the page, arrived at `now_ms` (performance.now()):
    /// its numbers packed as [`crate::sample::Sample::from_packed`] reads them, its gesture,
    /// phase and mode. Switches a replay back to live.
    #[wasm_bindgen(js_name = pushPose)]
    pub fn push_pose(
        &mut self,
        packed: &[f64],
        gesture: Option<String>,
        phase: Option<String>,
        mode: String,
        now_ms: f64,
    ) -> Result<(), JsValue> {
        let sample = Sample::from_packed(packed, crate::sample::Labels { gesture, phase, mode }).map_err(js_error)?;
        if let Source::Replay { .. } = self.source {
            self.source = Source::Live { timeline: Timeline::live(), clock: LiveClock::default() };
        }
        if let Source::Live { timeline, clock } = &mut self.source {
            let t = sample.t;
            if timeline.push(sample) {
                clock.arrived(t, now_ms);
            }
        }
        Ok(())
    }

    /// Play a recorded state log (JSON lines); returns how many states it holds.
    #[wasm_bindgen(js_name = loadReplay)]
    pub fn load_replay(&mut self, text: &str) -> Result<u32, JsValue> {
        let timeline = parse_state_log(text).map_err(js_error)?;
        let (t0, _) = timeline.span().expect("a parsed log is not empty");
        let count = timeline.len() as u32;
        self.source = Source::Replay { timeline, clock: ReplayClock::new(t0) };
        Ok(count)
    }

    /// Replay speed (1 = real time); ignored when live.
    #[wasm_bindgen(js_name = setReplaySpeed)]
    pub fn set_replay_speed(&mut self, speed: f64) {
        if let Source::Replay { clock, .. } = &mut self.source
            && speed.is_finite()
        {
            clock.speed = speed.clamp(0.0, 100.0);
        }
    }

    /// Pause or resume the replay.
    #[wasm_bindgen(js_name = setReplayPaused)]
    pub fn set_replay_paused(&mut self, paused: bool) {
        if let Source::Replay { clock, .. } = &mut self.source {
            clock.paused = paused;
        }
    }

    /// Jump to a fraction (0–1) of the replay.
    #[wasm_bindgen(js_name = seekReplay)]
    pub fn seek_replay(&mut self, fraction: f64) {
        if let Source::Replay { timeline, clock } = &mut self.source
            && let Some((a, b)) = timeline.span()
        {
            clock.seek(a + (b - a) * fraction.clamp(0.0, 1.0));
        }
    }

    /// The replay's span as `[start, end]` robot time, s (empty when live).
    #[wasm_bindgen(js_name = replaySpan)]
    pub fn replay_span(&self) -> Vec<f64> {
        match &self.source {
            Source::Replay { timeline, .. } => timeline.span().map(|(a, b)| vec![a, b]).unwrap_or_default(),
            Source::Live { .. } => Vec::new(),
        }
    }

    /// Whether the live stream has stopped (none, or no state for 0.5 s); a replay never is.
    #[wasm_bindgen(js_name = isStale)]
    pub fn is_stale(&self, now_ms: f64) -> bool {
        match &self.source {
            Source::Live { clock, .. } => clock.is_stale(now_ms),
            Source::Replay { .. } => false,
        }
    }

    /// Follow the canvas's size in pixels.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.shown = None;
        self.renderer.resize(width, height);
    }

    /// Show the frame for wall time `now_ms` (drawn, or the canvas kept when the robot looks as
    /// it did). Returns the robot time shown, or `None` while there is no state to show.
    pub fn frame(&mut self, now_ms: f64) -> Result<Option<f64>, JsValue> {
        let stale = self.is_stale(now_ms);
        let sample = match &mut self.source {
            Source::Live { timeline, clock } => clock.robot_time(now_ms).and_then(|t| timeline.at(t)),
            Source::Replay { timeline, clock } => {
                let span = timeline.span().expect("a replay is not empty");
                timeline.at(clock.robot_time(now_ms, span))
            }
        };
        let Some(sample) = sample else { return Ok(None) };
        let camera = self.camera;
        self.camera.track(sample.base_pos);
        if self.camera != camera {
            self.shown = None;
        }
        // A robot at rest looks the same frame after frame: the canvas keeps the picture.
        let unchanged =
            self.shown.as_ref().is_some_and(|(shown, was_stale)| *was_stale == stale && shown.looks_like(&sample));
        if !unchanged {
            self.renderer.sync_meshes(&self.scene.meshes.meshes);
            let list = self.scene.draw(&sample, &self.overlays, stale);
            let (w, h) = self.renderer.size();
            self.renderer.render(&list, self.camera.view_projection(w as f32 / h as f32)).map_err(js_error)?;
            self.shown = Some((sample.clone(), stale));
        }
        self.frames += 1;
        let t = sample.t;
        self.last_drawn = Some(sample);
        Ok(Some(t))
    }

    /// Frames shown so far (drawn, or kept because the robot looked the same).
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Turn the camera by a drag of (dx, dy) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.shown = None;
        self.camera.orbit(dx, dy);
    }

    /// Slide the view by a drag of (dx, dy) pixels (ends follow mode).
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.shown = None;
        let (_, h) = self.renderer.size();
        self.camera.pan(dx, dy, h as f32);
    }

    /// Zoom in (factor < 1) or out (> 1).
    pub fn zoom(&mut self, factor: f32) {
        self.shown = None;
        self.camera.zoom(factor);
    }

    /// Back to the default view (which follows the robot).
    #[wasm_bindgen(js_name = resetView)]
    pub fn reset_view(&mut self) {
        self.shown = None;
        let target = self.last_drawn.as_ref().map_or(Vec3::ZERO, |s| s.base_pos);
        self.camera = OrbitCamera::default();
        self.camera.track(target);
    }

    /// Whether the camera follows the robot.
    #[wasm_bindgen(js_name = setFollow)]
    pub fn set_follow(&mut self, on: bool) {
        self.camera.follow = on;
    }

    /// Whether the camera follows the robot.
    #[wasm_bindgen(getter)]
    pub fn follow(&self) -> bool {
        self.camera.follow
    }

    /// Switch an overlay: `forces`, `support`, `cop`, `target`, `limits`, `grid`.
    #[wasm_bindgen(js_name = setOverlay)]
    pub fn set_overlay(&mut self, name: &str, on: bool) -> Result<(), JsValue> {
        self.shown = None;
        self.overlays.set(name, on).map_err(js_error)
    }

    /// Where the centre of foot `leg` (SDK order: 0 FR, 1 FL, 2 RR, 3 RL) was drawn in the last
    /// frame, `[x, y]` in canvas pixels from the top-left (empty if not drawn or behind the
    /// camera).
    #[wasm_bindgen(js_name = projectFoot)]
    pub fn project_foot(&self, leg: usize) -> Vec<f32> {
        let Some(sample) = &self.last_drawn else { return Vec::new() };
        let Some(Some(foot)) = self.scene.feet(sample).get(leg).copied() else { return Vec::new() };
        self.project(foot)
    }

    /// The base pose of the last frame: `[x, y, z, w, qx, qy, qz]` (empty before the first).
    #[wasm_bindgen(js_name = drawnBase)]
    pub fn drawn_base(&self) -> Vec<f32> {
        self.last_drawn
            .as_ref()
            .map(|s| {
                let (p, r) = (s.base_pos, s.base_rot);
                vec![p.x, p.y, p.z, r.w, r.x, r.y, r.z]
            })
            .unwrap_or_default()
    }

    /// Where the world point (x, y, z) appears in the last frame, canvas pixels.
    #[wasm_bindgen(js_name = projectPoint)]
    pub fn project_point(&self, x: f32, y: f32, z: f32) -> Vec<f32> {
        self.project(Vec3::new(x, y, z))
    }

    fn project(&self, p: Vec3) -> Vec<f32> {
        let (w, h) = self.renderer.size();
        self.camera.project(p, w as f32, h as f32).map(|p| vec![p.x, p.y]).unwrap_or_default()
    }

    /// The last frame's pixels (RGBA, rows top to bottom) when drawing offscreen.
    #[wasm_bindgen(js_name = readPixels)]
    pub async fn read_pixels(&self) -> Result<Vec<u8>, JsValue> {
        match self.renderer.read_pixels().await {
            Some(result) => result.map_err(js_error),
            None => Err(js_error("the viewer draws on a canvas: take a screenshot instead")),
        }
    }
}
