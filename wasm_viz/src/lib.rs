//! pawlink's live 3D viewer: the robot drawn from its URDF, moving as the streamed joint
//! states and base pose say, with the balance overlays a supervisor needs (foot forces, support
//! polygon, centre of pressure, the lifted foot's target, joint-limit warnings).
//!
//! Everything but the GPU is plain Rust and tested natively: the URDF model ([`model`]), mesh
//! files ([`mesh_files`]), forward kinematics ([`kinematics`]), the SDK joint order
//! ([`joint_map`]), interpolation and staleness ([`timeline`]), the overlays' quantities
//! ([`balance`]), the camera ([`camera`]) and the frame's draw list ([`scene`]). In the browser
//! (wasm32) `render` draws that list with wgpu (WebGPU where the browser has an adapter, else
//! WebGL2) and `web` is the page's handle ([`web::Viewer`]).

pub mod balance;
pub mod camera;
pub mod joint_map;
pub mod kinematics;
pub mod mesh;
pub mod mesh_files;
pub mod model;
pub mod sample;
pub mod scene;
pub mod timeline;

#[cfg(target_arch = "wasm32")]
mod render;
#[cfg(target_arch = "wasm32")]
pub mod web;

/// The project's own Go1 description (primitive visuals): what the viewer falls back to when a
/// robot description cannot be read.
pub const BUILT_IN_URDF: &str = include_str!("../../static/robots/go1/go1.urdf");
