//! Diagnostics (the Table 4 thresholds they apply are [`crate::classify::thresholds`]): fault signatures
//! from a dataset ([`signatures`]) and the feature maps of seed 000 Tables 6-9
//! ([`featuremap`]), reduced measured records ([`record`]) and the nearest-signature
//! classifier ([`classifier`]). Reading the dataset's files is [`crate::dataset::read`]'s.

pub mod classifier;
pub mod evaluate;
pub mod featuremap;
pub mod index;
pub mod nnls;
pub mod raw;
pub mod record;
pub mod signatures;
pub mod store;

/// The sign of a fault's first-moment change when it is one of the centrifugal-imbalance
/// family (a point mass, moisture taken up, trim mass lost), None otherwise. The family shares
/// one 1/rev signature up to the radial distribution of the mass change, and one balance
/// weight corrects each of them.
pub fn imbalance_sign(kind: &str, severity: f64) -> Option<f64> {
    match kind {
        "mass_imbalance" => Some(severity.signum()),
        "moisture" => Some(1.0),
        "trim_mass_loss" => Some(-1.0),
        _ => None,
    }
}

/// Whether a fault kind is of the centrifugal-imbalance family ([`imbalance_sign`]).
pub fn is_imbalance(kind: &str) -> bool {
    imbalance_sign(kind, 1.0).is_some()
}
