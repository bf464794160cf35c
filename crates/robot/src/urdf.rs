//! Renders a [`RobotDescription`] as a URDF with primitive visuals and collisions.
//!
//! Capsules become cylinders between their two end points (URDF has no capsule); each site
//! (IMU, feet) becomes a massless link on a fixed joint.

use std::fmt::Write;

use crate::description::{Geom, GeomRole, RobotDescription, Shape};
use crate::geometry::{norm, quat_to_rpy, quat_z_to};

fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// A geom's origin (xyz, rpy) and URDF geometry element.
fn geometry(geom: &Geom) -> ([f64; 3], [f64; 3], String) {
    match &geom.shape {
        Shape::Box { half } => {
            (geom.pos, quat_to_rpy(geom.quat), format!(r#"<box size="{}"/>"#, v3(half.map(|h| 2.0 * h))))
        }
        Shape::Sphere { radius } => (geom.pos, [0.0; 3], format!(r#"<sphere radius="{radius}"/>"#)),
        Shape::Cylinder { radius, half_length } => (
            geom.pos,
            quat_to_rpy(geom.quat),
            format!(r#"<cylinder radius="{radius}" length="{}"/>"#, 2.0 * half_length),
        ),
        Shape::Capsule { radius, from, to } => {
            let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
            let centre = [(to[0] + from[0]) / 2.0, (to[1] + from[1]) / 2.0, (to[2] + from[2]) / 2.0];
            (centre, quat_to_rpy(quat_z_to(d)), format!(r#"<cylinder radius="{radius}" length="{}"/>"#, norm(d)))
        }
    }
}

fn write_geom(out: &mut String, geom: &Geom) {
    let (xyz, rpy, shape) = geometry(geom);
    let origin = format!(r#"<origin xyz="{}" rpy="{}"/>"#, v3(xyz), v3(rpy));
    let [r, g, b, a] = geom.rgba;
    let _ = writeln!(
        out,
        r#"    <visual name="{}">{origin}<geometry>{shape}</geometry><material name="{}_colour"><color rgba="{r} {g} {b} {a}"/></material></visual>"#,
        geom.name, geom.name
    );
    if geom.role != GeomRole::Visual {
        let _ =
            writeln!(out, r#"    <collision name="{}">{origin}<geometry>{shape}</geometry></collision>"#, geom.name);
    }
}

/// The URDF document for `robot`.
pub fn to_urdf(robot: &RobotDescription) -> String {
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0"?>"#);
    let _ =
        writeln!(out, "<!-- Generated from pawlink-robot's description by `cargo xtask gen-models`: do not edit. -->");
    let _ = writeln!(out, r#"<robot name="{}">"#, robot.name);
    for link in &robot.links {
        let i = &link.inertial;
        let _ = writeln!(out, r#"  <link name="{}">"#, link.name);
        let _ = writeln!(
            out,
            r#"    <inertial><origin xyz="{}" rpy="0 0 0"/><mass value="{}"/><inertia ixx="{}" iyy="{}" izz="{}" ixy="{}" ixz="{}" iyz="{}"/></inertial>"#,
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
            write_geom(&mut out, geom);
        }
        let _ = writeln!(out, "  </link>");
        if let (Some(parent), Some(joint)) = (link.parent, &link.joint) {
            let (lo, hi) = joint.kind.model_range();
            let _ = writeln!(out, r#"  <joint name="{}" type="revolute">"#, joint.name);
            let _ = writeln!(out, r#"    <origin xyz="{}" rpy="0 0 0"/>"#, v3(link.origin));
            let _ = writeln!(out, r#"    <parent link="{}"/>"#, robot.links[parent].name);
            let _ = writeln!(out, r#"    <child link="{}"/>"#, link.name);
            let _ = writeln!(out, r#"    <axis xyz="{}"/>"#, v3(joint.axis));
            let _ = writeln!(
                out,
                r#"    <limit lower="{lo}" upper="{hi}" effort="{}" velocity="{}"/>"#,
                joint.kind.torque_limit(),
                joint.kind.velocity_limit()
            );
            let _ = writeln!(
                out,
                r#"    <dynamics damping="{}" friction="{}"/>"#,
                joint.kind.damping(),
                crate::mjcf::FRICTION_LOSS
            );
            let _ = writeln!(out, "  </joint>");
        }
        for site in &link.sites {
            let _ = writeln!(out, r#"  <link name="{}"/>"#, site.name);
            let _ = writeln!(out, r#"  <joint name="{}_fixed" type="fixed">"#, site.name);
            let _ = writeln!(out, r#"    <origin xyz="{}" rpy="0 0 0"/>"#, v3(site.pos));
            let _ = writeln!(out, r#"    <parent link="{}"/>"#, link.name);
            let _ = writeln!(out, r#"    <child link="{}"/>"#, site.name);
            let _ = writeln!(out, "  </joint>");
        }
    }
    let _ = writeln!(out, "</robot>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urdf_has_every_link_joint_and_foot() {
        let xml = to_urdf(&crate::description::go1());
        assert_eq!(xml.matches(r#"type="revolute""#).count(), 12);
        for leg in ["FR", "FL", "RR", "RL"] {
            assert!(xml.contains(&format!(r#"<link name="{leg}_foot"/>"#)));
        }
    }
}
