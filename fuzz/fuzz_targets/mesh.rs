//! Arbitrary bytes as an STL or OBJ file (the first byte picks the format):
//! `parse_mesh` returns `Ok` or an `Error`, never panics. Meshes that parse are
//! built into a collision mesh (which may refuse them cleanly) and queried:
//! a signed distance and a full-hand collision check of the DLR Hand II, with
//! the first and with the deepest depths (the same hits, none shallower).
#![no_main]

use std::sync::Arc;

use grasp_core::collision::{
    check_collisions, parse_mesh, CollisionDepth, CollisionScene, CollisionSettings, HandCollision,
    MeshFormat, ObjectMesh, Obstacle,
};
use grasp_core::Hand;
use libfuzzer_sys::fuzz_target;
use nalgebra::{Isometry3, Vector3};

fuzz_target!(|data: &[u8]| {
    let Some((&selector, bytes)) = data.split_first() else {
        return;
    };
    let format = if selector & 1 == 0 {
        MeshFormat::Stl
    } else {
        MeshFormat::Obj
    };
    let Ok((vertices, triangles)) = parse_mesh(bytes, format, &Vector3::new(0.01, 0.01, 0.01))
    else {
        return;
    };
    let Ok(mesh) = ObjectMesh::new("fuzz", &vertices, &triangles) else {
        return;
    };
    let (d, _) = mesh.signed_distance(&Isometry3::identity(), &Vector3::new(0.01, 0.02, 0.03));
    assert!(!d.is_nan());
    let hand = Hand::dlr_hand2();
    let model = Arc::new(HandCollision::new(&hand).expect("the built-in hand has geometry"));
    let obstacle = Obstacle {
        mesh: Arc::new(mesh),
        pose: Isometry3::identity(),
    };
    let check = |depth| {
        let settings = CollisionSettings {
            depth,
            ..CollisionSettings::default()
        };
        let scene =
            CollisionScene::new(&hand, Arc::clone(&model), vec![obstacle.clone()], settings)
                .expect("valid scene");
        check_collisions(
            &hand,
            &scene,
            &Isometry3::identity(),
            &hand.mid_configuration(),
            &[],
        )
        .expect("valid configuration")
    };
    let (first, deepest) = (check(CollisionDepth::First), check(CollisionDepth::Deepest));
    assert!(first
        .hits
        .iter()
        .all(|h| h.depth.is_finite() && h.depth > 0.0));
    assert_eq!(first.hits.len(), deepest.hits.len());
    for (a, b) in first.hits.iter().zip(&deepest.hits) {
        assert_eq!((a.link, a.other), (b.link, b.other));
        assert!(b.depth.is_finite() && b.depth >= a.depth);
    }
});
