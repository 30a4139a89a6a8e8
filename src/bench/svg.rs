//! Hand-written SVG line plots for `docs/results.md`: a few series of (x, y) points on
//! linear axes, with a legend. No dependencies; the output is deterministic text.

use std::fmt::Write;

/// One series of a plot.
pub struct Series<'a> {
    pub name: &'a str,
    /// CSS colour.
    pub colour: &'a str,
    pub points: Vec<(f64, f64)>,
}

const W: f64 = 640.0;
const H: f64 = 320.0;
const L: f64 = 56.0; // left margin, px
const R: f64 = 16.0;
const T: f64 = 32.0;
const B: f64 = 44.0;

/// "Nice" tick step for a range of `span` with about `n` ticks.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-9);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    p * if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A line plot with markers; the y axis starts at 0 (scores and rates are ≥ 0).
pub fn line_plot(title: &str, x_label: &str, y_label: &str, series: &[Series<'_>]) -> String {
    let pts = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0f64);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let ys = tick_step(y1.max(1e-9), 5.0);
    let y1 = ((y1 / ys).ceil() * ys).max(ys);
    let px = |x: f64| L + (x - x0) / (x1 - x0) * (W - L - R);
    let py = |y: f64| H - B - y / y1 * (H - T - B);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="18" text-anchor="middle" font-size="13">{}</text>"#,
        W / 2.0,
        esc(title)
    );
    // Axes, grid and ticks.
    let _ = writeln!(
        s,
        r#"<path d="M{L} {T} V{} H{}" stroke="black" fill="none"/>"#,
        H - B,
        W - R
    );
    let mut y = 0.0;
    while y <= y1 + 1e-9 {
        let (yy, label) = (py(y), trim(y));
        let _ = writeln!(
            s,
            r##"<line x1="{L}" x2="{}" y1="{yy:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{label}</text>"##,
            W - R,
            L - 4.0,
            yy + 4.0
        );
        y += ys;
    }
    let xs = tick_step(x1 - x0, 8.0);
    let mut x = (x0 / xs).ceil() * xs;
    while x <= x1 + 1e-9 {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{}" text-anchor="middle">{}</text>"#,
            px(x),
            H - B + 14.0,
            trim(x)
        );
        x += xs;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        (L + W - R) / 2.0,
        H - 8.0,
        esc(x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="14" y="{}" text-anchor="middle" transform="rotate(-90 14 {})">{}</text>"#,
        (T + H - B) / 2.0,
        (T + H - B) / 2.0,
        esc(y_label)
    );
    for (i, se) in series.iter().enumerate() {
        let d: Vec<String> = se
            .points
            .iter()
            .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5" opacity="0.8"/>"#,
            d.join(" "),
            se.colour
        );
        if se.points.len() <= 60 {
            for &(x, y) in &se.points {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{}"/>"#,
                    px(x),
                    py(y),
                    se.colour
                );
            }
        }
        let ly = T + 4.0 + 14.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="10" height="10" fill="{}"/><text x="{}" y="{}">{}</text>"#,
            W - R - 180.0,
            ly,
            se.colour,
            W - R - 165.0,
            ly + 9.0,
            esc(se.name)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn trim(v: f64) -> String {
    let t = format!("{v:.2}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_has_every_series_at_its_coordinates() {
        let s = [
            Series {
                name: "expert <a>",
                colour: "black",
                points: vec![(0.0, 1.0), (1.0, 3.0)],
            },
            Series {
                name: "learned",
                colour: "red",
                points: vec![(0.0, 2.0), (1.0, 2.5)],
            },
        ];
        let a = line_plot("t", "episode", "kills", &s);
        // By hand: x 0..1 spans the plot's 56..624 px; y tops out at 3 (ticks of 1), so
        // y 0..3 spans 276..32 px (y grows downward) and y = 1 is 276 - 244 / 3.
        assert!(
            a.contains(r#"<polyline points="56.0,194.7 624.0,32.0""#),
            "{a}"
        );
        assert!(
            a.contains(r#"<polyline points="56.0,113.3 624.0,72.7""#),
            "{a}"
        );
        assert!(a.contains(r#"<circle cx="624.0" cy="32.0" r="2.5" fill="black"/>"#));
        // The y axis is labelled 0, 1, 2, 3.
        for label in ['0', '1', '2', '3'] {
            assert!(
                a.contains(&format!(r#"text-anchor="end">{label}</text>"#)),
                "{label}"
            );
        }
        assert!(a.starts_with("<svg") && a.ends_with("</svg>\n"));
        assert_eq!(a.matches("<polyline").count(), 2);
        assert!(a.contains("expert &lt;a&gt;"));
        assert_eq!(tick_step(10.0, 5.0), 2.0);
    }
}
