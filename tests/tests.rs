//! One integration-test binary (ripgrep style): modules mirror the library's parts.

mod util;

mod aero_reference;
mod campaign_files;
mod cli_modes;
mod contracts;
mod core_solvers;
mod coupling;
mod dataset_runs;
mod diagnose;
mod dynamic_inflow;
mod fault_modes;
mod featuremap;
mod flap;
mod free_wake;
mod fuselage_track;
mod fuzz;
mod object_store;
mod presets;
mod properties;
mod report;
mod rigid_flapping;
mod runs_hardening;
mod schema_versions;
mod seed000;
mod seed001;
mod structure_reference;
mod uff58;
