//! `pdr calibrate REC --sensor gyro|acc|mag [-o calib.toml] [--plot F.svg] [--json]`

use std::path::PathBuf;

use pdr::SensorKind;
use pdr::attitude::calibration::{self, Calibration};
use pdr::attitude::run::raw_stream;

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Sensor {
    Gyro,
    Acc,
    Mag,
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr calibrate tests/fixtures/attitude/calib_mag_Nexus5_d1 --sensor mag -o mag.toml\n  pdr calibrate tests/fixtures/attitude/calib_gyr_Nexus5_d1 --sensor gyro -o gyro.toml\n  pdr attitude tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting --calib mag.toml -o att.csv\n\n\
gyro: bias and noise per axis from the still periods (1 s windows where the gyroscope and the \
accelerometer magnitude are quiet). acc, mag: the ellipsoid fit of Kok & Schön (2016): least \
squares with Tr A = 1 and A positive definite, D and o from A, b, c, then Gauss-Newton on the \
sphere residuals; the accelerometer uses its still samples and is scaled to g, the \
magnetometer keeps µT (the fitted radius). Fitted on the platform's uncalibrated stream when \
the recording has one. The calibration file applies as calibrated = M (raw − o)."
)]
pub struct Args {
    /// The calibration recording (file or folder).
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    /// Which sensor to calibrate.
    #[arg(long, value_enum)]
    pub sensor: Sensor,
    /// Write the calibration (TOML) here.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw raw and calibrated samples on the unit sphere (three projections) to SVG.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
    /// Print the calibration as JSON.
    #[arg(long)]
    pub json: bool,
    /// Ellipsoid solver: ls (closed-form least squares, Tr A = 1, A checked positive
    /// definite) or sdp (the semidefinite program; needs pdr built with `--features sdp`).
    #[arg(long, default_value = "ls")]
    pub solver: calibration::EllipsoidSolver,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    let rec = crate::common::read(&a.path, a.format.0)?;
    let kind = match a.sensor {
        Sensor::Gyro => SensorKind::Gyroscope,
        Sensor::Acc => SensorKind::Accelerometer,
        Sensor::Mag => SensorKind::Magnetometer,
    };
    let (source, raw) = raw_stream(&rec, kind)?;
    let fitted_on = format!("{} ({})", a.path.display(), source.name());
    let (calib, used) = match a.sensor {
        Sensor::Gyro => {
            let acc = rec.stream(SensorKind::Accelerometer);
            (
                calibration::fit_gyro_bias(&raw, acc, &fitted_on)?,
                raw.clone(),
            )
        }
        Sensor::Mag => (
            calibration::fit_ellipsoid_calibration(
                &raw,
                SensorKind::Magnetometer,
                None,
                &fitted_on,
                a.solver,
            )?,
            raw.clone(),
        ),
        // Only samples at rest lie on the gravity sphere.
        Sensor::Acc => calibration::fit_accelerometer(&raw, &fitted_on, a.solver)?,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&calib).expect("json"));
    } else {
        print_text(&calib);
    }
    if let Some(out) = &a.output {
        calib.save(out)?;
        eprintln!("written {}", out.display());
    }
    if let Some(p) = &a.plot {
        let cal = calib.apply_stream(&used);
        pdr::report::plot_sphere(
            p,
            &format!("{} calibration: {}", kind.name(), a.path.display()),
            &used,
            &cal,
        )?;
        eprintln!("plot written to {}", p.display());
    }
    Ok(())
}

fn print_text(c: &Calibration) {
    println!(
        "{} calibration ({}), {} samples",
        c.sensor.name(),
        c.method,
        c.samples
    );
    println!("  fitted on   {}", c.fitted_on);
    println!(
        "  offset o    [{:.5}, {:.5}, {:.5}] {}",
        c.offset[0],
        c.offset[1],
        c.offset[2],
        c.sensor.unit()
    );
    if c.method == "ellipsoid" {
        println!("  matrix M    (calibrated = M (raw − o))");
        for r in &c.matrix {
            println!("              [{:>9.5} {:>9.5} {:>9.5}]", r[0], r[1], r[2]);
        }
        println!(
            "  residual    before {:.2} %  after {:.3} %  (RMS of |y| relative to the sphere)",
            100.0 * c.residual_before,
            100.0 * c.residual_after
        );
    } else {
        if let Some(n) = c.noise_sd {
            println!(
                "  noise sd    [{:.5}, {:.5}, {:.5}] rad/s",
                n[0], n[1], n[2]
            );
        }
        if let Some(s) = c.still_s {
            println!("  still       {s:.1} s");
        }
        println!(
            "  residual    before {:.5}  after {:.5} rad/s  (RMS rate while still)",
            c.residual_before, c.residual_after
        );
    }
}
