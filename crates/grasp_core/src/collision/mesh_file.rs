//! Reading triangle meshes from STL (binary or ASCII, with `stl_io`), OBJ
//! (with `tobj`: polygons triangulated, several `o` objects merged, a missing
//! `.mtl` library ignored) and PLY (ASCII or binary, with `ply-rs-bw`:
//! polygons triangulated as fans). Coordinates are multiplied by a per-axis `scale`
//! (the URDF `scale` attribute; `0.001` for a file in millimetres).

use std::io::BufReader;
use std::path::Path;

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// Vertices (m, after scaling) and triangles (vertex indices) read from a file.
pub type MeshData = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// Reads an STL or OBJ file, chosen by the extension (case-insensitive).
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened; [`Error::InvalidMesh`] for an
/// unknown extension, a malformed file, or one without a triangle.
pub fn read_mesh_file(path: &Path, scale: &Vector3<f64>) -> Result<MeshData> {
    let invalid = |message: String| Error::InvalidMesh {
        name: path.display().to_string(),
        message,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("stl") => MeshFormat::Stl,
        Some("obj") => MeshFormat::Obj,
        Some("ply") => MeshFormat::Ply,
        other => {
            return Err(invalid(format!(
                "unsupported mesh format {:?} (STL, OBJ and PLY are read here; load others \
                 with trimesh in Python)",
                other.unwrap_or("")
            )))
        }
    };
    let bytes = std::fs::read(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_mesh(&bytes, format, scale).map_err(|e| match e {
        Error::InvalidMesh { message, .. } => invalid(message),
        other => other,
    })
}

/// A mesh file format read by [`parse_mesh`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Binary or ASCII STL.
    Stl,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY (ASCII or binary).
    Ply,
}

/// Parses mesh file contents; coordinates multiplied by `scale`.
///
/// # Errors
/// [`Error::InvalidMesh`] for malformed contents or no triangle.
pub fn parse_mesh(bytes: &[u8], format: MeshFormat, scale: &Vector3<f64>) -> Result<MeshData> {
    let invalid = |message: String| Error::InvalidMesh {
        name: format!("{format:?} data"),
        message,
    };
    let mut reader = BufReader::new(std::io::Cursor::new(bytes));
    let (vertices, triangles) = match format {
        MeshFormat::Stl => read_stl(&mut reader).map_err(invalid)?,
        MeshFormat::Obj => read_obj(&mut reader).map_err(invalid)?,
        MeshFormat::Ply => read_ply(&mut reader).map_err(invalid)?,
    };
    if triangles.is_empty() {
        return Err(invalid("no triangle".into()));
    }
    let vertices = vertices
        .into_iter()
        .map(|v| v.component_mul(scale))
        .collect();
    Ok((vertices, triangles))
}

/// The first line of a parser's message: ply-rs appends the offending text and
/// its parser's state on further lines, which an error shown on one line leaves out.
fn first_line(message: &str) -> &str {
    message.lines().next().unwrap_or(message).trim_end()
}

fn read_stl<R: std::io::Read + std::io::Seek>(reader: &mut R) -> Result<MeshData, String> {
    let mesh = stl_io::read_stl(reader).map_err(|e| format!("malformed STL: {e}"))?;
    let vertices = mesh
        .vertices
        .iter()
        .map(|v| Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect::<Vec<_>>();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.vertices;
            let idx = |i: usize| u32::try_from(i).map_err(|_| "too many vertices".to_owned());
            Ok([idx(a)?, idx(b)?, idx(c)?])
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((vertices, triangles))
}

fn read_obj<R: std::io::BufRead>(reader: &mut R) -> Result<MeshData, String> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..tobj::LoadOptions::default()
    };
    // Materials are not needed; a missing library is not an error.
    let (models, _materials) =
        tobj::load_obj_buf(reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(|e| format!("malformed OBJ: {e}"))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in models {
        let mesh = model.mesh;
        let base = u32::try_from(vertices.len()).map_err(|_| "too many vertices".to_owned())?;
        vertices.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
        );
        for t in mesh.indices.chunks_exact(3) {
            triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok((vertices, triangles))
}

fn read_ply<R: std::io::BufRead>(reader: &mut R) -> Result<MeshData, String> {
    use ply_rs_bw::ply::{DefaultElement, Property};
    let parser = ply_rs_bw::parser::Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(reader)
        .map_err(|e| format!("malformed PLY: {}", first_line(&e.to_string())))?;
    let scalar = |p: Option<&Property>| -> Option<f64> {
        Some(match p? {
            Property::Float(x) => f64::from(*x),
            Property::Double(x) => *x,
            Property::Char(x) => f64::from(*x),
            Property::UChar(x) => f64::from(*x),
            Property::Short(x) => f64::from(*x),
            Property::UShort(x) => f64::from(*x),
            Property::Int(x) => f64::from(*x),
            Property::UInt(x) => f64::from(*x),
            _ => return None,
        })
    };
    let vertices = ply
        .payload
        .get("vertex")
        .map(|rows| {
            rows.iter()
                .map(|v| {
                    let c = |k: &str| scalar(v.get(k)).ok_or_else(|| format!("vertex without {k}"));
                    Ok(Vector3::new(c("x")?, c("y")?, c("z")?))
                })
                .collect::<Result<Vec<_>, String>>()
        })
        .transpose()?
        .unwrap_or_default();
    let mut triangles = Vec::new();
    for face in ply.payload.get("face").into_iter().flatten() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .ok_or("face without vertex_indices")?;
        let corners: Vec<i64> = match list {
            Property::ListChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
            _ => return Err("face vertex_indices is not a list of integers".into()),
        };
        let index = |i: i64| u32::try_from(i).map_err(|_| format!("face index {i} out of range"));
        for k in 1..corners.len().saturating_sub(1) {
            triangles.push([
                index(corners[0])?,
                index(corners[k])?,
                index(corners[k + 1])?,
            ]);
        }
    }
    Ok((vertices, triangles))
}
