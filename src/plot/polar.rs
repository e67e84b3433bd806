//! The RT&B clock chart: n/rev vibration vectors on a clock face, as a balancing kit's polar
//! chart shows them. 12 o'clock is at the top and the hours run clockwise on the page, whatever
//! way the rotor turns (the phase meter's clock runs with the rotor, and the chart is read as
//! that clock); a vector's length is its magnitude, from the centre. A dashed circle marks the
//! limit.
//!
//! Pure: [`ClockChart::to_svg`] builds the text. Vectors whose hours or magnitude are not
//! finite are left out (never drawn as NaN), as is a limit that is not a positive number.

use std::fmt::Write as _;

use super::{esc, fmt_tick, okabe_ito, tick_step, wrap};

/// One vector: where the phase meter's clock shows it, and its size.
#[derive(Clone, Debug, PartialEq)]
pub struct ClockVector {
    /// Text at its tip (a sensor or channel name).
    pub label: String,
    /// Clock angle, hours (12 a turn; 0 and 12 at the top, 3 at the right).
    pub hours: f64,
    /// Magnitude in the chart's unit; a negative one is drawn as the opposite vector.
    pub magnitude: f64,
}

/// A set of vectors drawn alike (e.g. the measured ones).
#[derive(Clone, Debug, PartialEq)]
pub struct ClockSeries {
    /// Its legend text.
    pub name: String,
    /// CSS colour of its lines and markers.
    pub color: String,
    /// Its tip markers filled (true) or open rings (false), so that series differ in shape as
    /// well as colour.
    pub filled: bool,
    /// Its vectors, drawn from the centre.
    pub vectors: Vec<ClockVector>,
}

/// A clock chart.
#[derive(Clone, Debug, PartialEq)]
pub struct ClockChart {
    /// The title at the top (the regime, the aircraft).
    pub title: String,
    /// Unit of the magnitudes (ring labels).
    pub unit: String,
    /// The limit circle's radius in `unit` and its legend text.
    pub limit: Option<(f64, String)>,
    /// The vectors, a series after another, with a legend entry each.
    pub series: Vec<ClockSeries>,
    /// Lines of text under the legend (conventions, readings).
    pub notes: Vec<String>,
}

/// Where a chart draws: its centre and scale, in SVG user units (px).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClockLayout {
    /// The centre's x.
    pub cx: f64,
    /// The centre's y (down the page).
    pub cy: f64,
    /// Pixels per unit of magnitude.
    pub px_per_unit: f64,
    /// The outer ring's magnitude.
    pub full_scale: f64,
    /// The step of magnitude between rings.
    pub ring_step: f64,
}

impl ClockLayout {
    /// The point at `hours` on the clock and `magnitude` from the centre.
    pub fn point(&self, hours: f64, magnitude: f64) -> (f64, f64) {
        let a = (hours * 30.0).to_radians();
        let r = magnitude * self.px_per_unit;
        (self.cx + r * a.sin(), self.cy - r * a.cos())
    }
}

const W: f64 = 760.0;
const H: f64 = 560.0;
/// Radius of the outer ring, px.
const R: f64 = 215.0;
const CX: f64 = 265.0;
const CY: f64 = 305.0;
/// Where the legend beside the clock starts.
const LEGEND_TOP: f64 = 70.0;
/// Characters of a line of the notes beside the clock.
const NOTE_WIDTH: usize = 36;

fn drawable(v: &ClockVector) -> bool {
    v.hours.is_finite() && v.magnitude.is_finite()
}

impl ClockChart {
    /// The limit circle's radius when it is drawn (a positive finite number).
    fn limit_radius(&self) -> Option<f64> {
        self.limit
            .as_ref()
            .map(|l| l.0)
            .filter(|r| r.is_finite() && *r > 0.0)
    }

    /// The centre and the scale: the outer ring a round number above the largest vector and
    /// the limit (with room to spare).
    pub fn layout(&self) -> ClockLayout {
        let largest = self
            .series
            .iter()
            .flat_map(|s| &s.vectors)
            .filter(|v| drawable(v))
            .map(|v| v.magnitude.abs())
            .fold(0.0f64, f64::max);
        let want = (1.1 * largest).max(1.25 * self.limit_radius().unwrap_or(0.0));
        let want = if want.is_finite() && want > 0.0 {
            want
        } else {
            1.0
        };
        let step = tick_step(0.0, want, 4.0);
        let full = ((want / step).ceil() * step).max(step);
        ClockLayout {
            cx: CX,
            cy: CY,
            px_per_unit: R / full,
            full_scale: full,
            ring_step: step,
        }
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let l = self.layout();
        let notes: Vec<String> = self
            .notes
            .iter()
            .flat_map(|n| wrap(n, NOTE_WIDTH))
            .collect();
        // Tall enough for the legend and the notes beside the clock.
        let entries = self.series.len() + usize::from(self.limit_radius().is_some());
        let h = H.max(LEGEND_TOP + 24.0 * entries as f64 + 10.0 + 17.0 * notes.len() as f64 + 10.0);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{h}" viewBox="0 0 {W} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
        );
        let _ = writeln!(s, r#"<rect width="{W}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="26" text-anchor="middle" font-size="17">{}</text>"#,
            W / 2.0,
            esc(&self.title)
        );
        // Rings, labelled along the 12 o'clock spoke.
        let rings = (l.full_scale / l.ring_step).round() as usize;
        for k in 1..=rings {
            let m = k as f64 * l.ring_step;
            let r = m * l.px_per_unit;
            let _ = writeln!(
                s,
                "<circle cx=\"{CX}\" cy=\"{CY}\" r=\"{r:.1}\" fill=\"none\" stroke=\"#ddd\"/>\
                 <text x=\"{:.1}\" y=\"{:.1}\" fill=\"#555\" font-size=\"11\">{}{}</text>",
                CX + 4.0,
                CY - r - 3.0,
                fmt_tick(m, l.ring_step),
                if k == rings {
                    format!(" {}", esc(&self.unit))
                } else {
                    String::new()
                }
            );
        }
        // Hour spokes and labels, half-hour ticks on the rim.
        for h in 0..24 {
            let hours = h as f64 / 2.0;
            let (x0, y0) = l.point(hours, if h % 2 == 0 { 0.0 } else { 0.97 * l.full_scale });
            let (x1, y1) = l.point(hours, l.full_scale);
            let _ = writeln!(
                s,
                "<line x1=\"{x0:.1}\" y1=\"{y0:.1}\" x2=\"{x1:.1}\" y2=\"{y1:.1}\" stroke=\"#e4e4e4\"/>"
            );
            if h % 2 == 0 {
                let (x, y) = l.point(hours, l.full_scale * (R + 17.0) / R);
                let _ = writeln!(
                    s,
                    r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle" font-size="14">{}</text>"#,
                    y + 5.0,
                    if h == 0 { 12 } else { h / 2 }
                );
            }
        }
        let _ = writeln!(
            s,
            r#"<circle cx="{CX}" cy="{CY}" r="{R}" fill="none" stroke="black"/>"#
        );
        // The limit.
        let mut legend: Vec<String> = Vec::new();
        if let (Some(r), Some((_, text))) = (self.limit_radius(), &self.limit) {
            let _ = writeln!(
                s,
                "<circle class=\"limit\" cx=\"{CX}\" cy=\"{CY}\" r=\"{:.3}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\" stroke-dasharray=\"7 4\"/>",
                r * l.px_per_unit,
                okabe_ito::GREY
            );
            // Its label just outside it, towards 4:30.
            let (x, y) = l.point(4.5, r + 0.04 * l.full_scale);
            let _ = writeln!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" fill=\"{}\" font-size=\"11\">limit</text>",
                y + 8.0,
                okabe_ito::GREY
            );
            legend.push(format!(
                "<line x1=\"0\" y1=\"0\" x2=\"24\" y2=\"0\" stroke=\"{}\" stroke-width=\"1.6\" stroke-dasharray=\"7 4\"/><text x=\"32\" y=\"4\">{}</text>",
                okabe_ito::GREY,
                esc(text)
            ));
        }
        // The vectors.
        for ser in &self.series {
            let color = esc(&ser.color);
            for v in ser.vectors.iter().filter(|v| drawable(v)) {
                let (x, y) = l.point(v.hours, v.magnitude);
                let (lx, ly) = l.point(v.hours, v.magnitude + 14.0 / l.px_per_unit);
                let _ = writeln!(
                    s,
                    "<line class=\"vector\" x1=\"{CX}\" y1=\"{CY}\" x2=\"{x:.3}\" y2=\"{y:.3}\" stroke=\"{color}\" stroke-width=\"2.5\"/>"
                );
                let _ = writeln!(
                    s,
                    "<circle class=\"tip\" cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"5\" fill=\"{}\" stroke=\"{color}\" stroke-width=\"2\" data-series=\"{}\" data-label=\"{}\" data-hours=\"{}\" data-magnitude=\"{}\"/>",
                    if ser.filled { color.as_str() } else { "white" },
                    esc(&ser.name),
                    esc(&v.label),
                    v.hours,
                    v.magnitude
                );
                let _ = writeln!(
                    s,
                    "<text x=\"{lx:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"{color}\" font-size=\"12\">{}</text>",
                    ly + 4.0,
                    esc(&v.label)
                );
            }
            legend.push(format!(
                "<line x1=\"0\" y1=\"0\" x2=\"24\" y2=\"0\" stroke=\"{color}\" stroke-width=\"2.5\"/><circle cx=\"24\" cy=\"0\" r=\"5\" fill=\"{}\" stroke=\"{color}\" stroke-width=\"2\"/><text x=\"36\" y=\"4\">{}</text>",
                if ser.filled { color.as_str() } else { "white" },
                esc(&ser.name)
            ));
        }
        // Legend, then the notes, to the right of the clock.
        let x = CX + R + 45.0;
        let mut y = LEGEND_TOP;
        for item in &legend {
            let _ = writeln!(s, r#"<g transform="translate({x} {y})">{item}</g>"#);
            y += 24.0;
        }
        y += 10.0;
        for n in notes {
            let _ = writeln!(
                s,
                r##"<text x="{x}" y="{y}" fill="#333" font-size="12" xml:space="preserve">{}</text>"##,
                esc(&n)
            );
            y += 17.0;
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::record::{Conventions, Rotation, parse_csv};

    fn chart(vectors: Vec<ClockVector>, after: Vec<ClockVector>) -> ClockChart {
        ClockChart {
            title: "hover <1/rev> & more".into(),
            unit: "in/s".into(),
            limit: Some((0.15, "limit 0.15 in/s (moderate)".into())),
            series: vec![
                ClockSeries {
                    name: "before".into(),
                    color: okabe_ito::VERMILION.into(),
                    filled: true,
                    vectors,
                },
                ClockSeries {
                    name: "after".into(),
                    color: okabe_ito::BLUE.into(),
                    filled: false,
                    vectors: after,
                },
            ],
            notes: vec!["A = copilot_vertical".into()],
        }
    }

    fn v(label: &str, hours: f64, magnitude: f64) -> ClockVector {
        ClockVector {
            label: label.into(),
            hours,
            magnitude,
        }
    }

    fn attr(n: &roxmltree::Node, name: &str) -> f64 {
        n.attribute(name)
            .unwrap_or_else(|| panic!("no {name}"))
            .parse()
            .unwrap()
    }

    /// The limit circle of a parsed chart: (cx, cy, r).
    fn limit_circle(doc: &roxmltree::Document) -> (f64, f64, f64) {
        let c = doc
            .descendants()
            .find(|n| n.attribute("class") == Some("limit"))
            .expect("a limit circle");
        assert_eq!(c.tag_name().name(), "circle");
        assert!(c.attribute("stroke-dasharray").is_some(), "dashed");
        (attr(&c, "cx"), attr(&c, "cy"), attr(&c, "r"))
    }

    /// The tips of the vector lines, in drawing order.
    fn tips(doc: &roxmltree::Document) -> Vec<(f64, f64, String)> {
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("vector"))
            .map(|n| {
                (
                    attr(&n, "x2"),
                    attr(&n, "y2"),
                    n.attribute("stroke").unwrap().to_string(),
                )
            })
            .collect()
    }

    /// The clock angle, hours, and the radius of a point about the centre.
    fn clock_of(x: f64, y: f64, cx: f64, cy: f64) -> (f64, f64) {
        let (dx, dy) = (x - cx, cy - y);
        let h = (dx.atan2(dy).to_degrees() / 30.0).rem_euclid(12.0);
        (h, dx.hypot(dy))
    }

    /// The chart parses as XML, has its limit circle and one vector element per vector; a
    /// vector at 3:00 of magnitude m lies on the right at m times the scale the limit circle
    /// gives, one at 12:00 straight up, one at 7:30 down and to the left.
    #[test]
    fn a_three_oclock_vector_is_drawn_on_the_right_at_its_magnitude() {
        let m = 0.26;
        let svg = chart(
            vec![v("A", 3.0, m), v("B", 0.0, 0.1)],
            vec![v("A", 7.5, 0.05), v("B", 12.0, 0.02)],
        )
        .to_svg();
        let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let (cx, cy, r) = limit_circle(&doc);
        let scale = r / 0.15;
        let t = tips(&doc);
        assert_eq!(t.len(), 4);
        assert_eq!(
            doc.descendants()
                .filter(|n| n.attribute("class") == Some("tip"))
                .count(),
            4
        );
        // 3:00: to the right of the centre, at the same height.
        assert!((t[0].0 - (cx + m * scale)).abs() < 0.02, "{t:?}");
        assert!((t[0].1 - cy).abs() < 0.02, "{t:?}");
        assert_eq!(t[0].2, okabe_ito::VERMILION);
        // 12:00: straight up.
        assert!((t[1].0 - cx).abs() < 0.02 && (t[1].1 - (cy - 0.1 * scale)).abs() < 0.02);
        // 7:30: down and to the left, at 45 deg.
        let d = 0.05 * scale / 2f64.sqrt();
        assert!((t[2].0 - (cx - d)).abs() < 0.02 && (t[2].1 - (cy + d)).abs() < 0.02);
        assert_eq!(t[2].2, okabe_ito::BLUE);
        assert!((t[3].1 - (cy - 0.02 * scale)).abs() < 0.02);
        // The layout says the same scale; the title is escaped; the legend names both series
        // and the limit.
        let l = chart(vec![v("A", 3.0, m)], vec![]).layout();
        assert!((l.px_per_unit - scale).abs() < 1e-6 * scale);
        assert!(svg.contains("hover &lt;1/rev&gt; &amp; more"));
        let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
        for want in [
            "before",
            "after",
            "limit 0.15 in/s (moderate)",
            "12",
            "3",
            "6",
            "9",
        ] {
            assert!(texts.contains(&want), "{want}: {texts:?}");
        }
    }

    /// Without vectors, with non-finite ones, a non-finite limit or huge values: no NaN or
    /// infinity in the text, and it still parses.
    #[test]
    fn no_nan_or_infinity_reaches_the_svg() {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let mut c = chart(
            bad.iter()
                .flat_map(|&b| [v("A", b, 0.2), v("B", 2.0, b)])
                .collect(),
            vec![v("A", 1.0, -0.1)],
        );
        for limit in [f64::NAN, f64::INFINITY, 0.0, -1.0, 0.15] {
            c.limit = Some((limit, "limit".into()));
            let svg = c.to_svg();
            let low = svg.to_lowercase();
            assert!(!low.contains("nan") && !low.contains("inf"), "{svg}");
            let doc = roxmltree::Document::parse(&svg).unwrap();
            // Only the one finite vector is drawn.
            assert_eq!(tips(&doc).len(), 1);
            assert_eq!(
                doc.descendants()
                    .any(|n| n.attribute("class") == Some("limit")),
                limit == 0.15
            );
        }
        c.series.clear();
        c.limit = None;
        let svg = c.to_svg();
        assert!(roxmltree::Document::parse(&svg).is_ok());
        assert!(!svg.to_lowercase().contains("nan"));
    }

    /// The clock convention round trip: a record's reading at a clock angle, read with the
    /// record's conversion (the tach azimuth, stated as degrees or as a clock position that
    /// the rotation turns into an azimuth), converted back with [`Conventions::clock_hours`]
    /// and drawn, lands at that clock angle on the chart, for both rotation directions and a
    /// tach away from blade 1.
    #[test]
    fn a_reading_given_at_a_clock_angle_is_drawn_at_that_angle() {
        let header = "regime,type,sensor,harmonic,magnitude_in_s,phase_clock\n";
        for rotation in ["ccw", "cw"] {
            for tach in ["tach_azimuth_deg: 37", "tach_clock: 4:10", "tach_clock: 0"] {
                for (clock, hours) in [("2:30", 2.5), ("4:55", 4.0 + 55.0 / 60.0), ("11:45", 11.75)]
                {
                    let text = format!(
                        "# rotation: {rotation}\n# {tach}\n{header}hover,vibration,copilot_vertical,1,0.3,{clock}\n"
                    );
                    let rec = parse_csv(std::path::Path::new("r.csv"), text.as_bytes()).unwrap();
                    let c: &Conventions = &rec.conventions;
                    assert_eq!(
                        c.rotation,
                        if rotation == "cw" {
                            Rotation::Cw
                        } else {
                            Rotation::Ccw
                        }
                    );
                    let read = &rec.regimes[0].vibration[0];
                    // The tach is away from blade 1 (a tach at 12 o'clock, the nose, fires
                    // with blade 1 at 180 deg): the phase the classifier sees is not the
                    // clock's.
                    assert!(c.tach_azimuth_deg != 0.0, "{tach} {rotation}");
                    assert!(
                        (read.phase_deg - 30.0 * hours).abs() > 1.0,
                        "{tach} {rotation}"
                    );
                    let back = c.clock_hours(read.phase_deg, read.harmonic);
                    assert!(
                        ((back - hours + 6.0).rem_euclid(12.0) - 6.0).abs() < 1e-9,
                        "{rotation} {tach} {clock}: {back}"
                    );
                    let svg = chart(vec![v("A", back, read.magnitude_in_s)], vec![]).to_svg();
                    let doc = roxmltree::Document::parse(&svg).unwrap();
                    let (cx, cy, r) = limit_circle(&doc);
                    let t = tips(&doc);
                    let (h, radius) = clock_of(t[0].0, t[0].1, cx, cy);
                    let dh = (h - hours + 6.0).rem_euclid(12.0) - 6.0;
                    assert!(
                        dh.abs() < 0.002,
                        "{rotation} {tach} {clock}: drawn at {h} h"
                    );
                    assert!((radius - 0.3 * r / 0.15).abs() < 0.02);
                }
            }
        }
        // The conversion itself: 75 deg from the tach with the tach at 37 deg is 112 deg in
        // blade 1's azimuth, and back.
        let c = Conventions {
            tach_azimuth_deg: 37.0,
            ..Conventions::default()
        };
        assert!((c.tach_phase_deg(112.0, 1) - 75.0).abs() < 1e-12);
        assert!((c.clock_hours(112.0, 1) - 2.5).abs() < 1e-12);
        assert!((c.tach_phase_deg(112.0 - 360.0, 1) - 75.0).abs() < 1e-9);
        let h = c.clock_hours(37.0 - 1e-13, 1);
        assert!((0.0..12.0).contains(&h), "{h}");
    }
}
