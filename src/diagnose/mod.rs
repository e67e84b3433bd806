//! Diagnostics (the Table 4 thresholds they apply are [`crate::classify::thresholds`]): fault signatures
//! from a dataset ([`signatures`]) and the feature maps of seed 000 Tables 6-9
//! ([`featuremap`]), reduced measured records ([`record`]), raw ones ([`raw`]; from and to the
//! Universal File Format dataset 58 of vibration test systems, [`uff58`]; between formats,
//! [`convert`]) and reading either from a file ([`measured`]), the nearest-signature classifier ([`classifier`]) and its
//! evaluation on hold-out campaigns ([`evaluate`]), the signature databases it reads (their
//! index, [`index`] and [`store`]; their calibration and the default database, [`database`]).
//! Reading the dataset's files is [`crate::dataset::read`]'s.

pub mod baseline;
pub mod classifier;
pub mod convert;
pub mod database;
pub mod evaluate;
pub mod featuremap;
pub mod index;
pub mod limits;
pub mod measured;
pub mod nnls;
pub mod raw;
pub mod record;
pub mod regimes;
pub mod robustness;
pub mod rtb;
pub mod signatures;
pub mod store;
pub mod uff58;

use crate::fault::{FaultKind, KindSet};

/// The sign of a fault's first-moment change when it is one of the centrifugal-imbalance
/// family (a point mass, moisture taken up, trim mass lost), None otherwise. The family shares
/// one 1/rev signature up to the radial distribution of the mass change, and one balance
/// weight corrects each of them. Exhaustive: a new kind must say whether it belongs.
pub fn imbalance_sign(kind: FaultKind, severity: f64) -> Option<f64> {
    match kind {
        FaultKind::MassImbalance => Some(severity.signum()),
        FaultKind::Moisture => Some(1.0),
        FaultKind::TrimMassLoss => Some(-1.0),
        FaultKind::PitchLink
        | FaultKind::Tab
        | FaultKind::PitchControl
        | FaultKind::LagDamper
        | FaultKind::Freeplay
        | FaultKind::CgShift
        | FaultKind::StiffnessLoss
        | FaultKind::FlapStuck
        | FaultKind::FlapGain
        | FaultKind::FlapFreeplay => None,
    }
}

/// Whether the kinds of a case are one kind of the centrifugal-imbalance family
/// ([`imbalance_sign`]); a combined case is not.
pub fn is_imbalance(kinds: &KindSet) -> bool {
    kinds
        .single()
        .is_some_and(|k| imbalance_sign(k, 1.0).is_some())
}
