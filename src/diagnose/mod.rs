//! Diagnostics: seed 000 Table 4 thresholds as configuration ([`thresholds`]), fault signatures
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
pub mod thresholds;
