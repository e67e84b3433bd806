//! One integration-test binary (ripgrep style): modules mirror the library's parts.

mod util;

mod cli_modes;
mod fault_modes;
mod presets;
mod properties;
mod structure_reference;
