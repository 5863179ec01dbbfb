//! Things several commands share: expanding folders into recordings, loading settings.

use std::path::{Path, PathBuf};

use pdr::Error;
use pdr::recording::{Recording, SensorKind};
use pdr::steps::DetectorSettings;

/// The sensors `--ignore-sensor` leaves out of every recording read (set once in `main`).
static IGNORED: std::sync::OnceLock<Vec<SensorKind>> = std::sync::OnceLock::new();

/// The device `--device` keeps alone (set once in `main`).
static ONLY: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();

/// Sets the sensors every recording is read without.
pub fn ignore_sensors(kinds: Vec<SensorKind>) {
    let _ = IGNORED.set(kinds);
}

/// Sets the one device every recording is read with.
pub fn only_device(name: Option<String>) {
    let _ = ONLY.set(name);
}

/// Reads a recording (the library's reader), without the sensors `--ignore-sensor` named.
pub fn read(path: &Path, format: Option<pdr::Format>) -> Result<Recording, Error> {
    as_asked(pdr::io::read(path, format)?)
}

/// The recording opened for streaming the samples of `kinds` (memory that does not grow
/// with it), when its format can stream and no `--ignore-sensor` or `--device` asks for
/// another view of it; else `None` (read it whole with [`read`]).
pub fn open_samples(
    path: &Path,
    format: Option<pdr::Format>,
    kinds: &[pdr::SensorKind],
    truth: bool,
) -> Result<Option<pdr::io::stream::Streamed>, Error> {
    if !can_stream() {
        return Ok(None);
    }
    pdr::io::stream::open(path, format, kinds, truth)
}

/// Whether no `--ignore-sensor` or `--device` asks for another view of the recording.
pub fn can_stream() -> bool {
    !(IGNORED.get().is_some_and(|k| !k.is_empty()) || ONLY.get().is_some_and(|o| o.is_some()))
}

/// [`read`] of only what `want` asks for (see [`pdr::io::Want`]).
pub fn read_wanted(
    path: &Path,
    format: Option<pdr::Format>,
    want: &pdr::io::Want,
) -> Result<Recording, Error> {
    as_asked(pdr::io::read_wanted(path, format, want)?)
}

/// A recording as `--ignore-sensor` and `--device` ask for it.
pub fn as_asked(mut rec: Recording) -> Result<Recording, Error> {
    let path = rec.source.clone();
    let path = path.as_path();
    if let Some(k) = IGNORED.get().filter(|k| !k.is_empty()) {
        rec.ignore(k);
    }
    if let Some(Some(name)) = ONLY.get()
        && !rec.only_device(name)
    {
        let have: Vec<&str> = rec.devices.iter().map(|d| d.name.as_str()).collect();
        return Err(Error::invalid(
            path,
            format!(
                "has no device '{name}' (--device); it has {}",
                have.join(", ")
            ),
        ));
    }
    Ok(rec)
}

/// Writes a command's output: to standard output for `-` (or no `-o`), else to the file,
/// saying on stderr what was written where.
pub fn write_output(path: Option<&Path>, text: &str, what: &str) -> Result<(), Error> {
    use std::io::Write;
    match path {
        Some(p) if p.as_os_str() != "-" => {
            std::fs::write(p, text).map_err(|e| Error::io(p, e))?;
            eprintln!("wrote {what} to {}", p.display());
            Ok(())
        }
        _ => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| Error::io(Path::new("<stdout>"), e))
        }
    }
}

/// An output written as it is made (a file, or standard output for `-` or none): for
/// commands whose output grows with the recording.
pub struct OutputStream {
    path: Option<std::path::PathBuf>,
    w: Box<dyn std::io::Write>,
}

impl OutputStream {
    pub fn create(path: Option<&Path>) -> Result<OutputStream, Error> {
        Ok(match path {
            Some(p) if p.as_os_str() != "-" => OutputStream {
                path: Some(p.to_path_buf()),
                w: Box::new(std::io::BufWriter::new(
                    std::fs::File::create(p).map_err(|e| Error::io(p, e))?,
                )),
            },
            _ => OutputStream {
                path: None,
                w: Box::new(std::io::BufWriter::new(std::io::stdout())),
            },
        })
    }

    fn err(&self, e: std::io::Error) -> Error {
        Error::io(self.path.as_deref().unwrap_or(Path::new("<stdout>")), e)
    }

    pub fn write(&mut self, text: &str) -> Result<(), Error> {
        self.w.write_all(text.as_bytes()).map_err(|e| self.err(e))
    }

    /// Gives up: the file written so far is removed.
    pub fn abandon(self) {
        let OutputStream { path, w } = self;
        drop(w);
        if let Some(p) = path {
            let _ = std::fs::remove_file(p);
        }
    }

    /// Flushes; says on stderr what was written where (as [`write_output`] does).
    pub fn finish(mut self, what: &str) -> Result<(), Error> {
        self.w.flush().map_err(|e| self.err(e))?;
        if let Some(p) = &self.path {
            eprintln!("wrote {what} to {}", p.display());
        }
        Ok(())
    }
}

/// Checks that an output file's name ends in one of `exts` (or is `-`, standard output):
/// a typo must not write the wrong format under a misleading name.
pub fn check_ext(path: Option<&Path>, exts: &[&str]) -> Result<(), Error> {
    let Some(p) = path.filter(|p| p.as_os_str() != "-") else {
        return Ok(());
    };
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if exts.contains(&ext.as_str()) {
        Ok(())
    } else {
        let list: Vec<String> = exts.iter().map(|e| format!(".{e}")).collect();
        Err(Error::invalid(
            p,
            format!(
                "this output is written as {}: name the file so",
                list.join(" or ")
            ),
        ))
    }
}

/// The step detector's options, named alike in every command that detects steps.
#[derive(clap::Args, Clone, Debug)]
pub struct StepOpts {
    /// Step detector preset: default (pdr's), stop-and-go or thesis (van Ingen 2020 /
    /// Salvi et al. 2018) [default: default, or the settings file's].
    #[arg(long, value_name = "P")]
    pub step_preset: Option<String>,
    /// A TOML file with step detector settings on top of the preset (see docs/settings.md).
    #[arg(long, value_name = "FILE")]
    pub step_settings: Option<PathBuf>,
}

impl StepOpts {
    /// The default preset with these options on top.
    pub fn load(&self) -> Result<DetectorSettings, Error> {
        let mut s = DetectorSettings::default();
        self.apply(&mut s)?;
        Ok(s)
    }

    /// The preset's name, as reports print it.
    pub fn preset_name(&self) -> &str {
        self.step_preset.as_deref().unwrap_or("default")
    }

    /// `s` with these options on top: a preset replaces it, a settings file overlays it.
    pub fn apply(&self, s: &mut DetectorSettings) -> Result<(), Error> {
        if let Some(p) = &self.step_preset {
            *s = DetectorSettings::preset(p)?;
        }
        if let Some(f) = &self.step_settings {
            *s = pdr::settings::overlay_file(s.clone(), f, "step detector settings")?;
        }
        pdr::settings::check_steps(s)
    }
}

/// Any settings struct: the preset's values, then a TOML file's keys on top (unknown keys
/// and wrong types are errors with the file and line).
pub fn toml_settings<T>(preset: T, file: Option<&Path>, what: &str) -> Result<T, Error>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    match file {
        Some(f) => pdr::settings::overlay_file(preset, f, what),
        None => Ok(preset),
    }
}

/// Prints an error on stderr, with the command-line flag that helps where the library's
/// sentence names a choice the user can make (the library does not know the flags).
pub fn print_error(e: &Error) {
    let msg = pdr::error::bounded(&e.to_string());
    eprintln!("{msg}");
    for (says, hint) in [
        (
            "name the format",
            "give the format with --format NAME (see pdr --help)",
        ),
        ("give the start as x,y", "give the start with --start x,y"),
        ("name the map spec instead", "give the map with --map SPEC"),
        (
            "give a reference file for it",
            "give the reference with --truth groundtruth.csv",
        ),
        (
            "needs the person's height",
            "give the walker's height with --height METRES (a profile fitted on many people has none)",
        ),
        (
            "taken as the wrist",
            "--wrist phone takes the phone as the wrist",
        ),
    ] {
        if msg.contains(says) {
            eprintln!("hint: {hint}");
        }
    }
}

/// The exit code of a single-recording command: 0, or the error printed and its code.
pub fn finish(r: Result<(), Error>) -> u8 {
    match r {
        Ok(()) => 0,
        Err(e) => {
            print_error(&e);
            // Every library error is bad input or usage (see the README's exit codes).
            2
        }
    }
}

/// Writes one CSV row per recording (see [`pdr::eval::rows_csv`]) when `path` is given.
pub fn write_rows_csv<T: serde::Serialize>(path: Option<&Path>, rows: &[T]) -> Result<(), Error> {
    match path {
        Some(p) => std::fs::write(p, pdr::eval::rows_csv(rows)).map_err(|e| Error::io(p, e)),
        None => Ok(()),
    }
}
