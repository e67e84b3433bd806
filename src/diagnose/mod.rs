//! Diagnostics: seed 000 Table 4 thresholds as configuration ([`thresholds`]), fault signatures
//! from a dataset ([`signatures`]) and the feature maps of seed 000 Tables 6-9
//! ([`featuremap`]). Pure: reading the dataset's files is [`crate::dataset::io`]'s.

pub mod featuremap;
pub mod signatures;
pub mod thresholds;
