//! A carpet map: a value on a regular grid of two inputs, drawn as shaded cells with the value
//! in each (seed 002's maps of the change of a 4/rev hub load against a flap harmonic's cosine
//! and sine inputs).

use std::fmt::Write as _;

use super::esc;

/// Values on a grid: `values[j][i]` at (`xs[i]`, `ys[j]`).
#[derive(Clone, Debug)]
pub struct Carpet {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    /// The value at which the shading saturates (blue below zero, vermilion above).
    pub saturation: f64,
    /// Points marked with a ring and a label, in input coordinates.
    pub marks: Vec<(f64, f64, String)>,
}

impl Carpet {
    /// The SVG text.
    pub fn to_svg(&self) -> String {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        let cell = 30.0;
        let (x0, y0) = (64.0, 44.0);
        let (w, h) = (x0 + cell * nx as f64 + 20.0, y0 + cell * ny as f64 + 50.0);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"10\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{:.1}\" y=\"22\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
            w / 2.0,
            esc(&self.title)
        );
        // Rows from the top: the largest y first.
        let sat = self.saturation.abs().max(f64::MIN_POSITIVE);
        for (j, row) in self.values.iter().enumerate().take(ny) {
            let y = y0 + cell * (ny - 1 - j) as f64;
            for (i, &v) in row.iter().enumerate().take(nx) {
                let x = x0 + cell * i as f64;
                let t = (v / sat).clamp(-1.0, 1.0);
                let mix = |a: f64, b: f64| (a + (b - a) * t.abs()).round() as u8;
                // White to blue (#0072B2) for a reduction, to vermilion (#D55E00) for a rise.
                let (r, g, b) = if t < 0.0 {
                    (mix(255.0, 0.0), mix(255.0, 114.0), mix(255.0, 178.0))
                } else {
                    (mix(255.0, 213.0), mix(255.0, 94.0), mix(255.0, 0.0))
                };
                // A cell without a value is light grey (never a colour computed from a NaN).
                let fill = if v.is_finite() {
                    format!("#{r:02x}{g:02x}{b:02x}")
                } else {
                    "#eeeeee".into()
                };
                let data = if v.is_finite() {
                    format!(" data-value=\"{v}\"")
                } else {
                    String::new()
                };
                let _ = writeln!(
                    s,
                    "<rect class=\"cell\" x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell}\" height=\"{cell}\" fill=\"{fill}\" stroke=\"#ddd\" data-at-x=\"{}\" data-at-y=\"{}\"{data}/>",
                    self.xs[i], self.ys[j]
                );
                let ink = if t.abs() > 0.6 { "white" } else { "#222" };
                let text = if v.is_finite() {
                    format!("{v:.0}")
                } else {
                    "-".into()
                };
                let _ = writeln!(
                    s,
                    "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"{ink}\">{text}</text>",
                    x + cell / 2.0,
                    y + cell / 2.0 + 3.5
                );
            }
        }
        // Axes: tick labels at every other input.
        for (i, v) in self.xs.iter().enumerate().step_by(2) {
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{v}</text>",
                x0 + cell * (i as f64 + 0.5),
                y0 + cell * ny as f64 + 14.0
            );
        }
        for (j, v) in self.ys.iter().enumerate().step_by(2) {
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{v}</text>",
                x0 - 6.0,
                y0 + cell * (ny - 1 - j) as f64 + cell / 2.0 + 3.5
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"12\">{}</text>",
            x0 + cell * nx as f64 / 2.0,
            y0 + cell * ny as f64 + 34.0,
            esc(&self.x_label)
        );
        let yc = y0 + cell * ny as f64 / 2.0;
        let _ = writeln!(
            s,
            "<text x=\"16\" y=\"{yc:.1}\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 16 {yc:.1})\">{}</text>",
            esc(&self.y_label)
        );
        // Marks at input coordinates (linear between the grid's first and last inputs).
        let at = |v: f64, axis: &[f64], n: usize| -> Option<f64> {
            let (a, b) = (*axis.first()?, *axis.last()?);
            (b != a).then(|| (v - a) / (b - a) * (n - 1) as f64 + 0.5)
        };
        for (mx, my, label) in &self.marks {
            let (Some(fx), Some(fy)) = (at(*mx, &self.xs, nx), at(*my, &self.ys, ny)) else {
                continue;
            };
            let (px, py) = (x0 + cell * fx, y0 + cell * (ny as f64 - fy));
            let _ = writeln!(
                s,
                "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"9\" fill=\"none\" stroke=\"#000\" stroke-width=\"2\"/>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" font-weight=\"bold\">{}</text>",
                px + 11.0,
                py - 8.0,
                esc(label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_carpet_draws_every_cell_and_mark_and_escapes_text() {
        let c = Carpet {
            title: "a < b".into(),
            x_label: "cos".into(),
            y_label: "sin".into(),
            xs: vec![-1.0, 0.0, 1.0],
            ys: vec![-1.0, 1.0],
            values: vec![vec![-50.0, 0.0, 50.0], vec![-200.0, f64::NAN, 10.0]],
            saturation: 100.0,
            marks: vec![(0.0, 1.0, "seed".into())],
        };
        let s = c.to_svg();
        assert_eq!(s.matches("<rect class=\"cell\"").count(), 6);
        assert!(s.contains("fill=\"#eeeeee\"") && !s.contains("NaN"));
        assert!(s.contains("a &lt; b") && s.contains(">seed<") && s.contains(">-<"));
        // Saturated blue for -200, white for 0.
        assert!(s.contains("fill=\"#0072b2\"") && s.contains("fill=\"#ffffff\""));
    }
}
