//! Grouped bar charts in stacked panels (a rotor's track: one panel for the blades' flap, one
//! for their lag; per blade a bar per series, before and after), with a limit drawn as dashed
//! lines at plus and minus its value.
//!
//! Pure: [`BarChart::to_svg`] builds the text. A value that is absent or not finite has no bar
//! (never a NaN in the text), as a limit that is not a positive number has no lines.

use std::fmt::Write as _;

use super::{esc, fmt_tick, okabe_ito, tick_step, wrap};

/// One series: a value per category (None: no bar).
#[derive(Clone, Debug, PartialEq)]
pub struct BarSeries {
    /// Its legend text.
    pub name: String,
    /// CSS colour of its bars.
    pub color: String,
    /// One per category of the panel, in its order.
    pub values: Vec<Option<f64>>,
}

/// One panel: categories along the bottom, the series' bars side by side in each.
#[derive(Clone, Debug, PartialEq)]
pub struct BarPanel {
    /// The panel's title, above it.
    pub title: String,
    /// Labels along the bottom (e.g. "blade 1").
    pub categories: Vec<String>,
    /// The series, side by side in each category.
    pub series: Vec<BarSeries>,
    /// Dashed lines at plus and minus this value.
    pub limit: Option<f64>,
}

/// A chart of panels stacked top to bottom, one value axis label and one legend.
#[derive(Clone, Debug, PartialEq)]
pub struct BarChart {
    /// The title at the top.
    pub title: String,
    /// The value axis' label (with its unit).
    pub y_label: String,
    /// The limit lines' legend text.
    pub limit_label: String,
    /// Top to bottom, each with its own symmetric value axis.
    pub panels: Vec<BarPanel>,
    /// Lines of text under the panels.
    pub notes: Vec<String>,
    /// The value axes start at zero (magnitudes) instead of running symmetric around it
    /// (signed values such as track); a negative value then has no bar.
    pub from_zero: bool,
    /// The value written at each bar's end (off for charts too dense to read them).
    pub value_labels: bool,
}

/// Where a panel draws: its value axis, in SVG user units (px).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelLayout {
    /// Top of the plot area.
    pub top: f64,
    /// The y of value 0.
    pub zero_y: f64,
    /// Pixels per unit of value (up positive).
    pub px_per_unit: f64,
    /// The axis runs from -range to +range.
    pub range: f64,
    /// The step between value ticks.
    pub tick: f64,
}

impl PanelLayout {
    /// The y of `value`.
    pub fn y(&self, value: f64) -> f64 {
        self.zero_y - value * self.px_per_unit
    }
}

const W: f64 = 640.0;
const ML: f64 = 78.0;
const MR: f64 = 24.0;
/// Above the first panel: the title and one row of the legend (another row adds
/// [`LEGEND_ROW`]).
const TOP: f64 = 86.0;
const LEGEND_ROW: f64 = 22.0;
/// Approximate width of a character of the legend, px.
const CHAR_W: f64 = 7.5;
/// Characters of a line of the notes under the panels.
const NOTE_WIDTH: usize = 84;
/// One panel's plot area, and the room below it for the categories and the next title.
const PH: f64 = 200.0;
const GAP: f64 = 62.0;

fn finite(v: &Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
}

impl BarPanel {
    fn limit_value(&self) -> Option<f64> {
        self.limit.filter(|l| l.is_finite() && *l > 0.0)
    }
}

impl BarChart {
    /// The layout of panel `k` (a symmetric axis around zero, a round number above its largest
    /// value and its limit).
    pub fn layout(&self, k: usize) -> PanelLayout {
        let top = self.top() + k as f64 * (PH + GAP);
        let largest = self
            .panels
            .get(k)
            .map(|p| {
                p.series
                    .iter()
                    .flat_map(|s| s.values.iter().filter_map(finite))
                    .map(f64::abs)
                    .fold(1.2 * p.limit_value().unwrap_or(0.0), f64::max)
            })
            .unwrap_or(0.0);
        let want = 1.1 * largest;
        let want = if want.is_finite() && want > 0.0 {
            want
        } else {
            1.0
        };
        let tick = tick_step(0.0, want, if self.from_zero { 5.0 } else { 3.0 });
        let range = ((want / tick).ceil() * tick).max(tick);
        if self.from_zero {
            return PanelLayout {
                top,
                zero_y: top + PH,
                px_per_unit: PH / range,
                range,
                tick,
            };
        }
        PanelLayout {
            top,
            zero_y: top + PH / 2.0,
            px_per_unit: PH / (2.0 * range),
            range,
            tick,
        }
    }

    /// The legend's entries, (x, row, swatch, its width, text): the series of the first panel
    /// that has any, then the limit lines, a row after another as they fill the width.
    fn legend(&self) -> Vec<(f64, usize, String, f64, &str)> {
        let mut items: Vec<(String, f64, &str)> = Vec::new();
        if let Some(p) = self.panels.iter().find(|p| !p.series.is_empty()) {
            for ser in &p.series {
                items.push((
                    format!(
                        r#"<rect x="0" y="-7" width="14" height="14" fill="{}"/>"#,
                        esc(&ser.color)
                    ),
                    14.0,
                    &ser.name,
                ));
            }
        }
        if self.panels.iter().any(|p| p.limit_value().is_some()) {
            items.push((
                format!(
                    r#"<line x1="0" y1="0" x2="26" y2="0" stroke="{}" stroke-width="1.6" stroke-dasharray="7 4"/>"#,
                    okabe_ito::GREY
                ),
                26.0,
                &self.limit_label,
            ));
        }
        let (mut x, mut row) = (ML, 0);
        let mut out = Vec::new();
        for (swatch, sw, text) in items {
            let w = sw + 6.0 + CHAR_W * text.chars().count() as f64;
            if x > ML && x + w > W - MR {
                (x, row) = (ML, row + 1);
            }
            out.push((x, row, swatch, sw, text));
            x += w + 14.0;
        }
        out
    }

    /// The top of the first panel: below the title and the legend's rows.
    fn top(&self) -> f64 {
        let rows = self.legend().iter().map(|e| e.1 + 1).max().unwrap_or(1);
        TOP + LEGEND_ROW * (rows.max(1) - 1) as f64
    }

    /// The height of the whole chart.
    fn height(&self) -> f64 {
        self.top()
            + self.panels.len().max(1) as f64 * (PH + GAP)
            + 18.0 * self.note_lines().len() as f64
            + 10.0
    }

    fn note_lines(&self) -> Vec<String> {
        self.notes
            .iter()
            .flat_map(|n| wrap(n, NOTE_WIDTH))
            .collect()
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let h = self.height();
        let pw = W - ML - MR;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{h}" viewBox="0 0 {W} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
        );
        let _ = writeln!(s, r#"<rect width="{W}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="24" text-anchor="middle" font-size="17">{}</text>"#,
            W / 2.0,
            esc(&self.title)
        );
        for (x, row, swatch, sw, text) in self.legend() {
            let y = 47.0 + LEGEND_ROW * row as f64;
            let _ = writeln!(
                s,
                r#"<g transform="translate({x} {y})">{swatch}<text x="{}" y="5">{}</text></g>"#,
                sw + 6.0,
                esc(text)
            );
        }
        for (k, p) in self.panels.iter().enumerate() {
            let l = self.layout(k);
            let bottom = l.top + PH;
            let _ = writeln!(
                s,
                r#"<text x="{ML}" y="{:.1}" font-size="14" font-weight="bold">{}</text>"#,
                l.top - 8.0,
                esc(&p.title)
            );
            // Grid and value ticks.
            let n = (l.range / l.tick).round() as i64;
            let first = if self.from_zero { 0 } else { -n };
            for i in first..=n {
                let v = i as f64 * l.tick + 0.0;
                let y = l.y(v);
                let _ = writeln!(
                    s,
                    "<line x1=\"{ML}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{}\"/>\
                     <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                    ML + pw,
                    if i == 0 { "#333" } else { "#eee" },
                    ML - 6.0,
                    y + 4.0,
                    fmt_tick(v, l.tick)
                );
            }
            let _ = writeln!(
                s,
                r#"<rect x="{ML}" y="{:.1}" width="{pw}" height="{PH}" fill="none" stroke="black"/>"#,
                l.top
            );
            let mid = l.top + PH / 2.0;
            let _ = writeln!(
                s,
                r#"<text x="20" y="{mid:.1}" text-anchor="middle" transform="rotate(-90 20 {mid:.1})">{}</text>"#,
                esc(&self.y_label)
            );
            // Bars.
            let nc = p.categories.len().max(1) as f64;
            let ns = p.series.len().max(1) as f64;
            let slot = pw / nc;
            let bw = (0.7 * slot / ns).min(46.0);
            for (c, name) in p.categories.iter().enumerate() {
                let x0 = ML + slot * (c as f64 + 0.5) - 0.5 * bw * ns;
                let _ = writeln!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    ML + slot * (c as f64 + 0.5),
                    bottom + 18.0,
                    esc(name)
                );
                for (j, ser) in p.series.iter().enumerate() {
                    let Some(value) = ser.values.get(c).and_then(finite) else {
                        continue;
                    };
                    if self.from_zero && value < 0.0 {
                        continue;
                    }
                    let v = value.clamp(-l.range, l.range);
                    let (ya, yb) = (l.y(v.max(0.0)), l.y(v.min(0.0)));
                    let x = x0 + bw * j as f64;
                    let _ = writeln!(
                        s,
                        r#"<rect class="bar" x="{x:.2}" y="{ya:.2}" width="{:.2}" height="{:.2}" fill="{}" data-series="{}" data-category="{}" data-value="{value}"/>"#,
                        bw - 2.0,
                        (yb - ya).max(0.5),
                        esc(&ser.color),
                        esc(&ser.name),
                        esc(name)
                    );
                    if !self.value_labels {
                        continue;
                    }
                    // The value at the bar's end.
                    let ty = if v >= 0.0 { ya - 4.0 } else { yb + 13.0 };
                    let _ = writeln!(
                        s,
                        r##"<text x="{:.1}" y="{ty:.1}" text-anchor="middle" font-size="11" fill="#333">{}</text>"##,
                        x + 0.5 * (bw - 2.0),
                        fmt_tick(v, l.tick / 10.0)
                    );
                }
            }
            if let Some(lim) = p.limit_value() {
                for v in [lim, -lim] {
                    let y = l.y(v);
                    let _ = writeln!(
                        s,
                        r#"<line class="limit" x1="{ML}" y1="{y:.2}" x2="{:.1}" y2="{y:.2}" stroke="{}" stroke-width="1.6" stroke-dasharray="7 4"/>"#,
                        ML + pw,
                        okabe_ito::GREY
                    );
                }
            }
        }
        let mut y = self.top() + self.panels.len().max(1) as f64 * (PH + GAP) - 10.0;
        for n in self.note_lines() {
            let _ = writeln!(
                s,
                r##"<text x="{ML}" y="{y:.1}" fill="#333" font-size="12" xml:space="preserve">{}</text>"##,
                esc(&n)
            );
            y += 18.0;
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(before: Vec<Option<f64>>, after: Vec<Option<f64>>, limit: f64) -> BarChart {
        let series = |b: Vec<Option<f64>>, a: Vec<Option<f64>>| {
            vec![
                BarSeries {
                    name: "before".into(),
                    color: okabe_ito::VERMILION.into(),
                    values: b,
                },
                BarSeries {
                    name: "after".into(),
                    color: okabe_ito::BLUE.into(),
                    values: a,
                },
            ]
        };
        BarChart {
            title: "hover: track <mm>".into(),
            y_label: "mm from the blade mean".into(),
            limit_label: "limit ±6.35 mm".into(),
            panels: vec![
                BarPanel {
                    title: "flap".into(),
                    categories: (1..=4).map(|b| format!("blade {b}")).collect(),
                    series: series(before.clone(), after.clone()),
                    limit: Some(limit),
                },
                BarPanel {
                    title: "lag".into(),
                    categories: (1..=4).map(|b| format!("blade {b}")).collect(),
                    series: series(before, after),
                    limit: Some(limit),
                },
            ],
            notes: vec!["a note".into()],
            from_zero: false,
            value_labels: true,
        }
    }

    fn attr(n: &roxmltree::Node, name: &str) -> f64 {
        n.attribute(name).unwrap().parse().unwrap()
    }

    /// One bar per finite value, each from zero to its value on the panel's scale, the limit
    /// dashed at plus and minus its value in each panel, the text escaped, well-formed XML.
    #[test]
    fn bars_stand_at_their_values_and_the_limit_is_dashed_at_both_signs() {
        let b = vec![Some(-6.0), Some(18.0), Some(-6.0), Some(-6.0)];
        let a = vec![Some(0.5), Some(-1.0), None, Some(0.0)];
        let c = chart(b, a, 6.35);
        let svg = c.to_svg();
        let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
        let bars: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("bar"))
            .collect();
        assert_eq!(bars.len(), 2 * 7);
        let l = c.layout(0);
        // Blade 2's flap before: 18 up from zero.
        let tall = &bars[2];
        assert_eq!(tall.attribute("fill"), Some(okabe_ito::VERMILION));
        assert!((attr(tall, "y") - l.y(18.0)).abs() < 0.01);
        assert!((attr(tall, "y") + attr(tall, "height") - l.zero_y).abs() < 0.01);
        // Blade 1's before: 6 down from zero.
        let down = &bars[0];
        assert!((attr(down, "y") - l.zero_y).abs() < 0.01);
        assert!((attr(down, "height") - 6.0 * l.px_per_unit).abs() < 0.01);
        let limits: Vec<f64> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("limit"))
            .inspect(|n| assert!(n.attribute("stroke-dasharray").is_some()))
            .map(|n| attr(&n, "y1"))
            .collect();
        assert_eq!(limits.len(), 4);
        assert!((limits[0] - l.y(6.35)).abs() < 0.01 && (limits[1] - l.y(-6.35)).abs() < 0.01);
        let l1 = c.layout(1);
        assert!(l1.top > l.top + PH);
        assert!((limits[2] - l1.y(6.35)).abs() < 0.01);
        assert!(l.range >= 18.0);
        assert!(svg.contains("hover: track &lt;mm&gt;"));
        let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
        for want in [
            "before",
            "after",
            "limit ±6.35 mm",
            "flap",
            "lag",
            "blade 4",
        ] {
            assert!(texts.contains(&want), "{want}: {texts:?}");
        }
    }

    /// NaN, infinite and absent values have no bar, a bad limit no lines, and no NaN or
    /// infinity reaches the text.
    #[test]
    fn no_nan_or_infinity_reaches_the_svg() {
        for limit in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
            let c = chart(
                vec![
                    Some(f64::NAN),
                    Some(f64::INFINITY),
                    None,
                    Some(f64::NEG_INFINITY),
                ],
                vec![None, None, Some(1.0), None],
                limit,
            );
            let svg = c.to_svg();
            let low = svg.to_lowercase();
            assert!(!low.contains("nan") && !low.contains("inf"), "{svg}");
            let doc = roxmltree::Document::parse(&svg).unwrap();
            assert_eq!(
                doc.descendants()
                    .filter(|n| n.attribute("class") == Some("bar"))
                    .count(),
                2
            );
            assert!(
                !doc.descendants()
                    .any(|n| n.attribute("class") == Some("limit"))
            );
        }
        let empty = BarChart {
            title: String::new(),
            y_label: String::new(),
            limit_label: String::new(),
            panels: Vec::new(),
            notes: Vec::new(),
            from_zero: false,
            value_labels: true,
        };
        assert!(roxmltree::Document::parse(&empty.to_svg()).is_ok());
    }
}
