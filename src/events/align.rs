//! Clock alignment of two devices worn by one walker: the offset between the phone's and
//! the watch's clocks from their acceleration magnitudes. Coarse: the cross-correlation of
//! the two activity envelopes (moving std over 1 s), which rise and fall together at every
//! start and stop, over ±`max_lag_s`; fine: the cross-correlation of the magnitudes
//! themselves (the step bounce both feel) within ±1.5 s of it, refined by a parabola
//! through the peak.

use crate::recording::Stream;
use crate::signal::moving::MovingStats;
use crate::signal::resample::Resampler;

/// The offset found: watch clock = phone clock + `offset_s`; `confidence` is the fine
/// peak's normalised correlation (0..1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Offset {
    pub offset_s: f64,
    pub confidence: f64,
}

const FS: f64 = 50.0;

fn magnitudes(s: &Stream) -> (f64, Vec<f64>) {
    let mut r = Resampler::<3>::new(FS);
    let mut out = Vec::new();
    for (t, v) in s.rows() {
        r.push(t, [v[0], v[1], v[2]], &mut out);
    }
    r.finish(&mut out);
    let t0 = out.first().map(|o| o.0).unwrap_or(0.0);
    (
        t0,
        out.iter()
            .map(|(_, a)| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt())
            .collect(),
    )
}

fn normalise(x: &mut [f64]) {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n)
        .sqrt()
        .max(1e-12);
    for v in x {
        *v = (*v - m) / sd;
    }
}

/// Normalised correlation of `a[i]` with `b[i + lag]`.
fn corr(a: &[f64], b: &[f64], lag: i64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (i, &x) in a.iter().enumerate() {
        let j = i as i64 + lag;
        if j >= 0 && (j as usize) < b.len() {
            s += x * b[j as usize];
            n += 1;
        }
    }
    if n < 10 {
        f64::NEG_INFINITY
    } else {
        s / n as f64
    }
}

/// Estimates the watch's clock offset from the phone's, or None when the streams do not
/// overlap enough (under 30 s).
pub fn estimate(phone_acc: &Stream, watch_acc: &Stream, max_lag_s: f64) -> Option<Offset> {
    let (tp, p) = magnitudes(phone_acc);
    let (tw, w) = magnitudes(watch_acc);
    if (p.len().min(w.len()) as f64) < 30.0 * FS {
        return None;
    }
    let envelope = |x: &[f64]| {
        let mut m = MovingStats::new(FS as usize);
        let mut e: Vec<f64> = x
            .iter()
            .map(|&v| m.push(v).map(|s| s.1).unwrap_or(0.0))
            .collect();
        normalise(&mut e);
        e
    };
    let (ep, ew) = (envelope(&p), envelope(&w));
    // Lag in samples such that p[i] matches w[i + lag]; the clocks' starts differ by
    // tw − tp, which the lag absorbs.
    let base = ((tp - tw) * FS).round() as i64;
    let span = (max_lag_s * FS) as i64;
    let coarse = (base - span..=base + span)
        .max_by(|&a, &b| corr(&ep, &ew, a).total_cmp(&corr(&ep, &ew, b)))?;
    let (mut pm, mut wm) = (p.clone(), w.clone());
    normalise(&mut pm);
    normalise(&mut wm);
    // The magnitudes correlate at every step period too; with the cadence jittering and
    // pauses in between, only the true lag lines up all steps, so search ±1.5 s.
    let fine_span = (1.5 * FS) as i64;
    let fine = (coarse - fine_span..=coarse + fine_span)
        .max_by(|&a, &b| corr(&pm, &wm, a).total_cmp(&corr(&pm, &wm, b)))?;
    let (c0, c1, c2) = (
        corr(&pm, &wm, fine - 1),
        corr(&pm, &wm, fine),
        corr(&pm, &wm, fine + 1),
    );
    let denom = c0 - 2.0 * c1 + c2;
    let frac = if denom < 0.0 {
        (0.5 * (c0 - c2) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let lag = fine as f64 + frac;
    // Sample i of the phone is at tp + i/FS (phone clock); sample i + lag of the watch at
    // tw + (i + lag)/FS (watch clock): the offset is their difference.
    let offset_s = tw + lag / FS - tp;
    Some(Offset {
        offset_s,
        confidence: c1.clamp(0.0, 1.0),
    })
}
