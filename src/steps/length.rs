//! Step-length models and fitting their constant K from walks of known length.
//!
//! - constant: `L = K`;
//! - Tian et al. (2016): `L = K · h · √F`, h the person's height (m), F the step frequency (Hz);
//! - Weinberg (2002): `L = K · (Amax − Amin)^¼`, the range of the acceleration magnitude
//!   within the step (m/s²).
//!
//! K is fitted by least squares on the total distance of each walk (van Ingen 2020 §4-2):
//! with `S_j = Σ_steps g(step)` the model's sum for walk j without K, minimising
//! `Σ_j (D_j − K S_j)²` gives `K = Σ D_j S_j / Σ S_j²`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::steps::Step;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthModel {
    Constant,
    Tian,
    Weinberg,
}

impl std::str::FromStr for LengthModel {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "constant" => Ok(LengthModel::Constant),
            "tian" => Ok(LengthModel::Tian),
            "weinberg" => Ok(LengthModel::Weinberg),
            _ => Err(format!(
                "unknown step-length model '{s}'; use constant, tian or weinberg"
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
        }
    }

    pub fn needs_height(self) -> bool {
        self == LengthModel::Tian
    }

    /// The model without K for each step. A step's length is the distance between two
    /// consecutive foot contacts, so the first step after a pause (no previous step, no
    /// frequency, no range within the step) has none: `None`. Counting it with a guessed
    /// cadence biases K fitted on short walks (one such step in 20 on a 15 m walk, 5 %).
    pub fn terms(self, steps: &[Step], height_m: Option<f64>) -> Result<Vec<Option<f64>>> {
        let h = match (self.needs_height(), height_m) {
            (true, Some(h)) => crate::config::check_height(h)?,
            (true, None) => {
                return Err(Error::Settings(
                    "the tian model needs the person's height in metres, and neither the settings nor the recording state it".into(),
                ));
            }
            (false, _) => 1.0,
        };
        Ok(steps.iter().map(|s| self.term(s, h)).collect())
    }

    /// The model without K for one step; `h` the height in metres (ignored by models that
    /// do not use it). `None` for the first step after a pause (see [`LengthModel::terms`]).
    pub fn term(self, s: &Step, h: f64) -> Option<f64> {
        let f = s.frequency_hz?;
        Some(match self {
            LengthModel::Constant => 1.0,
            LengthModel::Tian => h * f.sqrt(),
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

impl Profile {
    pub fn load(path: &Path) -> Result<Profile> {
        crate::config::load_toml(path, "step-length profile")
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        crate::config::save_toml(path, "pdr step-length profile (pdr fit-steps)", self)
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
        let terms = self.model.terms(steps, height_m.or(self.height_m))?;
        let k = self.k_for(person);
        for (s, g) in steps.iter_mut().zip(terms) {
            s.length_m = g.map(|g| k * g);
        }
        Ok(())
    }
}

/// A step-length model ready for one walker: `length_m = K · term` per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLength {
    pub model: LengthModel,
    pub k: f64,
    /// Height, m (1 for models that do not use it).
    pub h: f64,
}

impl StepLength {
    /// The step's length, m; `None` for the first step after a pause.
    pub fn of(&self, s: &Step) -> Option<f64> {
        self.model.term(s, self.h).map(|g| self.k * g)
    }
}

/// One walk for fitting: its model sum without K, its true distance, who walked it.
#[derive(Clone, Debug)]
pub struct FitWalk {
    pub sum: f64,
    pub distance_m: f64,
    pub person: Option<String>,
}

/// Least-squares K over walks (see the module docs); `None` without usable walks.
pub fn fit_k(walks: &[&FitWalk]) -> Option<f64> {
    let (num, den) = walks.iter().fold((0.0, 0.0), |(n, d), w| {
        (n + w.distance_m * w.sum, d + w.sum * w.sum)
    });
    (den > 0.0).then(|| num / den)
}

/// Fits a profile: one global K, and one per person when `per_person`.
pub fn fit(
    model: LengthModel,
    walks: &[FitWalk],
    per_person: bool,
    height_m: Option<f64>,
) -> Result<Profile> {
    let all: Vec<&FitWalk> = walks.iter().collect();
    let k = fit_k(&all).ok_or_else(|| Error::Settings("no walks with steps to fit K on".into()))?;
    let mut pp = BTreeMap::new();
    if per_person {
        let mut by: BTreeMap<&str, Vec<&FitWalk>> = BTreeMap::new();
        for w in walks {
            if let Some(p) = &w.person {
                by.entry(p.as_str()).or_default().push(w);
            }
        }
        for (p, ws) in by {
            if let Some(kp) = fit_k(&ws) {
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
    let res: Vec<f64> = walks.iter().map(|w| kf(w) * w.sum - w.distance_m).collect();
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
        let t = LengthModel::Tian.terms(&steps, Some(2.0)).unwrap();
        assert_eq!(t, vec![None, Some(3.0), Some(4.0)], "2·√2.25, 2·√4");
        let w = LengthModel::Weinberg.terms(&steps, None).unwrap();
        assert_eq!(w, vec![None, Some(2.0), Some(1.0)]);
        assert!(LengthModel::Tian.terms(&steps, None).is_err());
    }

    #[test]
    fn least_squares_recovers_k() {
        let walks: Vec<FitWalk> = [(10.0, 'a'), (20.0, 'a'), (30.0, 'b')]
            .iter()
            .map(|&(s, p)| FitWalk {
                sum: s,
                distance_m: s * if p == 'a' { 0.4 } else { 0.5 },
                person: Some(p.to_string()),
            })
            .collect();
        let prof = fit(LengthModel::Tian, &walks, true, None).unwrap();
        // Global: (4·10 + 8·20 + 15·30) / (100 + 400 + 900) = 650 / 1400.
        assert!((prof.k - 650.0 / 1400.0).abs() < 1e-12);
        assert!((prof.per_person["a"] - 0.4).abs() < 1e-12);
        assert!((prof.per_person["b"] - 0.5).abs() < 1e-12);
        assert!(prof.residual_rms_m < 1e-9, "per-person fit is exact here");
        let mut steps = vec![step(Some(4.0), 1.0)];
        prof.apply(&mut steps, Some(1.5), Some("b")).unwrap();
        assert!((steps[0].length_m.unwrap() - 0.5 * 1.5 * 2.0).abs() < 1e-12);
    }

    #[test]
    fn profile_round_trips_through_toml() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.toml");
        let prof = Profile {
            model: LengthModel::Weinberg,
            k: 0.47,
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
    }
}
