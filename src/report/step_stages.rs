//! The step detector's stages for one recording and a time window, like thesis Fig. 3-1:
//! (1) the accelerometer magnitude and its low-passed version with the walking periods,
//! (2) the signal the peak picker works on with detected and true steps,
//! (3) the picker's score against its threshold.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::steps::detector::Trace;

/// The step detector's stages over a window of `rec` (seconds since its first sample;
/// default: 12 s from 2 s before the first true or detected step) with the detected and
/// the true steps (debounced at `debounce_s`), to SVG; `title` comes first in the heading.
pub fn plot_recording_steps(
    path: &Path,
    rec: &crate::Recording,
    settings: &crate::steps::DetectorSettings,
    debounce_s: f64,
    window: Option<(f64, f64)>,
    title: &str,
) -> Result<()> {
    let acc = rec.require(crate::SensorKind::Accelerometer)?;
    let mut d = crate::steps::StepDetector::new(settings.clone())?.with_trace();
    let mut steps = Vec::new();
    for (t, r) in acc.rows() {
        d.push(t, [r[0], r[1], r[2]], &mut steps);
    }
    d.finish(&mut steps);
    let trace = d.take_trace().expect("trace was requested");
    let det: Vec<f64> = steps.iter().map(|s| s.t).collect();
    let truth = rec
        .truth
        .steps
        .as_deref()
        .map(|t| crate::eval::steps::debounce(t, debounce_s));
    let origin = acc.t[0];
    let window = match window {
        Some((s, e)) => (origin + s, origin + e),
        None => {
            let first = truth
                .as_ref()
                .and_then(|t| t.first().copied())
                .or(det.first().copied())
                .unwrap_or(origin);
            let s = (first - 2.0).max(origin);
            (s, s + 12.0)
        }
    };
    let title = format!(
        "{title} ({} detected, {} true)",
        det.len(),
        truth.as_ref().map_or(0, Vec::len)
    );
    plot_step_stages(path, &title, &trace, &det, truth.as_deref(), window, origin)
}

/// Draws the stages of `trace` within `[t0, t1]` (s, the recording's clock) to an SVG file.
/// `detected` and `truth` are step instants; `t_origin` is subtracted from all times so the
/// axis reads seconds since the recording's start.
pub fn plot_step_stages(
    path: &Path,
    title: &str,
    trace: &Trace,
    detected: &[f64],
    truth: Option<&[f64]>,
    window: (f64, f64),
    t_origin: f64,
) -> Result<()> {
    super::check_svg_path(path)?;
    let root = SVGBackend::new(path, (1400, 1000)).into_drawing_area();
    draw(root, path, title, trace, detected, truth, window, t_origin)
}

/// The same drawing as an SVG string (for the HTML report), `size` in pixels.
#[allow(clippy::too_many_arguments)]
pub fn step_stages_svg(
    size: (u32, u32),
    title: &str,
    trace: &Trace,
    detected: &[f64],
    truth: Option<&[f64]>,
    window: (f64, f64),
    t_origin: f64,
) -> Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        draw(
            root,
            Path::new("report"),
            title,
            trace,
            detected,
            truth,
            window,
            t_origin,
        )?;
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    path: &Path,
    title: &str,
    trace: &Trace,
    detected: &[f64],
    truth: Option<&[f64]>,
    window: (f64, f64),
    t_origin: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    let (t0, t1) = window;
    if t1 <= t0 {
        return Err(Error::Settings(format!("empty plot window {t0}..{t1}")));
    }
    let x0 = t0 - t_origin;
    let x1 = t1 - t_origin;
    let inside = |t: f64| t >= t0 && t <= t1;
    let front: Vec<usize> = (0..trace.t.len()).filter(|&i| inside(trace.t[i])).collect();
    if front.is_empty() {
        return Err(Error::Settings(format!(
            "no samples in the plot window {x0:.1}..{x1:.1} s"
        )));
    }
    // The picker's signal lags by the filter; drawn moved back by the same shift as the
    // step instants, its peaks sit on the steps.
    let sh = trace.shift_s;
    let picker: Vec<_> = trace.picker.iter().filter(|r| inside(r.t - sh)).collect();
    let range = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        if lo.is_finite() && hi > lo {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        } else {
            (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0)
        }
    };

    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| fail(&e))?;
    let panels = root.split_evenly((3, 1));
    let det_color = RGBColor(214, 39, 40);
    let true_color = RGBColor(44, 160, 44);

    // (1) magnitude, filtered, walking.
    let (lo, hi) = range(
        &mut front
            .iter()
            .flat_map(|&i| [trace.magnitude[i], trace.filtered[i]]),
    );
    let mut c = ChartBuilder::on(&panels[0])
        .margin(12)
        .caption(
            "1. |a| resampled, low-passed; shaded: walking",
            ("sans-serif", 17),
        )
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, lo..hi)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .y_desc("m/s²")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    let dt = front
        .windows(2)
        .map(|w| trace.t[w[1]] - trace.t[w[0]])
        .next()
        .unwrap_or(0.01);
    c.draw_series(front.iter().filter(|&&i| trace.walking[i]).map(|&i| {
        let x = trace.t[i] - t_origin;
        Rectangle::new([(x, lo), (x + dt, hi)], RGBColor(255, 236, 179).filled())
    }))
    .map_err(|e| fail(&e))?;
    c.draw_series(LineSeries::new(
        front
            .iter()
            .map(|&i| (trace.t[i] - t_origin, trace.magnitude[i])),
        RGBColor(150, 150, 150).stroke_width(1),
    ))
    .map_err(|e| fail(&e))?
    .label("|a|")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RGBColor(150, 150, 150)));
    c.draw_series(LineSeries::new(
        front
            .iter()
            .map(|&i| (trace.t[i] - t_origin, trace.filtered[i])),
        BLUE.stroke_width(2),
    ))
    .map_err(|e| fail(&e))?
    .label("low-passed")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLUE));
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;

    // (2) the picker's signal with steps.
    let (lo, hi) = range(&mut picker.iter().map(|r| r.smoothed));
    let mut c = ChartBuilder::on(&panels[1])
        .margin(12)
        .caption(
            format!(
                "2. peak picker's signal (moved back {sh:.2} s); red: detected steps, green: true steps"
            ),
            ("sans-serif", 17),
        )
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, lo..hi)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .y_desc("m/s²")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    if let Some(tr) = truth {
        c.draw_series(tr.iter().filter(|&&t| inside(t)).map(|&t| {
            let x = t - t_origin;
            PathElement::new([(x, lo), (x, hi)], true_color.stroke_width(2))
        }))
        .map_err(|e| fail(&e))?
        .label("true step")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], true_color));
    }
    c.draw_series(LineSeries::new(
        picker.iter().map(|r| (r.t - sh - t_origin, r.smoothed)),
        BLUE.stroke_width(2),
    ))
    .map_err(|e| fail(&e))?;
    // Mark each step at the value the picker saw at its peak.
    let at = |t: f64| {
        let i = picker.partition_point(|r| r.t - sh < t);
        picker
            .get(i.min(picker.len().saturating_sub(1)))
            .map_or(lo, |r| r.smoothed)
    };
    c.draw_series(
        detected
            .iter()
            .filter(|&&t| inside(t))
            .map(|&t| Circle::new((t - t_origin, at(t)), 6, det_color.filled())),
    )
    .map_err(|e| fail(&e))?
    .label("detected step")
    .legend(move |(x, y)| Circle::new((x + 9, y), 5, det_color.filled()));
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;

    // (3) score and threshold.
    let (lo, hi) = range(&mut picker.iter().flat_map(|r| [r.score, r.threshold]));
    let mut c = ChartBuilder::on(&panels[2])
        .margin(12)
        .caption(
            "3. score (salvi: mean difference; periodic: prominence) and its threshold",
            ("sans-serif", 17),
        )
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, lo..hi)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .x_desc("time since the recording's start (s)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    c.draw_series(LineSeries::new(
        picker
            .iter()
            .filter(|r| r.score.is_finite())
            .map(|r| (r.t - sh - t_origin, r.score)),
        RGBColor(31, 119, 180).stroke_width(1),
    ))
    .map_err(|e| fail(&e))?
    .label("score")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RGBColor(31, 119, 180)));
    c.draw_series(LineSeries::new(
        picker
            .iter()
            .filter(|r| r.threshold.is_finite())
            .map(|r| (r.t - sh - t_origin, r.threshold)),
        RGBColor(255, 127, 14).stroke_width(2),
    ))
    .map_err(|e| fail(&e))?
    .label("threshold")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RGBColor(255, 127, 14)));
    c.draw_series(
        picker
            .iter()
            .filter(|r| r.candidate && r.score.is_finite())
            .map(|r| Circle::new((r.t - sh - t_origin, r.score), 3, det_color.filled())),
    )
    .map_err(|e| fail(&e))?
    .label("candidate / accepted peak")
    .legend(move |(x, y)| Circle::new((x + 9, y), 3, det_color.filled()));
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
