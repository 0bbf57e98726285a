//! Reading triangle meshes from STL (binary or ASCII, with `stl_io`) and OBJ
//! (with `tobj`: polygons triangulated, several `o` objects merged, a missing
//! `.mtl` library ignored). Coordinates are multiplied by a per-axis `scale`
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
        other => {
            return Err(invalid(format!(
                "unsupported mesh format {:?} (STL and OBJ are read here; load others with \
                 trimesh in Python)",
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
