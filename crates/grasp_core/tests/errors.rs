//! Misuse and malformed input give the matching error, never a panic.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests: unwrap is the assertion; exact values are intended

use grasp_core::{Error, FingerSpec, GraspProblem, GraspType, Hand, SolveOptions};
use nalgebra::Vector3;

fn robot(body: &str) -> String {
    format!(r#"<robot name="t"><link name="palm"/><link name="tip"/>{body}</robot>"#)
}

const JOINT: &str = r#"<joint name="j" type="revolute"><parent link="palm"/><child link="tip"/>
  <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

fn spec(link: &str) -> FingerSpec {
    FingerSpec::new(
        "f",
        link,
        Vector3::zeros(),
        Vector3::new(0.03, 0.0, 0.0),
        Vector3::y(),
        0.01,
    )
}

#[test]
fn broken_trees_are_refused_by_kind() {
    let missing = robot(&JOINT.replace("child link=\"tip\"", "child link=\"nowhere\""));
    assert!(matches!(
        Hand::from_urdf_str(&missing, vec![]),
        Err(Error::InvalidTree { .. })
    ));
    let two_roots = format!(
        r#"<robot name="t"><link name="palm"/><link name="tip"/><link name="stray"/>{JOINT}</robot>"#
    );
    assert!(
        matches!(Hand::from_urdf_str(&two_roots, vec![]), Err(Error::InvalidTree { message }) if message.contains("several roots"))
    );
    let cycle = robot(&format!(
        "{JOINT}{}",
        r#"<joint name="back" type="fixed"><parent link="tip"/><child link="palm"/></joint>"#
    ));
    assert!(
        matches!(Hand::from_urdf_str(&cycle, vec![]), Err(Error::InvalidTree { message }) if message.contains("cycle"))
    );
    let twice = robot(&format!("{JOINT}{JOINT}"));
    assert!(matches!(
        Hand::from_urdf_str(&twice, vec![]),
        Err(Error::InvalidTree { .. })
    ));
}

#[test]
fn bad_limits_and_mimics_are_refused() {
    let inverted = robot(&JOINT.replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\""));
    assert!(matches!(
        Hand::from_urdf_str(&inverted, vec![]),
        Err(Error::InvalidJointLimits { joint, .. }) if joint == "j"
    ));
    let mimic = robot(&JOINT.replace("</joint>", "<mimic joint=\"ghost\"/></joint>"));
    assert!(matches!(
        Hand::from_urdf_str(&mimic, vec![]),
        Err(Error::InvalidMimic { target, .. }) if target == "ghost"
    ));
    let itself = robot(&JOINT.replace("</joint>", "<mimic joint=\"j\"/></joint>"));
    assert!(matches!(
        Hand::from_urdf_str(&itself, vec![]),
        Err(Error::InvalidMimic { .. })
    ));
    assert!(matches!(
        Hand::from_urdf_str("<robot><link", vec![]),
        Err(Error::MalformedUrdf { .. })
    ));
}

#[test]
fn bad_finger_specs_are_refused() {
    let urdf = robot(JOINT);
    assert!(matches!(
        Hand::from_urdf_str(&urdf, vec![spec("ghost")]),
        Err(Error::InvalidFinger { .. })
    ));
    let mut zero = spec("tip");
    zero.segment_end = zero.segment_start;
    assert!(matches!(
        Hand::from_urdf_str(&urdf, vec![zero]),
        Err(Error::InvalidFinger { .. })
    ));
    let mut parallel = spec("tip");
    parallel.pad = Vector3::x();
    assert!(matches!(
        Hand::from_urdf_str(&urdf, vec![parallel]),
        Err(Error::InvalidFinger { .. })
    ));
    assert!(matches!(
        Hand::from_urdf_str(&urdf, vec![spec("tip"), spec("tip")]),
        Err(Error::InvalidFinger { .. })
    ));
}

#[test]
fn bad_contacts_are_refused() {
    let hand = Hand::dlr_hand2();
    let p = [[0.0, 0.0, 0.2], [0.0, 0.05, 0.2]];
    let n = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let fingers = ["thumb", "index"];
    let pinch = [GraspType::Pinch];
    assert!(GraspProblem::new(&hand, &p, &n, &fingers, &pinch).is_ok());
    let nan = [[f64::NAN, 0.0, 0.2], p[1]];
    assert!(matches!(
        GraspProblem::new(&hand, &nan, &n, &fingers, &pinch),
        Err(Error::NonFinite { .. })
    ));
    let zero = [[0.0; 3], n[1]];
    assert!(matches!(
        GraspProblem::new(&hand, &p, &zero, &fingers, &pinch),
        Err(Error::InvalidNormal { index: 0, .. })
    ));
    assert!(matches!(
        GraspProblem::new(&hand, &p, &n[..1], &fingers, &pinch),
        Err(Error::ShapeMismatch { .. })
    ));
    assert!(matches!(
        GraspProblem::new(&hand, &p, &n, &["thumb", "pinky"], &pinch),
        Err(Error::UnknownName { .. })
    ));
    assert!(matches!(
        GraspProblem::new(&hand, &p, &n, &["thumb", "thumb"], &pinch),
        Err(Error::RepeatedFinger { .. })
    ));
    assert!(matches!(
        "grab".parse::<GraspType>(),
        Err(Error::UnknownName { .. })
    ));
    let bad = SolveOptions {
        position_tolerance: -1.0,
        ..SolveOptions::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(Error::InvalidOption {
            option: "position_tolerance",
            ..
        })
    ));
}
