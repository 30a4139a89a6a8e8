//! The maps a page can pick: the bundled ones (compiled in, so the binary alone is the
//! whole application) and any given with `--map`, by name.

use crate::sim::{Scenario, Wave};
use std::path::PathBuf;
use std::sync::Arc;

/// The bundled maps: file name and text.
const BUNDLED: &[(&str, &str)] = &[
    ("kiting.json", include_str!("../../maps/kiting.json")),
    (
        "dragoons_vs_hydralisks.json",
        include_str!("../../maps/dragoons_vs_hydralisks.json"),
    ),
    (
        "fall_of_the_empire.json",
        include_str!("../../maps/fall_of_the_empire.json"),
    ),
    (
        "kiting_resized.json",
        include_str!("../../maps/kiting_resized.json"),
    ),
    (
        "dragoons_vs_hydralisks_rotated.json",
        include_str!("../../maps/dragoons_vs_hydralisks_rotated.json"),
    ),
    (
        "fall_of_the_empire_mirrored.json",
        include_str!("../../maps/fall_of_the_empire_mirrored.json"),
    ),
];

/// Maps by name, in the order the page lists them.
#[derive(Clone, Debug)]
pub struct Catalogue {
    maps: Vec<Arc<Scenario>>,
    /// The map a new session starts on.
    default: usize,
}

impl Catalogue {
    /// The bundled maps plus `extra` (a file replaces a bundled map of the same name);
    /// the first of `extra`, else `kiting`, is the default. `frame_limit` caps every
    /// map's episodes (frames), e.g. for short test episodes.
    pub fn load(extra: &[PathBuf], frame_limit: Option<u32>) -> anyhow::Result<Self> {
        let mut maps: Vec<Arc<Scenario>> = Vec::new();
        let cap = |s: Scenario| -> anyhow::Result<Scenario> {
            Ok(match frame_limit {
                Some(n) => {
                    let mut f = s.file().clone();
                    f.end.frame_limit = n.min(f.end.frame_limit).max(1);
                    Scenario::from_file(f, s.origin())?
                }
                None => s,
            })
        };
        for (file, text) in BUNDLED {
            maps.push(Arc::new(cap(Scenario::from_json(
                text,
                &format!("maps/{file}"),
            )?)?));
        }
        let mut default = 0;
        for (i, path) in extra.iter().enumerate() {
            let s = Arc::new(cap(Scenario::load(path)?)?);
            let at = match maps.iter().position(|m| m.name() == s.name()) {
                Some(j) => {
                    maps[j] = s;
                    j
                }
                None => {
                    maps.push(s);
                    maps.len() - 1
                }
            };
            if i == 0 {
                default = at;
            }
        }
        for m in &maps {
            crate::agents::by_name(m.opponent())?;
        }
        Ok(Catalogue { maps, default })
    }

    /// The map new sessions start on.
    pub fn default_map(&self) -> &Arc<Scenario> {
        &self.maps[self.default]
    }

    /// The map named `name`.
    pub fn get(&self, name: &str) -> Option<&Arc<Scenario>> {
        self.maps.iter().find(|m| m.name() == name)
    }

    /// The maps' names, in order.
    pub fn names(&self) -> Vec<String> {
        self.maps.iter().map(|m| m.name().to_string()).collect()
    }
}

/// The frames before `limit` at which map `s` sends units (waves and timed triggers),
/// at most 1000 of them, for the page's wave counter.
pub fn spawn_frames(s: &Scenario, limit: u32) -> Vec<u32> {
    let f = s.file();
    let mut out: Vec<u32> = f.waves.iter().flat_map(|w| wave_frames(w, limit)).collect();
    out.extend(f.triggers.iter().filter_map(|t| match t.when {
        crate::sim::Condition::Frame { frame } if frame < limit => Some(frame),
        _ => None,
    }));
    out.sort_unstable();
    out.dedup();
    out.truncate(1000);
    out
}

fn wave_frames(w: &Wave, limit: u32) -> impl Iterator<Item = u32> + '_ {
    let n = w.waves.unwrap_or(u32::MAX);
    (0..n)
        .map(move |k| w.start.saturating_add(k.saturating_mul(w.every.max(1))))
        .take_while(move |&t| t < limit)
        .take(1000)
}
