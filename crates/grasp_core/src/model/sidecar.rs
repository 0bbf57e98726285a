//! The hand sidecar: a small TOML file next to a URDF that gives the finger
//! specs ([`FingerSpec`]) the URDF lacks.
//!
//! ```toml
//! urdf = "dlr_hand2.urdf"            # optional, relative to this file
//! [[finger]]
//! name = "thumb"
//! link = "thumb_distal"               # the finger's distal link
//! segment_start = [0.0, 0.0, 0.0]     # m, link frame
//! segment_end = [0.029, 0.0, 0.0]     # m, link frame: fingertip sphere centre
//! pad = [0.0, 0.0, 1.0]               # palmar side, link frame
//! radius = 0.014                      # m
//! ```

use nalgebra::Vector3;
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::model::finger::FingerSpec;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarFile {
    urdf: Option<String>,
    #[serde(default)]
    finger: Vec<SidecarFinger>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarFinger {
    name: String,
    link: String,
    segment_start: [f64; 3],
    segment_end: [f64; 3],
    pad: [f64; 3],
    radius: f64,
}

/// A parsed sidecar.
#[derive(Debug, Clone, PartialEq)]
pub struct Sidecar {
    /// The URDF path as written in the file (relative to the sidecar), if any.
    pub urdf: Option<String>,
    /// The finger specs, in file order.
    pub fingers: Vec<FingerSpec>,
}

/// Parses sidecar TOML text.
///
/// # Errors
/// [`Error::MalformedSidecar`] for TOML errors, unknown keys, missing keys or
/// an empty finger list.
pub fn parse_sidecar(text: &str) -> Result<Sidecar> {
    let file: SidecarFile = toml::from_str(text).map_err(|e| Error::MalformedSidecar {
        message: e.to_string(),
    })?;
    if file.finger.is_empty() {
        return Err(Error::MalformedSidecar {
            message: "no [[finger]] tables".to_owned(),
        });
    }
    Ok(Sidecar {
        urdf: file.urdf,
        fingers: file
            .finger
            .into_iter()
            .map(|f| FingerSpec {
                name: f.name,
                link: f.link,
                segment_start: Vector3::from(f.segment_start),
                segment_end: Vector3::from(f.segment_end),
                pad: Vector3::from(f.pad),
                radius: f.radius,
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_fingers_and_rejects_typos() {
        let text = "urdf = \"h.urdf\"\n[[finger]]\nname = \"a\"\nlink = \"l\"\nsegment_start = [0, 0, 0]\nsegment_end = [0.02, 0, 0]\npad = [0, 0, 1]\nradius = 0.01\n";
        let s = parse_sidecar(text).unwrap();
        assert_eq!(s.urdf.as_deref(), Some("h.urdf"));
        assert_eq!(s.fingers[0].segment_end, Vector3::new(0.02, 0.0, 0.0));
        assert!(parse_sidecar(&text.replace("radius", "radios")).is_err());
        assert!(parse_sidecar("urdf = \"x\"").is_err());
        assert!(parse_sidecar(&text.replace("[0, 0, 1]", "[0, 1]")).is_err());
    }
}
