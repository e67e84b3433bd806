//! Writes the shipped C81 tables, `src/aero/tables/{naca0012,sc1095,sc1094r8}.c81`, from the
//! published section parameters listed in `src/aero/tables/README.md` (and in
//! docs/references.md section 6). They are representative tables, not wind-tunnel tables: a
//! smooth model through the published lift slope, zero-lift angle, maximum lift against Mach
//! number, minimum drag, drag-divergence Mach number and moment, with a flat plate's
//! coefficients past stall and in reversed flow.
//!
//! ```text
//! cargo run --release --example c81_tables            # writes the three files
//! cargo run --release --example c81_tables -- --check # fails if a file differs
//! ```
//!
//! The model, per Mach number M (the same for the three sections but for their parameters):
//! - lift slope a(M) = a0 / sqrt(1 - min(M, 0.8)^2) (Prandtl-Glauert, held above M 0.8);
//! - attached lift a(M) (alpha - alpha0), limited to [cl_min(M), cl_max(M)] by the model's own
//!   smooth stall limit (`rotorfault::aero::stall_limit`); cl_max(M) = cl_max(0.3) f(M) with
//!   the shape f of [`CLMAX_SHAPE`] (1 at M 0.3), cl_min(M) = -cl_max(M) + 2 cl(alpha = 0);
//! - past stall the lift blends (raised cosine over [`STALL_BLEND_DEG`]) into the flat plate's
//!   sin(2 alpha) (normal force 2 sin alpha, Hoerner's C_D90 = 2); in reversed flow (flow from
//!   the trailing edge, near +-180 deg) an attached lift of slope 0.8 a0 limited to +-0.8
//!   blends into the same flat plate;
//! - drag cd0 + 0.15 alpha^2 (alpha in rad) attached, plus the Korn-Lock drag rise
//!   20 (M - Mcr)^4 above Mcr = Mdd - (0.1/80)^(1/3) (which makes dcd/dM = 0.1 at Mdd, the
//!   usual definition of drag divergence; M held at 0.95 above it), blending into the flat
//!   plate's 0.02 + 1.98 sin^2 alpha; reversed flow attached drag twice cd0;
//! - moment cm0 attached, with a nose-down break -2 (M - Mdd)^2 above Mdd, blending into the
//!   flat plate's -0.4 sin alpha (centre of pressure moving aft of the quarter chord).

use std::path::PathBuf;

use rotorfault::aero::c81::{C81Table, Table2};

/// Maximum lift against Mach number relative to its value at M 0.3: a representative shape
/// (falling from about 0.4 to about 0.75 of the M 0.3 value at M 0.8), not measured data.
const CLMAX_SHAPE: [(f64, f64); 8] = [
    (0.0, 1.03),
    (0.3, 1.0),
    (0.4, 0.92),
    (0.5, 0.83),
    (0.6, 0.74),
    (0.7, 0.66),
    (0.8, 0.58),
    (1.0, 0.52),
];

/// Width over which the attached coefficients hand over to the flat plate's past the stall
/// angle, deg.
const STALL_BLEND_DEG: f64 = 12.0;

struct Section {
    file: &'static str,
    title: &'static str,
    /// Lift slope at M = 0, per rad.
    a0: f64,
    alpha0_deg: f64,
    cl_max_m03: f64,
    cd0: f64,
    mdd: f64,
    cm0: f64,
}

const SECTIONS: [Section; 3] = [
    Section {
        file: "naca0012.c81",
        title: "NACA 0012 representative",
        a0: 0.107 * 180.0 / std::f64::consts::PI,
        alpha0_deg: 0.0,
        cl_max_m03: 1.5,
        cd0: 0.008,
        mdd: 0.75,
        cm0: 0.0,
    },
    Section {
        file: "sc1095.c81",
        title: "SC1095 representative",
        a0: 5.73,
        alpha0_deg: -0.72,
        cl_max_m03: 1.4,
        cd0: 0.008,
        mdd: 0.80,
        cm0: -0.014,
    },
    Section {
        file: "sc1094r8.c81",
        title: "SC1094 R8 representative",
        a0: 5.73,
        alpha0_deg: -0.72,
        cl_max_m03: 1.6,
        cd0: 0.008,
        mdd: 0.78,
        cm0: -0.014,
    },
];

const MACH: [f64; 12] = [0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 1.0];

/// -180 to 180 deg: every 10 deg past 30 deg, every degree within 20 deg, and 25 deg.
fn alphas() -> Vec<f64> {
    let mut a: Vec<f64> = (0..=15).map(|k| -180.0 + 10.0 * k as f64).collect();
    a.push(-25.0);
    a.extend((-20..=20).map(f64::from));
    a.push(25.0);
    a.extend((0..=15).map(|k| 30.0 + 10.0 * k as f64));
    a
}

fn interp(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (table[0], table[table.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let k = table.iter().rposition(|p| p.0 <= x).unwrap_or(0);
    let (a, b) = (table[k], table[k + 1]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// Raised-cosine weight: 1 inside [lo, hi], 0 beyond `STALL_BLEND_DEG` outside.
fn weight(a: f64, lo: f64, hi: f64) -> f64 {
    let d = if a > hi {
        a - hi
    } else if a < lo {
        lo - a
    } else {
        0.0
    };
    if d >= STALL_BLEND_DEG {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * d / STALL_BLEND_DEG).cos())
    }
}

/// (cl, cd, cm) of a section at alpha (deg) and Mach number.
fn polar(s: &Section, alpha_deg: f64, mach: f64) -> (f64, f64, f64) {
    let rad = alpha_deg.to_radians();
    let beta = (1.0 - mach.min(0.8).powi(2)).sqrt();
    let a = s.a0 / beta;
    let cl0 = -a * s.alpha0_deg.to_radians();
    let cl_max = s.cl_max_m03 * interp(&CLMAX_SHAPE, mach);
    let cl_min = -cl_max + 2.0 * cl0;
    // Flat plate.
    let cl_fp = (2.0 * rad).sin();
    let cd_fp = 0.02 + 1.98 * rad.sin().powi(2);
    let cm_fp = -0.4 * rad.sin();
    let mcr = s.mdd - (0.1f64 / 80.0).cbrt();
    let m = mach.min(0.95);
    let d_cd = if m > mcr {
        20.0 * (m - mcr).powi(4)
    } else {
        0.0
    };
    let d_cm = if mach > s.mdd {
        -2.0 * (mach - s.mdd).powi(2)
    } else {
        0.0
    };
    if alpha_deg.abs() <= 90.0 {
        let lin = a * (rad - s.alpha0_deg.to_radians());
        let cl_att = rotorfault::aero::stall_limit(lin, cl_min, cl_max);
        let hi = s.alpha0_deg + (cl_max / a).to_degrees();
        let lo = s.alpha0_deg + (cl_min / a).to_degrees();
        let w = weight(alpha_deg, lo, hi);
        let cd_att = s.cd0 + 0.15 * rad * rad + d_cd;
        let cm_att = s.cm0 + d_cm;
        (
            w * cl_att + (1.0 - w) * cl_fp,
            w * cd_att + (1.0 - w) * cd_fp,
            w * cm_att + (1.0 - w) * cm_fp,
        )
    } else {
        // Reversed flow: the angle from the trailing edge's side.
        let ar = alpha_deg - 180.0 * alpha_deg.signum();
        let rr = ar.to_radians();
        let a_rev = 0.8 * s.a0;
        let cl_att = rotorfault::aero::stall_limit(a_rev * rr, -0.8, 0.8);
        let stall = (0.8 / a_rev).to_degrees();
        let w = weight(ar, -stall, stall);
        let cd_att = 2.0 * s.cd0 + 0.15 * rr * rr;
        (
            w * cl_att + (1.0 - w) * cl_fp,
            w * cd_att + (1.0 - w) * cd_fp,
            (1.0 - w) * cm_fp,
        )
    }
}

fn table(s: &Section) -> C81Table {
    let alpha = alphas();
    let mk = |k: usize| {
        let mut values = Vec::with_capacity(alpha.len() * MACH.len());
        for &a in &alpha {
            for &m in &MACH {
                let c = polar(s, a, m);
                values.push([c.0, c.1, c.2][k]);
            }
        }
        Table2::new(MACH.to_vec(), alpha.clone(), values)
    };
    C81Table {
        title: s.title.to_string(),
        lift: mk(0),
        drag: mk(1),
        moment: mk(2),
    }
}

fn main() {
    let check = std::env::args().any(|a| a == "--check");
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/aero/tables");
    let mut stale = Vec::new();
    for s in &SECTIONS {
        let text = table(s).to_c81_string();
        // What is written reads back as the same text.
        let back = C81Table::parse(&text, s.file).expect("the written table parses");
        assert_eq!(back.to_c81_string(), text, "{}", s.file);
        let path = dir.join(s.file);
        if check {
            if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
                stale.push(path.display().to_string());
            }
        } else {
            std::fs::write(&path, &text).expect("write the table");
            println!("wrote {}", path.display());
        }
    }
    if !stale.is_empty() {
        eprintln!("out of date (run the example without --check): {stale:?}");
        std::process::exit(1);
    }
}
