//! One entry per format: its name (the [`Format`]), how to recognise it (a folder's files,
//! or the first 64 KiB of a file), how to read it from disk, and how to parse one file
//! already in memory. Adding a format is a reader file and one entry here.

use std::path::Path;

use super::{
    Format, csv, folder, ilc, ipin, oxford, phyphox, senslogs, sensorlog, sensorlogger, sle,
    spswhar,
};
use crate::error::Result;
use crate::recording::{Device, Recording};

/// Parses one file's decompressed bytes (`path` names it in messages).
pub type ParseFn = fn(&Path, &[u8]) -> Result<Recording>;

/// A format's reader.
pub struct Reader {
    pub format: Format,
    /// Does this folder hold a recording of the format?
    pub sniff_dir: Option<fn(&Path) -> bool>,
    /// Does a file starting with these bytes (decompressed, at most 64 KiB) hold one?
    pub sniff_head: Option<fn(&[u8]) -> bool>,
    /// Reads the file or folder.
    pub read: fn(&Path) -> Result<Recording>,
    /// Parses a single file's (decompressed) bytes; `None` for folder formats.
    pub parse: Option<ParseFn>,
}

/// The registry, in the order sniffing tries the formats (the more specific first).
pub const READERS: [Reader; 11] = [
    Reader {
        format: Format::Oxford,
        sniff_dir: Some(oxford::looks_like),
        sniff_head: Some(oxford::sniff),
        read: oxford::read,
        parse: Some(oxford::parse_single),
    },
    Reader {
        format: Format::Senslogs,
        sniff_dir: Some(senslogs::looks_like),
        sniff_head: None,
        read: senslogs::read,
        parse: None,
    },
    Reader {
        format: Format::Folder,
        sniff_dir: Some(folder::looks_like),
        sniff_head: None,
        read: folder::read,
        parse: None,
    },
    Reader {
        format: Format::Sensorlog,
        sniff_dir: Some(|d| !sensorlog::files_in(d).is_empty()),
        sniff_head: Some(|h| first_line(h).is_some_and(|l| sensorlog::is_header(&l))),
        read: sensorlog::read,
        parse: Some(parse_sensorlog),
    },
    Reader {
        format: Format::Phyphox,
        sniff_dir: Some(|d| !phyphox::files_in(d).is_empty()),
        sniff_head: Some(|h| first_line(h).is_some_and(|l| phyphox::is_header(&l))),
        read: phyphox::read,
        parse: Some(parse_phyphox),
    },
    Reader {
        format: Format::Sensorlogger,
        sniff_dir: Some(sensorlogger::looks_like),
        sniff_head: None,
        read: sensorlogger::read,
        parse: None,
    },
    Reader {
        format: Format::Sle,
        sniff_dir: None,
        sniff_head: Some(sle::sniff),
        read: sle::read,
        parse: Some(sle::parse),
    },
    Reader {
        format: Format::Ipin,
        sniff_dir: None,
        sniff_head: Some(ipin::sniff),
        read: ipin::read,
        parse: Some(ipin::parse),
    },
    Reader {
        format: Format::SpSwHar,
        sniff_dir: None,
        sniff_head: Some(spswhar::sniff),
        read: spswhar::read,
        parse: Some(spswhar::parse),
    },
    Reader {
        format: Format::Ilc,
        sniff_dir: None,
        sniff_head: Some(ilc::sniff),
        read: ilc::read,
        parse: Some(ilc::parse),
    },
    Reader {
        format: Format::Csv,
        sniff_dir: None,
        sniff_head: Some(csv::sniff),
        read: csv::read,
        parse: Some(csv::parse),
    },
];

/// The reader of `format`.
pub fn reader(format: Format) -> &'static Reader {
    READERS
        .iter()
        .find(|r| r.format == format)
        .expect("every format has a reader")
}

/// The first line of a file's head that is not empty or a `#` comment, trimmed.
pub(crate) fn first_line(head: &[u8]) -> Option<String> {
    super::text::lines(head)
        .map(|(_, l)| String::from_utf8_lossy(l).trim().to_string())
        .find(|s| !s.is_empty() && !s.starts_with('#'))
}

fn parse_sensorlog(path: &Path, data: &[u8]) -> Result<Recording> {
    let (d, notes) = sensorlog::parse(path, data, "phone")?;
    let mut rec = Recording::new(path, Format::Sensorlog);
    rec.devices.push(d);
    rec.notes = notes;
    Ok(rec)
}

fn parse_phyphox(path: &Path, data: &[u8]) -> Result<Recording> {
    let mut rec = Recording::new(path, Format::Phyphox);
    let mut dev = Device::new("phone");
    dev.streams = phyphox::parse(path, data, &mut rec.notes)?;
    rec.devices.push(dev);
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_reader_per_format_and_heads_are_partial() {
        for f in Format::ALL {
            assert_eq!(READERS.iter().filter(|r| r.format == f).count(), 1, "{f}");
            assert!(reader(f).sniff_dir.is_some() || reader(f).sniff_head.is_some());
        }
        let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/ilc/site1/F4/path_data_files/5ddb656fc5b77e0006b1792e.txt.gz");
        let all = super::super::text::load(&p).unwrap();
        let head = super::super::text::head(&p, 64 * 1024).unwrap();
        assert!(all.len() > head.len() && head.len() == 64 * 1024);
        assert_eq!(&all[..head.len()], &head[..]);
        assert_eq!(super::super::detect::detect(&p).unwrap(), Format::Ilc);
    }
}
