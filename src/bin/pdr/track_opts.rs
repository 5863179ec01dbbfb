//! The options `pdr track`, `pdr eval track` and `pdr report` share: how the walk starts,
//! the events, the map, and the settings (a settings file, then the flags on top).

use std::path::PathBuf;
use std::sync::Arc;

use pdr::Settings;
use pdr::events::EventSource;
use pdr::pipeline::{HeadingSource, MapCache, Options, TrackJob};
use pdr::steps::heading::HeadingMethod;

/// Where a walk is tracked: the floor plan, and the building it belongs to.
type Place = (
    Option<Arc<pdr::map::FloorMap>>,
    Option<Arc<pdr::map::Building>>,
);

#[derive(clap::Args, Clone)]
pub struct TrackOpts {
    /// Start: `first-waypoint` (the recording's first ground-truth position, nothing else
    /// from the truth), `x,y` in the map's metres, `x,y,heading` (heading in degrees
    /// clockwise from the map's north; the dead-reckoned path leaves in it, turned from the
    /// magnetometer's if there is one), or `anywhere` (particles over the whole map: global
    /// localisation; needs --map and many particles, and the SHS then starts at the first
    /// waypoint, or 0,0 without one).
    #[arg(
        long,
        default_value = "first-waypoint",
        value_name = "START",
        allow_hyphen_values = true
    )]
    pub start: pdr::filter::StartSpec,
    /// The start's time, seconds on the recording's clock (default: the first waypoint's
    /// for `first-waypoint`, else the first sample's). Steps before it do not move the
    /// estimate (e.g. a phone picked up and waved before the walk).
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = crate::finite)]
    pub start_time: Option<f64>,
    /// The floor the walk starts on (0 ground, negative below) [default: the first
    /// waypoint's floor, else 0 with a barometer]. Floor changes come from the barometer;
    /// every trajectory then gets a `floor` column.
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub start_floor: Option<i32>,
    /// The storey height (floor to floor) in metres, for the floor changes from the
    /// barometer [default: 3.5, or the settings file's `events.storey_m`].
    #[arg(long, value_name = "M", value_parser = crate::finite)]
    pub storey: Option<f64>,
    /// Landmark events: a CSV `t,type[,device][,confidence]` (t on the recording's clock),
    /// `detect` (pdr's detectors, see `pdr events`), or `truth` (the recording's own true
    /// events, e.g. a simulation's: the upper bound). Each event reweights the particles by
    /// their distance to the map's landmarks of that type.
    #[arg(long, value_name = "FILE|detect|truth", requires = "map")]
    pub events: Option<PathBuf>,
    #[command(flatten)]
    pub detect: crate::events::DetectOpts,
    /// Landmarks (CSV `x,y,type` or GeoJSON points, map metres), added to the map's own.
    #[arg(long, value_name = "FILE", requires = "map")]
    pub landmarks: Option<PathBuf>,
    /// A step-length profile from `pdr fit-steps` (default: Tian, K = 0.3076 from the SLE
    /// walks, height 1.70 m unless known).
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// The walker's height in metres.
    #[arg(long, value_name = "METRES", value_parser = crate::height)]
    pub height: Option<f64>,
    /// Headings from pdr's attitude filter (ekf) or the phone's rotation vector [default: ekf].
    #[arg(long, value_name = "SOURCE")]
    pub heading_source: Option<HeadingSource>,
    /// Step heading method: auto, axis or pca [default: auto].
    #[arg(long, value_name = "METHOD")]
    pub heading_method: Option<HeadingMethod>,
    /// Magnetic declination, degrees east (the map's y axis is then true north), or `auto`:
    /// the World Magnetic Model's at the recording's place (the map's geographic reference,
    /// or an IPIN logfile's first POSI) and day (the recording's start), 0 where either is
    /// unknown; the note says what was used [default: 0, or the settings file's].
    #[arg(long, value_name = "DEG|auto", allow_hyphen_values = true, value_parser = crate::parse::declination_or_auto)]
    pub declination: Option<crate::parse::Declination>,
    /// One settings file for every stage (`[steps]`, `[length]`, `[attitude]`, `[heading]`,
    /// `[filter]`, `[events]`; see docs/settings.md). The flags win over it.
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
    #[command(flatten)]
    pub attitude: crate::attitude::AttitudeOpts,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// Track without a map: the step-and-heading trajectory alone.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// The floor plan for the particle filter: a map spec, an ILC floor folder, or `auto`
    /// (an ILC trace's own floor).
    #[arg(long, value_name = "SPEC")]
    pub map: Option<PathBuf>,
    /// Particle count (the most, with adaptive KLD-sampling) [default: 2000, or the settings
    /// file's].
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub particles: Option<usize>,
    /// Random seed: runs are deterministic for a seed [default: 1, or the settings file's].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// A TOML file with particle-filter settings only (the `[filter]` table's keys, without
    /// the header), on top of --settings.
    #[arg(long, value_name = "FILE")]
    pub pf_settings: Option<PathBuf>,
    /// A smoothed trajectory (offline: the backward paths through the stored particle
    /// clouds near the most probable path; with a lag: their mean; `smoother = "backward"`
    /// or `"ancestry"` in --pf-settings for the others): `off`, `all` (offline, the whole
    /// walk) or a fixed lag in steps (e.g. 10: each step estimated 10 steps later). Default: off for `track`, all for `eval track` (which reports the filter and
    /// the smoothed trajectory side by side).
    #[arg(long, value_name = "off|all|LAG")]
    pub smooth: Option<pdr::filter::Smoothing>,
}

impl TrackOpts {
    /// The job for every recording: the settings file, the flags on top (`smoothing` is
    /// the command's default), the events and extra landmarks read once.
    pub fn job(&self, smoothing: pdr::filter::Smoothing) -> pdr::Result<TrackJob> {
        if self.map.is_none() && !self.no_map {
            return Err(pdr::Error::Settings(
                "give the floor plan with --map SPEC (or --map auto for an ILC trace), or --no-map for the step-and-heading trajectory alone".into(),
            ));
        }
        // The command's smoothing is the default a settings file can change.
        let mut s = Settings::default();
        s.filter.smoothing = smoothing;
        if let Some(p) = &self.settings {
            s = Settings::load_onto(s, p)?;
        }
        if let Some(p) = &self.pf_settings {
            s.filter = pdr::settings::overlay_file(s.filter, p, "particle-filter settings")?;
        }
        self.step.apply(&mut s.steps)?;
        let calibs = self.attitude.apply(&mut s.attitude)?;
        self.detect.apply(&mut s.events)?;
        if let Some(p) = &self.profile {
            s.length = (&pdr::steps::Profile::load(p)?).into();
        }
        let h = &mut s.heading;
        h.source = self.heading_source.unwrap_or(h.source);
        h.method = self.heading_method.unwrap_or(h.method);
        if let Some(crate::parse::Declination::Deg(d)) = self.declination {
            h.declination_deg = d;
        }
        let f = &mut s.filter;
        f.particles = self.particles.unwrap_or(f.particles);
        f.seed = self.seed.unwrap_or(f.seed);
        f.smoothing = self.smooth.unwrap_or(f.smoothing);
        s.events.storey_m = self.storey.unwrap_or(s.events.storey_m);
        s.check()?;
        let (events, notes) = match &self.events {
            Some(p) => EventSource::parse(p)?,
            None => (EventSource::None, Vec::new()),
        };
        for n in notes {
            eprintln!("note: {n}");
        }
        Ok(TrackJob {
            options: Options {
                settings: s,
                calibs,
                height_m: self.height,
            },
            start: self.start,
            start_time: self.start_time,
            extra_landmarks: match &self.landmarks {
                Some(p) => pdr::map::landmarks::load(p)?,
                None => Vec::new(),
            },
            events,
            snapshot: 0,
            progress: Default::default(),
            start_floor: self.start_floor,
            declination_auto: self.declination == Some(crate::parse::Declination::Auto),
        })
    }

    /// The recording's floor plan (`None` with --no-map), loaded once per path in `cache`
    /// (a floor mismatch is left to the run's warnings), and, when --map names a building
    /// (or `auto` finds a recording's building.toml), the building; the plan is then its
    /// lowest floor's (the pipeline starts on the start floor's).
    pub fn place(&self, rec: &pdr::Recording, cache: &MapCache) -> pdr::Result<Place> {
        let Some(spec) = self.map.as_ref() else {
            return Ok((None, None));
        };
        if let Some(b) = cache.building(rec, spec)? {
            let first = b.floors.first().map(|f| f.map.clone());
            return Ok((first, Some(b)));
        }
        Ok((Some(cache.get(rec, spec)?), None))
    }
}
