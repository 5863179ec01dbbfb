//! One self-contained HTML report of a tracked walk: inline SVG and a little plain
//! JavaScript, no network. The floor plan is an embedded PNG; trajectories, waypoints and
//! events are SVG; a slider shows the particle cloud at each step; charts of the step
//! detection window, the attitude and the error CDF; the evaluation tables; a header with
//! the recording, the settings and pdr's version so that a report can be reproduced.
//!
//! Opening `report.html#selftest` moves the slider itself and writes the outcome into the
//! page title (`selftest ok …`), which the headless-browser check reads.

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;

use crate::error::{Error, Result};
use crate::eval::Stats;
use crate::map::FloorMap;
use crate::recording::Waypoint;

/// A time series for a chart: label, CSS colour, points.
pub type Series = (String, String, Vec<(f64, f64)>);

/// What the report shows.
pub struct ReportInput<'a> {
    pub title: String,
    /// Key–value lines for the header (recording, format, version, command, settings).
    pub header: Vec<(String, String)>,
    /// Settings shown as a table of key and value.
    pub settings: Vec<(String, String)>,
    /// The floor plan; without one the trajectory is drawn on a blank metric grid.
    pub map: Option<&'a FloorMap>,
    /// The recording's first sample (its clock): every time on the page counts from here.
    pub t0: f64,
    /// (t, x, y) per step of the particle filter (empty without a map).
    pub filter: Vec<(f64, f64, f64)>,
    pub smoothed: Option<Vec<(f64, f64, f64)>>,
    pub shs: Vec<(f64, f64, f64)>,
    pub waypoints: &'a [Waypoint],
    /// (t, type, x, y) of the events used, at the filter's position then.
    pub events: Vec<(f64, String, f64, f64)>,
    /// Per filter point after the start, a subsample of the particles.
    pub snapshots: &'a [Vec<[f32; 2]>],
    /// The step detector's stages over a window, as an SVG drawing (thesis Fig. 3-1).
    pub step_stages: String,
    /// The window, s since the first sample.
    pub step_window_s: (f64, f64),
    /// Attitude over time: heading (clockwise from north), pitch, roll in degrees.
    pub attitude: Vec<Series>,
    /// When the recording has a reference orientation: pdr's angle and heading errors over
    /// time (degrees) and their summary line.
    pub attitude_error: Option<(Vec<Series>, String)>,
    /// Evaluation rows (name, stats) and error CDFs (name, errors).
    pub tables: Vec<(String, Stats)>,
    pub cdf: Vec<(String, Vec<f64>)>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The floor plan as a PNG data URI (free white, obstacles blue, outside grey).
fn floor_png(map: &FloorMap) -> Result<String> {
    let img = map.grid.to_rgba([
        [255, 255, 255, 255],
        [120, 168, 200, 255],
        [225, 225, 225, 255],
    ]);
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::Settings(format!("cannot encode the floor plan: {e}")))?;
    Ok(format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ))
}

/// A line chart as inline SVG: series, axes with a few ticks, a legend.
pub fn line_chart(
    w: f64,
    h: f64,
    series: &[Series],
    marks: &[f64],
    x_label: &str,
    y_label: &str,
) -> String {
    let pts = series.iter().flat_map(|s| s.2.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        return String::from("<p>(no data)</p>");
    }
    if x1 - x0 < 1e-9 {
        x1 = x0 + 1.0;
    }
    if y1 - y0 < 1e-9 {
        y1 = y0 + 1.0;
    }
    let (ml, mr, mt, mb) = (55.0, 10.0, 10.0, 35.0);
    let sx = |x: f64| ml + (x - x0) / (x1 - x0) * (w - ml - mr);
    let sy = |y: f64| mt + (y1 - y) / (y1 - y0) * (h - mt - mb);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" class=\"chart\">\
         <rect x=\"{ml}\" y=\"{mt}\" width=\"{}\" height=\"{}\" fill=\"#fafafa\" stroke=\"#999\"/>",
        w - ml - mr,
        h - mt - mb
    );
    for fx in nice_ticks(x0, x1, 6) {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
            sx(fx),
            h - mb + 14.0,
            format_num(fx),
        );
    }
    for fy in nice_ticks(y0, y1, 5) {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">{}</text>",
            ml - 4.0,
            sy(fy) + 4.0,
            format_num(fy)
        );
    }
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\">{}</text>\
         <text x=\"12\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 12 {:.1})\">{}</text>",
        (ml + w - mr) / 2.0,
        h - 4.0,
        esc(x_label),
        (mt + h - mb) / 2.0,
        (mt + h - mb) / 2.0,
        esc(y_label)
    );
    for &m in marks {
        if (x0..=x1).contains(&m) {
            let _ = write!(
                s,
                "<line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"{mt}\" y2=\"{1:.1}\" stroke=\"#d62728\" stroke-width=\"1\" opacity=\"0.6\"/>",
                sx(m),
                h - mb
            );
        }
    }
    for (i, (label, colour, p)) in series.iter().enumerate() {
        // A non-finite point breaks the line (e.g. where an angle wraps).
        for part in p.split(|q| !(q.0.is_finite() && q.1.is_finite())) {
            let mut d = String::new();
            for &(x, y) in part {
                let _ = write!(d, "{:.1},{:.1} ", sx(x), sy(y));
            }
            let _ = write!(
                s,
                "<polyline points=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>"
            );
        }
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" fill=\"{colour}\">{}</text>",
            ml + 8.0,
            mt + 14.0 + 14.0 * i as f64,
            esc(label)
        );
    }
    s.push_str("</svg>");
    s
}

/// Tick values at round numbers (1, 2 or 5 × 10^k apart) covering `lo..=hi`, about `n`.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn format_num(v: f64) -> String {
    // Round tick values print without trailing zeros: 0.5, 2, 150.
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Writes the report.
pub fn write_html(path: &Path, r: &ReportInput) -> Result<()> {
    let html = render(r)?;
    std::fs::write(path, html).map_err(|e| Error::io(path, e))
}

/// The report as one HTML string.
pub fn render(r: &ReportInput) -> Result<String> {
    // The view: the walk's bounding box plus 5 m. With a map, the filter and the waypoints
    // set it, cropped to the map: a drifting step-and-heading path must not shrink the
    // plan into a corner. Without one, every trajectory.
    let on_map: Vec<(f64, f64)> = r
        .filter
        .iter()
        .map(|p| (p.1, p.2))
        .chain(r.waypoints.iter().map(|w| (w.x, w.y)))
        .chain(
            r.shs
                .iter()
                .filter(|_| r.map.is_none() || r.filter.is_empty())
                .map(|p| (p.1, p.2)),
        )
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &on_map {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 10.0, 0.0, 10.0);
        if let Some(m) = r.map {
            let (gw, gh) = m.grid.size_m();
            (x0, x1, y0, y1) = (
                m.grid.origin[0],
                m.grid.origin[0] + gw,
                m.grid.origin[1],
                m.grid.origin[1] + gh,
            );
        }
    }
    let (mut vx0, mut vx1, mut vy0, mut vy1) = (x0 - 5.0, x1 + 5.0, y0 - 5.0, y1 + 5.0);
    if let Some(m) = r.map {
        let (gw, gh) = m.grid.size_m();
        let (ox, oy) = (m.grid.origin[0], m.grid.origin[1]);
        vx0 = vx0.max(ox);
        vx1 = vx1.min(ox + gw);
        vy0 = vy0.max(oy);
        vy1 = vy1.min(oy + gh);
        if vx1 - vx0 < 1.0 || vy1 - vy0 < 1.0 {
            (vx0, vx1, vy0, vy1) = (ox, ox + gw, oy, oy + gh);
        }
    }
    // SVG y grows down: map y ↦ −y.
    let view = format!("{vx0:.2} {:.2} {:.2} {:.2}", -vy1, vx1 - vx0, vy1 - vy0);
    let line = |pts: &[(f64, f64, f64)], colour: &str, width: f64, dash: &str| {
        let mut d = String::new();
        for p in pts {
            let _ = write!(d, "{:.2},{:.2} ", p.1, -p.2);
        }
        format!(
            "<polyline points=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width}\" stroke-dasharray=\"{dash}\" vector-effect=\"non-scaling-stroke\"/>"
        )
    };
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"floor\" viewBox=\"{view}\" width=\"900\" height=\"{:.0}\">",
        (900.0 * (vy1 - vy0) / (vx1 - vx0)).clamp(200.0, 1400.0),
    );
    match r.map {
        Some(m) => {
            let (gw, gh) = m.grid.size_m();
            let (ox, oy) = (m.grid.origin[0], m.grid.origin[1]);
            let _ = write!(
                svg,
                "<image href=\"{}\" x=\"{ox:.3}\" y=\"{:.3}\" width=\"{gw:.3}\" height=\"{gh:.3}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\"/>",
                floor_png(m)?,
                -(oy + gh)
            );
        }
        None => {
            // A blank metric grid, lines at round metres, labelled.
            let _ = write!(
                svg,
                "<rect x=\"{vx0:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#fff\"/>",
                -vy1,
                vx1 - vx0,
                vy1 - vy0
            );
            let fs = (vx1 - vx0) / 70.0;
            for x in nice_ticks(vx0, vx1, 8) {
                let _ = write!(
                    svg,
                    "<line x1=\"{x:.2}\" x2=\"{x:.2}\" y1=\"{:.2}\" y2=\"{:.2}\" stroke=\"#ddd\" vector-effect=\"non-scaling-stroke\"/>\
                     <text x=\"{x:.2}\" y=\"{:.2}\" font-size=\"{fs:.2}\" fill=\"#888\">{} m</text>",
                    -vy1,
                    -vy0,
                    -vy0 - fs * 0.3,
                    format_num(x)
                );
            }
            for y in nice_ticks(vy0, vy1, 8) {
                let _ = write!(
                    svg,
                    "<line x1=\"{vx0:.2}\" x2=\"{vx1:.2}\" y1=\"{:.2}\" y2=\"{:.2}\" stroke=\"#ddd\" vector-effect=\"non-scaling-stroke\"/>\
                     <text x=\"{:.2}\" y=\"{:.2}\" font-size=\"{fs:.2}\" fill=\"#888\">{} m</text>",
                    -y,
                    -y,
                    vx0 + fs * 0.3,
                    -y - fs * 0.3,
                    format_num(y)
                );
            }
        }
    }
    svg.push_str(&line(&r.shs, "#888", 1.5, "4 3"));
    if let Some(s) = &r.smoothed {
        svg.push_str(&line(s, "#2ca02c", 1.5, ""));
    }
    svg.push_str(&line(&r.filter, "#1f77b4", 2.0, ""));
    let rad = ((vx1 - vx0) / 250.0).max(0.03);
    for w in r.waypoints {
        let _ = write!(
            svg,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"#d62728\"><title>waypoint at {:.1} s</title></circle>",
            w.x,
            -w.y,
            rad * 1.5,
            w.t - r.t0
        );
    }
    for (t, k, x, y) in &r.events {
        let _ = write!(
            svg,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#ff7f0e\"><title>{} at {:.2} s</title></rect>",
            x - rad * 2.0,
            -y - rad * 2.0,
            rad * 4.0,
            rad * 4.0,
            esc(k),
            t - r.t0
        );
    }
    let _ = write!(
        svg,
        "<g id=\"cloud\" fill=\"#9467bd\" fill-opacity=\"0.5\"></g>\
         <circle id=\"now\" r=\"{:.2}\" fill=\"none\" stroke=\"#000\" stroke-width=\"2\" vector-effect=\"non-scaling-stroke\"/></svg>",
        rad * 3.0
    );
    // The data the slider needs.
    let snaps: Vec<Vec<[f64; 2]>> = r
        .snapshots
        .iter()
        .map(|s| {
            s.iter()
                .map(|p| {
                    [
                        (p[0] as f64 * 100.0).round() / 100.0,
                        (p[1] as f64 * 100.0).round() / 100.0,
                    ]
                })
                .collect()
        })
        .collect();
    // The slider walks the filter's steps, or the step-and-heading path without a map.
    let slider_track = if r.filter.is_empty() {
        &r.shs
    } else {
        &r.filter
    };
    let track: Vec<[f64; 3]> = slider_track
        .iter()
        .skip(1)
        .map(|p| {
            [
                ((p.0 - r.t0) * 1000.0).round() / 1000.0,
                (p.1 * 100.0).round() / 100.0,
                (p.2 * 100.0).round() / 100.0,
            ]
        })
        .collect();
    let data = serde_json::json!({
        "snapshots": snaps,
        "track": track,
        "dot": rad,
        "cloud": !r.snapshots.is_empty(),
    });
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>body{{font-family:sans-serif;margin:20px;max-width:1000px}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}th{{background:#f0f0f0}}\
         .legend span{{margin-right:14px}}code{{font-size:12px;word-break:break-all}}</style></head><body>\
         <h1>{}</h1><table>",
        esc(&r.title),
        esc(&r.title)
    );
    for (k, v) in &r.header {
        let _ = write!(
            html,
            "<tr><th style=\"text-align:left\">{}</th><td style=\"text-align:left\"><code>{}</code></td></tr>",
            esc(k),
            esc(v)
        );
    }
    html.push_str("</table>");
    if !r.settings.is_empty() {
        html.push_str("<h3>Settings</h3><table><tr><th style=\"text-align:left\">setting</th><th style=\"text-align:left\">value</th></tr>");
        for (k, v) in &r.settings {
            let _ = write!(
                html,
                "<tr><td style=\"text-align:left\"><code>{}</code></td><td style=\"text-align:left\">{}</td></tr>",
                esc(k),
                esc(v)
            );
        }
        html.push_str("</table>");
    }
    if r.map.is_some() {
        html.push_str("<h2>Trajectory on the floor plan</h2><p class=\"legend\">\
        <span style=\"color:#1f77b4\">━ particle filter</span><span style=\"color:#2ca02c\">━ smoothed</span>\
        <span style=\"color:#888\">┅ step-and-heading (no map)</span><span style=\"color:#d62728\">● waypoints</span>\
        <span style=\"color:#ff7f0e\">■ events</span><span style=\"color:#9467bd\">● particles at the step</span></p>");
    } else {
        html.push_str("<h2>Trajectory (no map: step-and-heading, metres)</h2><p class=\"legend\">\
        <span style=\"color:#888\">┅ step-and-heading</span><span style=\"color:#d62728\">● waypoints</span>\
        <span style=\"color:#ff7f0e\">■ events</span></p>");
    }
    let n = track.len().max(1);
    let _ = write!(
        html,
        "<p><input type=\"range\" id=\"step\" min=\"0\" max=\"{}\" value=\"0\" style=\"width:600px\"> <span id=\"info\"></span></p>{svg}",
        n - 1
    );
    if !r.tables.is_empty() {
        html.push_str("<h2>Errors at the waypoints (m)</h2><table><tr><th>trajectory</th><th>n</th><th>mean</th><th>median</th><th>p75</th><th>p90</th><th>max</th></tr>");
        for (k, s) in &r.tables {
            let _ = write!(
                html,
                "<tr><th>{}</th><td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td></tr>",
                esc(k),
                s.n,
                crate::eval::Num(s.mean),
                crate::eval::Num(s.median),
                crate::eval::Num(s.p75),
                crate::eval::Num(s.p90),
                crate::eval::Num(s.max)
            );
        }
        html.push_str("</table>");
        let colours = ["#888", "#1f77b4", "#2ca02c"];
        let cdf: Vec<Series> = r
            .cdf
            .iter()
            .enumerate()
            .map(|(i, (k, e))| {
                let mut e = e.clone();
                e.sort_by(f64::total_cmp);
                let n = e.len().max(1) as f64;
                (
                    k.clone(),
                    colours[i % 3].to_string(),
                    e.iter()
                        .enumerate()
                        .map(|(j, &v)| (v, (j + 1) as f64 / n))
                        .collect(),
                )
            })
            .collect();
        html.push_str("<h3>Error CDF</h3>");
        html.push_str(&line_chart(
            700.0,
            300.0,
            &cdf,
            &[],
            "error (m)",
            "fraction of waypoints",
        ));
    }
    let _ = write!(
        html,
        "<h2>Step detection, {:.1}–{:.1} s (the detector's stages)</h2>",
        r.step_window_s.0, r.step_window_s.1
    );
    // The drawing without its XML prolog, inline.
    let stages = r
        .step_stages
        .find("<svg")
        .map(|i| &r.step_stages[i..])
        .unwrap_or("");
    html.push_str("<div style=\"max-width:100%;overflow-x:auto\">");
    html.push_str(stages);
    html.push_str("</div><h2>Attitude</h2>");
    html.push_str(&line_chart(
        900.0,
        300.0,
        &r.attitude,
        &[],
        "time since the first sample (s)",
        "degrees",
    ));
    if let Some((series, summary)) = &r.attitude_error {
        let _ = write!(
            html,
            "<h3>Attitude error against the reference</h3><p>{}</p>",
            esc(summary)
        );
        html.push_str(&line_chart(
            900.0,
            250.0,
            series,
            &[],
            "time since the first sample (s)",
            "degrees",
        ));
    }
    let _ = write!(
        html,
        "<script id=\"data\" type=\"application/json\">{}</script><script>\n{}\n</script></body></html>\n",
        serde_json::to_string(&data)
            .expect("json")
            .replace("</", "<\\/"),
        SCRIPT
    );
    Ok(html)
}

const SCRIPT: &str = r#"
(function () {
  var data = JSON.parse(document.getElementById('data').textContent);
  var slider = document.getElementById('step');
  var cloud = document.getElementById('cloud');
  var now = document.getElementById('now');
  var info = document.getElementById('info');
  var NS = 'http://www.w3.org/2000/svg';
  function show(i) {
    while (cloud.firstChild) { cloud.removeChild(cloud.firstChild); }
    var s = data.snapshots[i] || [];
    for (var k = 0; k < s.length; k++) {
      var c = document.createElementNS(NS, 'circle');
      c.setAttribute('cx', s[k][0]);
      c.setAttribute('cy', -s[k][1]);
      c.setAttribute('r', data.dot);
      cloud.appendChild(c);
    }
    var p = data.track[i];
    if (p) {
      now.setAttribute('cx', p[1]);
      now.setAttribute('cy', -p[2]);
      info.textContent = 'step ' + (i + 1) + ' of ' + data.track.length + ', ' + p[0].toFixed(1) + ' s since the first sample' + (data.cloud ? ', ' + s.length + ' particles shown' : '');
    }
    return s.length;
  }
  slider.addEventListener('input', function () { show(parseInt(slider.value, 10)); });
  show(0);
  if (location.hash === '#selftest') {
    var mid = Math.floor(data.track.length / 2);
    slider.value = mid;
    slider.dispatchEvent(new Event('input'));
    var shown = cloud.childNodes.length;
    var ok = data.track.length > 1 && (shown > 0 || !data.cloud);
    document.title = (ok ? 'selftest ok ' : 'selftest failed ') + shown + ' particles at step ' + mid;
  }
})();
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fall_on_round_numbers() {
        assert_eq!(nice_ticks(0.3, 9.7, 5), vec![2.0, 4.0, 6.0, 8.0]);
        assert_eq!(nice_ticks(-13.0, 117.0, 6), vec![0.0, 50.0, 100.0]);
        assert_eq!(
            nice_ticks(1574571773.2, 1574571815.0, 5).first(),
            Some(&1574571780.0)
        );
        assert_eq!(format_num(0.5), "0.5");
        assert_eq!(format_num(150.0), "150");
        assert_eq!(format_num(-0.0), "0");
    }
}
