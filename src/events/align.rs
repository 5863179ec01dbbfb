//! Clock alignment of two devices worn by one walker: the offset between the phone's and
//! the watch's clocks from their acceleration magnitudes. Coarse: the cross-correlation of
//! the two activity envelopes (moving std over 1 s), which rise and fall together at every
//! start and stop, over ±`max_lag_s`; fine: the cross-correlation of the magnitudes
//! themselves (the step bounce both feel) within ±1.5 s of it, refined by a parabola
//! through the peak. That needs 30 s of overlap; shorter recordings (8-30 s, e.g. a
//! timed up-and-go test) are aligned by [`estimate_short`] on the magnitudes of both the
//! acceleration and the rotation rate.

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

/// Where the parabola through three equally spaced values peaks, from the middle one, in
/// samples (within ±0.5; 0 when they do not bend down).
fn parabolic_peak(c0: f64, c1: f64, c2: f64) -> f64 {
    let denom = c0 - 2.0 * c1 + c2;
    if denom < 0.0 {
        (0.5 * (c0 - c2) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// Half the window of [`estimate_short`]'s coarse scale, samples (0.5 s at [`FS`]).
const COARSE_HALF: usize = 12;

/// The centred mean over `2·half + 1` samples (fewer at the ends: no padding, so the ends
/// of the two recordings, which lie at different times, add nothing to the correlation).
fn centred_mean(x: &[f64], half: usize) -> Vec<f64> {
    let mut cum = Vec::with_capacity(x.len() + 1);
    cum.push(0.0);
    for v in x {
        cum.push(cum.last().unwrap() + v);
    }
    (0..x.len())
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            (cum[hi] - cum[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// The least overlap [`estimate_short`] works with, s.
pub const MIN_SHORT_S: f64 = 8.0;

/// Aligns short recordings (at least [`MIN_SHORT_S`]): the offset within ±`max_lag_s`
/// (at most 3 s) that maximises the sum of the normalised correlations of |a| and |ω|
/// (50 Hz), each at two scales (a 3-sample and a 0.5 s centred mean), refined by a
/// parabola through the peak. On the sp-sw-har executions (12 s, phone in a pocket, watch
/// on a wrist) it lands within 50 ms of the offset on three quarters of them and within
/// 100 ms on 85 % (the fine scale alone: 71 % and 82 %; the coarse scale keeps the peak off
/// a neighbouring step): the devices' motions share the standing up, the steps and the
/// sitting down, but a thigh and a wrist move differently in between.
pub fn estimate_short(
    phone: (&Stream, &Stream),
    watch: (&Stream, &Stream),
    max_lag_s: f64,
) -> Option<Offset> {
    // Each magnitude at two scales: a 3-sample mean (the steps' detail, for the fine peak)
    // and a 0.5 s mean (the rise, the turns and the sitting, which do not repeat at the
    // step period: they keep the peak off a neighbouring step).
    let feature = |s: &Stream| {
        let (t0, m) = magnitudes(s);
        let (mut fine, mut coarse) = (centred_mean(&m, 1), centred_mean(&m, COARSE_HALF));
        normalise(&mut fine);
        normalise(&mut coarse);
        (t0, fine, coarse)
    };
    let (tpa, pa, pa2) = feature(phone.0);
    let (tpg, pg, pg2) = feature(phone.1);
    let (twa, wa, wa2) = feature(watch.0);
    let (twg, wg, wg2) = feature(watch.1);
    if (pa.len().min(wa.len()) as f64) < MIN_SHORT_S * FS {
        return None;
    }
    // Each pair's lag such that p[i] matches w[i + lag], on the accelerometer's grids; the
    // gyroscope grids start elsewhere, by a whole or part sample: their lag is shifted so.
    let base = ((tpa - twa) * FS).round() as i64;
    let gyro_shift = ((tpg - tpa) - (twg - twa)) * FS;
    let span = (max_lag_s.min(3.0) * FS) as i64;
    let score = |lag: i64| {
        let lg = lag + gyro_shift.round() as i64;
        corr(&pa, &wa, lag) + corr(&pg, &wg, lg) + corr(&pa2, &wa2, lag) + corr(&pg2, &wg2, lg)
    };
    let best = (base - span..=base + span).max_by(|&a, &b| score(a).total_cmp(&score(b)))?;
    let (c0, c1, c2) = (score(best - 1), score(best), score(best + 1));
    let lag = best as f64 + parabolic_peak(c0, c1, c2);
    Some(Offset {
        offset_s: twa + lag / FS - tpa,
        confidence: (0.25 * c1).clamp(0.0, 1.0),
    })
}

/// How much of each device's recording [`estimate_auto`] looks at, s: the first ten
/// minutes hold hundreds of steps and starts and stops, enough for a millisecond-level
/// alignment, and a file of any length is aligned in bounded memory and time (a streaming
/// reader reads just these minutes first). A watch whose clock drifts is aligned at the
/// start.
pub const ALIGN_WINDOW_S: f64 = 600.0;

/// The first `secs` of `s` (from its first sample).
pub fn head(s: &Stream, secs: f64) -> std::borrow::Cow<'_, Stream> {
    match s.t.first() {
        Some(&t0) if s.t.last().is_some_and(|&t| t - t0 > secs) => {
            let n = s.t.partition_point(|&t| t - t0 <= secs);
            let mut c = Stream::new(
                s.kind,
                &s.columns.iter().map(|c| c.as_str()).collect::<Vec<_>>(),
            );
            for (t, v) in s.rows().take(n) {
                c.push(t, v);
            }
            std::borrow::Cow::Owned(c)
        }
        _ => std::borrow::Cow::Borrowed(s),
    }
}

/// The watch's clock offset from the first [`ALIGN_WINDOW_S`] of each device: [`estimate`]
/// on the accelerations, else (under 30 s of overlap) [`estimate_short`] on the
/// accelerations and rotation rates; `None` when neither can tell.
pub fn estimate_auto(
    phone: (&Stream, Option<&Stream>),
    watch: (&Stream, Option<&Stream>),
    max_lag_s: f64,
) -> Option<Offset> {
    let w = ALIGN_WINDOW_S;
    let (pa, wa) = (head(phone.0, w), head(watch.0, w));
    estimate(&pa, &wa, max_lag_s).or_else(|| {
        let pg = head(phone.1?, w);
        let wg = head(watch.1?, w);
        estimate_short((&pa, &pg), (&wa, &wg), max_lag_s)
    })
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
    let lag = fine as f64 + parabolic_peak(c0, c1, c2);
    // Sample i of the phone is at tp + i/FS (phone clock); sample i + lag of the watch at
    // tw + (i + lag)/FS (watch clock): the offset is their difference.
    let offset_s = tw + lag / FS - tp;
    Some(Offset {
        offset_s,
        confidence: c1.clamp(0.0, 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::SensorKind;

    /// 12 s of an up-and-go (rise, steps, sit) seen by two devices whose clocks differ
    /// by `offset` (watch = phone + offset), each with its own motion on top.
    fn pair(offset: f64) -> [Stream; 4] {
        let motion = |t: f64| {
            let rise = (-((t - 1.5) / 0.4).powi(2)).exp() * 4.0;
            let sit = (-((t - 10.5) / 0.3).powi(2)).exp() * 6.0;
            let walk = if (2.5..9.5).contains(&t) {
                2.0 * (std::f64::consts::TAU * 1.8 * t).sin().max(0.0).powi(4)
            } else {
                0.0
            };
            rise + sit + walk
        };
        let mut s = [
            Stream::xyz(SensorKind::Accelerometer),
            Stream::xyz(SensorKind::Gyroscope),
            Stream::xyz(SensorKind::Accelerometer),
            Stream::xyz(SensorKind::Gyroscope),
        ];
        for i in 0..1200 {
            let t = 1000.0 + i as f64 * 0.01;
            let m = motion(t - 1000.0);
            // The wrist adds its own swing; the clocks differ.
            let swing = 0.5 * (std::f64::consts::TAU * 0.9 * t).sin();
            s[0].push(t, &[0.0, 0.0, 9.81 + m]);
            s[1].push(t, &[0.0, 0.0, 0.3 * m]);
            s[2].push(t + offset, &[0.0, 9.81 + m + swing, 0.0]);
            s[3].push(t + offset, &[0.3 * m + swing, 0.0, 0.0]);
        }
        s
    }

    #[test]
    fn the_head_is_the_first_minutes_from_the_first_sample() {
        let mut s = Stream::xyz(SensorKind::Accelerometer);
        for i in 0..1000 {
            s.push(50.0 + i as f64, &[i as f64, 0.0, 0.0]);
        }
        let h = head(&s, ALIGN_WINDOW_S);
        assert_eq!(h.len(), 601);
        assert_eq!(h.t[600], 650.0);
        assert_eq!(h.row(600)[0], 600.0);
        assert!(matches!(
            head(&h, ALIGN_WINDOW_S),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn short_recordings_align_on_their_shared_motions() {
        for offset in [-2.0, -0.7, 0.0, 0.4, 1.5] {
            let [pa, pg, wa, wg] = pair(offset);
            assert!(estimate(&pa, &wa, 10.0).is_none(), "under 30 s");
            let o = estimate_short((&pa, &pg), (&wa, &wg), 10.0).unwrap();
            assert!((o.offset_s - offset).abs() < 0.02, "{offset}: {o:?}");
        }
        // Under 8 s: none.
        let [pa, pg, wa, wg] = pair(0.3);
        let cut = |s: &Stream| {
            let mut c = Stream::xyz(s.kind);
            for (t, v) in s.rows().take(500) {
                c.push(t, v);
            }
            c
        };
        let (pa, pg, wa, wg) = (cut(&pa), cut(&pg), cut(&wa), cut(&wg));
        assert!(estimate_short((&pa, &pg), (&wa, &wg), 10.0).is_none());
    }
}
