//! Step-length models and fitting their constant K from walks of known length.
//!
//! - constant: `L = K`;
//! - Tian et al. (2016): `L = K · h · √F`, h the person's height (m), F the step frequency (Hz);
//! - power: `L = K · h · F^α`, Tian's form with the exponent fitted too. Within a walker step
//!   length grows with cadence faster than √F (the SLE walks of one person at slow, normal
//!   and fast speeds fit α ≈ 0.6–0.7), so a fixed √F makes slow steps too long and fast ones
//!   too short;
//! - Weinberg (2002): `L = K · (Amax − Amin)^¼`, the range of the acceleration magnitude
//!   within the step (m/s²).
//!
//! K is fitted by least squares on the total distance of each walk (van Ingen 2020 §4-2):
//! with `S_j = Σ_steps g(step)` the model's sum for walk j without K, minimising
//! `Σ_j (D_j − K S_j)²` gives `K = Σ D_j S_j / Σ S_j²`. For the power model α is found by a
//! golden-section search on the same residual, K in closed form at each α.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::steps::{DetectorSettings, KnownDistance, Step, detect_steps};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthModel {
    Constant,
    Tian,
    Weinberg,
    Power,
}

impl std::str::FromStr for LengthModel {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "constant" => Ok(LengthModel::Constant),
            "tian" => Ok(LengthModel::Tian),
            "weinberg" => Ok(LengthModel::Weinberg),
            "power" => Ok(LengthModel::Power),
            _ => Err(format!(
                "unknown step-length model '{s}'; use constant, tian, power or weinberg"
            )),
        }
    }
}

impl LengthModel {
    pub fn name(self) -> &'static str {
        match self {
            LengthModel::Constant => "constant",
            LengthModel::Tian => "tian",
            LengthModel::Weinberg => "weinberg",
            LengthModel::Power => "power",
        }
    }

    pub fn needs_height(self) -> bool {
        matches!(self, LengthModel::Tian | LengthModel::Power)
    }

    /// The model without K for each step. A step's length is the distance between two
    /// consecutive foot contacts, so the first step after a pause (no previous step, no
    /// frequency, no range within the step) has none: `None`. Counting it with a guessed
    /// cadence biases K fitted on short walks (one such step in 20 on a 15 m walk, 5 %).
    /// `alpha` is the power model's exponent (ignored by the others).
    pub fn terms(
        self,
        steps: &[Step],
        height_m: Option<f64>,
        alpha: f64,
    ) -> Result<Vec<Option<f64>>> {
        let h = self.height(height_m)?;
        Ok(steps.iter().map(|s| self.term(s, h, alpha)).collect())
    }

    /// The height the model uses: checked, 1 for models without one; an error when the
    /// model needs it and it is unknown.
    pub fn height(self, height_m: Option<f64>) -> Result<f64> {
        match (self.needs_height(), height_m) {
            (true, Some(h)) => crate::config::check_height(h),
            (true, None) => Err(Error::Settings(format!(
                "the {} model needs the person's height in metres, and neither the settings nor the recording state it",
                self.name()
            ))),
            (false, _) => Ok(1.0),
        }
    }

    /// The model without K for one step; `h` the height in metres and `alpha` the power
    /// model's exponent (each ignored by models that do not use it). `None` for the first
    /// step after a pause (see [`LengthModel::terms`]).
    pub fn term(self, s: &Step, h: f64, alpha: f64) -> Option<f64> {
        let f = s.frequency_hz?;
        Some(match self {
            LengthModel::Constant => 1.0,
            LengthModel::Tian => h * f.sqrt(),
            LengthModel::Power => h * f.powf(alpha),
            LengthModel::Weinberg => s.acc_range.max(0.0).powf(0.25),
        })
    }
}

/// A fitted step-length profile, saved as TOML and used with `--profile`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub model: LengthModel,
    /// The fitted constant (one for everybody).
    pub k: f64,
    /// The power model's fitted exponent α (`L = K·h·F^α`; 0.5 is Tian's).
    #[serde(default = "half", skip_serializing_if = "is_half")]
    pub alpha: f64,
    /// The person's height, m, when the profile is for one person.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// Walks the fit used.
    #[serde(default)]
    pub walks: usize,
    /// RMS of the distance residuals of the fit, m.
    #[serde(default)]
    pub residual_rms_m: f64,
    /// Mean absolute distance error of the fit, %.
    #[serde(default)]
    pub mean_abs_error_pct: f64,
    /// One K per person (`--per-person`), by the person's name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub per_person: BTreeMap<String, f64>,
}

fn half() -> f64 {
    0.5
}

fn is_half(a: &f64) -> bool {
    *a == 0.5
}

impl Profile {
    /// Reads a profile; K and α out of their bounds (what `[length]` allows) are an error
    /// that names the file: a hand-edited α of 50 would make every step absurd.
    pub fn load(path: &Path) -> Result<Profile> {
        let p: Profile = crate::config::load_toml(path, "step-length profile")?;
        let (lo, hi) = ALPHA_RANGE;
        let bad = |what: &str, v: f64, lo: f64, hi: f64| {
            Error::invalid(
                path,
                format!("the profile's {what} must lie between {lo} and {hi}; got {v}"),
            )
        };
        if !(p.k.is_finite() && (1e-3..=5.0).contains(&p.k)) {
            return Err(bad("k", p.k, 1e-3, 5.0));
        }
        if !(p.alpha.is_finite() && (lo..=hi).contains(&p.alpha)) {
            return Err(bad("alpha", p.alpha, lo, hi));
        }
        Ok(p)
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        crate::config::save_toml(path, "pdr step-length profile (pdr fit-steps)", self)
    }

    /// "model power, K = 0.2857, alpha = 0.637": what a table says of the profile.
    pub fn describe(&self) -> String {
        let alpha = if self.model == LengthModel::Power {
            format!(", alpha = {:.3}", self.alpha)
        } else {
            String::new()
        };
        format!("model {}, K = {:.4}{alpha}", self.model.name(), self.k)
    }

    /// K for a person: their own when the profile has one, else the global one.
    pub fn k_for(&self, person: Option<&str>) -> f64 {
        person
            .and_then(|p| self.per_person.get(p))
            .copied()
            .unwrap_or(self.k)
    }

    /// Fills `length_m` of every step. `height_m` overrides the profile's height.
    pub fn apply(
        &self,
        steps: &mut [Step],
        height_m: Option<f64>,
        person: Option<&str>,
    ) -> Result<()> {
        let l = self.for_walker(height_m, person)?;
        for s in steps {
            s.length_m = l.of(s);
        }
        Ok(())
    }

    /// The profile's model for one walker (`height_m` wins over the profile's height), for
    /// steps one at a time: what [`Self::apply`] gives each step.
    pub fn for_walker(&self, height_m: Option<f64>, person: Option<&str>) -> Result<StepLength> {
        Ok(StepLength {
            model: self.model,
            k: self.k_for(person),
            h: self.model.height(height_m.or(self.height_m))?,
            alpha: self.alpha,
        })
    }
}

/// A step-length model ready for one walker: `length_m = K · term` per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLength {
    pub model: LengthModel,
    pub k: f64,
    /// Height, m (1 for models that do not use it).
    pub h: f64,
    /// The power model's exponent.
    pub alpha: f64,
}

impl StepLength {
    /// The step's length, m; `None` for the first step after a pause.
    pub fn of(&self, s: &Step) -> Option<f64> {
        self.model.term(s, self.h, self.alpha).map(|g| self.k * g)
    }
}

/// One walk for fitting: what the models need of its steps (those with a frequency), the
/// walker's height (1 when unknown and not needed), its true distance, who walked it.
#[derive(Clone, Debug)]
pub struct FitWalk {
    /// (frequency Hz, acceleration range m/s²) of each step that has a length.
    pub steps: Vec<(f64, f64)>,
    pub height_m: f64,
    pub distance_m: f64,
    pub person: Option<String>,
}

impl FitWalk {
    /// A walk from its detected steps; errors when the model needs a height and none is
    /// known.
    pub fn new(
        model: LengthModel,
        steps: &[Step],
        height_m: Option<f64>,
        distance_m: f64,
        person: Option<String>,
    ) -> Result<FitWalk> {
        Ok(FitWalk {
            steps: steps
                .iter()
                .filter_map(|s| Some((s.frequency_hz?, s.acc_range)))
                .collect(),
            height_m: model.height(height_m)?,
            distance_m,
            person,
        })
    }

    /// A recording as a walk to fit on: its steps over the distance its ground truth
    /// states ([`KnownDistance`]: a stated total, else the lines between its waypoints on
    /// one floor), its walker's height (`height_m` where the recording states none), its
    /// `person`. Errors when it states no distance, or the model needs a height none gives.
    pub fn of_recording(
        model: LengthModel,
        rec: &Recording,
        settings: &DetectorSettings,
        height_m: Option<f64>,
    ) -> Result<FitWalk> {
        let known = KnownDistance::of(rec).ok_or_else(|| {
            Error::no_truth(
                &rec.source,
                "has no true walked distance (nor two waypoints on one floor) to fit on",
            )
        })?;
        let steps = known.steps(&detect_steps(rec, settings)?);
        FitWalk::new(
            model,
            &steps,
            rec.meta.person_height_m.or(height_m),
            known.distance_m,
            rec.meta.extra.get("person").cloned(),
        )
        .map_err(|e| Error::invalid(&rec.source, e.to_string()))
    }

    /// The model's sum over the walk without K.
    pub fn sum(&self, model: LengthModel, alpha: f64) -> f64 {
        let h = self.height_m;
        self.steps
            .iter()
            .map(|&(f, range)| match model {
                LengthModel::Constant => 1.0,
                LengthModel::Tian => h * f.sqrt(),
                LengthModel::Power => h * f.powf(alpha),
                LengthModel::Weinberg => range.max(0.0).powf(0.25),
            })
            .sum()
    }
}

/// Least-squares K over walks (see the module docs); `None` without usable walks.
pub fn fit_k(walks: &[&FitWalk], model: LengthModel, alpha: f64) -> Option<f64> {
    let (num, den) = walks.iter().fold((0.0, 0.0), |(n, d), w| {
        let s = w.sum(model, alpha);
        (n + w.distance_m * s, d + s * s)
    });
    (den > 0.0).then(|| num / den)
}

/// The exponents the power model may take: a length falling with cadence, or rising faster
/// than its square, is not walking.
pub const ALPHA_RANGE: (f64, f64) = (0.0, 2.0);

/// The power model's α minimising the residual `Σ (D − K(α)·S(α))²` (golden-section search;
/// the residual is smooth and has one minimum over the range on real walks).
fn fit_alpha(walks: &[&FitWalk]) -> f64 {
    let ss = |a: f64| {
        let k = fit_k(walks, LengthModel::Power, a).unwrap_or(0.0);
        walks
            .iter()
            .map(|w| (w.distance_m - k * w.sum(LengthModel::Power, a)).powi(2))
            .sum::<f64>()
    };
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = ALPHA_RANGE;
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (ss(x1), ss(x2));
    while hi - lo > 1e-4 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = ss(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = ss(x2);
        }
    }
    (lo + hi) / 2.0
}

/// Fits a profile: one global K, and one per person when `per_person`.
pub fn fit(
    model: LengthModel,
    walks: &[FitWalk],
    per_person: bool,
    height_m: Option<f64>,
) -> Result<Profile> {
    let all: Vec<&FitWalk> = walks.iter().collect();
    let alpha = if model == LengthModel::Power {
        fit_alpha(&all)
    } else {
        0.5
    };
    let k = fit_k(&all, model, alpha)
        .ok_or_else(|| Error::Settings("no walks with steps to fit K on".into()))?;
    let mut pp = BTreeMap::new();
    if per_person {
        let mut by: BTreeMap<&str, Vec<&FitWalk>> = BTreeMap::new();
        for w in walks {
            if let Some(p) = &w.person {
                by.entry(p.as_str()).or_default().push(w);
            }
        }
        for (p, ws) in by {
            if let Some(kp) = fit_k(&ws, model, alpha) {
                pp.insert(p.to_string(), kp);
            }
        }
    }
    let kf = |w: &FitWalk| {
        w.person
            .as_deref()
            .and_then(|p| pp.get(p))
            .copied()
            .unwrap_or(k)
    };
    let res: Vec<f64> = walks
        .iter()
        .map(|w| kf(w) * w.sum(model, alpha) - w.distance_m)
        .collect();
    let rms = (res.iter().map(|r| r * r).sum::<f64>() / res.len().max(1) as f64).sqrt();
    let mape = walks
        .iter()
        .zip(&res)
        .map(|(w, r)| 100.0 * r.abs() / w.distance_m)
        .sum::<f64>()
        / walks.len().max(1) as f64;
    Ok(Profile {
        model,
        k,
        alpha,
        height_m,
        walks: walks.len(),
        residual_rms_m: rms,
        mean_abs_error_pct: mape,
        per_person: pp,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(f: Option<f64>, range: f64) -> Step {
        Step {
            t: 0.0,
            frequency_hz: f,
            acc_range: range,
            length_m: None,
            heading: None,
        }
    }

    #[test]
    fn models_known_answers() {
        let steps = [
            step(None, 16.0),
            step(Some(2.25), 16.0),
            step(Some(4.0), 1.0),
        ];
        let t = LengthModel::Tian.terms(&steps, Some(2.0), 0.5).unwrap();
        assert_eq!(t, vec![None, Some(3.0), Some(4.0)], "2·√2.25, 2·√4");
        let p = LengthModel::Power.terms(&steps, Some(2.0), 1.5).unwrap();
        assert_eq!(p, vec![None, Some(6.75), Some(16.0)], "2·2.25^1.5, 2·4^1.5");
        let w = LengthModel::Weinberg.terms(&steps, None, 0.5).unwrap();
        assert_eq!(w, vec![None, Some(2.0), Some(1.0)]);
        assert!(LengthModel::Tian.terms(&steps, None, 0.5).is_err());
        let e = LengthModel::Power.terms(&steps, None, 0.7).unwrap_err();
        assert!(e.to_string().contains("power model needs"), "{e}");
    }

    #[test]
    fn least_squares_recovers_k() {
        // Constant-model walks of 10, 20 and 30 steps: the sum is the step count.
        let walks: Vec<FitWalk> = [(10, 'a'), (20, 'a'), (30, 'b')]
            .iter()
            .map(|&(n, p)| FitWalk {
                steps: vec![(2.0, 1.0); n],
                height_m: 1.0,
                distance_m: n as f64 * if p == 'a' { 0.4 } else { 0.5 },
                person: Some(p.to_string()),
            })
            .collect();
        let prof = fit(LengthModel::Constant, &walks, true, None).unwrap();
        // Global: (4·10 + 8·20 + 15·30) / (100 + 400 + 900) = 650 / 1400.
        assert!((prof.k - 650.0 / 1400.0).abs() < 1e-12);
        assert!((prof.per_person["a"] - 0.4).abs() < 1e-12);
        assert!((prof.per_person["b"] - 0.5).abs() < 1e-12);
        assert!(prof.residual_rms_m < 1e-9, "per-person fit is exact here");
        let mut steps = vec![step(Some(4.0), 1.0)];
        prof.apply(&mut steps, Some(1.5), Some("b")).unwrap();
        assert!((steps[0].length_m.unwrap() - 0.5).abs() < 1e-12);
    }

    /// Walks whose steps follow L = 0.3·h·F^0.8, at cadences from slow to fast and with a
    /// cadence that varies within each walk: the power fit finds both constants, and Tian's
    /// √F, fitted on the same walks, leaves a trend from slow to fast.
    #[test]
    fn the_power_fit_recovers_the_exponent_and_tian_does_not() {
        let (k, alpha) = (0.3, 0.8);
        let walks: Vec<FitWalk> = (0..12)
            .map(|i| {
                let base = 1.3 + 0.08 * i as f64;
                let h = 1.6 + 0.02 * i as f64;
                let steps: Vec<(f64, f64)> = (0..40)
                    .map(|j| (base * (1.0 + 0.05 * ((j % 5) as f64 - 2.0)), 1.0))
                    .collect();
                let d = steps.iter().map(|&(f, _)| k * h * f.powf(alpha)).sum();
                FitWalk {
                    steps,
                    height_m: h,
                    distance_m: d,
                    person: None,
                }
            })
            .collect();
        let p = fit(LengthModel::Power, &walks, false, None).unwrap();
        assert!((p.alpha - alpha).abs() < 1e-3, "alpha {}", p.alpha);
        assert!((p.k - k).abs() < 1e-3, "K {}", p.k);
        assert!(p.mean_abs_error_pct < 0.01, "{}", p.mean_abs_error_pct);
        assert!(p.describe().contains("alpha = 0.800"), "{}", p.describe());
        let t = fit(LengthModel::Tian, &walks, false, None).unwrap();
        let err = |w: &FitWalk| t.k * w.sum(LengthModel::Tian, 0.5) / w.distance_m - 1.0;
        let (slow, fast) = (err(&walks[0]), err(&walks[11]));
        assert!(
            slow > 0.03 && fast < -0.03,
            "Tian: slow {slow:+.3}, fast {fast:+.3}"
        );
    }

    #[test]
    fn profile_round_trips_through_toml() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.toml");
        let prof = Profile {
            model: LengthModel::Power,
            k: 0.47,
            alpha: 0.7,
            height_m: Some(1.8),
            walks: 3,
            residual_rms_m: 0.1,
            mean_abs_error_pct: 2.0,
            per_person: BTreeMap::new(),
        };
        prof.save(&p).unwrap();
        assert_eq!(Profile::load(&p).unwrap(), prof);
        std::fs::write(&p, "model = \"tian\"\nk = \"x\"\n").unwrap();
        let e = Profile::load(&p).unwrap_err().to_string();
        assert!(e.contains("p.toml:2: "), "{e}");
        std::fs::write(&p, "model = \"power\"\nk = 0.3\nalpha = 50\n").unwrap();
        let e = Profile::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("p.toml") && e.contains("alpha must lie between 0 and 2; got 50"),
            "{e}"
        );
    }
}
