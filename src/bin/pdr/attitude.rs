//! `pdr attitude REC [--preset P] [--settings S] [--calib C]... [--declination DEG] [--rate HZ] [--euler] [-o att.csv]`

use std::path::PathBuf;

use pdr::attitude::{self, Calibration, EkfSettings};

#[derive(clap::Args, Clone)]
pub struct AttitudeOpts {
    /// Attitude filter preset: default (pdr's), uncalibrated (pdr's with the gyroscope bias as a
    /// state, for phones that do not calibrate it) or thesis (Kok et al. 2017 as in the thesis)
    /// [default: default, or the settings file's].
    #[arg(long, value_name = "P")]
    pub attitude_preset: Option<String>,
    /// A TOML file with attitude filter settings on top of the preset (see docs/settings.md).
    #[arg(long, value_name = "FILE")]
    pub attitude_settings: Option<PathBuf>,
    /// A calibration from `pdr calibrate` (repeat for several sensors); it replaces the
    /// platform's correction of that sensor.
    #[arg(long = "calib", value_name = "FILE")]
    pub calib: Vec<PathBuf>,
}

/// Where north is: `--declination`, or the World Magnetic Model at `--lat/--lon/--date`.
#[derive(clap::Args, Clone, Debug)]
pub struct North {
    /// Magnetic declination in degrees (east positive): output relative to true north.
    #[arg(
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        conflicts_with = "lat", value_parser = crate::declination)]
    pub declination: Option<f64>,
    /// Latitude in degrees, for the declination from the World Magnetic Model (with --lon
    /// and --date).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, requires_all = ["lon", "date"], value_parser = crate::latitude)]
    pub lat: Option<f64>,
    /// Longitude in degrees (east positive).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, requires = "lat", value_parser = crate::longitude)]
    pub lon: Option<f64>,
    /// Date of the recording, YYYY-MM-DD (the WMM covers 2020–2029).
    #[arg(long, value_name = "YYYY-MM-DD", requires = "lat")]
    pub date: Option<String>,
    /// Altitude above the WGS 84 ellipsoid, metres.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_hyphen_values = true, value_parser = crate::finite)]
    pub altitude: f64,
}

impl North {
    /// The declination in degrees, and a note saying where it came from; `None` = magnetic.
    pub fn declination(&self) -> pdr::Result<Option<(f64, String)>> {
        if let Some(d) = self.declination {
            return Ok(Some((d, format!("declination {d}° given"))));
        }
        match (self.lat, self.lon, self.date.as_deref()) {
            (Some(lat), Some(lon), Some(date)) => {
                let w = pdr::attitude::declination::wmm(lat, lon, self.altitude, date)?;
                Ok(Some((
                    w.declination_deg,
                    format!(
                        "declination {:.2}° from WMM at {lat}, {lon} on {date} (field {:.1} µT, dip {:.1}°)",
                        w.declination_deg, w.field_ut, w.inclination_deg
                    ),
                )))
            }
            _ => Ok(None),
        }
    }
}

impl AttitudeOpts {
    /// The preset with the settings file on top, and the calibrations.
    pub fn load(&self) -> pdr::Result<(EkfSettings, Vec<Calibration>)> {
        let mut s = EkfSettings::default();
        let c = self.apply(&mut s)?;
        Ok((s, c))
    }

    /// `s` with these options on top (a preset replaces it, a settings file overlays it);
    /// returns the calibrations.
    pub fn apply(&self, s: &mut EkfSettings) -> pdr::Result<Vec<Calibration>> {
        if let Some(p) = &self.attitude_preset {
            *s = EkfSettings::preset(p)?;
        }
        if let Some(f) = &self.attitude_settings {
            *s = pdr::settings::overlay_file(s.clone(), f, "attitude settings")?;
        }
        pdr::settings::check_attitude(s)?;
        self.calib.iter().map(|p| Calibration::load(p)).collect()
    }
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr attitude tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting -o att.csv\n  pdr simulate -o walk && pdr attitude walk --declination 1.47 --euler --rate 50\n\n\
Output: t,qw,qx,qy,qz (body → East-North-Up; body = the phone's sensor axes: x right, y top, \
z out of the screen), one row per gyroscope sample or at --rate. North is magnetic unless \
--declination (or --lat/--lon/--date for the World Magnetic Model) is given; the first \
comment line says which. --euler adds yaw,pitch,roll in \
degrees (ZYX: yaw about Up from East, counter-clockwise)."
)]
pub struct Args {
    /// The recording (file or folder).
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: AttitudeOpts,
    #[command(flatten)]
    pub north: North,
    /// Output rate in Hz (slerp between filter states) instead of every gyroscope sample.
    #[arg(long, value_name = "HZ", value_parser = crate::positive)]
    pub rate: Option<f64>,
    /// Add yaw, pitch, roll columns (degrees).
    #[arg(long)]
    pub euler: bool,
    /// Write the CSV here (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    crate::common::check_ext(a.output.as_deref(), &["csv"])?;
    let (settings, calibs) = a.opts.load()?;
    let north = a.north.declination()?;
    let corr = attitude::north_correction(north.as_ref().map_or(0.0, |n| n.0));
    let provenance = |notes: &[String]| {
        // Provenance goes to stderr: the CSV itself loads with any CSV reader, no options.
        eprintln!(
            "attitude: body to ENU, yaw from {}{}",
            match &north {
                Some((_, how)) => format!("true north ({how})"),
                None => "magnetic north".to_string(),
            },
            if notes.is_empty() {
                String::new()
            } else {
                format!("; {}", notes.join("; "))
            }
        );
    };
    let stats_line = |states: usize, s: attitude::EkfStats| {
        eprintln!(
            "{states} states; accelerometer updates {} (gated {}), magnetometer updates {} (gated {}, rejected {}){}",
            s.acc_updates,
            s.acc_gated,
            s.mag_updates,
            s.mag_gated,
            s.mag_rejected,
            if s.bias_switches > 0 {
                format!(
                    "; a gyroscope bias found while moving: the bias state's attitude taken {} time(s)",
                    s.bias_switches
                )
            } else {
                String::new()
            }
        );
    };
    // Without resampling or smoothing the attitude streams: rows written as the filter
    // makes them.
    if a.rate.is_none()
        && !pdr::io::stream::whole_for_smoothing(&a.path, settings.smooth_heading)
        && let Some(mut streamed) = crate::common::open_samples(
            &a.path,
            a.format.0,
            &[
                pdr::SensorKind::Gyroscope,
                pdr::SensorKind::Accelerometer,
                pdr::SensorKind::Magnetometer,
            ],
            false,
        )?
    {
        let mut out = crate::common::OutputStream::create(a.output.as_deref())?;
        let mut text = String::from(attitude::run::csv_header(a.euler));
        let mut states = 0usize;
        let run =
            attitude::run::estimate_streamed(&mut streamed, &calibs, &settings, &mut |t, q| {
                states += 1;
                attitude::run::push_csv_row(&mut text, t, q, &corr, a.euler);
                if text.len() > 1 << 16 {
                    out.write(&text)?;
                    text.clear();
                }
                Ok(())
            })
            .and_then(|r| out.write(&text).map(|()| r));
        let (stats, notes) = match run {
            Ok(r) => r,
            Err(e) => {
                // No half-written file is left behind a bad input.
                out.abandon();
                return Err(e);
            }
        };
        provenance(&notes);
        if settings.smooth_heading && streamed.kinds.contains(&pdr::SensorKind::Magnetometer) {
            eprintln!("note: {}", pdr::pipeline::STREAMED_HEADING_NOTE);
        }
        out.finish("the attitude")?;
        stats_line(states, stats);
        return Ok(());
    }
    let want = pdr::io::Want::attitude_with(!calibs.is_empty());
    let rec = crate::common::read_wanted(&a.path, a.format.0, &want)?;
    let inputs = attitude::inputs(&rec, &calibs)?;
    let track = attitude::estimate(&inputs, &settings)?;
    provenance(&inputs.notes);
    let text = track.csv(&corr, a.euler, a.rate)?;
    crate::common::write_output(a.output.as_deref(), &text, "the attitude")?;
    stats_line(track.t.len(), track.stats);
    Ok(())
}
