//! Mesh files (STL, OBJ, COLLADA), the primitives, and the scene's fallback while a mesh is
//! missing.

use std::path::PathBuf;

use glam::Vec3;
use pawlink_viz::mesh::{self, TriMesh};
use pawlink_viz::mesh_files::{MeshError, load};
use pawlink_viz::model::RobotModel;
use pawlink_viz::scene::Scene;

fn binary_stl(triangles: &[[Vec3; 3]]) -> Vec<u8> {
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for tri in triangles {
        bytes.extend([0u8; 12]);
        for v in tri {
            for c in v.to_array() {
                bytes.extend(c.to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    bytes
}

#[test]
fn stl_reads_binary_and_ascii() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mesh = load("part.STL", &binary_stl(&[tri, tri])).unwrap();
    assert_eq!(mesh.triangle_count(), 2);
    assert_eq!(mesh.normals[0], Vec3::Z);
    let ascii = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n";
    assert_eq!(load("part.stl", ascii.as_bytes()).unwrap().triangle_count(), 1);
    assert!(matches!(load("part.stl", b"garbage"), Err(MeshError::Malformed { .. })));
    let mut truncated = binary_stl(&[tri]);
    truncated.truncate(100);
    assert!(load("part.stl", &truncated).is_err());
}

#[test]
fn obj_triangulates_polygons_and_resolves_negative_indices() {
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2/2/2 3/3/3 4/4/4\nf -4 -3 -2\n";
    assert_eq!(load("quad.obj", obj.as_bytes()).unwrap().triangle_count(), 3);
    assert!(load("bad.obj", b"v 0 0 0\nf 1 2 3\n").unwrap_err().to_string().contains("line 2"));
}

#[test]
fn collada_applies_node_transforms_and_unit() {
    let dae = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimetre" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g-mesh"><mesh>
    <source id="g-pos"><float_array id="g-pos-array" count="9">0 0 0 100 0 0 0 100 0</float_array>
      <technique_common><accessor source="#g-pos-array" count="3" stride="3"/></technique_common></source>
    <source id="g-nrm"><float_array id="g-nrm-array" count="3">0 0 1</float_array>
      <technique_common><accessor source="#g-nrm-array" count="1" stride="3"/></technique_common></source>
    <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#g-vtx" offset="0"/><input semantic="NORMAL" source="#g-nrm" offset="1"/><p>0 0 1 0 2 0</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><matrix sid="transform">1 0 0 0 0 1 0 0 0 0 1 50 0 0 0 1</matrix>
    <instance_geometry url="#g-mesh"/></node></visual_scene></library_visual_scenes>
</COLLADA>"##;
    let mesh = load("tri.dae", dae.as_bytes()).unwrap();
    assert_eq!(mesh.triangle_count(), 1);
    let (lo, hi) = mesh.bounds().unwrap();
    // 100 units of 1 cm = 1 m; lifted 50 cm by the node.
    assert!(lo.distance(Vec3::new(0.0, 0.0, 0.5)) < 1e-5 && hi.distance(Vec3::new(1.0, 1.0, 0.5)) < 1e-5, "{lo} {hi}");
    assert!(
        load(
            "broken.dae",
            b"<COLLADA><library_geometries><geometry id=\"g\"><mesh><triangles><p>0 1 2</p></triangles>"
        )
        .is_err()
    );
    assert!(matches!(load("model.ply", b"ply"), Err(MeshError::Unsupported(_))));
    // An index that would overflow the position arithmetic is an error, not a panic.
    let huge = dae.replace("<p>0 0 1 0 2 0</p>", "<p>0 0 1 0 18446744073709551615 0</p>");
    assert!(load("huge.dae", huge.as_bytes()).unwrap_err().to_string().contains("out of range"));
}

#[test]
fn unitrees_collada_and_menageries_stl_meshes_read_at_go1_size() {
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/go1/reference");
    if !shared.is_dir() {
        eprintln!("skipped: ../shared/go1/reference is not here");
        return;
    }
    for file in [
        "unitree_ros_go1_description/meshes/hip.dae",
        "unitree_ros_go1_description/meshes/calf.dae",
        "mujoco_menagerie_unitree_go1/assets/calf.stl",
    ] {
        let bytes = std::fs::read(shared.join(file)).unwrap();
        let mesh = load(file, &bytes).unwrap();
        let (lo, hi) = mesh.bounds().unwrap();
        let size = hi - lo;
        assert!(mesh.triangle_count() > 500, "{file}: {} triangles", mesh.triangle_count());
        assert!(size.max_element() > 0.05 && size.max_element() < 0.35, "{file}: {size}");
    }
}

fn closed_and_outward(mesh: &TriMesh) {
    // Every triangle's winding agrees with its vertices' normals (seen from outside).
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
        let face = (b - a).cross(c - a);
        if face.length() < 1e-6 {
            // Degenerate (a pole of a sphere): no winding to check.
            continue;
        }
        let n = mesh.normals[tri[0] as usize] + mesh.normals[tri[1] as usize] + mesh.normals[tri[2] as usize];
        assert!(face.dot(n) > 0.0, "inward triangle {a} {b} {c}");
    }
}

#[test]
fn primitives_face_outwards_and_have_their_size() {
    for m in [
        mesh::cuboid(Vec3::new(1.0, 2.0, 3.0)),
        mesh::cylinder(0.5, 2.0, 16),
        mesh::capsule(0.5, 1.0, 16, 4),
        mesh::sphere(1.0),
        mesh::cone(1.0, 2.0, 12),
    ] {
        closed_and_outward(&m);
    }
    let (lo, hi) = mesh::cuboid(Vec3::new(1.0, 2.0, 3.0)).bounds().unwrap();
    assert_eq!((lo, hi), (Vec3::new(-0.5, -1.0, -1.5), Vec3::new(0.5, 1.0, 1.5)));
    let (lo, hi) = mesh::capsule(0.5, 1.0, 16, 4).bounds().unwrap();
    assert!((hi.z - 1.0).abs() < 1e-6 && (lo.z + 1.0).abs() < 1e-6);
}

#[test]
fn a_mesh_visual_is_drawn_as_its_collision_shape_until_its_file_arrives() {
    let urdf = r#"<robot name="r"><link name="body">
        <visual><geometry><mesh filename="package://r/meshes/body.stl"/></geometry></visual>
        <collision><geometry><box size="0.4 0.2 0.1"/></geometry></collision></link></robot>"#;
    let mut scene = Scene::new(RobotModel::from_urdf(urdf).unwrap());
    assert_eq!(scene.awaited_meshes(), ["package://r/meshes/body.stl"]);
    let sample = pawlink_viz::sample::Sample {
        t: 0.0,
        base_pos: Vec3::ZERO,
        base_rot: glam::Quat::IDENTITY,
        q: [0.0; 12],
        foot_force: [0.0; 4],
        gesture: None,
        foot_target: None,
        mode: String::new(),
    };
    let overlays = pawlink_viz::scene::Overlays::default();
    let before = scene.draw(&sample, &overlays, false);
    assert_eq!(before.solids.len(), 1);
    assert_eq!(before.solids[0].mesh, pawlink_viz::scene::UNIT_BOX);
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    scene.set_mesh("package://r/meshes/body.stl", load("body.stl", &binary_stl(&[tri])).unwrap());
    assert!(scene.awaited_meshes().is_empty());
    let after = scene.draw(&sample, &overlays, false);
    assert_eq!(after.solids.len(), 1);
    assert_eq!(scene.meshes.meshes[after.solids[0].mesh].triangle_count(), 1);
}
