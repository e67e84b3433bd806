//! The fault catalogue: what each rotor fault does to one blade.
//!
//! A fault is written `KIND:VALUE[UNIT][@STATION]`, for example `moisture:2.74%`,
//! `pitch_link:-1deg`, `pitch_link:-11clicks`, `mass_imbalance:5lb`, `mass_imbalance:-3lb@41.5in`,
//! `tab:0.015in`, `lag_damper:100%`, `stiffness_loss:30%@0.5R`. A value without a unit takes
//! the kind's default unit. The station, where a kind has one, is in `in`, `m` or `R`
//! (fraction of the radius); without it the seed's location is used.
//!
//! | kind | severity (default unit; others) | model | default location |
//! |---|---|---|---|
//! | `moisture` | mass increase (%) | all distributed mass and polar inertia x (1 + p) | whole blade |
//! | `trim_mass_loss` | fraction of the element's mass lost (%) | mass and polar inertia of a 1 %R element x (1 - p) | centred at 0.94 R |
//! | `mass_imbalance` | point mass (lb; kg, g), signed | point mass on the elastic axis | 41.5 in from the shaft |
//! | `pitch_link` | pitch offset (deg; clicks, 0.43/11 deg each), signed | rigid pitch offset of the blade | root |
//! | `tab` | tab bend (in) or flap angle (deg), signed | zero-lift angle and moment increments (aerodynamic) | 0.70-0.87 R (in), 0.94-1.0 R (deg) |
//! | `pitch_control` | control-system stiffness reduction (%) | pitch-link stiffness x (1 - p) | root |
//! | `lag_damper` | damper constant reduction (%) | damper constant x (1 - p) | root |
//! | `freeplay` | pitch-link bearing clearance (in) | dead band in the pitch-link load (seed 001 Eq. (6)), |phi| < phi_s with the clearance the total play: phi_s = clearance / (2 pitch-horn arm) (SH-60 preset: 0.015 in / (2 x 0.2032 m) = 0.054 deg) | root |
//! | `cg_shift` | chordwise CG shift toward the leading edge (in; mm, m), signed | CG offset + d, polar inertia by the parallel-axis theorem | whole blade |
//! | `stiffness_loss` | flap, lag and torsion stiffness reduction (%) | EI and GJ x (1 - p) over 0.02 R | centred at 0.5 R |
//! | `flap_stuck` | deflection the trailing-edge flap is stuck at (deg), signed | the blade's flap holds that deflection whatever its schedule | the rotor's `[flap]` |
//! | `flap_gain` | actuator authority lost (%) | the blade's flap moves (1 - p) times its schedule | the rotor's `[flap]` |
//! | `flap_freeplay` | total play of the flap's drive (deg) | the flap gives way by up to half the play in the direction its hinge moment pushes (a smooth dead band, [`crate::aero::flap::TrailingEdgeFlap::play_rad`]) | the rotor's `[flap]` |
//!
//! Aerodynamic and kinematic faults (`pitch_link`, `tab`, `freeplay`, the flap faults) leave the
//! structure, and so the rotating natural frequencies, unchanged; they act in the response. The
//! flap faults need a rotor with a trailing-edge flap ([`crate::aero::flap::Flap`]).
//!
//! ```
//! use rotorfault::fault::{Fault, FaultKind};
//! let f: Fault = "pitch_link:-11clicks".parse().unwrap();
//! assert_eq!(f.kind, FaultKind::PitchLink);
//! assert!((f.pitch_offset_rad().to_degrees() + 0.43).abs() < 1e-12);
//! assert_eq!(f.to_string(), "pitch_link:-11clicks");
//! assert!("pitch_link:-1lb".parse::<Fault>().is_err());
//! ```

use std::fmt;

use crate::rotor::{Blade, PointMass, Rotor, Section};
use crate::units::{KG_PER_LB, M_PER_IN};

/// Degrees of pitch per pitch-link click (seed 001: 11 clicks down = -0.43 deg).
pub const DEG_PER_CLICK: f64 = 0.43 / 11.0;
/// Balance-weight station of the SH-60 (seed 001), m from the shaft.
pub const BALANCE_STATION_M: f64 = 41.5 * M_PER_IN;
/// Trim-mass element of seed 000: centre and length as fractions of the radius.
pub const TRIM_MASS_CENTRE_R: f64 = 0.94;
pub const TRIM_MASS_LENGTH_R: f64 = 0.01;
/// Trim-tab span of the SH-60 (seed 001), fractions of the radius.
pub const TAB_SPAN_R: (f64, f64) = (0.70, 0.87);
/// Span of seed 000's damaged flap: the tip element, fractions of the radius.
pub const DAMAGED_FLAP_SPAN_R: (f64, f64) = (0.94, 1.0);
/// Control-system stiffness reduction that takes the SH-60 preset's first torsion frequency from
/// 4.29 to 4.00 /rev (seed 000's damaged pitch control; found by bisection, checked by a test).
pub const SEED000_PITCH_CONTROL_PCT: f64 = 38.0;
/// Default station and length of a local stiffness loss, fractions of the radius.
pub const STIFFNESS_LOSS_CENTRE_R: f64 = 0.5;
pub const STIFFNESS_LOSS_LENGTH_R: f64 = 0.02;

/// The kinds of fault, with the identifiers used on the command line and in data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    Moisture,
    TrimMassLoss,
    MassImbalance,
    PitchLink,
    Tab,
    PitchControl,
    LagDamper,
    Freeplay,
    CgShift,
    StiffnessLoss,
    FlapStuck,
    FlapGain,
    FlapFreeplay,
}

impl FaultKind {
    pub const ALL: [FaultKind; 13] = [
        FaultKind::Moisture,
        FaultKind::TrimMassLoss,
        FaultKind::MassImbalance,
        FaultKind::PitchLink,
        FaultKind::Tab,
        FaultKind::PitchControl,
        FaultKind::LagDamper,
        FaultKind::Freeplay,
        FaultKind::CgShift,
        FaultKind::StiffnessLoss,
        FaultKind::FlapStuck,
        FaultKind::FlapGain,
        FaultKind::FlapFreeplay,
    ];

    pub fn id(self) -> &'static str {
        match self {
            FaultKind::Moisture => "moisture",
            FaultKind::TrimMassLoss => "trim_mass_loss",
            FaultKind::MassImbalance => "mass_imbalance",
            FaultKind::PitchLink => "pitch_link",
            FaultKind::Tab => "tab",
            FaultKind::PitchControl => "pitch_control",
            FaultKind::LagDamper => "lag_damper",
            FaultKind::Freeplay => "freeplay",
            FaultKind::CgShift => "cg_shift",
            FaultKind::StiffnessLoss => "stiffness_loss",
            FaultKind::FlapStuck => "flap_stuck",
            FaultKind::FlapGain => "flap_gain",
            FaultKind::FlapFreeplay => "flap_freeplay",
        }
    }

    pub fn from_id(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == s)
    }

    /// Units accepted for the severity, the default first.
    pub fn units(self) -> &'static [Unit] {
        match self {
            FaultKind::Moisture
            | FaultKind::TrimMassLoss
            | FaultKind::PitchControl
            | FaultKind::LagDamper
            | FaultKind::StiffnessLoss
            | FaultKind::FlapGain => &[Unit::Percent],
            FaultKind::MassImbalance => &[Unit::Lb, Unit::Kg, Unit::G],
            FaultKind::PitchLink => &[Unit::Deg, Unit::Clicks],
            FaultKind::Tab => &[Unit::In, Unit::Deg],
            FaultKind::Freeplay => &[Unit::In],
            FaultKind::CgShift => &[Unit::In, Unit::Mm, Unit::M],
            FaultKind::FlapStuck | FaultKind::FlapFreeplay => &[Unit::Deg],
        }
    }

    /// Allowed severity range in the default unit (or the given unit for `tab`).
    fn range(self, unit: Unit) -> (f64, f64) {
        match (self, unit) {
            (FaultKind::Moisture, _) => (-50.0, 50.0),
            (FaultKind::TrimMassLoss, _) => (0.0, 100.0),
            (FaultKind::MassImbalance, Unit::Lb) => (-50.0, 50.0),
            (FaultKind::MassImbalance, Unit::Kg) => (-25.0, 25.0),
            (FaultKind::MassImbalance, _) => (-25_000.0, 25_000.0),
            (FaultKind::PitchLink, Unit::Clicks) => (-100.0, 100.0),
            (FaultKind::PitchLink, _) => (-5.0, 5.0),
            (FaultKind::Tab, Unit::Deg) => (-20.0, 20.0),
            (FaultKind::Tab, _) => (-0.2, 0.2),
            (FaultKind::PitchControl, _) => (0.0, 99.0),
            (FaultKind::LagDamper, _) => (0.0, 100.0),
            (FaultKind::Freeplay, _) => (0.0, 0.2),
            (FaultKind::CgShift, Unit::Mm) => (-100.0, 100.0),
            (FaultKind::CgShift, Unit::M) => (-0.1, 0.1),
            (FaultKind::CgShift, _) => (-4.0, 4.0),
            (FaultKind::StiffnessLoss, _) => (0.0, 95.0),
            (FaultKind::FlapStuck, _) => (-15.0, 15.0),
            (FaultKind::FlapGain, _) => (0.0, 100.0),
            (FaultKind::FlapFreeplay, _) => (0.0, 5.0),
        }
    }

    /// Whether the kind takes an `@STATION`.
    pub fn has_station(self) -> bool {
        matches!(
            self,
            FaultKind::TrimMassLoss | FaultKind::MassImbalance | FaultKind::StiffnessLoss
        )
    }

    /// One line for `--help`.
    pub fn help_line(self) -> String {
        let units: Vec<&str> = self.units().iter().map(|u| u.suffix()).collect();
        format!("{} [{}]", self.id(), units.join(", "))
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// A name that is no fault kind.
#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
#[error("{value:?} is not a fault kind (known kinds: {known})")]
pub struct UnknownKind {
    pub value: String,
    pub known: String,
}

impl std::str::FromStr for FaultKind {
    type Err = UnknownKind;

    /// A kind from its identifier ([`FaultKind::id`]), as files and tables write it.
    fn from_str(s: &str) -> Result<Self, UnknownKind> {
        FaultKind::from_id(s).ok_or_else(|| UnknownKind {
            value: s.to_string(),
            known: FaultKind::ALL.map(|k| k.id()).join(", "),
        })
    }
}

/// The fault kinds of a case, as the dataset's `fault_kind` column writes them: `none` for a
/// baseline, one kind's identifier, or the distinct kinds of a combined case joined by `+` in
/// the order of their identifiers (`mass_imbalance+pitch_link`). Parsed back wherever data is
/// read, so that nothing downstream compares kind strings.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct KindSet(Vec<FaultKind>);

impl KindSet {
    /// The column's word for a case without a fault.
    pub const NONE: &'static str = "none";

    /// The kinds of a case's faults: distinct, in the order of their identifiers.
    pub fn of(kinds: impl IntoIterator<Item = FaultKind>) -> KindSet {
        let mut v: Vec<FaultKind> = kinds.into_iter().collect();
        v.sort_by_key(|k| k.id());
        v.dedup();
        KindSet(v)
    }

    /// No fault (a baseline).
    pub fn is_none(&self) -> bool {
        self.0.is_empty()
    }

    /// The kind of a single-kind case.
    pub fn single(&self) -> Option<FaultKind> {
        match self.0.as_slice() {
            [k] => Some(*k),
            _ => None,
        }
    }

    /// The kinds.
    pub fn kinds(&self) -> &[FaultKind] {
        &self.0
    }
}

impl From<FaultKind> for KindSet {
    fn from(k: FaultKind) -> KindSet {
        KindSet(vec![k])
    }
}

impl fmt::Display for KindSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str(KindSet::NONE);
        }
        for (i, k) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("+")?;
            }
            f.write_str(k.id())?;
        }
        Ok(())
    }
}

impl std::str::FromStr for KindSet {
    type Err = UnknownKind;

    fn from_str(s: &str) -> Result<Self, UnknownKind> {
        if s == KindSet::NONE {
            return Ok(KindSet::default());
        }
        s.split('+')
            .map(str::parse)
            .collect::<Result<Vec<FaultKind>, _>>()
            .map(KindSet)
    }
}

impl serde::Serialize for KindSet {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A severity unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Unit {
    Percent,
    Lb,
    Kg,
    G,
    Deg,
    Clicks,
    In,
    Mm,
    M,
}

impl Unit {
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Percent => "%",
            Unit::Lb => "lb",
            Unit::Kg => "kg",
            Unit::G => "g",
            Unit::Deg => "deg",
            Unit::Clicks => "clicks",
            Unit::In => "in",
            Unit::Mm => "mm",
            Unit::M => "m",
        }
    }
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "%" | "pct" | "percent" => Unit::Percent,
            "lb" | "lbs" => Unit::Lb,
            "kg" => Unit::Kg,
            "g" => Unit::G,
            "deg" => Unit::Deg,
            "click" | "clicks" => Unit::Clicks,
            "in" => Unit::In,
            "mm" => Unit::Mm,
            "m" => Unit::M,
            _ => return None,
        })
    }
}

/// A severity: a value with its unit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Severity {
    pub value: f64,
    pub unit: Unit,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.value, self.unit.suffix())
    }
}

/// A spanwise station given with a fault.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Station {
    /// Metres from the shaft.
    M(f64),
    /// Fraction of the rotor radius.
    R(f64),
}

impl Station {
    pub fn radius_m(self, radius: f64) -> f64 {
        match self {
            Station::M(m) => m,
            Station::R(f) => f * radius,
        }
    }
}

/// One fault: kind, severity and optional station.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Fault {
    pub kind: FaultKind,
    pub severity: Severity,
    pub station: Option<Station>,
}

/// Why a fault could not be parsed or applied.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FaultError {
    #[error("{text:?}: expected KIND:VALUE[UNIT][@STATION], e.g. moisture:2.74%")]
    Syntax { text: String },
    #[error("{text:?}: unknown fault kind {kind:?}; known kinds: {known}")]
    UnknownKind {
        text: String,
        kind: String,
        known: String,
    },
    #[error("{text:?}: {kind} takes {allowed}, not {unit:?}")]
    WrongUnit {
        text: String,
        kind: FaultKind,
        unit: String,
        allowed: String,
    },
    #[error("{text:?}: {kind} severity {value} {unit} is outside [{lo}, {hi}]")]
    OutOfRange {
        text: String,
        kind: FaultKind,
        value: f64,
        unit: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("{text:?}: {kind} takes no @station")]
    NoStation { text: String, kind: FaultKind },
    #[error("{text:?}: bad station {station:?} (use e.g. @41.5in, @1.05m or @0.94R)")]
    BadStation { text: String, station: String },
    #[error("{fault}: the station {r_m:.4} m is not on the blade ({start:.4} m to {tip:.4} m)")]
    StationOffBlade {
        fault: String,
        r_m: f64,
        start: f64,
        tip: f64,
    },
    #[error("{fault}: blade {blade} does not exist on a {blades}-bladed rotor")]
    NoSuchBlade {
        fault: String,
        blade: usize,
        blades: usize,
    },
    #[error("{fault}: leaves a negative mass or polar inertia on the blade (or no mass at all)")]
    NegativeMass { fault: String },
    #[error(
        "{fault}: the rotor has no trailing-edge flap (a rotor file's [flap]; the presets s76-flap and s76-flap-soft have one)"
    )]
    NoFlap { fault: String },
}

impl std::str::FromStr for Fault {
    type Err = FaultError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let t = text.trim();
        let syntax = || FaultError::Syntax { text: t.into() };
        let (kind_s, rest) = t.split_once(':').ok_or_else(syntax)?;
        let kind = FaultKind::from_id(kind_s.trim()).ok_or_else(|| FaultError::UnknownKind {
            text: t.into(),
            kind: kind_s.into(),
            known: FaultKind::ALL.map(|k| k.id()).join(", "),
        })?;
        let (sev_s, station_s) = match rest.split_once('@') {
            Some((a, b)) => (a.trim(), Some(b.trim())),
            None => (rest.trim(), None),
        };
        let split = sev_s
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
            .unwrap_or(sev_s.len());
        // 'e' may begin no unit we accept, so a number never swallows one.
        let (num_s, unit_s) = sev_s.split_at(split);
        let value: f64 = num_s.parse().map_err(|_| syntax())?;
        if !value.is_finite() {
            return Err(syntax());
        }
        let unit_s = unit_s.trim();
        let allowed = kind.units();
        let unit = if unit_s.is_empty() {
            allowed[0]
        } else {
            match Unit::parse(unit_s) {
                Some(u) if allowed.contains(&u) => u,
                _ => {
                    return Err(FaultError::WrongUnit {
                        text: t.into(),
                        kind,
                        unit: unit_s.into(),
                        allowed: allowed
                            .iter()
                            .map(|u| u.suffix())
                            .collect::<Vec<_>>()
                            .join(" or "),
                    });
                }
            }
        };
        let (lo, hi) = kind.range(unit);
        if !(lo..=hi).contains(&value) {
            return Err(FaultError::OutOfRange {
                text: t.into(),
                kind,
                value,
                unit: unit.suffix(),
                lo,
                hi,
            });
        }
        let station = match station_s {
            None => None,
            Some(_) if !kind.has_station() => {
                return Err(FaultError::NoStation {
                    text: t.into(),
                    kind,
                });
            }
            Some(s) => Some(parse_station(s).ok_or_else(|| FaultError::BadStation {
                text: t.into(),
                station: s.into(),
            })?),
        };
        Ok(Fault {
            kind,
            severity: Severity { value, unit },
            station,
        })
    }
}

fn parse_station(s: &str) -> Option<Station> {
    let (num, unit) = if let Some(n) = s.strip_suffix('R') {
        (n, "R")
    } else if let Some(n) = s.strip_suffix("in") {
        (n, "in")
    } else if let Some(n) = s.strip_suffix('m') {
        (n, "m")
    } else {
        return None;
    };
    let v: f64 = num.trim().parse().ok()?;
    if !v.is_finite() || v < 0.0 {
        return None;
    }
    Some(match unit {
        "R" => Station::R(v),
        "in" => Station::M(v * M_PER_IN),
        _ => Station::M(v),
    })
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.kind, self.severity)?;
        match self.station {
            Some(Station::M(m)) => write!(f, "@{m}m"),
            Some(Station::R(r)) => write!(f, "@{r}R"),
            None => Ok(()),
        }
    }
}

impl Fault {
    /// Severity as a fraction for percent kinds.
    fn fraction(&self) -> f64 {
        self.severity.value / 100.0
    }

    /// Pitch offset of the blade, rad (pitch-link faults; zero otherwise).
    pub fn pitch_offset_rad(&self) -> f64 {
        if self.kind != FaultKind::PitchLink {
            return 0.0;
        }
        match self.severity.unit {
            Unit::Clicks => (self.severity.value * DEG_PER_CLICK).to_radians(),
            _ => self.severity.value.to_radians(),
        }
    }

    /// Signed point mass in kg (mass-imbalance faults).
    pub fn point_mass_kg(&self) -> f64 {
        match self.severity.unit {
            Unit::Lb => self.severity.value * KG_PER_LB,
            Unit::Kg => self.severity.value,
            Unit::G => self.severity.value / 1000.0,
            _ => 0.0,
        }
    }

    /// Aerodynamic increments of the fault (empty for structural faults); span-limited ones are
    /// static section devices ([`crate::aero::device::StaticIncrement`]).
    ///
    /// - `pitch_link`: a rigid pitch offset of the blade.
    /// - `tab` in inches (seed 001): a tab bent up by 0.015 in over 0.70-0.87 R lowers the
    ///   section lift by the equivalent of 0.11 deg of angle of attack (the seed's "decrease in
    ///   zero-lift angle ... reduces blade sectional lift") and adds a nose-up moment
    ///   coefficient of 0.0042; both scale linearly with the bend.
    /// - `tab` in degrees (seed 000 damaged flap): a 5 deg flap on the tip element (0.94-1.0 R,
    ///   6 % of the blade) adds 0.0061 to the lift at zero angle and -0.0084 to the moment
    ///   coefficient, scaled linearly with the flap angle.
    pub fn aero_increments(&self, radius_m: f64) -> crate::aero::AeroIncrements {
        use crate::aero::device::{SectionIncrement, StaticIncrement};
        let mut inc = crate::aero::AeroIncrements::default();
        let span = |name, (r1, r2): (f64, f64), setting_rad, increment| {
            std::sync::Arc::new(StaticIncrement {
                name,
                r1_m: r1 * radius_m,
                r2_m: r2 * radius_m,
                setting_rad,
                increment,
            })
        };
        match (self.kind, self.severity.unit) {
            (FaultKind::PitchLink, _) => inc.pitch_offset_rad = self.pitch_offset_rad(),
            (FaultKind::Tab, Unit::Deg) => {
                let k = self.severity.value / 5.0;
                inc.devices.push(span(
                    "damaged flap",
                    DAMAGED_FLAP_SPAN_R,
                    self.severity.value.to_radians(),
                    SectionIncrement {
                        d_cl: 0.0061 * k,
                        d_cm: -0.0084 * k,
                        ..Default::default()
                    },
                ));
            }
            (FaultKind::Tab, _) => {
                let k = self.severity.value / 0.015;
                // The setting a bent tab reports: its bend over the tab chord is not modelled,
                // so the equivalent zero-lift angle change stands for it.
                let d_alpha0_rad = (0.11 * k).to_radians();
                inc.devices.push(span(
                    "tab",
                    TAB_SPAN_R,
                    d_alpha0_rad,
                    SectionIncrement {
                        d_alpha0_rad,
                        d_cm: 0.0042 * k,
                        ..Default::default()
                    },
                ));
            }
            _ => {}
        }
        inc
    }

    /// Whether the fault is one of the trailing-edge flap's (it needs a rotor with a flap).
    pub fn is_flap(&self) -> bool {
        matches!(
            self.kind,
            FaultKind::FlapStuck | FaultKind::FlapGain | FaultKind::FlapFreeplay
        )
    }

    /// The blade's trailing-edge flap with this fault (unchanged for other kinds): stuck at the
    /// deflection, moving (1 - p) times its schedule, or with play in its drive.
    pub fn apply_to_flap(&self, flap: &mut crate::aero::flap::TrailingEdgeFlap) {
        use crate::aero::flap::{FlapHarmonic, FlapSchedule};
        match self.kind {
            FaultKind::FlapStuck => {
                flap.schedule = FlapSchedule {
                    harmonics: vec![FlapHarmonic {
                        n: 0,
                        cos_rad: self.severity.value.to_radians(),
                        sin_rad: 0.0,
                    }],
                };
            }
            FaultKind::FlapGain => {
                let g = 1.0 - self.fraction();
                for h in &mut flap.schedule.harmonics {
                    h.cos_rad *= g;
                    h.sin_rad *= g;
                }
            }
            FaultKind::FlapFreeplay => flap.play_rad += self.severity.value.to_radians(),
            _ => {}
        }
    }

    /// Whether the fault changes the blade's structure or inertia (and so its modes).
    pub fn is_structural(&self) -> bool {
        !matches!(
            self.kind,
            FaultKind::PitchLink
                | FaultKind::Tab
                | FaultKind::Freeplay
                | FaultKind::FlapStuck
                | FaultKind::FlapGain
                | FaultKind::FlapFreeplay
        )
    }

    /// The damaged blade: `blade` with this fault applied. `radius_m` converts stations given
    /// as fractions of the radius.
    pub fn apply(&self, blade: &Blade, radius_m: f64) -> Result<Blade, FaultError> {
        let mut b = blade.clone();
        let p = self.fraction();
        let (start, tip) = (blade.root.beam_start_m(), blade.tip_m());
        let check_station = |r: f64| {
            if r < start || r > tip {
                Err(FaultError::StationOffBlade {
                    fault: self.to_string(),
                    r_m: r,
                    start,
                    tip,
                })
            } else {
                Ok(r)
            }
        };
        match self.kind {
            FaultKind::Moisture => {
                for s in &mut b.sections {
                    s.mass_kg_per_m *= 1.0 + p;
                    s.polar_inertia_kg_m *= 1.0 + p;
                }
            }
            FaultKind::TrimMassLoss => {
                let c = check_station(
                    self.station
                        .map_or(TRIM_MASS_CENTRE_R * radius_m, |s| s.radius_m(radius_m)),
                )?;
                let half = 0.5 * TRIM_MASS_LENGTH_R * radius_m;
                modify_span(&mut b, c - half, c + half, |s| {
                    s.mass_kg_per_m *= 1.0 - p;
                    s.polar_inertia_kg_m *= 1.0 - p;
                });
            }
            FaultKind::MassImbalance => {
                let r = check_station(
                    self.station
                        .map_or(BALANCE_STATION_M, |s| s.radius_m(radius_m)),
                )?;
                b.point_masses.push(PointMass {
                    r_m: r,
                    mass_kg: self.point_mass_kg(),
                    cg_offset_m: 0.0,
                });
            }
            FaultKind::PitchControl => {
                b.root.pitch_link_stiffness_n_per_m *= 1.0 - p;
            }
            FaultKind::LagDamper => {
                b.root.lag_damper_n_s_per_m *= 1.0 - p;
            }
            FaultKind::CgShift => {
                let d = match self.severity.unit {
                    Unit::Mm => self.severity.value / 1000.0,
                    Unit::M => self.severity.value,
                    _ => self.severity.value * M_PER_IN,
                };
                for s in &mut b.sections {
                    let e0 = s.cg_offset_m;
                    s.polar_inertia_kg_m += s.mass_kg_per_m * ((e0 + d).powi(2) - e0 * e0);
                    s.cg_offset_m = e0 + d;
                }
            }
            FaultKind::StiffnessLoss => {
                let c = check_station(
                    self.station
                        .map_or(STIFFNESS_LOSS_CENTRE_R * radius_m, |s| s.radius_m(radius_m)),
                )?;
                let half = 0.5 * STIFFNESS_LOSS_LENGTH_R * radius_m;
                modify_span(&mut b, c - half, c + half, |s| {
                    s.ei_flap_n_m2 *= 1.0 - p;
                    s.ei_lag_n_m2 *= 1.0 - p;
                    s.gj_n_m2 *= 1.0 - p;
                });
            }
            FaultKind::Freeplay => {
                // Clearance of the pitch-link bearing; the angle is clearance / horn arm.
                b.root.pitch_link_freeplay_m += self.severity.value * M_PER_IN;
            }
            FaultKind::PitchLink
            | FaultKind::Tab
            | FaultKind::FlapStuck
            | FaultKind::FlapGain
            | FaultKind::FlapFreeplay => {}
        }
        if b.sections
            .iter()
            .any(|s| s.polar_inertia_kg_m < 0.0 || s.mass_kg_per_m < 0.0)
            || b.mass_kg() <= 0.0
        {
            return Err(FaultError::NegativeMass {
                fault: self.to_string(),
            });
        }
        Ok(b)
    }
}

/// The rotor with faults applied, each `(fault, blade)` with 1-based blade numbers. Faults on
/// the same blade apply in order.
pub fn apply(rotor: &Rotor, faults: &[(Fault, usize)]) -> Result<Rotor, FaultError> {
    let mut r = rotor.clone();
    for (f, k) in faults {
        if *k < 1 || *k > r.blades.len() {
            return Err(FaultError::NoSuchBlade {
                fault: f.to_string(),
                blade: *k,
                blades: r.blades.len(),
            });
        }
        if f.is_flap() && r.flap.is_none() {
            return Err(FaultError::NoFlap {
                fault: f.to_string(),
            });
        }
        r.blades[k - 1] = f.apply(&r.blades[k - 1], r.radius_m)?;
    }
    Ok(r)
}

/// Applies `f` to the properties over [r1, r2] with step changes at both ends: the table gets
/// a pair of coincident stations at r1 and at r2 (outside and inside values), so the change is
/// confined to the span exactly.
pub fn modify_span(b: &mut Blade, r1: f64, r2: f64, f: impl Fn(&mut Section)) {
    let (r1, r2) = (r1.max(b.sections[0].r_m), r2.min(b.tip_m()));
    if r2 <= r1 {
        return;
    }
    let (a_out, b_out) = (b.at(r1), b.at(r2));
    let mut a_in = a_out.clone();
    let mut b_in = b_out.clone();
    f(&mut a_in);
    f(&mut b_in);
    let mut out = Vec::with_capacity(b.sections.len() + 4);
    for s in &b.sections {
        if s.r_m < r1 {
            out.push(s.clone());
        }
    }
    if r1 > b.sections[0].r_m {
        out.push(a_out);
    }
    out.push(a_in);
    for s in &b.sections {
        if s.r_m > r1 && s.r_m < r2 {
            let mut m = s.clone();
            f(&mut m);
            out.push(m);
        }
    }
    out.push(b_in);
    if r2 < b.tip_m() {
        out.push(b_out);
    }
    for s in &b.sections {
        if s.r_m > r2 {
            out.push(s.clone());
        }
    }
    b.sections = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_design_examples() {
        let f: Fault = "moisture:2.74%".parse().unwrap();
        assert_eq!(f.kind, FaultKind::Moisture);
        assert_eq!(f.severity.value, 2.74);
        let f: Fault = "pitch_link:-11clicks".parse().unwrap();
        assert!((f.pitch_offset_rad().to_degrees() + 0.43).abs() < 1e-12);
        let f: Fault = "pitch_link:-1".parse().unwrap();
        assert_eq!(f.severity.unit, Unit::Deg);
        let f: Fault = "mass_imbalance:-3lb@41.5in".parse().unwrap();
        assert!((f.point_mass_kg() + 3.0 * KG_PER_LB).abs() < 1e-12);
        assert_eq!(f.station, Some(Station::M(41.5 * M_PER_IN)));
        let f: Fault = "stiffness_loss:30%@0.5R".parse().unwrap();
        assert_eq!(f.station, Some(Station::R(0.5)));
        assert_eq!(f.to_string(), "stiffness_loss:30%@0.5R");
    }

    #[test]
    fn rejects_bad_faults_with_reasons() {
        for (s, want) in [
            ("moisture", "expected KIND"),
            ("humidity:3%", "unknown fault kind"),
            ("moisture:3lb", "takes %"),
            ("lag_damper:150%", "outside"),
            ("moisture:3%@0.5R", "takes no @station"),
            ("mass_imbalance:5lb@here", "bad station"),
            ("moisture:NaN%", "expected KIND"),
        ] {
            let e = s.parse::<Fault>().unwrap_err().to_string();
            assert!(e.contains(want), "{s}: {e}");
        }
    }

    #[test]
    fn kinds_parse_back_from_their_column_form() {
        for k in FaultKind::ALL {
            assert_eq!(k.id().parse::<FaultKind>(), Ok(k));
            assert_eq!(k.id().parse::<KindSet>().unwrap().single(), Some(k));
        }
        let none: KindSet = "none".parse().unwrap();
        assert!(none.is_none() && none.to_string() == "none");
        let both = KindSet::of([FaultKind::PitchLink, FaultKind::MassImbalance]);
        assert_eq!(both.to_string(), "mass_imbalance+pitch_link");
        assert_eq!(both.to_string().parse::<KindSet>(), Ok(both));
        let e = "tab+dent".parse::<KindSet>().unwrap_err().to_string();
        assert!(e.contains("\"dent\" is not a fault kind"), "{e}");
        assert!("".parse::<FaultKind>().is_err());
    }
}
