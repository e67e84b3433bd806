//! Airfoil section coefficients: what the section model ([`super::section_loads`]) reads of
//! each airfoil a rotor names.

/// Airfoil section coefficients (quasi-steady, per radian).
///
/// Cl = cl0 + lift_slope * alpha (limited to [cl_min, cl_max] by [`super::stall_limit`],
/// the flat plate's past 30-60 deg by [`super::post_stall`]);
/// Cd = cd0 + cd1 * alpha + cd2 * alpha^2; Cm about the aerodynamic centre = cm0.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Airfoil {
    pub name: String,
    pub lift_slope_per_rad: f64,
    pub cl0: f64,
    pub cd0: f64,
    pub cd1_per_rad: f64,
    pub cd2_per_rad2: f64,
    pub cm0: f64,
    pub cl_max: f64,
    pub cl_min: f64,
}
