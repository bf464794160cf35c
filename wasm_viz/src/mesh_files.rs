//! Mesh files a URDF may name: STL (binary and ASCII), Wavefront OBJ and COLLADA (`.dae`,
//! triangles and polygons, with the node transforms of its visual scene and its unit).

use glam::{Affine3A, Mat4, Vec3};
use quick_xml::events::Event;

use crate::mesh::TriMesh;

/// Why a mesh file cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    /// The file's extension is not one the viewer reads.
    #[error("{0}: unsupported mesh format (STL, OBJ and COLLADA are read)")]
    Unsupported(String),
    /// The file does not parse.
    #[error("{file}: {reason}")]
    Malformed {
        /// The file name.
        file: String,
        /// What is wrong.
        reason: String,
    },
}

/// Read a mesh from `bytes`, choosing the format by `filename`'s extension.
pub fn load(filename: &str, bytes: &[u8]) -> Result<TriMesh, MeshError> {
    let bad = |reason: String| MeshError::Malformed { file: filename.to_owned(), reason };
    let extension = filename.rsplit('.').next().unwrap_or_default().to_ascii_lowercase();
    let mesh = match extension.as_str() {
        "stl" => stl(bytes).map_err(bad)?,
        "obj" => obj(std::str::from_utf8(bytes).map_err(|e| bad(e.to_string()))?).map_err(bad)?,
        "dae" => collada(std::str::from_utf8(bytes).map_err(|e| bad(e.to_string()))?).map_err(bad)?,
        _ => return Err(MeshError::Unsupported(filename.to_owned())),
    };
    if mesh.triangle_count() == 0 {
        return Err(bad("no triangles".to_owned()));
    }
    if mesh.positions.iter().any(|p| !p.is_finite()) {
        return Err(bad("a vertex is not a finite number".to_owned()));
    }
    Ok(mesh)
}

fn stl(bytes: &[u8]) -> Result<TriMesh, String> {
    // A binary STL may also begin with "solid"; its size settles which it is.
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + count * 50 {
            let f = |at: usize| f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
            let mut positions = Vec::with_capacity(count * 3);
            for t in 0..count {
                let at = 84 + t * 50 + 12;
                for v in 0..3 {
                    let p = at + v * 12;
                    positions.push(Vec3::new(f(p), f(p + 4), f(p + 8)));
                }
            }
            return Ok(TriMesh::from_triangles(positions));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "neither a binary STL (size mismatch) nor ASCII".to_owned())?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither a binary STL (size mismatch) nor an ASCII one".to_owned());
    }
    let mut positions = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        if words.next() == Some("vertex") {
            positions.push(vec3(&mut words).ok_or_else(|| format!("bad vertex line: {line}"))?);
        }
    }
    if positions.len() % 3 != 0 {
        return Err("vertex count is not a multiple of three".to_owned());
    }
    Ok(TriMesh::from_triangles(positions))
}

fn vec3<'a>(words: &mut impl Iterator<Item = &'a str>) -> Option<Vec3> {
    let mut next = || words.next()?.parse::<f32>().ok();
    Some(Vec3::new(next()?, next()?, next()?))
}

fn obj(text: &str) -> Result<TriMesh, String> {
    let mut vertices = Vec::new();
    let mut positions = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices.push(vec3(&mut words).ok_or_else(|| format!("line {}: bad vertex", n + 1))?),
            Some("f") => {
                let corners: Vec<Vec3> = words
                    .map(|w| {
                        let index: i64 = w.split('/').next()?.parse().ok()?;
                        let i = if index < 0 { vertices.len() as i64 + index } else { index - 1 };
                        vertices.get(usize::try_from(i).ok()?).copied()
                    })
                    .collect::<Option<_>>()
                    .ok_or_else(|| format!("line {}: bad face", n + 1))?;
                for k in 1..corners.len().saturating_sub(1) {
                    positions.extend([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(TriMesh::from_triangles(positions))
}

/// One `<mesh>` of a COLLADA geometry, flattened to triangles.
#[derive(Default)]
struct ColladaGeometry {
    id: String,
    triangles: Vec<Vec3>,
}

fn floats(text: &str) -> Result<Vec<f32>, String> {
    text.split_whitespace().map(|w| w.parse::<f32>().map_err(|_| format!("not a number: {w}"))).collect()
}

/// Read a COLLADA document: every geometry's triangles (from `<triangles>`, `<polylist>` or
/// `<polygons>`), placed by the transforms of the visual-scene nodes that instance them.
fn collada(text: &str) -> Result<TriMesh, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut path: Vec<String> = Vec::new();
    let mut sources: std::collections::HashMap<String, (Vec<f32>, usize)> = Default::default();
    let mut vertices_source: std::collections::HashMap<String, String> = Default::default();
    let mut geometries: Vec<ColladaGeometry> = Vec::new();
    let mut current_source: Option<(String, usize)> = None;
    let mut current_vertices: Option<String> = None;
    // Inputs of the primitive being read: (semantic, source id, offset); vcount for polylist.
    let mut inputs: Vec<(String, String, usize)> = Vec::new();
    let mut vcount: Vec<usize> = Vec::new();
    let mut text_target: Option<&'static str> = None;
    let mut unit = 1.0f32;
    // Visual scene: node transform stack and the placed instances.
    let mut node_stack: Vec<Mat4> = vec![Mat4::IDENTITY];
    let mut instances: Vec<(String, Mat4)> = Vec::new();
    let mut pending_matrix = false;
    loop {
        let event = reader.read_event().map_err(|e| format!("XML error at {}: {e}", reader.buffer_position()))?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                let attr = |key: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.local_name().as_ref() == key.as_bytes())
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                };
                match name.as_str() {
                    "unit" => {
                        if let Some(m) = attr("meter").and_then(|m| m.parse().ok()) {
                            unit = m;
                        }
                    }
                    "geometry" => {
                        geometries.push(ColladaGeometry { id: attr("id").unwrap_or_default(), ..Default::default() })
                    }
                    "source" if path.last().is_some_and(|p| p == "mesh") => {
                        current_source = Some((attr("id").unwrap_or_default(), 3));
                    }
                    "float_array" if current_source.is_some() => text_target = Some("float_array"),
                    "accessor" => {
                        if let (Some(source), Some(stride)) =
                            (current_source.as_mut(), attr("stride").and_then(|s| s.parse().ok()))
                        {
                            source.1 = stride;
                        }
                    }
                    "vertices" => current_vertices = attr("id"),
                    "input" => {
                        let semantic = attr("semantic").unwrap_or_default();
                        let source = attr("source").unwrap_or_default().trim_start_matches('#').to_owned();
                        if let Some(v) = &current_vertices {
                            if semantic == "POSITION" {
                                vertices_source.insert(v.clone(), source);
                            }
                        } else {
                            let offset = attr("offset").and_then(|o| o.parse().ok()).unwrap_or(0);
                            inputs.push((semantic, source, offset));
                        }
                    }
                    "triangles" | "polylist" | "polygons" => {
                        inputs.clear();
                        vcount.clear();
                    }
                    "vcount" => text_target = Some("vcount"),
                    "p" => text_target = Some("p"),
                    "node" => {
                        let top = *node_stack.last().expect("stack has the root");
                        if !empty {
                            node_stack.push(top);
                        }
                    }
                    "matrix" if path.last().is_some_and(|p| p == "node") => pending_matrix = true,
                    "instance_geometry" => {
                        let url = attr("url").unwrap_or_default().trim_start_matches('#').to_owned();
                        instances.push((url, *node_stack.last().expect("stack has the root")));
                    }
                    _ => {}
                }
                if !empty {
                    path.push(name);
                }
            }
            Event::Text(t) => {
                let content = t.decode().map_err(|e| e.to_string())?;
                if pending_matrix {
                    let m = floats(&content)?;
                    if m.len() != 16 {
                        return Err("a node matrix does not have 16 numbers".to_owned());
                    }
                    // COLLADA matrices are row-major.
                    let local = Mat4::from_cols_array(&m.try_into().expect("16 numbers")).transpose();
                    if let Some(top) = node_stack.last_mut() {
                        *top *= local;
                    }
                    pending_matrix = false;
                } else {
                    match text_target.take() {
                        Some("float_array") => {
                            if let Some((id, stride)) = &current_source {
                                sources.insert(id.clone(), (floats(&content)?, *stride));
                            }
                        }
                        Some("vcount") => {
                            vcount = content
                                .split_whitespace()
                                .map(|w| w.parse().map_err(|_| format!("bad vcount: {w}")))
                                .collect::<Result<_, _>>()?
                        }
                        Some("p") => {
                            let indices: Vec<usize> = content
                                .split_whitespace()
                                .map(|w| w.parse().map_err(|_| format!("bad index: {w}")))
                                .collect::<Result<_, _>>()?;
                            let primitive = path.iter().rev().nth(1).cloned().unwrap_or_default();
                            let triangles = primitive_triangles(
                                &primitive,
                                &indices,
                                &inputs,
                                &vcount,
                                &sources,
                                &vertices_source,
                            )?;
                            if let Some(g) = geometries.last_mut() {
                                g.triangles.extend(triangles);
                            }
                        }
                        _ => {}
                    }
                }
            }
            Event::End(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                match name.as_str() {
                    "source" => current_source = None,
                    "vertices" => current_vertices = None,
                    "node" if node_stack.len() > 1 => {
                        node_stack.pop();
                    }
                    _ => {}
                }
                text_target = None;
                pending_matrix = false;
                path.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let scale = Mat4::from_scale(Vec3::splat(unit));
    let mut mesh = TriMesh::default();
    // Geometries placed by the scene; where the scene instances none, each geometry as it is.
    let placed: Vec<(&ColladaGeometry, Mat4)> = if instances.is_empty() {
        geometries.iter().map(|g| (g, Mat4::IDENTITY)).collect()
    } else {
        instances.iter().filter_map(|(url, m)| geometries.iter().find(|g| &g.id == url).map(|g| (g, *m))).collect()
    };
    for (geometry, transform) in placed {
        let part = TriMesh::from_triangles(geometry.triangles.clone());
        mesh.append(&part, Affine3A::from_mat4(scale * transform));
    }
    Ok(mesh)
}

fn primitive_triangles(
    primitive: &str,
    indices: &[usize],
    inputs: &[(String, String, usize)],
    vcount: &[usize],
    sources: &std::collections::HashMap<String, (Vec<f32>, usize)>,
    vertices_source: &std::collections::HashMap<String, String>,
) -> Result<Vec<Vec3>, String> {
    let stride = inputs.iter().map(|(_, _, o)| o + 1).max().unwrap_or(1);
    let (_, source, offset) =
        inputs.iter().find(|(s, _, _)| s == "VERTEX").ok_or("a primitive without a VERTEX input")?;
    let position_source = vertices_source.get(source).unwrap_or(source);
    let (data, data_stride) =
        sources.get(position_source).ok_or_else(|| format!("missing source {position_source}"))?;
    let point = |corner: usize| -> Result<Vec3, String> {
        let i = *indices.get(corner * stride + offset).ok_or("index list too short")?;
        let out_of_range = || format!("vertex index {i} out of range");
        let at = i.checked_mul(*data_stride).ok_or_else(out_of_range)?;
        let end = at.checked_add(3).ok_or_else(out_of_range)?;
        data.get(at..end).map(|v| Vec3::new(v[0], v[1], v[2])).ok_or_else(out_of_range)
    };
    let corners = indices.len() / stride;
    let mut out = Vec::new();
    let polygon_sizes: Vec<usize> = match primitive {
        "polylist" if !vcount.is_empty() => vcount.to_vec(),
        "polygons" => vec![corners],
        _ => vec![3; corners / 3],
    };
    let mut first = 0;
    for size in polygon_sizes {
        for k in 1..size.saturating_sub(1) {
            out.extend([point(first)?, point(first + k)?, point(first + k + 1)?]);
        }
        first += size;
    }
    Ok(out)
}
