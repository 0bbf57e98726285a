//! Hands that ship with the library, loaded through the same URDF and sidecar
//! loaders as any user hand.

use crate::model::hand::Hand;
use crate::model::sidecar::parse_sidecar;

/// URDF of the DLR Hand II (sources and uncertainties in its header comment).
pub const DLR_HAND2_URDF: &str = include_str!("../../data/dlr_hand2/dlr_hand2.urdf");
/// Sidecar (finger specs) of the DLR Hand II.
pub const DLR_HAND2_SIDECAR: &str = include_str!("../../data/dlr_hand2/dlr_hand2.hand.toml");

impl Hand {
    /// The DLR Hand II of Borst et al. (2002): four identical fingers (thumb,
    /// index, middle, ring), each with abduction, proximal, medial and distal
    /// flexion, the distal joint coupled 1:1 to the medial one; 12 DOF, 16 joints.
    ///
    /// # Panics
    /// Never: the embedded files are checked by the crate's tests.
    #[must_use]
    #[allow(clippy::missing_panics_doc, clippy::expect_used)]
    pub fn dlr_hand2() -> Self {
        let sidecar = parse_sidecar(DLR_HAND2_SIDECAR).expect("built-in sidecar parses");
        Self::from_urdf_str(DLR_HAND2_URDF, sidecar.fingers).expect("built-in URDF loads")
    }

    /// The names of the built-in hands, for [`Hand::builtin`].
    #[must_use]
    pub fn builtin_names() -> &'static [&'static str] {
        &["dlr2"]
    }

    /// A built-in hand by name (`"dlr2"`, also `"dlr_hand2"`).
    ///
    /// # Errors
    /// [`crate::Error::UnknownName`] listing [`Hand::builtin_names`].
    pub fn builtin(name: &str) -> crate::Result<Self> {
        match name {
            "dlr2" | "dlr_hand2" => Ok(Self::dlr_hand2()),
            _ => Err(crate::Error::UnknownName {
                kind: "built-in hand",
                name: name.to_owned(),
                known: Self::builtin_names().join(", "),
            }),
        }
    }
}
