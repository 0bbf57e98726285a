//! Arbitrary text as a hand sidecar (TOML): `parse_sidecar` returns `Ok` or an
//! `Error`, never panics; finger specs that parse are then built against the
//! DLR Hand II URDF, which must also fail cleanly or build.
#![no_main]

use grasp_core::sidecar::parse_sidecar;
use grasp_core::{Hand, DLR_HAND2_URDF};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(sidecar) = parse_sidecar(&text) {
        if let Ok(hand) = Hand::from_urdf_str(DLR_HAND2_URDF, sidecar.fingers) {
            let q = hand.mid_configuration();
            let _ = hand.link_poses(&q);
            assert!(hand.scale().is_finite() && hand.scale() > 0.0);
        }
    }
});
