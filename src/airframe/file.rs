//! The airframe file: TOML, SI units, the unit in every key name. A rotor file's
//! `[helicopter] airframe = "uh60a"` names a shipped one or a file beside the rotor file.
//!
//! ```toml
//! units = "SI"
//! name = "my-airframe"
//! shaft_tilt_deg = 3.0              # forward tilt of the shaft on the airframe
//! # Positions: relative to the main-rotor hub, airframe frame (x aft along the fuselage
//! # reference line, y starboard, z up), m.
//!
//! [fuselage]                        # optional
//! reference_m = [0.11, 0.0, -2.06]  # where the moments are given
//! alpha_deg = [-10.0, 0.0, 10.0]    # angle of attack, strictly increasing
//! drag_m2 = [2.3, 2.2, 2.6]         # D/q, wind axes
//! lift_m2 = [-1.2, 0.1, 1.9]        # L/q
//! pitch_m3 = [-10.8, -2.5, 2.8]     # M/q, nose up
//! wash = { skew_deg = [0.0, 90.0], flapping_deg = [0.0],   # optional: the main rotor's
//!          kx = [[0.0, 0.5]], kz = [[1.1, 1.0]] }          # wash, one row per flapping
//!
//! [stabilator]                      # optional
//! position_m = [9.1, 0.0, -1.8]
//! area_m2 = 4.18
//! alpha_deg = [-15.0, 0.0, 15.0]    # its own angle of attack
//! cl = [-1.03, 0.0, 1.03]
//! cd = [0.19, 0.01, 0.19]
//! schedule_airspeed_m_s = [0.0, 41.2, 75.6]   # incidence against airspeed
//! schedule_incidence_deg = [42.0, 5.2, -2.3]  # trailing edge down positive
//! fuselage_alpha_deg = [-10.0, 0.0, 10.0]     # optional: interference against the
//! q_ratio = [0.76, 0.73, 0.76]                # fuselage's angle of attack
//! downwash_deg = [0.55, 0.45, 0.38]
//! wash = { ... }                    # optional, as the fuselage's
//!
//! [tail_rotor]                      # optional
//! position_m = [9.93, 0.36, 0.25]
//! radius_m = 1.676
//! solidity = 0.1875
//! rotor_speed_rad_per_s = 124.62
//! cant_deg = 20.0                   # thrust to starboard, tilted up
//! cd0 = 0.0105
//! induced_power_factor = 1.15
//! ```
//!
//! Every key is checked as in the rotor file: unknown or missing keys, wrong types,
//! non-finite or implausible values, tables of unequal length or with angles not strictly
//! increasing are errors naming the file, the line and the key.

use std::path::Path;

use serde::Deserialize;

use super::{Airframe, Curve, Fuselage, RotorWash, Stabilator, TailRotor};
use crate::input::{Checker, InputError, KeyPath, TomlSource};

/// The shipped airframes: GenHel's UH-60A.
pub const UH60A_TOML: &str = include_str!("presets/uh60a.toml");

/// Names of the shipped airframes.
pub const NAMES: [&str; 1] = ["uh60a"];

/// Physical bounds (inclusive), in the keys' units.
pub mod bounds {
    pub const TILT_DEG: (f64, f64) = (-20.0, 20.0);
    pub const POSITION_M: (f64, f64) = (-50.0, 50.0);
    pub const ANGLE_DEG: (f64, f64) = (-180.0, 180.0);
    pub const AREA_M2: (f64, f64) = (-500.0, 500.0);
    pub const MOMENT_M3: (f64, f64) = (-5000.0, 5000.0);
    pub const SURFACE_M2: (f64, f64) = (0.01, 100.0);
    pub const COEFFICIENT: (f64, f64) = (-5.0, 5.0);
    pub const AIRSPEED_M_S: (f64, f64) = (0.0, 200.0);
    pub const Q_RATIO: (f64, f64) = (0.0, 3.0);
    pub const WASH: (f64, f64) = (-10.0, 10.0);
    pub const RADIUS_M: (f64, f64) = (0.05, 10.0);
    pub const SOLIDITY: (f64, f64) = (0.001, 1.0);
    pub const ROTOR_SPEED_RAD_PER_S: (f64, f64) = (1.0, 1000.0);
    pub const CD0: (f64, f64) = (0.0, 0.2);
    pub const INDUCED_POWER_FACTOR: (f64, f64) = (1.0, 2.0);
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    units: String,
    name: String,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
    shaft_tilt_deg: f64,
    #[serde(default)]
    fuselage: Option<RawFuselage>,
    #[serde(default)]
    stabilator: Option<RawStabilator>,
    #[serde(default)]
    tail_rotor: Option<RawTailRotor>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWash {
    skew_deg: Vec<f64>,
    flapping_deg: Vec<f64>,
    kx: Vec<Vec<f64>>,
    kz: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFuselage {
    reference_m: [f64; 3],
    alpha_deg: Vec<f64>,
    drag_m2: Vec<f64>,
    lift_m2: Vec<f64>,
    pitch_m3: Vec<f64>,
    #[serde(default)]
    wash: Option<RawWash>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStabilator {
    position_m: [f64; 3],
    area_m2: f64,
    alpha_deg: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    schedule_airspeed_m_s: Vec<f64>,
    schedule_incidence_deg: Vec<f64>,
    #[serde(default)]
    fuselage_alpha_deg: Option<Vec<f64>>,
    #[serde(default)]
    q_ratio: Option<Vec<f64>>,
    #[serde(default)]
    downwash_deg: Option<Vec<f64>>,
    #[serde(default)]
    wash: Option<RawWash>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTailRotor {
    position_m: [f64; 3],
    radius_m: f64,
    solidity: f64,
    rotor_speed_rad_per_s: f64,
    cant_deg: f64,
    cd0: f64,
    induced_power_factor: f64,
}

/// Loads a shipped airframe by name, or `None` if there is none of that name.
pub fn load_shipped(name: &str) -> Option<Result<Airframe, InputError>> {
    let text = match name {
        "uh60a" => UH60A_TOML,
        _ => return None,
    };
    Some(parse_str(
        Path::new(&format!("<shipped airframe {name}>")),
        text,
    ))
}

/// Loads and validates an airframe file from disk.
pub fn load(path: &Path) -> Result<Airframe, InputError> {
    parse(&TomlSource::read(path)?)
}

/// Parses and validates airframe text; `file` names it in errors.
pub fn parse_str(file: &Path, text: &str) -> Result<Airframe, InputError> {
    parse(&TomlSource::from_text(file, text.to_string()))
}

/// Values checked finite and within bounds.
fn values(
    c: &Checker,
    p: &KeyPath,
    v: &[f64],
    b: (f64, f64),
    unit: &str,
) -> Result<Vec<f64>, InputError> {
    v.iter()
        .enumerate()
        .map(|(i, &x)| {
            let k = p.index(i);
            c.within(&k, c.finite(&k, x)?, b, unit)
        })
        .collect()
}

/// Abscissae: at least one, finite, within bounds, strictly increasing.
fn abscissae(
    c: &Checker,
    p: &KeyPath,
    v: &[f64],
    b: (f64, f64),
    unit: &str,
) -> Result<Vec<f64>, InputError> {
    if v.is_empty() {
        return Err(c.src.error(p, "needs at least one value"));
    }
    let x = values(c, p, v, b, unit)?;
    if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
        return Err(c.src.error(
            &p.index(i),
            format!("must be strictly increasing: {} follows {}", x[i], x[i - 1]),
        ));
    }
    Ok(x)
}

/// A curve from its abscissae (already checked) and ordinates `y` at key `p`.
fn curve(
    c: &Checker,
    x: &[f64],
    xkey: &str,
    p: &KeyPath,
    y: &[f64],
    b: (f64, f64),
    unit: &str,
) -> Result<Curve, InputError> {
    if y.len() != x.len() {
        return Err(c.src.error(
            p,
            format!(
                "has {} values but {xkey} has {}: one per angle or speed",
                y.len(),
                x.len()
            ),
        ));
    }
    Ok(Curve {
        x: x.to_vec(),
        y: values(c, p, y, b, unit)?,
    })
}

fn position(c: &Checker, p: &KeyPath, v: [f64; 3]) -> Result<[f64; 3], InputError> {
    for (i, &x) in v.iter().enumerate() {
        let k = p.index(i);
        c.within(&k, c.finite(&k, x)?, bounds::POSITION_M, "m")?;
    }
    Ok(v)
}

fn wash(c: &Checker, p: &KeyPath, w: &Option<RawWash>) -> Result<Option<RotorWash>, InputError> {
    let Some(w) = w else { return Ok(None) };
    let skew = abscissae(c, &p.key("skew_deg"), &w.skew_deg, bounds::ANGLE_DEG, "deg")?;
    let flap = abscissae(
        c,
        &p.key("flapping_deg"),
        &w.flapping_deg,
        bounds::ANGLE_DEG,
        "deg",
    )?;
    let table = |key: &str, t: &[Vec<f64>]| -> Result<Vec<Vec<f64>>, InputError> {
        let k = p.key(key);
        if t.len() != flap.len() {
            return Err(c.src.error(
                &k,
                format!(
                    "has {} rows but flapping_deg has {}: one row per flapping value",
                    t.len(),
                    flap.len()
                ),
            ));
        }
        t.iter()
            .enumerate()
            .map(|(j, row)| {
                curve(c, &skew, "skew_deg", &k.index(j), row, bounds::WASH, "").map(|cv| cv.y)
            })
            .collect()
    };
    Ok(Some(RotorWash {
        kx: table("kx", &w.kx)?,
        kz: table("kz", &w.kz)?,
        skew_deg: skew,
        flapping_deg: flap,
    }))
}

fn parse(src: &TomlSource) -> Result<Airframe, InputError> {
    let raw: RawFile = src.deserialize()?;
    let c = Checker { src };
    let top = KeyPath::root();
    c.si_units(&top.key("units"), &raw.units, "airframe", "drag_m2")?;
    let k = top.key("shaft_tilt_deg");
    let tilt = c.within(
        &k,
        c.finite(&k, raw.shaft_tilt_deg)?,
        bounds::TILT_DEG,
        "deg",
    )?;

    let fuselage = match &raw.fuselage {
        None => None,
        Some(f) => {
            let p = top.key("fuselage");
            let x = abscissae(
                &c,
                &p.key("alpha_deg"),
                &f.alpha_deg,
                bounds::ANGLE_DEG,
                "deg",
            )?;
            let cv =
                |key: &str, y: &[f64], b, unit| curve(&c, &x, "alpha_deg", &p.key(key), y, b, unit);
            Some(Fuselage {
                reference_m: position(&c, &p.key("reference_m"), f.reference_m)?,
                drag_m2: cv("drag_m2", &f.drag_m2, bounds::AREA_M2, "m^2")?,
                lift_m2: cv("lift_m2", &f.lift_m2, bounds::AREA_M2, "m^2")?,
                pitch_m3: cv("pitch_m3", &f.pitch_m3, bounds::MOMENT_M3, "m^3")?,
                wash: wash(&c, &p.key("wash"), &f.wash)?,
            })
        }
    };

    let stabilator = match &raw.stabilator {
        None => None,
        Some(h) => {
            let p = top.key("stabilator");
            let x = abscissae(
                &c,
                &p.key("alpha_deg"),
                &h.alpha_deg,
                bounds::ANGLE_DEG,
                "deg",
            )?;
            let v = abscissae(
                &c,
                &p.key("schedule_airspeed_m_s"),
                &h.schedule_airspeed_m_s,
                bounds::AIRSPEED_M_S,
                "m/s",
            )?;
            let k = p.key("area_m2");
            let area = c.within(&k, c.positive(&k, h.area_m2)?, bounds::SURFACE_M2, "m^2")?;
            // The interference tables go together: all three or none.
            let interference = [
                ("fuselage_alpha_deg", &h.fuselage_alpha_deg),
                ("q_ratio", &h.q_ratio),
                ("downwash_deg", &h.downwash_deg),
            ];
            let given = interference.iter().filter(|(_, v)| v.is_some()).count();
            let (q_ratio, downwash_deg) = match (&h.fuselage_alpha_deg, &h.q_ratio, &h.downwash_deg)
            {
                (Some(a), Some(q), Some(e)) => {
                    let xa = abscissae(
                        &c,
                        &p.key("fuselage_alpha_deg"),
                        a,
                        bounds::ANGLE_DEG,
                        "deg",
                    )?;
                    (
                        curve(
                            &c,
                            &xa,
                            "fuselage_alpha_deg",
                            &p.key("q_ratio"),
                            q,
                            bounds::Q_RATIO,
                            "",
                        )?,
                        curve(
                            &c,
                            &xa,
                            "fuselage_alpha_deg",
                            &p.key("downwash_deg"),
                            e,
                            bounds::ANGLE_DEG,
                            "deg",
                        )?,
                    )
                }
                _ if given == 0 => (Curve::constant(1.0), Curve::constant(0.0)),
                _ => {
                    let (missing, _) = interference
                        .iter()
                        .find(|(_, v)| v.is_none())
                        .expect("one is missing");
                    return Err(src.error(
                        &p,
                        format!(
                            "the fuselage's interference at the stabilator needs \
                             fuselage_alpha_deg, q_ratio and downwash_deg together: {missing} is missing"
                        ),
                    ));
                }
            };
            Some(Stabilator {
                position_m: position(&c, &p.key("position_m"), h.position_m)?,
                area_m2: area,
                cl: curve(
                    &c,
                    &x,
                    "alpha_deg",
                    &p.key("cl"),
                    &h.cl,
                    bounds::COEFFICIENT,
                    "",
                )?,
                cd: curve(
                    &c,
                    &x,
                    "alpha_deg",
                    &p.key("cd"),
                    &h.cd,
                    bounds::COEFFICIENT,
                    "",
                )?,
                incidence_deg: curve(
                    &c,
                    &v,
                    "schedule_airspeed_m_s",
                    &p.key("schedule_incidence_deg"),
                    &h.schedule_incidence_deg,
                    bounds::ANGLE_DEG,
                    "deg",
                )?,
                q_ratio,
                downwash_deg,
                wash: wash(&c, &p.key("wash"), &h.wash)?,
            })
        }
    };

    let tail_rotor = match &raw.tail_rotor {
        None => None,
        Some(t) => {
            let p = top.key("tail_rotor");
            let pos = |key: &str, v: f64, b, unit| {
                let k = p.key(key);
                c.within(&k, c.positive(&k, v)?, b, unit)
            };
            let k = p.key("cant_deg");
            let cant = c.within(&k, c.finite(&k, t.cant_deg)?, (-60.0, 60.0), "deg")?;
            let k = p.key("cd0");
            let cd0 = c.within(&k, c.non_negative(&k, t.cd0)?, bounds::CD0, "")?;
            let k = p.key("induced_power_factor");
            let kappa = c.within(
                &k,
                c.finite(&k, t.induced_power_factor)?,
                bounds::INDUCED_POWER_FACTOR,
                "",
            )?;
            Some(TailRotor {
                position_m: position(&c, &p.key("position_m"), t.position_m)?,
                radius_m: pos("radius_m", t.radius_m, bounds::RADIUS_M, "m")?,
                solidity: pos("solidity", t.solidity, bounds::SOLIDITY, "")?,
                omega_rad_s: pos(
                    "rotor_speed_rad_per_s",
                    t.rotor_speed_rad_per_s,
                    bounds::ROTOR_SPEED_RAD_PER_S,
                    "rad/s",
                )?,
                cant_rad: cant.to_radians(),
                cd0,
                induced_power_factor: kappa,
            })
        }
    };
    if let Some(t) = &tail_rotor
        && t.position_m[0] <= 0.0
    {
        return Err(src.error(
            &top.key("tail_rotor").key("position_m").index(0),
            "the tail rotor must sit aft of the hub (x > 0): its thrust to starboard \
             balances the torque of a rotor turning counter-clockwise seen from above",
        ));
    }

    Ok(Airframe {
        name: raw.name,
        shaft_tilt_rad: tilt.to_radians(),
        fuselage,
        stabilator,
        tail_rotor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Airframe, InputError> {
        parse_str(Path::new("test.toml"), text)
    }

    const MINIMAL: &str = "units = \"SI\"\nname = \"a\"\nshaft_tilt_deg = 3.0\n\
        [fuselage]\nreference_m = [0.0, 0.0, -2.0]\nalpha_deg = [-10.0, 0.0, 10.0]\n\
        drag_m2 = [2.0, 2.0, 2.0]\nlift_m2 = [0.0, 0.0, 0.0]\npitch_m3 = [0.0, 0.0, 0.0]\n";

    #[test]
    fn the_shipped_airframe_parses_with_every_component() {
        let a = load_shipped("uh60a").expect("shipped").expect("valid");
        assert!(a.fuselage.is_some() && a.stabilator.is_some() && a.tail_rotor.is_some());
        // GenHel's D/q at zero angle, 23.58 ft^2.
        let f = a.fuselage.unwrap();
        assert!((f.drag_m2.at(0.0) - 23.58 * 0.3048f64.powi(2)).abs() < 1e-3);
        assert!(load_shipped("nope").is_none());
        assert!(parse(MINIMAL).is_ok());
    }

    #[test]
    fn bad_tables_are_errors_that_name_line_and_key() {
        let cases = [
            (
                MINIMAL.replace(
                    "alpha_deg = [-10.0, 0.0, 10.0]",
                    "alpha_deg = [-10.0, 10.0, 0.0]",
                ),
                "fuselage.alpha_deg[2]",
                "strictly increasing",
            ),
            (
                MINIMAL.replace("drag_m2 = [2.0, 2.0, 2.0]", "drag_m2 = [2.0, 2.0]"),
                "fuselage.drag_m2",
                "has 2 values",
            ),
            (
                MINIMAL.replace("drag_m2 = [2.0, 2.0, 2.0]", "drag_m2 = [2.0, nan, 2.0]"),
                "fuselage.drag_m2[1]",
                "finite",
            ),
            (
                MINIMAL.replace("units = \"SI\"", "units = \"ft\""),
                "units",
                "SI",
            ),
            (
                MINIMAL.replace("shaft_tilt_deg = 3.0", "shaft_tilt_deg = 30.0"),
                "shaft_tilt_deg",
                "plausible",
            ),
            (
                format!(
                    "{MINIMAL}[tail_rotor]\nposition_m = [-9.0, 0.0, 0.0]\nradius_m = 1.6\n\
                    solidity = 0.19\nrotor_speed_rad_per_s = 124.0\ncant_deg = 20.0\ncd0 = 0.01\n\
                    induced_power_factor = 1.15\n"
                ),
                "tail_rotor.position_m[0]",
                "aft of the hub",
            ),
        ];
        for (text, key, what) in cases {
            let e = parse(&text).expect_err(key).to_string();
            assert!(e.contains(key) && e.contains(what), "{e}");
            assert!(e.starts_with("test.toml:"), "{e}");
        }
        let e = parse(&format!("{MINIMAL}bogus = 1\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus"), "{e}");
    }
}
