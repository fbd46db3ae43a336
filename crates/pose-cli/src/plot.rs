//! `--plot FILE.svg`: per frame (or calibration view), the observed pixels, the reprojected
//! points and the residual vectors (magnified by a stated factor, since a good fit's residuals
//! are a pixel or less), as small multiples, so that a person sees the fit at a glance.

use crate::error::CliError;
use nalgebra::Vector2;
use std::fmt::Write;

/// One panel.
pub struct Panel {
    pub title: String,
    pub observed: Vec<Vector2<f64>>,
    /// `None` for a point that did not reproject (behind the camera).
    pub reprojected: Vec<Option<Vector2<f64>>>,
    /// Inlier flags (RANSAC); outliers are drawn grey.
    pub inlier: Option<Vec<bool>>,
    pub rms_px: Option<f64>,
}

const MAX_PANELS: usize = 24;
const PANEL_W: f64 = 320.0;
const PANEL_H: f64 = 260.0;

/// A 1-2-5 factor that makes the median residual about 2 % of the panel.
fn magnification(panels: &[Panel], extent: f64) -> f64 {
    let mut r: Vec<f64> = panels
        .iter()
        .flat_map(|p| p.observed.iter().zip(&p.reprojected).filter_map(|(o, q)| q.map(|q| (q - o).norm())))
        .filter(|x| x.is_finite())
        .collect();
    if r.is_empty() {
        return 1.0;
    }
    r.sort_by(|a, b| a.total_cmp(b));
    let med = r[r.len() / 2].max(1e-12);
    let want = 0.02 * extent / med;
    if want <= 1.0 {
        return 1.0;
    }
    let e = want.log10().floor();
    let base = 10f64.powf(e);
    [5.0, 2.0, 1.0].iter().map(|m| m * base).find(|f| *f <= want).unwrap_or(base)
}

/// The SVG text; `size` is the image size when known (else each panel's bounding box).
pub fn svg(panels: &[Panel], size: Option<(u32, u32)>, what: &str) -> String {
    let shown = &panels[..panels.len().min(MAX_PANELS)];
    let cols = shown.len().clamp(1, 4);
    let rows = shown.len().div_ceil(cols).max(1);
    let (w, h) = (cols as f64 * PANEL_W, rows as f64 * PANEL_H + 40.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let extent = size.map_or(1000.0, |(a, b)| (a as f64).hypot(b as f64));
    let k = magnification(shown, extent);
    let mut legend = format!(
        "{what}: observed (blue circles), reprojected (red crosses), residuals x{k} (green); outliers grey"
    );
    if panels.len() > shown.len() {
        let _ = write!(legend, "; first {} of {} shown", shown.len(), panels.len());
    }
    let _ = writeln!(s, r#"<text x="8" y="16">{}</text>"#, esc(&legend));
    for (i, p) in shown.iter().enumerate() {
        let (ox, oy) = ((i % cols) as f64 * PANEL_W, (i / cols) as f64 * PANEL_H + 30.0);
        // The panel maps the image (or the points' box) into a 300 x 220 area, y down.
        let (x0, y0, x1, y1) = match size {
            Some((a, b)) => (0.0, 0.0, a as f64, b as f64),
            None => bbox(&p.observed),
        };
        let scale = (300.0 / (x1 - x0).max(1e-9)).min(200.0 / (y1 - y0).max(1e-9));
        let tx = |v: &Vector2<f64>| (ox + 10.0 + (v.x - x0) * scale, oy + 22.0 + (v.y - y0) * scale);
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#fafafa" stroke="#999"/>"##,
            ox + 10.0,
            oy + 22.0,
            (x1 - x0) * scale,
            (y1 - y0) * scale
        );
        let title = match p.rms_px {
            Some(r) => format!("{}  rms {:.3} px", p.title, r),
            None => p.title.clone(),
        };
        let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}">{}</text>"#, ox + 10.0, oy + 16.0, esc(&title));
        for (j, o) in p.observed.iter().enumerate() {
            let inl = p.inlier.as_ref().is_none_or(|m| m[j]);
            let (c1, c2, c3) = if inl { ("#1f5fbf", "#c0392b", "#2e8b57") } else { ("#aaa", "#aaa", "#aaa") };
            let (a, b) = tx(o);
            let _ = writeln!(s, r#"<circle cx="{a:.2}" cy="{b:.2}" r="2.2" fill="none" stroke="{c1}"/>"#);
            if let Some(q) = p.reprojected[j] {
                let (c, d) = tx(&q);
                let _ = writeln!(
                    s,
                    r#"<path d="M{:.2} {:.2}L{:.2} {:.2}M{:.2} {:.2}L{:.2} {:.2}" stroke="{c2}" stroke-width="0.8"/>"#,
                    c - 2.0,
                    d - 2.0,
                    c + 2.0,
                    d + 2.0,
                    c - 2.0,
                    d + 2.0,
                    c + 2.0,
                    d - 2.0
                );
                let tip = o + (q - o) * k;
                let (e, f) = tx(&tip);
                let _ = writeln!(
                    s,
                    r#"<line x1="{a:.2}" y1="{b:.2}" x2="{e:.2}" y2="{f:.2}" stroke="{c3}" stroke-width="0.8"/>"#
                );
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

fn bbox(p: &[Vector2<f64>]) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for v in p {
        b = (b.0.min(v.x), b.1.min(v.y), b.2.max(v.x), b.3.max(v.y));
    }
    if !b.0.is_finite() {
        return (0.0, 0.0, 1.0, 1.0);
    }
    let pad = 0.05 * (b.2 - b.0).max(b.3 - b.1).max(1e-9);
    (b.0 - pad, b.1 - pad, b.2 + pad, b.3 + pad)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

pub fn write(path: &str, panels: &[Panel], size: Option<(u32, u32)>, what: &str) -> Result<(), CliError> {
    crate::output::write_atomic(path, &svg(panels, size, what))
}
