//! A synthetic dataset of the shape a campaign writes (cases and harmonic rows of every
//! source), for the report's tests and benchmark: no physics, only deterministic numbers with
//! a fault's change proportional to its severity, so that every figure has something to draw.

use crate::dataset::read::{CaseRecord, HarmonicRecord};

/// The sample's knobs.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Flight speeds, kt.
    pub speeds: Vec<f64>,
    /// Severities of each fault entry.
    pub severities: Vec<f64>,
    /// Fault entries (name = kind): `pitch_link`, `tab`, `mass_imbalance`, ...
    pub faults: Vec<&'static str>,
    /// Rotor instances (dissimilarity draws); 0: none.
    pub draws: u32,
    pub blades: u32,
}

impl Sample {
    /// About `n` cases: 4 faults on every blade at 5 severities, over speeds and draws.
    pub fn of_size(n: usize) -> Self {
        let per_condition = 1 + 4 * 4 * 5;
        let conditions = n.div_ceil(per_condition).max(1);
        let speeds = conditions.min(16);
        Sample {
            speeds: (0..speeds).map(|k| 10.0 * k as f64).collect(),
            severities: vec![-1.0, -0.5, 0.5, 1.0, 2.0],
            faults: vec!["pitch_link", "tab", "mass_imbalance", "lag_damper"],
            draws: conditions.div_ceil(speeds) as u32,
            blades: 4,
        }
    }

    /// The records.
    pub fn records(&self) -> (Vec<CaseRecord>, Vec<HarmonicRecord>) {
        let mut cases = Vec::new();
        let mut rows = Vec::new();
        let draws: Vec<Option<u32>> = if self.draws == 0 {
            vec![None]
        } else {
            (0..self.draws).map(Some).collect()
        };
        for (si, &speed) in self.speeds.iter().enumerate() {
            for &draw in &draws {
                let cond = format!("c{si:03}-{}", draw.unwrap_or(0));
                let mut push = |name: &str, blade: Option<u32>, sev: Option<f64>| {
                    let id = format!("{:016x}", cases.len());
                    let kind = if blade.is_some() { name } else { "none" };
                    cases.push(CaseRecord {
                        case_id: id.clone(),
                        condition_id: cond.clone(),
                        fault_name: name.to_string(),
                        fault_kind: kind.parse().expect("a fault kind"),
                        fault_blades: blade.map(|b| b.to_string()).unwrap_or_default(),
                        severity: sev,
                        severity_unit: sev.map(|_| "deg".to_string()),
                        speed_kt: Some(speed),
                        mu_input: None,
                        weight_lb: Some(16000.0),
                        draw,
                        status: "converged".into(),
                        message: None,
                        rotor: "sh60".into(),
                        ct_over_sigma_target: None,
                        flap_harmonic: None,
                        flap_cos_deg: None,
                        flap_sin_deg: None,
                        altitude_ft: None,
                        shaft_deg: None,
                        model:
                            "sh60 propulsive quasi-steady uniform one-way 0 absorber set(s) 6 modes"
                                .into(),
                    });
                    let effect = sev.unwrap_or(0.0);
                    let fb = blade.unwrap_or(0);
                    self.rows(&id, speed, effect, fb, &mut rows);
                };
                push("baseline", None, None);
                for f in &self.faults {
                    for b in 1..=self.blades {
                        for &s in &self.severities {
                            push(f, Some(b), Some(s));
                        }
                    }
                }
            }
        }
        (cases, rows)
    }

    /// Every row of one case: a smooth function of speed and the harmonic, plus the fault's
    /// effect on its blade and at 1/rev in the fixed frame (turning with the blade).
    fn rows(&self, id: &str, speed: f64, effect: f64, blade: u32, out: &mut Vec<HarmonicRecord>) {
        let nb = self.blades;
        let turn = |b: u32| std::f64::consts::TAU * (b.max(1) - 1) as f64 / nb as f64;
        let mut row = |source: &str, comp: &str, unit: &str, b: Option<u32>, n: u32, c, s| {
            out.push(HarmonicRecord {
                case_id: id.to_string(),
                source: source.into(),
                component: comp.into(),
                blade: b,
                harmonic: n,
                cos: c,
                sin: s,
                unit: unit.into(),
            });
        };
        let v = 1.0 + speed / 100.0;
        for b in 1..=nb {
            let e = if b == blade { effect } else { 0.0 };
            for (k, (comp, unit)) in [("flap", "in"), ("lag", "in"), ("torsion", "deg")]
                .iter()
                .enumerate()
            {
                for n in 0..=5u32 {
                    let a = v / (1.0 + n as f64) * (1.0 + 0.1 * k as f64) + 0.3 * e;
                    let p = 0.4 * n as f64 + turn(b) * n as f64;
                    row("tip", comp, unit, Some(b), n, a * p.cos(), a * p.sin());
                }
            }
            row("track", "flap", "in", Some(b), 0, 0.5 * e, 0.0);
            row("track", "lag", "in", Some(b), 0, -0.2 * e, 0.0);
        }
        let fault_turn = turn(blade);
        for (k, (comp, unit)) in [
            ("fx", "lb"),
            ("fy", "lb"),
            ("fz", "lb"),
            ("mx", "lb-in"),
            ("my", "lb-in"),
            ("mz", "lb-in"),
        ]
        .iter()
        .enumerate()
        {
            let scale = if k < 3 { 100.0 } else { 2000.0 };
            for n in 0..=8u32 {
                let base = if n % nb == 0 { scale * v } else { 0.0 };
                let f = if n == 1 { 3.0 * scale * effect } else { 0.0 };
                let (c, s) = (
                    base * (0.3 * k as f64).cos() + f * fault_turn.cos(),
                    base * (0.3 * k as f64).sin() + f * fault_turn.sin(),
                );
                row("hub", comp, unit, None, n, c, s);
            }
        }
        for station in ["pilot_vertical", "copilot_vertical"] {
            for n in 1..=8u32 {
                let base = if n % nb == 0 { 0.2 * v } else { 0.0 };
                let f = if n == 1 { 0.3 * effect } else { 0.0 };
                let (c, s) = (base + f * fault_turn.cos(), f * fault_turn.sin());
                row("station", station, "in/s", None, n, c, s);
                let w = n as f64 * 0.1;
                row("station", station, "g", None, n, w * c, w * s);
            }
        }
    }
}
