//! A sharded recording's parts into one trace: each part is a trace holding its shard's
//! block of episodes (numbered as in the whole run); the merged file is the header of the
//! whole run followed by the parts' episode bytes as they are, in order — the file one
//! process recording every episode writes, byte for byte.

use super::TraceError;
use super::format::{TraceHeader, TraceLine};
use super::writer::TraceWriter;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

/// What a merged trace holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    pub episodes: u32,
    pub frames: u64,
    /// Mean of the observed player's score over the episodes, in episode order.
    pub mean_score: f64,
}

fn is_gzip(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "gz")
}

/// Checks that part `path` holds whole episodes `items`, numbered in order, and returns
/// their frames and scores. Only the episode start and end lines are parsed (a frame line
/// is counted by its tag), so the check costs little more than reading the file; a torn
/// last line or gzip member is an error.
fn check_part(path: &Path, items: [u32; 2]) -> Result<(u64, Vec<f64>), TraceError> {
    let bad = |message: String| TraceError::Mismatch {
        path: path.to_path_buf(),
        message,
    };
    let file = File::open(path).map_err(|e| TraceError::io(path, e))?;
    let mut input: Box<dyn BufRead> = if is_gzip(path) {
        Box::new(BufReader::new(flate2::read::MultiGzDecoder::new(file)))
    } else {
        Box::new(BufReader::new(file))
    };
    let (mut frames, mut scores) = (0, Vec::new());
    // The episode in progress, with its frames so far.
    let mut open: Option<(u32, u64)> = None;
    let mut next = items[0];
    let mut line = Vec::new();
    for line_no in 1u64.. {
        line.clear();
        let n = input
            .read_until(b'\n', &mut line)
            .map_err(|e| TraceError::io(path, e))?;
        if n == 0 {
            break;
        }
        if line.last() != Some(&b'\n') {
            return Err(bad(format!(
                "line {line_no} is torn: a part is whole or absent"
            )));
        }
        if line_no == 1 {
            continue; // the header, read by the caller
        }
        if line.starts_with(br#"{"type":"frame""#) {
            let Some((_, f)) = open.as_mut() else {
                return Err(bad(format!("line {line_no}: a frame outside an episode")));
            };
            *f += 1;
            continue;
        }
        let parsed: TraceLine = serde_json::from_slice(&line).map_err(|e| TraceError::Parse {
            path: path.to_path_buf(),
            line: line_no,
            message: e.to_string(),
        })?;
        match (parsed, open) {
            (TraceLine::EpisodeStart { episode, .. }, None) => {
                if episode != next || next >= items[1] {
                    return Err(bad(format!(
                        "line {line_no}: episode {episode}, where its block {}..{} has {}",
                        items[0],
                        items[1],
                        if next < items[1] {
                            next.to_string()
                        } else {
                            "no more".into()
                        }
                    )));
                }
                open = Some((episode, 0));
            }
            (TraceLine::EpisodeEnd(end), Some((episode, f))) if end.episode == episode => {
                frames += f;
                scores.push(end.score_value);
                next += 1;
                open = None;
            }
            _ => return Err(bad(format!("line {line_no}: out of place"))),
        }
    }
    if next != items[1] || open.is_some() {
        return Err(bad(format!(
            "holds whole episodes {}..{next} of its block {}..{}",
            items[0], items[0], items[1]
        )));
    }
    Ok((frames, scores))
}

/// Copies the bytes of trace `path` after its header line (gzip: after its first
/// member) to `out`.
fn copy_episodes(path: &Path, out: &mut impl Write) -> Result<(), TraceError> {
    let io = |e| TraceError::io(path, e);
    let mut input = BufReader::new(File::open(path).map_err(io)?);
    if is_gzip(path) {
        // The bufread decoder consumes exactly the first member from `input`.
        let mut header = flate2::bufread::GzDecoder::new(&mut input);
        std::io::copy(&mut header, &mut std::io::sink()).map_err(io)?;
    } else {
        let mut line = Vec::new();
        input.read_until(b'\n', &mut line).map_err(io)?;
    }
    let mut rest = Vec::new();
    input.read_to_end(&mut rest).map_err(io)?;
    out.write_all(&rest).map_err(io)
}

/// Writes trace `out` (through `out.tmp` and a rename) with `header` and the episodes of
/// `parts`, each given with the block of episode ids it must hold, in order.
pub fn concat_parts(
    out: &Path,
    header: &TraceHeader,
    parts: &[(PathBuf, [u32; 2])],
) -> Result<Merged, TraceError> {
    let (mut frames, mut scores) = (0, Vec::new());
    for (p, items) in parts {
        if is_gzip(p) != is_gzip(out) {
            return Err(TraceError::Mismatch {
                path: p.clone(),
                message: format!(
                    "the parts and {} must both be gzip (.gz) or both plain",
                    out.display()
                ),
            });
        }
        let (f, s) = check_part(p, *items)?;
        frames += f;
        scores.extend(s);
    }
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut header = header.clone();
    header.part = None;
    drop(TraceWriter::create_from(&tmp, &header, 0, is_gzip(out))?);
    let io = |e| TraceError::io(&tmp, e);
    let mut file = OpenOptions::new().append(true).open(&tmp).map_err(io)?;
    for (p, _) in parts {
        copy_episodes(p, &mut file)?;
    }
    file.sync_all().map_err(io)?;
    std::fs::rename(&tmp, out).map_err(|e| TraceError::io(out, e))?;
    let n = scores.len();
    Ok(Merged {
        episodes: n as u32,
        frames,
        mean_score: if n > 0 {
            scores.iter().sum::<f64>() / n as f64
        } else {
            0.0
        },
    })
}
