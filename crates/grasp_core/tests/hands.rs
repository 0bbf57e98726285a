//! Loading hands: the built-in DLR Hand II and the five third-party URDFs.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests: unwrap is the assertion; exact values are intended

mod common;

use approx::assert_relative_eq;
use grasp_core::Hand;
use nalgebra::{Point3, Vector3};

#[test]
fn dlr_hand2_has_the_published_structure() {
    let hand = Hand::dlr_hand2();
    assert_eq!(
        hand.finger_names(),
        vec!["thumb", "index", "middle", "ring"]
    );
    assert_eq!(hand.joint_names().len(), 16);
    assert_eq!(hand.n_dofs(), 12);
    let mimics: Vec<_> = hand.joints().iter().filter(|j| j.is_mimic).collect();
    assert_eq!(mimics.len(), 4);
    for m in mimics {
        let c = m.coupling.unwrap();
        assert_eq!((c.multiplier, c.offset), (1.0, 0.0));
        assert!(hand.joints()[hand.dofs()[c.dof].joint]
            .name
            .ends_with("medial_flexion"));
    }
    assert!(hand.urdf_path().is_none());
}

/// Tip-sphere centres at q = 0 in the palm frame, as computed in the research
/// notes from the published parameters (`shared/research/dlr_hand2_model.json`, `fk_check_q0`).
#[test]
fn dlr_hand2_tip_centres_at_zero_match_the_research_notes() {
    let hand = Hand::dlr_hand2();
    let expected = [
        ("thumb", [0.129_033, 0.050_276, 0.214_428]),
        ("index", [-0.077_02, 0.007_027, 0.271_961]),
        ("middle", [-0.075_712, -0.032_804, 0.266_417]),
        ("ring", [-0.066_24, -0.078_885, 0.260_927]),
    ];
    let poses = hand.link_poses(&vec![0.0; hand.n_dofs()]).unwrap();
    for (name, p) in expected {
        let f = &hand.fingers()[hand.finger_index(name).unwrap()];
        let tip = poses[f.link] * Point3::from(f.spec.segment_end);
        assert_relative_eq!(tip.coords, Vector3::from(p), epsilon = 2e-6);
    }
}

#[test]
#[should_panic(expected = "PINCHGRASP_REQUIRE_SHARED=1")]
fn missing_shared_assets_fail_when_required() {
    let bogus = std::env::temp_dir().join("pinchgrasp-no-such-shared-folder");
    assert!(common::shared_dir_at(bogus.clone(), false).is_none());
    let _ = common::shared_dir_at(bogus, true);
}

#[test]
fn every_third_party_hand_loads_and_matches_its_tip_frames() {
    let Some(_) = common::shared_dir() else {
        eprintln!("shared assets not found: skipped");
        return;
    };
    // Tip-frame positions at q = 0 in the root frame (shared/assets/README.md, from yourdfpy).
    let tips: [(&str, &str, [f64; 3]); 5] = [
        ("allegro", "link_3.0_tip", [0.0, 0.0564, 0.1454]),
        ("leap", "index_tip_head", [0.0195, 0.0456, 0.2282]),
        ("ability", "thumb_anchor", [-0.1012, 0.0024, 0.0793]),
        ("shadow", "thtip", [0.0186, 0.1029, 0.345]),
        ("barrett", "finger_3_dist_link", [0.0, -0.1199, 0.0784]),
    ];
    for (stem, link, p) in tips {
        let hand = common::third_party(stem).unwrap();
        let zero = vec![0.0; hand.n_dofs()];
        let poses = hand.link_poses(&zero).unwrap();
        let l = hand.links().iter().position(|l| l.name == link).unwrap();
        assert_relative_eq!(
            poses[l].translation.vector,
            Vector3::from(p),
            epsilon = 1.5e-4
        );
        assert!(
            hand.scale() > 0.01 && hand.scale() < 1.0,
            "{stem}: scale {}",
            hand.scale()
        );
    }
    let ability = common::third_party("ability").unwrap();
    assert_eq!(ability.joint_names().len(), 10);
    assert_eq!(ability.n_dofs(), 6);
    let leap = common::third_party("leap").unwrap();
    assert!(leap.joint_names().contains(&"0"));
    let shadow = common::third_party("shadow").unwrap();
    assert_eq!(shadow.links()[shadow.root_link()].name, "world");
    // Shadow's wrist joints move every finger: they are shared DOF.
    let wrj = shadow.movable_joint_index("WRJ1").unwrap();
    let wrist_dof = shadow.joints()[wrj].coupling.unwrap().dof;
    assert!(shadow.fingers().iter().all(|f| f.dofs.contains(&wrist_dof)));
}
