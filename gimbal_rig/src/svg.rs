//! Small SVG charts for the HTML report: line charts and a heat map.

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Most ticks on an axis.
pub const MAX_TICKS: usize = 12;

/// "Nice" tick positions in `[lo, hi]`: at most [`MAX_TICKS`], each computed from its index
/// (never by accumulating a step, which at large `|lo|` may not change the value). The span
/// is floored at a few ulps of the magnitude so the step is always representable; a
/// non-finite range has no ticks.
pub fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let mag_floor = lo.abs().max(hi.abs()) * 1e-12;
    let span = (hi - lo).max(mag_floor).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    if !(step.is_finite() && step > 0.0) {
        return Vec::new();
    }
    let first = (lo / step).ceil();
    let mut out = Vec::with_capacity(MAX_TICKS);
    for i in 0..MAX_TICKS {
        let t = (first + i as f64) * step;
        if t > hi + 1e-9 * step {
            break;
        }
        if out.last().is_some_and(|p| *p >= t) {
            break; // no longer distinct at this magnitude
        }
        out.push(t);
    }
    out
}

/// One series of a line chart: name, colour, points.
pub type Series<'a> = (&'a str, &'a str, Vec<(f64, f64)>);

/// A line chart of several series.
pub fn line_chart(title: &str, xlabel: &str, ylabel: &str, series: &[Series<'_>]) -> String {
    let (w, h, l, r, t, b) = (780.0, 260.0, 60.0, 200.0, 28.0, 40.0);
    let pts = series.iter().flat_map(|s| s.2.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    // a degenerate range (one point, or all equal) is widened by a representable amount
    let widen = |a: &mut f64, b: &mut f64| {
        let min_span = (a.abs().max(b.abs()) * 1e-9).max(1e-12);
        if *b - *a < min_span {
            let d = (a.abs().max(b.abs()) * 1e-3).max(1.0);
            *a -= d;
            *b += d;
        }
    };
    widen(&mut x0, &mut x1);
    widen(&mut y0, &mut y1);
    let pad = (y1 - y0) * 0.05;
    let (y0, y1) = (y0 - pad, y1 + pad);
    let sx = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
    let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
    let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">");
    s.push_str(&format!(
        "<text x=\"{}\" y=\"16\" font-size=\"13\" text-anchor=\"middle\">{}</text>",
        (w - r + l) / 2.0,
        esc(title)
    ));
    s.push_str(&format!(
        "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>",
        w - l - r,
        h - t - b
    ));
    for tx in ticks(x0, x1) {
        s.push_str(&format!("<line x1=\"{0}\" x2=\"{0}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#eee\"/><text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">{4}</text>", sx(tx), t, h - b, h - b + 14.0, fmt(tx)));
    }
    for ty in ticks(y0, y1) {
        s.push_str(&format!("<line x1=\"{1}\" x2=\"{2}\" y1=\"{0}\" y2=\"{0}\" stroke=\"#eee\"/><text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">{5}</text>", sy(ty), l, w - r, l - 4.0, sy(ty) + 4.0, fmt(ty)));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        (w - r + l) / 2.0,
        h - 6.0,
        esc(xlabel)
    ));
    s.push_str(&format!(
        "<text x=\"14\" y=\"{}\" transform=\"rotate(-90 14 {})\" text-anchor=\"middle\">{}</text>",
        (h - b + t) / 2.0,
        (h - b + t) / 2.0,
        esc(ylabel)
    ));
    for (k, (name, colour, data)) in series.iter().enumerate() {
        // at most ~2000 points per series keeps the page light
        let stride = (data.len() / 2000).max(1);
        let path: Vec<String> = data
            .iter()
            .step_by(stride)
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
            .collect();
        s.push_str(&format!(
            "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.2\" points=\"{}\"/>",
            path.join(" ")
        ));
        let ly = t + 14.0 + 16.0 * k as f64;
        s.push_str(&format!("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2}\" y2=\"{2}\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{3}\" y=\"{4}\">{5}</text>", w - r + 10.0, w - r + 30.0, ly, w - r + 34.0, ly + 4.0, esc(name)));
    }
    s.push_str("</svg>");
    s
}

fn fmt(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1000.0 || x.abs() < 0.01 {
        format!("{x:.1e}")
    } else {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A heat map of `values[j][i]` over log-spaced `xs` (columns) and `ys` (rows), with the
/// cell `mark` outlined. Colour: log of the value, dark = small.
pub fn heat_map(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    xs: &[f64],
    ys: &[f64],
    values: &[Vec<f64>],
    mark: Option<(f64, f64)>,
) -> String {
    let (w, h, l, r, t, b) = (640.0, 460.0, 70.0, 110.0, 28.0, 50.0);
    let (nx, ny) = (xs.len().max(1), ys.len().max(1));
    let (cw, ch) = ((w - l - r) / nx as f64, (h - t - b) / ny as f64);
    let finite: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = finite.iter().cloned().fold(f64::INFINITY, f64::min).ln();
    let hi = finite
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        .ln();
    let colour = |v: f64| {
        if !(v.is_finite() && v > 0.0) {
            return "#999".to_string();
        }
        let u = ((v.ln() - lo) / (hi - lo).max(1e-12)).clamp(0.0, 1.0);
        // dark blue (good) -> yellow (bad)
        let (r0, g0, b0) = (20.0, 30.0, 110.0);
        let (r1, g1, b1) = (250.0, 230.0, 60.0);
        format!(
            "rgb({:.0},{:.0},{:.0})",
            r0 + (r1 - r0) * u,
            g0 + (g1 - g0) * u,
            b0 + (b1 - b0) * u
        )
    };
    let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">");
    s.push_str(&format!(
        "<text x=\"{}\" y=\"16\" font-size=\"13\" text-anchor=\"middle\">{}</text>",
        (w - r + l) / 2.0,
        esc(title)
    ));
    for (j, row) in values.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            let (x, y) = (l + i as f64 * cw, h - b - (j + 1) as f64 * ch);
            s.push_str(&format!("<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"><title>k_p={:.3} k_b={:.4}: {:.3} deg</title></rect>", cw + 0.5, ch + 0.5, colour(*v), xs[i], ys[j], v.to_degrees()));
        }
    }
    let every = |n: usize| (n / 6).max(1);
    for (i, x) in xs.iter().enumerate().step_by(every(nx)) {
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            l + (i as f64 + 0.5) * cw,
            h - b + 14.0,
            fmt(*x)
        ));
    }
    for (j, y) in ys.iter().enumerate().step_by(every(ny)) {
        s.push_str(&format!(
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            l - 4.0,
            h - b - (j as f64 + 0.5) * ch + 4.0,
            fmt(*y)
        ));
    }
    if let Some((mx, my)) = mark {
        let near = |v: &[f64], x: f64| {
            v.iter()
                .enumerate()
                .min_by(|a, b| {
                    (a.1.ln() - x.ln())
                        .abs()
                        .total_cmp(&(b.1.ln() - x.ln()).abs())
                })
                .map(|p| p.0)
                .unwrap_or(0)
        };
        let (i, j) = (near(xs, mx), near(ys, my));
        s.push_str(&format!("<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{cw:.1}\" height=\"{ch:.1}\" fill=\"none\" stroke=\"red\" stroke-width=\"2\"/>", l + i as f64 * cw, h - b - (j + 1) as f64 * ch));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        (w - r + l) / 2.0,
        h - 14.0,
        esc(xlabel)
    ));
    s.push_str(&format!(
        "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">{}</text>",
        (h - b + t) / 2.0,
        (h - b + t) / 2.0,
        esc(ylabel)
    ));
    // colour bar
    for k in 0..50 {
        let u = k as f64 / 49.0;
        let v = (lo + (hi - lo) * u).exp();
        s.push_str(&format!(
            "<rect x=\"{}\" y=\"{:.1}\" width=\"16\" height=\"{:.1}\" fill=\"{}\"/>",
            w - r + 20.0,
            h - b - (k + 1) as f64 * (h - t - b) / 50.0,
            (h - t - b) / 50.0 + 0.5,
            colour(v)
        ));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">{} deg</text>",
        w - r + 40.0,
        h - b,
        fmt(lo.exp().to_degrees())
    ));
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">{} deg</text>",
        w - r + 40.0,
        t + 10.0,
        fmt(hi.exp().to_degrees())
    ));
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_bounded_and_distinct_at_any_magnitude() {
        // before: a degenerate range at t >= ~3000 s looped forever adding a step too
        // small to change t
        for &(lo, hi) in &[
            (3000.0, 3000.0),
            (3000.0, 3000.0 + 1e-13),
            (1e15, 1e15),
            (-1e300, 1e300),
            (0.0, 0.0),
            (5e-324, 1e-323),
            (f64::MAX / 2.0, f64::MAX),
            (1.0, 0.0),
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
        ] {
            let t = ticks(lo, hi);
            assert!(t.len() <= MAX_TICKS, "{lo}..{hi}: {} ticks", t.len());
            assert!(t.windows(2).all(|w| w[0] < w[1]), "{lo}..{hi}: {t:?}");
        }
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
    }

    #[test]
    fn a_chart_of_one_late_point_is_made() {
        let s = line_chart("x", "t", "y", &[("a", "#000", vec![(3000.0, 1.0)])]);
        assert!(s.ends_with("</svg>"));
        let s = line_chart(
            "x",
            "t",
            "y",
            &[("a", "#000", vec![(1e16, 1e16), (1e16, 1e16)])],
        );
        assert!(s.ends_with("</svg>"));
    }
}
