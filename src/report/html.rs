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
    pub map: &'a FloorMap,
    /// (t, x, y) per step.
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
    /// Attitude over time: yaw, pitch, roll in degrees.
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
    .map_err(|e| Error::Usage(format!("cannot encode the floor plan: {e}")))?;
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
    for k in 0..=4 {
        let (fx, fy) = (
            x0 + (x1 - x0) * k as f64 / 4.0,
            y0 + (y1 - y0) * k as f64 / 4.0,
        );
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">{}</text>",
            sx(fx),
            h - mb + 14.0,
            format_num(fx),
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

fn format_num(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// Writes the report.
pub fn write_html(path: &Path, r: &ReportInput) -> Result<()> {
    let html = render(r)?;
    std::fs::write(path, html).map_err(|e| Error::io(path, e))
}

/// The report as one HTML string.
pub fn render(r: &ReportInput) -> Result<String> {
    let map = r.map;
    let (gw, gh) = map.grid.size_m();
    let (ox, oy) = (map.grid.origin[0], map.grid.origin[1]);
    // The view: the walk's bounding box plus 5 m.
    let all = r
        .filter
        .iter()
        .chain(&r.shs)
        .map(|p| (p.1, p.2))
        .chain(r.waypoints.iter().map(|w| (w.x, w.y)));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (ox, ox + gw, oy, oy + gh);
    }
    let (vx0, vx1, vy0, vy1) = (x0 - 5.0, x1 + 5.0, y0 - 5.0, y1 + 5.0);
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
        "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"floor\" viewBox=\"{view}\" width=\"900\" height=\"{:.0}\">\
         <image href=\"{}\" x=\"{ox:.3}\" y=\"{:.3}\" width=\"{gw:.3}\" height=\"{gh:.3}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\"/>",
        (900.0 * (vy1 - vy0) / (vx1 - vx0)).clamp(200.0, 1400.0),
        floor_png(map)?,
        -(oy + gh)
    );
    svg.push_str(&line(&r.shs, "#888", 1.5, "4 3"));
    if let Some(s) = &r.smoothed {
        svg.push_str(&line(s, "#2ca02c", 1.5, ""));
    }
    svg.push_str(&line(&r.filter, "#1f77b4", 2.0, ""));
    let rad = ((vx1 - vx0) / 250.0).max(0.15);
    for w in r.waypoints {
        let _ = write!(
            svg,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"#d62728\"><title>waypoint t = {:.2} s</title></circle>",
            w.x,
            -w.y,
            rad * 1.5,
            w.t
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
            t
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
    let track: Vec<[f64; 3]> = r
        .filter
        .iter()
        .skip(1)
        .map(|p| {
            [
                (p.0 * 1000.0).round() / 1000.0,
                (p.1 * 100.0).round() / 100.0,
                (p.2 * 100.0).round() / 100.0,
            ]
        })
        .collect();
    let data = serde_json::json!({ "snapshots": snaps, "track": track, "dot": rad });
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
    html.push_str("</table><h2>Trajectory on the floor plan</h2><p class=\"legend\">\
        <span style=\"color:#1f77b4\">━ particle filter</span><span style=\"color:#2ca02c\">━ smoothed</span>\
        <span style=\"color:#888\">┅ step-and-heading (no map)</span><span style=\"color:#d62728\">● waypoints</span>\
        <span style=\"color:#ff7f0e\">■ events</span><span style=\"color:#9467bd\">● particles at the step</span></p>");
    let n = r.snapshots.len().max(1);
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
                s.mean,
                s.median,
                s.p75,
                s.p90,
                s.max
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
      info.textContent = 'step ' + (i + 1) + ' of ' + data.track.length + ', t = ' + p[0].toFixed(2) + ' s, ' + s.length + ' particles shown';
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
    document.title = (shown > 0 && data.track.length > 1 ? 'selftest ok ' : 'selftest failed ') + shown + ' particles at step ' + mid;
  }
})();
"#;
