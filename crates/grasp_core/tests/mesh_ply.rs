//! PLY files through the core's mesh reader (ASCII and binary, polygons as fans).

use grasp_core::collision::{parse_mesh, MeshFormat};
use grasp_core::Error;
use nalgebra::Vector3;

const ASCII_SQUARE: &str = "ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
1 1 0
0 1 0
4 0 1 2 3
";

#[test]
fn ascii_ply_quad_becomes_two_triangles_scaled() {
    let (v, t) = parse_mesh(
        ASCII_SQUARE.as_bytes(),
        MeshFormat::Ply,
        &Vector3::repeat(0.5),
    )
    .unwrap();
    assert_eq!(v.len(), 4);
    assert_eq!(v[2], Vector3::new(0.5, 0.5, 0.0));
    assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn binary_ply_reads_like_ascii() {
    let mut bytes = b"ply
format binary_little_endian 1.0
element vertex 3
property double x
property double y
property double z
element face 1
property list uchar uint vertex_indices
end_header
"
    .to_vec();
    for c in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0] {
        bytes.extend(c.to_le_bytes());
    }
    bytes.push(3);
    for i in [0u32, 1, 2] {
        bytes.extend(i.to_le_bytes());
    }
    let (v, t) = parse_mesh(&bytes, MeshFormat::Ply, &Vector3::repeat(1.0)).unwrap();
    assert_eq!(v[2], Vector3::new(0.0, 2.0, 0.0));
    assert_eq!(t, vec![[0, 1, 2]]);
}

#[test]
fn malformed_or_empty_ply_is_an_invalid_mesh() {
    for text in [
        "ply\nformat ascii 1.0\nelement vertex 1\nend_head",
        "not a ply",
    ] {
        match parse_mesh(text.as_bytes(), MeshFormat::Ply, &Vector3::repeat(1.0)) {
            Err(e @ Error::InvalidMesh { .. }) => {
                let message = e.to_string();
                assert!(message.contains("malformed PLY"), "{message}");
                assert!(!message.contains('\n'), "one line: {message:?}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    let no_faces = ASCII_SQUARE
        .replace("element face 1", "element face 0")
        .replace("4 0 1 2 3\n", "");
    assert!(matches!(
        parse_mesh(no_faces.as_bytes(), MeshFormat::Ply, &Vector3::repeat(1.0)),
        Err(Error::InvalidMesh { .. })
    ));
}
