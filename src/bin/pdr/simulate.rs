//! `pdr simulate [--map SPEC] [--route x,y;x,y;...] [--minutes M] [--seed S] -o OUT`.

use std::path::PathBuf;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk                  # 5 minutes through the bundled 10-room office\n  pdr simulate --minutes 2 --seed 7 -o walk7\n  pdr simulate --building -o tower             # stairs and a lift between three floors\n  pdr track tower --map auto                   # through tower/building.toml\n  pdr simulate --map walk/map.toml --route '2,10;30,10;30,4' -o along\n  pdr track walk --map walk/map.toml --events walk/truth_events.csv\n\n\
OUT is a folder: phone.csv and watch.csv (pdr's CSV, one device each; the watch's clock is \
offset, see sim.toml), truth_positions.csv (t,x,y,heading per step), truth_steps.csv, \
truth_events.csv (t,type: door, still), sim.toml (the settings), and the map as map.toml + \
map.png + map_landmarks.csv. Every pdr command reads OUT as one recording. The models and \
their constants are documented in the README (pdr simulate) and src/sim/mod.rs."
)]
pub struct Args {
    /// The floor plan to walk on (a map spec or ILC floor; its `door` landmarks are the
    /// doors). Default: the bundled 40 m × 20 m office with ten rooms.
    #[arg(long, value_name = "SPEC")]
    pub map: Option<PathBuf>,
    /// Walk this route (map points `x,y;x,y;...`, joined by shortest free paths) instead of
    /// a random walk through the doors.
    /// (Quote it in a shell: `;` separates commands there.)
    #[arg(long, value_name = "POINTS", allow_hyphen_values = true)]
    pub route: Option<String>,
    /// Length of the random walk, minutes [default: 5, or the settings file's].
    #[arg(long, value_parser = crate::positive)]
    pub minutes: Option<f64>,
    /// Random seed [default: 1, or the settings file's].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Floors: 2-5 stacks the plan that many times, joined by stairs and a lift at the
    /// bundled office's corridor ends; the walk changes floor every few room visits and
    /// the barometer follows (with noise, drift and a weather trend); truth_positions.csv
    /// gains a floor column [default: 1].
    #[arg(long, value_name = "N")]
    pub floors: Option<usize>,
    /// The bundled multi-floor building: three floors of the office (as `--floors 3`),
    /// written as building.toml beside the walk.
    #[arg(long, conflicts_with = "floors")]
    pub building: bool,
    /// A TOML file with simulator settings (cadence, step length, pauses, clock offset, ...;
    /// see the docs). Options given on the command line win over the file.
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
    /// The output folder (refused when it exists and is not empty, unless --force).
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Overwrite the output folder's files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    let occupied =
        a.output.is_file() || std::fs::read_dir(&a.output).is_ok_and(|mut d| d.next().is_some());
    if occupied && !a.force {
        return Err(pdr::Error::invalid(
            &a.output,
            "exists and is not empty; choose another folder, or pass --force to overwrite its files",
        ));
    }
    let map = match &a.map {
        Some(p) => pdr::map::load(p)?,
        None => pdr::sim::floor::bundled(),
    };
    let route = a.route.as_deref().map(parse_route).transpose()?;
    // The file's values on the defaults, then the command line's on top.
    let mut s = crate::common::toml_settings(
        pdr::sim::SimSettings::default(),
        a.settings.as_deref(),
        "simulator settings",
    )?;
    if let Some(m) = a.minutes {
        s.minutes = m;
    }
    if let Some(seed) = a.seed {
        s.seed = seed;
    }
    if let Some(f) = a.floors {
        s.floors = f;
    }
    if a.building {
        s.floors = 3;
    }
    s.check()?;
    let sim = pdr::sim::simulate(&map, route.as_deref(), &s)?;
    sim.write(&a.output)?;
    pdr::map::save(&map, &a.output, "map")?;
    let doors = sim.events.iter().filter(|e| e.1 == "door").count();
    let dur = sim.phone.last().map(|r| r[0]).unwrap_or(0.0);
    let changes = sim.floors.windows(2).filter(|w| w[0] != w[1]).count();
    let floors = if s.floors > 1 {
        format!(", {changes} floor changes over {} floors", s.floors)
    } else {
        String::new()
    };
    eprintln!(
        "simulated {dur:.0} s: {} steps, {doors} doors opened{floors}, on {}; written to {}",
        sim.positions.len(),
        map.name,
        a.output.display()
    );
    Ok(())
}

fn parse_route(s: &str) -> pdr::Result<Vec<[f64; 2]>> {
    s.split(';')
        .map(|p| {
            let v: Vec<f64> = p
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| {
                    pdr::Error::Settings(format!("--route: '{p}' is not x,y in metres"))
                })?;
            match v[..] {
                [x, y] => Ok([x, y]),
                _ => Err(pdr::Error::Settings(format!(
                    "--route: '{p}' is not x,y in metres"
                ))),
            }
        })
        .collect()
}
