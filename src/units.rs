//! Unit conversions, defined once.
//!
//! Inside the solver everything is SI (kg, m, s, N, rad). The seeds, the Table 4 thresholds and
//! rotor track-and-balance practice are US customary (lb, in, ft, slug, deg, in/s), so every
//! boundary that a person reads converts with these constants, and every name that carries a
//! dimensional number says its unit (`_m`, `_kg_per_m`, `_lb`, `_deg`, ...).

/// Metres per inch (exact).
pub const M_PER_IN: f64 = 0.0254;
/// Metres per foot (exact).
pub const M_PER_FT: f64 = 0.3048;
/// Kilograms per pound mass (exact).
pub const KG_PER_LB: f64 = 0.453_592_37;
/// Standard gravity, m/s^2 (exact).
pub const G_M_PER_S2: f64 = 9.806_65;
/// Newtons per pound force (exact: lb mass times standard gravity).
pub const N_PER_LBF: f64 = KG_PER_LB * G_M_PER_S2;
/// Kilograms per slug (lbf s^2 / ft).
pub const KG_PER_SLUG: f64 = N_PER_LBF / M_PER_FT;
/// Metres per second per knot (exact: 1852 m per hour).
pub const M_PER_S_PER_KT: f64 = 1852.0 / 3600.0;
/// Watts per mechanical horsepower (550 ft lbf/s, exact).
pub const W_PER_HP: f64 = 550.0 * M_PER_FT * N_PER_LBF;
/// Sea-level standard air density, kg/m^3 (ISA).
pub const RHO_SEA_LEVEL_KG_PER_M3: f64 = 1.225;

/// Air density of the International Standard Atmosphere in the troposphere (ISO 2533: sea level
/// 288.15 K and 1.225 kg/m^3, lapse rate 0.0065 K/m, R = 287.05287 J/(kg K)), kg/m^3, for a
/// geopotential altitude in metres up to the tropopause (11 km); `None` outside [-610 m, 11 km].
pub fn isa_density_kg_m3(altitude_m: f64) -> Option<f64> {
    if !(-610.0..=11_000.0).contains(&altitude_m) {
        return None;
    }
    let theta = 1.0 - 0.0065 * altitude_m / 288.15;
    let exponent = G_M_PER_S2 / (287.052_87 * 0.0065) - 1.0;
    Some(RHO_SEA_LEVEL_KG_PER_M3 * theta.powf(exponent))
}

/// Degrees to radians.
#[inline]
pub fn deg_to_rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Radians to degrees.
#[inline]
pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Lag damper constant: lb s/in to N s/m.
#[inline]
pub fn lbf_s_per_in_to_n_s_per_m(c: f64) -> f64 {
    c * N_PER_LBF / M_PER_IN
}

/// Second moment of mass: kg m^2 to slug ft^2.
#[inline]
pub fn kg_m2_to_slug_ft2(i: f64) -> f64 {
    i / (KG_PER_SLUG * M_PER_FT * M_PER_FT)
}

/// Wrap an angle in degrees into (-180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let mut x = a % 360.0;
    if x <= -180.0 {
        x += 360.0;
    } else if x > 180.0 {
        x -= 360.0;
    }
    x
}

/// `x` rounded to `digits` significant decimal digits (0 and non-finite values unchanged): for
/// numbers written back as text, so that a grid point or an angle converted from radians reads
/// as it was written.
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slug_is_14_59_kg() {
        // 1 slug = 14.593903 kg (NIST SP 811).
        assert!((KG_PER_SLUG - 14.593_903).abs() < 1e-6);
    }

    #[test]
    fn seed_damper_constant_in_si() {
        // 3000 lb s/in (seed 000) = 525.380 kN s/m.
        assert!((lbf_s_per_in_to_n_s_per_m(3000.0) - 525_380.5).abs() < 0.1);
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-541.0), 179.0);
    }

    #[test]
    fn isa_density_matches_the_standard_table() {
        // ISO 2533 / U.S. Standard Atmosphere 1976 table: 1000 m 1.1117, 3048 m (10,000 ft)
        // 0.9046, 11000 m 0.3639 kg/m^3, tabulated to 4 digits.
        for (h, rho) in [
            (0.0, 1.225),
            (1000.0, 1.1117),
            (3048.0, 0.9046),
            (11000.0, 0.3639),
        ] {
            let got = isa_density_kg_m3(h).unwrap();
            assert!((got - rho).abs() < 1e-4, "{h} m: {got} vs {rho}");
        }
        assert!(isa_density_kg_m3(12_000.0).is_none());
    }
}
