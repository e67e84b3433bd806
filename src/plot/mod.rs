//! Small self-contained SVG line plots (fan plots, trends against speed), count matrices, RT&B
//! clock charts ([`polar`]), bar charts ([`bars`]) and carpet maps ([`heatmap`]).
//!
//! The output is plain SVG 1.1 text with no fonts or scripts to fetch, so it renders the same in
//! a browser, an image viewer or a Markdown preview. Pure: builds a `String`; writing the file
//! is the caller's business.

pub mod bars;
pub mod heatmap;
pub mod polar;

use std::fmt::Write as _;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Solid line with round markers at the points.
    LineMarkers,
    /// Thin dashed grey line (reference lines such as n/rev rays).
    Reference,
}

/// One series of (x, y) points.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// CSS colour; `None` picks from the palette.
    pub color: Option<String>,
}

/// A line plot.
#[derive(Clone, Debug)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub series: Vec<Series>,
    /// Text labels placed at data coordinates (e.g. "4/rev" at the end of a ray).
    pub annotations: Vec<(f64, f64, String)>,
}

/// Series colours: Okabe and Ito's colour-blind-safe palette without its yellow (too pale on
/// white); a series past the seventh is drawn dashed, so that two series never look alike.
pub const PALETTE: [&str; 7] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
];

/// The dash pattern of the `k`-th series drawn from [`PALETTE`] (0-based): solid for the
/// first round of colours, dashed for the second, dotted after.
fn dash_of(k: usize) -> &'static str {
    match k / PALETTE.len() {
        0 => "",
        1 => r#" stroke-dasharray="7 4""#,
        _ => r#" stroke-dasharray="2 3""#,
    }
}

/// Colour-blind-safe colours (Okabe and Ito's palette) and a neutral grey for reference lines.
pub mod okabe_ito {
    /// Vermilion: what was measured ("before").
    pub const VERMILION: &str = "#D55E00";
    /// Blue: what is predicted ("after").
    pub const BLUE: &str = "#0072B2";
    /// Grey of limits and reference lines (not in the palette; distinct from all of it).
    pub const GREY: &str = "#666666";
}

const W: f64 = 720.0;
const H: f64 = 520.0;
const ML: f64 = 70.0;
const MR: f64 = 170.0;
const MT: f64 = 40.0;
const MB: f64 = 55.0;

/// "Nice" tick spacing for a range, about `n` ticks.
pub(crate) fn tick_step(lo: f64, hi: f64, n: f64) -> f64 {
    let raw = ((hi - lo) / n).abs().max(f64::MIN_POSITIVE);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Text escaped for SVG element content or a double-quoted attribute value.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word is a line
/// of its own); continuation lines are indented by two spaces.
pub(crate) fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let indent = if lines.is_empty() { 0 } else { 2 };
        if !line.is_empty() && indent + line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    for l in lines.iter_mut().skip(1) {
        l.insert_str(0, "  ");
    }
    lines
}

/// A tick value with as many decimals as its step needs.
pub(crate) fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    // A value that rounds to zero is "0", not "-0".
    match s.strip_prefix('-') {
        Some(z) if z.chars().all(|c| c == '0' || c == '.') => z.to_string(),
        _ => s,
    }
}

impl LinePlot {
    /// Renders the plot as an SVG document.
    pub fn to_svg(&self) -> String {
        self.to_svg_with_id("area")
    }

    /// [`Self::to_svg`] with `id` as the id of its clip path, so that several plots can be
    /// panels of one document ([`grid`]) without two elements of the same id.
    pub fn to_svg_with_id(&self, id: &str) -> String {
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let pw = W - ML - MR;
        let ph = H - MT - MB;
        let sx = |x: f64| ML + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| MT + ph - (y - y0) / (y1 - y0) * ph;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
            ML + pw / 2.0,
            esc(&self.title)
        );
        // Grid and ticks.
        let xs = tick_step(x0, x1, 8.0);
        let ys = tick_step(y0, y1, 8.0);
        let mut t = (x0 / xs).ceil() * xs;
        while t <= x1 + 1e-9 * xs {
            let px = sx(t);
            let _ = writeln!(
                s,
                "<line x1=\"{px:.1}\" y1=\"{MT}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"#eee\"/>\
                 <text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                MT + ph,
                MT + ph + 16.0,
                fmt_tick(t, xs)
            );
            t += xs;
        }
        let mut t = (y0 / ys).ceil() * ys;
        while t <= y1 + 1e-9 * ys {
            let py = sy(t);
            let _ = writeln!(
                s,
                "<line x1=\"{ML}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"#eee\"/>\
                 <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                ML + pw,
                ML - 6.0,
                py + 4.0,
                fmt_tick(t, ys)
            );
            t += ys;
        }
        let _ = writeln!(
            s,
            r#"<rect x="{ML}" y="{MT}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ML + pw / 2.0,
            H - 15.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{}</text>"#,
            MT + ph / 2.0,
            MT + ph / 2.0,
            esc(&self.y_label)
        );
        // Clip series to the plot area.
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="{id}"><rect x="{ML}" y="{MT}" width="{pw}" height="{ph}"/></clipPath></defs><g clip-path="url(#{id})">"#
        );
        let mut legend = Vec::new();
        let mut ci = 0;
        for ser in &self.series {
            if ser.points.is_empty() {
                continue;
            }
            let (color, dash) = match (&ser.color, ser.style) {
                (Some(c), _) => (c.clone(), ""),
                (None, Style::Reference) => ("#999".to_string(), ""),
                (None, Style::LineMarkers) => {
                    ci += 1;
                    (
                        PALETTE[(ci - 1) % PALETTE.len()].to_string(),
                        dash_of(ci - 1),
                    )
                }
            };
            let finite: Vec<(f64, f64)> = ser
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let pts: Vec<String> = finite
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
                .collect();
            match ser.style {
                Style::Reference => {
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="1" stroke-dasharray="4 3"/>"#,
                        pts.join(" ")
                    );
                }
                Style::LineMarkers => {
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="1.8"{dash}/>"#,
                        pts.join(" ")
                    );
                    // Each marker carries its values (shortest round-trip text), so that what
                    // a figure shows can be read back from it.
                    for &(x, y) in &finite {
                        let _ = writeln!(
                            s,
                            r#"<circle class="point" cx="{:.1}" cy="{:.1}" r="2.5" fill="{color}" data-series="{}" data-x="{x}" data-y="{y}"/>"#,
                            sx(x),
                            sy(y),
                            esc(&ser.name)
                        );
                    }
                    legend.push((ser.name.clone(), color, dash));
                }
            }
        }
        let _ = writeln!(s, "</g>");
        for (x, y, text) in &self.annotations {
            if *x >= x0 && *x <= x1 && *y >= y0 && *y <= y1 {
                let _ = writeln!(
                    s,
                    "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#666\" font-size=\"10\">{}</text>",
                    sx(*x) + 3.0,
                    sy(*y) - 3.0,
                    esc(text)
                );
            }
        }
        for (i, (name, color, dash)) in legend.iter().enumerate() {
            let y = MT + 10.0 + 18.0 * i as f64;
            let x = ML + pw + 12.0;
            let _ = writeln!(
                s,
                r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{color}" stroke-width="2"{dash}/><text x="{}" y="{}">{}</text>"#,
                x + 18.0,
                x + 24.0,
                y + 4.0,
                esc(name)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

/// Several SVG documents (each with `width` and `height` attributes, as every plot of this
/// module has) as panels of one, `cols` to a row in the order given, under a title. The panels
/// keep their own coordinates (nested `svg` elements placed by `x` and `y`).
pub fn grid(title: &str, panels: &[String], cols: usize) -> String {
    let cols = cols.max(1);
    let size = |p: &str, attr: &str| -> f64 {
        p.split_once(&format!(" {attr}=\""))
            .and_then(|(_, rest)| rest.split_once('"'))
            .and_then(|(v, _)| v.parse().ok())
            .unwrap_or(0.0)
    };
    let (pw, ph) = panels.iter().fold((0.0f64, 0.0f64), |(w, h), p| {
        (w.max(size(p, "width")), h.max(size(p, "height")))
    });
    let rows = panels.len().div_ceil(cols);
    let top = 36.0;
    let (w, h) = (
        pw * cols.min(panels.len()).max(1) as f64,
        top + ph * rows as f64,
    );
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"17\">{}</text>\n",
        w / 2.0,
        esc(title)
    );
    for (i, p) in panels.iter().enumerate() {
        let (x, y) = (pw * (i % cols) as f64, top + ph * (i / cols) as f64);
        // The panel's root element, placed.
        let _ = writeln!(
            s,
            "{}",
            p.trim()
                .replacen("<svg ", &format!("<svg x=\"{x}\" y=\"{y}\" "), 1)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A matrix of counts drawn as shaded cells (a confusion matrix: rows true, columns predicted),
/// with the count in each non-empty cell and the diagonal (row label equal to column label)
/// outlined.
#[derive(Clone, Debug)]
pub struct CountMatrix {
    pub title: String,
    pub row_title: String,
    pub col_title: String,
    pub rows: Vec<String>,
    pub cols: Vec<String>,
    /// `counts[r][c]`: row r, column c.
    pub counts: Vec<Vec<usize>>,
}

impl CountMatrix {
    /// The SVG text. Shading is the count relative to its row's total (what share of a true
    /// class went where).
    pub fn to_svg(&self) -> String {
        let cell = 44.0;
        let label_w = 8.0 * self.rows.iter().map(|r| r.len()).max().unwrap_or(4) as f64 + 24.0;
        let label_h = 7.0 * self.cols.iter().map(|c| c.len()).max().unwrap_or(4) as f64 + 24.0;
        let (x0, y0) = (label_w + 30.0, label_h + 50.0);
        // Column labels run up and to the right at 60 deg: room for the last one.
        let w = x0 + cell * self.cols.len() as f64 + 0.5 * label_h;
        let h = y0 + cell * self.rows.len() as f64 + 20.0;
        let mut s = String::new();
        let _ = write!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{:.1}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
            w / 2.0,
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#444\">{}</text>",
            x0 + cell * self.cols.len() as f64 / 2.0,
            38.0,
            esc(&self.col_title)
        );
        let _ = writeln!(
            s,
            "<text x=\"14\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#444\" transform=\"rotate(-90 14 {:.1})\">{}</text>",
            y0 + cell * self.rows.len() as f64 / 2.0,
            y0 + cell * self.rows.len() as f64 / 2.0,
            esc(&self.row_title)
        );
        for (c, name) in self.cols.iter().enumerate() {
            let x = x0 + cell * (c as f64 + 0.5);
            let _ = writeln!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" transform=\"rotate(-60 {x:.1} {:.1})\">{}</text>",
                y0 - 6.0,
                y0 - 6.0,
                esc(name)
            );
        }
        for (r, name) in self.rows.iter().enumerate() {
            let y = y0 + cell * r as f64;
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                x0 - 6.0,
                y + cell / 2.0 + 4.0,
                esc(name)
            );
            let total: usize = self.counts.get(r).map_or(0, |row| row.iter().sum());
            for c in 0..self.cols.len() {
                let k = self
                    .counts
                    .get(r)
                    .and_then(|row| row.get(c))
                    .copied()
                    .unwrap_or(0);
                let share = if total == 0 {
                    0.0
                } else {
                    k as f64 / total as f64
                };
                // White to a dark blue by share.
                let shade = |a: f64, b: f64| (a + (b - a) * share).round() as u8;
                let fill = format!(
                    "#{:02x}{:02x}{:02x}",
                    shade(255.0, 33.0),
                    shade(255.0, 102.0),
                    shade(255.0, 172.0)
                );
                let x = x0 + cell * c as f64;
                let diagonal = self.cols[c] == *name;
                let _ = writeln!(
                    s,
                    "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell}\" height=\"{cell}\" fill=\"{fill}\" stroke=\"{}\" stroke-width=\"{}\"/>",
                    if diagonal { "#222" } else { "#ccc" },
                    if diagonal { 2 } else { 1 }
                );
                if k > 0 {
                    let _ = writeln!(
                        s,
                        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"{}\">{k}</text>",
                        x + cell / 2.0,
                        y + cell / 2.0 + 4.0,
                        if share > 0.5 { "white" } else { "black" }
                    );
                }
            }
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_well_formed_svg() {
        let p = LinePlot {
            title: "t <1>".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: (0.0, 1.2),
            y_range: (0.0, 8.0),
            series: vec![
                Series {
                    name: "a".into(),
                    points: vec![(0.0, 0.0), (1.0, 1.0)],
                    style: Style::LineMarkers,
                    color: None,
                },
                Series {
                    name: "1/rev".into(),
                    points: vec![(0.0, 0.0), (1.2, 1.2)],
                    style: Style::Reference,
                    color: None,
                },
            ],
            annotations: vec![(1.2, 1.2, "1/rev".into())],
        };
        let svg = p.to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("t &lt;1&gt;"));
        assert_eq!(svg.matches("<polyline").count(), 2);
    }

    #[test]
    fn notes_wrap_at_spaces() {
        assert_eq!(wrap("short", 10), vec!["short"]);
        assert_eq!(
            wrap("adjust the pitch link of blade 2", 14),
            vec!["adjust the", "  pitch link", "  of blade 2"]
        );
        assert_eq!(wrap("", 10), vec![""]);
        assert_eq!(
            wrap("averyveryverylongword x", 5),
            vec!["averyveryverylongword", "  x"]
        );
    }

    #[test]
    fn tick_steps_are_nice() {
        assert_eq!(tick_step(0.0, 8.0, 8.0), 1.0);
        assert_eq!(tick_step(0.0, 2.0, 8.0), 0.2);
        assert_eq!(tick_step(0.0, 100.0, 8.0), 10.0);
        assert_eq!(fmt_tick(-0.02, 1.0), "0");
        assert_eq!(fmt_tick(-0.0, 0.1), "0.0");
        assert_eq!(fmt_tick(-0.2, 0.1), "-0.2");
    }

    #[test]
    fn count_matrix_has_one_cell_per_entry_and_labels_escaped() {
        let m = CountMatrix {
            title: "a <b>".into(),
            row_title: "true".into(),
            col_title: "predicted".into(),
            rows: vec!["x".into(), "y".into()],
            cols: vec!["x".into(), "y".into(), "z & w".into()],
            counts: vec![vec![3, 0, 1], vec![0, 0, 0]],
        };
        let svg = m.to_svg();
        assert_eq!(svg.matches("<rect x=").count(), 6);
        assert!(svg.contains("a &lt;b&gt;") && svg.contains("z &amp; w"));
        // Counts shown where non-zero; the diagonal outlined (x/x and y/y).
        assert!(svg.contains(">3</text>") && svg.contains(">1</text>"));
        assert_eq!(svg.matches("stroke-width=\"2\"").count(), 2);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
}
