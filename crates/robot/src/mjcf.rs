//! Renders a [`RobotDescription`] as a MuJoCo MJCF scene (robot, floor, sensors, torque motors).
//!
//! Conventions the simulation relies on (and tests):
//! - one free joint `root` on the first link, then the leg joints in SDK order;
//! - one `motor` actuator per joint, in SDK order, `ctrl` = torque in N·m, clamped to the
//!   motor's peak torque: PD control is done by the controller, not by MuJoCo;
//! - sensors, in this order: `imu_quat` (4), `imu_gyro` (3), `imu_acc` (3), `base_pos` (3),
//!   `base_linvel` (3, world frame), then `<leg>_touch` (1 each, normal force on the foot).
//! - robot geoms collide with the floor only (no self-collision).

use std::fmt::Write;

use crate::description::{Geom, GeomRole, Link, RobotDescription, Shape};

/// Simulation time step, seconds (500 Hz control).
pub const TIMESTEP: f64 = 0.002;
/// Armature (reflected rotor inertia) of every leg joint, kg·m².
pub const ARMATURE: f64 = 0.01;
/// Dry friction of every leg joint, N·m.
pub const FRICTION_LOSS: f64 = 0.2;
/// Sliding friction coefficient of the feet.
pub const FOOT_FRICTION: f64 = 0.8;
/// Height of the base frame when the model is loaded (the simulation places it anew).
const INITIAL_BASE_HEIGHT: f64 = 0.3;

fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn v4(v: [f64; 4]) -> String {
    format!("{} {} {} {}", v[0], v[1], v[2], v[3])
}

fn write_geom(out: &mut String, geom: &Geom, indent: &str) {
    let class = match geom.role {
        GeomRole::Collision => "collision",
        GeomRole::Foot => "foot",
        GeomRole::Visual => "visual",
    };
    let shape = match &geom.shape {
        Shape::Box { half } => {
            format!(r#"type="box" size="{}" pos="{}" quat="{}""#, v3(*half), v3(geom.pos), v4(geom.quat))
        }
        Shape::Sphere { radius } => format!(r#"type="sphere" size="{radius}" pos="{}""#, v3(geom.pos)),
        Shape::Cylinder { radius, half_length } => {
            format!(r#"type="cylinder" size="{radius} {half_length}" pos="{}" quat="{}""#, v3(geom.pos), v4(geom.quat))
        }
        Shape::Capsule { radius, from, to } => {
            format!(r#"type="capsule" size="{radius}" fromto="{} {}""#, v3(*from), v3(*to))
        }
    };
    let _ = writeln!(out, r#"{indent}<geom name="{}" class="{class}" {shape} rgba="{}"/>"#, geom.name, v4(geom.rgba));
}

fn write_link(out: &mut String, robot: &RobotDescription, index: usize, depth: usize) {
    let link: &Link = &robot.links[index];
    let indent = "  ".repeat(depth);
    let pos = if link.parent.is_none() { [0.0, 0.0, INITIAL_BASE_HEIGHT] } else { link.origin };
    let class = if link.parent.is_none() { r#" childclass="go1""# } else { "" };
    let _ = writeln!(out, r#"{indent}<body name="{}" pos="{}"{class}>"#, link.name, v3(pos));
    let inner = format!("{indent}  ");
    match &link.joint {
        None => {
            let _ = writeln!(out, r#"{inner}<freejoint name="root"/>"#);
        }
        Some(joint) => {
            let (lo, hi) = joint.kind.model_range();
            let _ = writeln!(
                out,
                r#"{inner}<joint name="{}" axis="{}" range="{lo} {hi}" damping="{}"/>"#,
                joint.name,
                v3(joint.axis),
                joint.kind.damping()
            );
        }
    }
    let i = &link.inertial;
    let _ = writeln!(
        out,
        r#"{inner}<inertial pos="{}" mass="{}" fullinertia="{} {} {} {} {} {}"/>"#,
        v3(i.com),
        i.mass,
        i.inertia[0],
        i.inertia[1],
        i.inertia[2],
        i.inertia[3],
        i.inertia[4],
        i.inertia[5]
    );
    for geom in &link.geoms {
        write_geom(out, geom, &inner);
    }
    for site in &link.sites {
        let _ = writeln!(out, r#"{inner}<site name="{}" pos="{}" size="{}"/>"#, site.name, v3(site.pos), site.radius);
    }
    for child in (0..robot.links.len()).filter(|&c| robot.links[c].parent == Some(index)) {
        write_link(out, robot, child, depth + 1);
    }
    let _ = writeln!(out, "{indent}</body>");
}

/// The MJCF scene for `robot`: options, defaults, a floor, the robot, motors and sensors.
pub fn to_mjcf(robot: &RobotDescription) -> String {
    let mut out = String::new();
    let _ =
        writeln!(out, "<!-- Generated from pawlink-robot's description by `cargo xtask gen-models`: do not edit. -->");
    let _ = writeln!(out, r#"<mujoco model="{}">"#, robot.name);
    let _ = writeln!(out, r#"  <compiler angle="radian" autolimits="true"/>"#);
    let _ =
        writeln!(out, r#"  <option timestep="{TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="100"/>"#);
    let _ = writeln!(out, "  <default>");
    let _ = writeln!(out, r#"    <default class="go1">"#);
    let _ = writeln!(out, r#"      <joint armature="{ARMATURE}" frictionloss="{FRICTION_LOSS}"/>"#);
    let _ = writeln!(out, r#"      <motor ctrllimited="true"/>"#);
    let _ = writeln!(out, r#"      <site group="5" rgba="1 0 0 0.3"/>"#);
    let _ = writeln!(
        out,
        r#"      <default class="collision"><geom contype="2" conaffinity="1" condim="3" friction="0.6"/></default>"#
    );
    let _ = writeln!(
        out,
        r#"      <default class="foot"><geom contype="2" conaffinity="1" condim="3" priority="1" friction="{FOOT_FRICTION} 0.02 0.01"/></default>"#
    );
    let _ = writeln!(out, r#"      <default class="visual"><geom contype="0" conaffinity="0" group="2"/></default>"#);
    let _ = writeln!(out, "    </default>");
    let _ = writeln!(out, "  </default>");
    let _ = writeln!(out, "  <asset>");
    let _ = writeln!(
        out,
        r#"    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="256" height="256"/>"#
    );
    let _ = writeln!(out, r#"    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true"/>"#);
    let _ = writeln!(out, "  </asset>");
    let _ = writeln!(out, "  <worldbody>");
    let _ = writeln!(out, r#"    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>"#);
    let _ = writeln!(
        out,
        r#"    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2" condim="3" friction="0.8"/>"#
    );
    write_link(&mut out, robot, 0, 2);
    let _ = writeln!(out, "  </worldbody>");
    let _ = writeln!(out, "  <actuator>");
    for link in &robot.links {
        if let Some(joint) = &link.joint {
            let limit = joint.kind.torque_limit();
            let _ = writeln!(
                out,
                r#"    <motor class="go1" name="{}" joint="{}" ctrlrange="{} {limit}"/>"#,
                joint.name.trim_end_matches("_joint"),
                joint.name,
                -limit
            );
        }
    }
    let _ = writeln!(out, "  </actuator>");
    let _ = writeln!(out, "  <sensor>");
    let _ = writeln!(out, r#"    <framequat name="imu_quat" objtype="site" objname="imu"/>"#);
    let _ = writeln!(out, r#"    <gyro name="imu_gyro" site="imu"/>"#);
    let _ = writeln!(out, r#"    <accelerometer name="imu_acc" site="imu"/>"#);
    let _ = writeln!(out, r#"    <framepos name="base_pos" objtype="site" objname="imu"/>"#);
    let _ = writeln!(out, r#"    <framelinvel name="base_linvel" objtype="site" objname="imu"/>"#);
    for link in &robot.links {
        for site in link.sites.iter().filter(|s| s.name.ends_with("_foot")) {
            let leg = site.name.trim_end_matches("_foot");
            let _ = writeln!(out, r#"    <touch name="{leg}_touch" site="{}"/>"#, site.name);
        }
    }
    let _ = writeln!(out, "  </sensor>");
    let _ = writeln!(out, "</mujoco>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_joint_gets_a_motor_and_every_foot_a_touch_sensor() {
        let xml = to_mjcf(&crate::description::go1());
        assert_eq!(xml.matches("<motor class").count(), 12);
        assert_eq!(xml.matches("<touch ").count(), 4);
        assert_eq!(xml.matches("<freejoint").count(), 1);
        let fr = xml.find(r#"name="FR_touch""#).unwrap();
        let rl = xml.find(r#"name="RL_touch""#).unwrap();
        assert!(fr < rl, "sensors follow the SDK order");
    }
}
