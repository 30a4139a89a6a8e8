//! The learner's files on disk — behaviour models, search checkpoints, RL policies: read
//! gunzipped when their name ends in `.gz`, written whole through a temporary file and a
//! rename so that a reader never sees half a file.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The bytes of `path`, gunzipped when its name ends in `.gz` (a file that is not gzip is
/// an `InvalidData` error): how models and RL policies are read.
pub fn read_maybe_gz(path: &Path) -> std::io::Result<Vec<u8>> {
    let bytes = std::fs::read(path)?;
    if path.extension().is_some_and(|e| e == "gz") {
        let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidData, m);
        if !bytes.starts_with(&[0x1f, 0x8b]) {
            return Err(bad("no gzip header".into()));
        }
        let mut plain = Vec::new();
        flate2::read::GzDecoder::new(&bytes[..])
            .read_to_end(&mut plain)
            .map_err(|e| bad(e.to_string()))?;
        return Ok(plain);
    }
    Ok(bytes)
}

/// Writes `bytes` to `path` (gzip-compressed when its name ends in `.gz`) through
/// `path.tmp` and a rename, creating the directory.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let f = std::fs::File::create(&tmp)?;
        let mut f = std::io::BufWriter::new(f);
        if path.extension().is_some_and(|e| e == "gz") {
            let mut z = flate2::write::GzEncoder::new(f, flate2::Compression::default());
            z.write_all(bytes)?;
            f = z.finish()?;
        } else {
            f.write_all(bytes)?;
        }
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
