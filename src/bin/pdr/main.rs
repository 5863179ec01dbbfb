//! The `pdr` command line: a thin layer over the library, one file per subcommand.
//!
//! Exit codes: 0 success; 1 the work ran but some inputs failed (a batch); 2 bad input or
//! usage, with `file:line: message` on stderr.

mod attitude;
mod batch;
mod calibrate;
mod common;
mod demo;
mod eval;
mod eval_attitude;
mod eval_distance;
mod eval_events;
mod eval_headings;
mod eval_steps;
mod eval_track;
mod events;
mod fit_steps;
mod info;
mod map;
mod parse;
mod report;
mod simulate;
mod steps;
mod track;
mod track_opts;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "pdr",
    version,
    about = "Pedestrian dead reckoning: phone (and watch) sensor recordings + a floor plan → the path walked",
    long_about = "Pedestrian dead reckoning: phone (and watch) sensor recordings + a floor plan → the path walked.\n\n\
Every command reads recordings in any supported format (oxford, sle, senslogs, ilc, csv, folder, \
sensorlog, phyphox, sensorlogger, ipin, sp-sw-har; .gz \
is read transparently) and works in SI units on the file's own clock. Without a magnetometer \
(or with --ignore-sensor magnetometer) pdr runs on six axes: the heading is relative to the start.",
    after_help = "Examples:\n  pdr demo\n  pdr info demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz\n  pdr simulate -o walk && pdr track walk --map auto -o walk.csv\n\n\
Exit codes: 0 success, 1 some inputs of a batch failed, 2 bad input or usage."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Read every recording without this sensor (repeat for more): `magnetometer` runs a
    /// nine-axis recording as a six-axis one (heading relative to the start), e.g. to compare
    /// the two on the same walks. Also gyroscope, accelerometer, barometer or a stream name.
    #[arg(long, global = true, value_name = "SENSOR")]
    ignore_sensor: Vec<parse::IgnoredSensor>,
    /// Read every recording with this device alone (`watch`, `phone`): it takes the
    /// phone's place, e.g. to detect turns from the watch by itself.
    #[arg(long, global = true, value_name = "NAME")]
    device: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Describe recordings: format, devices, streams (samples, rate, duration, gaps, ranges)
    /// and ground truth.
    Info(info::Args),
    /// Track the sample bundled with pdr (an ILC trace from a shopping mall) on its floor
    /// plan: errors at the waypoints and a plot.
    Demo(demo::Args),
    /// Detect steps (and their lengths with a profile); CSV t,frequency_hz,acc_range,length_m.
    Steps(steps::Args),
    /// Fit a step-length model's K on walks of known length; writes a profile.
    FitSteps(fit_steps::Args),
    /// Calibrate a gyroscope (bias), accelerometer or magnetometer (ellipsoid fit).
    Calibrate(calibrate::Args),
    /// Estimate the phone's attitude (quaternion EKF); CSV t,qw,qx,qy,qz (body → ENU).
    Attitude(attitude::Args),
    /// Track a walk on a floor plan (particle filter) or without one (step-and-heading).
    Track(track::Args),
    /// Load a floor plan (map spec or ILC floor folder), check it, draw what pdr understood.
    Map(map::Args),
    /// Detect events (still, door, turns, stairs) from the sensors; CSV t,type,confidence.
    Events(events::Args),
    /// Track a walk and write one self-contained HTML report (trajectory with the particle
    /// cloud, errors, step detection, attitude).
    Report(report::Args),
    /// Simulate a walk (phone in front, watch on the wrist) with exact ground truth.
    Simulate(simulate::Args),
    /// Evaluate against ground truth: steps, distance, attitude, headings, track.
    #[command(subcommand)]
    Eval(eval::EvalCommand),
}

fn main() -> ExitCode {
    // `pdr eval ... | head` must end quietly like other Unix tools, not panic on a closed
    // pipe: restore the default SIGPIPE action that Rust's runtime replaces.
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    common::ignore_sensors(cli.ignore_sensor.into_iter().flat_map(|s| s.0).collect());
    common::only_device(cli.device);
    let code = match cli.command {
        Command::Info(a) => info::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Steps(a) => steps::run(a),
        Command::FitSteps(a) => fit_steps::run(a),
        Command::Attitude(a) => attitude::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Map(a) => map::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Report(a) => report::run(a),
        Command::Events(a) => events::run(a),
        Command::Track(a) => track::run(a),
        Command::Eval(c) => eval::run(c),
    };
    ExitCode::from(code)
}

pub use parse::{
    InputFormat, count, declination, finite, height, latitude, longitude, non_negative, positive,
    svg_path,
};
