//! Data sets from learning traces: one sample per own unit per frame.
//!
//! [`Observed::from_traces`] reads the traces once (in parallel over episodes) into raw
//! samples: the unit's [`UnitView`], its raw action and a link to the same unit's sample
//! one frame earlier (for temporal windows). [`Observed::table`] then encodes them with a
//! [`StateSpec`] and labels them with the fixed [`Vocab`] of an [`ActionSpec`] — cheap
//! enough to run once per iteration of the representation search.

use super::features::{Feature, StateSpec, UnitView};
use super::labels::{
    ActionQsr, ActionSpec, CommandLabeller, LABELS_COMMANDS, RawAction, raw_action,
};
use crate::trace::{EpisodeTrace, Trace, TraceError, TraceReader};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// No such sample (the `prev` of a unit's first frame).
pub const NONE: u32 = u32::MAX;
/// Label index of an unlabelled sample.
pub const UNLABELLED: u16 = u16::MAX;

/// One own unit in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Index of the episode over all traces read (the cross-validation group).
    pub group: u32,
    pub frame: u32,
    pub unit: u32,
    /// Index of the same unit's sample in the previous frame, or [`NONE`].
    pub prev: u32,
    pub view: UnitView,
    /// What the unit did (`None`: no label, e.g. the episode's last frame).
    pub action: Option<RawAction>,
}

/// Where a trace came from, for a model's provenance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceProvenance {
    pub path: String,
    /// FNV-1a 64-bit hash of the file's bytes, hex.
    pub fnv1a64: String,
    pub map: String,
    pub agent: String,
    pub episodes: u32,
    /// The map's named regions (what RCC5 and the region features are computed against).
    #[serde(default)]
    pub regions: Vec<crate::game::Region>,
    /// `commands` when the labels were read from the frames' commands although the trace's
    /// header does not say so (`train --command-labels`); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<String>,
}

/// Where the action labels of a trace's frames are read from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LabelSource {
    /// As the trace's header says: the next frame's orders, or the frames' commands in a
    /// trace with `"labels": "commands"` (DAgger, DART).
    #[default]
    AsRecorded,
    /// The frames' commands in every trace ([`CommandLabeller`]): what the observed
    /// player told its units, not what they were doing a frame later.
    Commands,
}

/// All samples of a set of traces.
#[derive(Clone, Debug, Default)]
pub struct Observed {
    pub samples: Vec<Sample>,
    pub episodes: u32,
    pub sources: Vec<TraceProvenance>,
}

/// FNV-1a of a file's bytes, read in 1 MiB blocks.
fn hash_file(p: &Path) -> Result<u64, TraceError> {
    use std::io::Read;
    let io = |e| TraceError::Io {
        path: p.to_path_buf(),
        source: e,
    };
    let mut f = std::fs::File::open(p).map_err(io)?;
    let mut buf = vec![0u8; 1 << 20];
    let mut h: u64 = FNV_OFFSET;
    loop {
        let n = f.read(&mut buf).map_err(io)?;
        if n == 0 {
            return Ok(h);
        }
        h = fnv1a64_from(h, &buf[..n]);
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

fn fnv1a64_from(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// FNV-1a, 64 bits: a cheap, dependency-free fingerprint of a trace file.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_from(FNV_OFFSET, bytes)
}

/// Whether a trace's labels are its frames' commands (a labeller's, e.g. DAgger's expert)
/// rather than the observed player's next-frame orders.
fn labels_from_commands(h: &crate::trace::TraceHeader) -> bool {
    h.labels.as_deref() == Some(LABELS_COMMANDS)
}

/// One episode's samples. A unit inside its attack animation gets no label: it cannot take
/// a decision then (a new order cancels the shot, so the expert gives none and the learned
/// agent's realiser issues none), and its order is still the attack it is carrying out.
/// Labelled, those frames made "weapon cooling, standing" mean "attack" — the animation
/// outnumbers the frames where a Dragoon that has fired stands for one frame before it
/// walks away — and the learned Dragoons stood through their cooldown in attack orders
/// (docs/experiments/label-rules.md). The samples stay, unlabelled, as the next frames' history.
fn episode_samples(
    map: &crate::game::MapInfo,
    ep: &EpisodeTrace,
    group: u32,
    by_commands: bool,
) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut labeller = CommandLabeller::new();
    // Index (within this episode) of each unit's sample in the previous frame.
    let mut last: HashMap<u32, u32> = HashMap::new();
    let mut now: HashMap<u32, u32> = HashMap::new();
    for (i, f) in ep.frames.iter().enumerate() {
        let next = ep.frames.get(i + 1);
        now.clear();
        for me in &f.obs.own {
            if me.hp <= 0 {
                continue;
            }
            let idx = out.len() as u32;
            now.insert(me.id, idx);
            out.push(Sample {
                group,
                frame: f.obs.frame,
                unit: me.id,
                prev: last.get(&me.id).copied().unwrap_or(NONE),
                view: UnitView::from_obs_on(map, &f.obs, me),
                action: if by_commands {
                    // Called for every frame: the labeller remembers its moves.
                    labeller.label(map, &f.obs, me, &f.commands)
                } else {
                    next.and_then(|n| raw_action(map, &f.obs, me, &n.obs))
                }
                .filter(|_| !me.attacking),
            });
        }
        std::mem::swap(&mut last, &mut now);
    }
    out
}

impl Observed {
    /// Samples of in-memory traces (parallel over episodes; the order is the traces'
    /// order, so the result does not depend on the number of threads).
    pub fn from_loaded(traces: &[Trace]) -> Self {
        let mut jobs = Vec::new();
        for t in traces {
            for ep in &t.episodes {
                jobs.push((
                    &t.header.map_info,
                    ep,
                    jobs.len() as u32,
                    labels_from_commands(&t.header),
                ));
            }
        }
        let parts: Vec<Vec<Sample>> = jobs
            .par_iter()
            .map(|(map, ep, g, c)| episode_samples(map, ep, *g, *c))
            .collect();
        let mut samples = Vec::with_capacity(parts.iter().map(Vec::len).sum());
        for mut p in parts {
            let base = samples.len() as u32;
            for s in &mut p {
                if s.prev != NONE {
                    s.prev += base;
                }
            }
            samples.append(&mut p);
        }
        Observed {
            samples,
            episodes: jobs.len() as u32,
            sources: traces
                .iter()
                .map(|t| TraceProvenance {
                    path: "(in memory)".into(),
                    fnv1a64: String::new(),
                    map: t.header.map.clone(),
                    agent: t.header.agent.clone(),
                    episodes: t.episodes.len() as u32,
                    regions: t.header.map_info.regions.clone(),
                    labels: None,
                })
                .collect(),
        }
    }

    /// Reads trace files (each whole episode of a torn file is kept; what was dropped is
    /// logged) and builds their samples. Episodes are streamed: only the samples are kept,
    /// not the observations, so a large trace does not have to fit in memory.
    pub fn from_traces<P: AsRef<Path> + Sync>(paths: &[P]) -> Result<Self, TraceError> {
        Self::from_traces_labelled(paths, LabelSource::AsRecorded)
    }

    /// [`from_traces`](Self::from_traces) with the labels read from `labels`.
    pub fn from_traces_labelled<P: AsRef<Path> + Sync>(
        paths: &[P],
        labels: LabelSource,
    ) -> Result<Self, TraceError> {
        let per_file: Vec<(Vec<Vec<Sample>>, TraceProvenance)> = paths
            .par_iter()
            .map(|p| {
                let mut eps = Vec::new();
                let prov = Self::for_each_episode_labelled(p.as_ref(), labels, |ep| eps.push(ep))?;
                Ok((eps, prov))
            })
            .collect::<Result<_, TraceError>>()?;
        let mut o = Observed::default();
        for (eps, prov) in per_file {
            for samples in eps {
                o.append(Observed {
                    samples,
                    episodes: 1,
                    sources: Vec::new(),
                });
            }
            o.sources.push(prov);
        }
        Ok(o)
    }

    /// Streams the episodes of trace file `p` through `f`, each one's samples as
    /// [`from_traces`](Self::from_traces) builds them (`group` 0, `prev` numbered within the
    /// episode; each whole episode of a torn file, what was dropped logged), and returns the
    /// file's provenance. Only one episode's observations are in memory at a time.
    pub fn for_each_episode(
        p: &Path,
        f: impl FnMut(Vec<Sample>),
    ) -> Result<TraceProvenance, TraceError> {
        Self::for_each_episode_labelled(p, LabelSource::AsRecorded, f)
    }

    /// [`for_each_episode`](Self::for_each_episode) with the labels read from `labels`.
    pub fn for_each_episode_labelled(
        p: &Path,
        labels: LabelSource,
        mut f: impl FnMut(Vec<Sample>),
    ) -> Result<TraceProvenance, TraceError> {
        let hash = hash_file(p)?;
        let mut r = TraceReader::open(p)?;
        let map = r.header().map_info.clone();
        let recorded = labels_from_commands(r.header());
        let by_commands = recorded || labels == LabelSource::Commands;
        let mut episodes = 0u32;
        while let Some(ep) = r.next_episode()? {
            f(episode_samples(&map, &ep, 0, by_commands));
            episodes += 1;
        }
        if let Some(d) = r.dropped() {
            tracing::warn!("{}: {d}", p.display());
        }
        Ok(TraceProvenance {
            path: p.display().to_string(),
            fnv1a64: format!("{hash:016x}"),
            map: r.header().map.clone(),
            agent: r.header().agent.clone(),
            episodes,
            regions: map.regions.clone(),
            labels: (by_commands && !recorded).then(|| LABELS_COMMANDS.to_string()),
        })
    }

    /// Appends `part` (samples of later episodes, `group` and `prev` numbered from 0) as
    /// [`from_traces`](Self::from_traces) merges its files: episodes renumbered after this
    /// data's, `prev` shifted, sources appended.
    pub fn append(&mut self, mut part: Observed) {
        let base = self.samples.len() as u32;
        for s in &mut part.samples {
            s.group += self.episodes;
            if s.prev != NONE {
                s.prev += base;
            }
        }
        self.samples.append(&mut part.samples);
        self.episodes += part.episodes;
        self.sources.append(&mut part.sources);
    }

    /// The named regions of the (first) trace's map: what a representation's RCC5 and region
    /// features are computed against. (A model is learnt for one map; traces of other maps
    /// are encoded against the first map's regions.)
    pub fn regions(&self) -> &[crate::game::Region] {
        self.sources.first().map_or(&[], |s| &s.regions)
    }

    /// The label vocabulary of `spec` over every labelled sample, sorted.
    pub fn vocab(&self, spec: &ActionSpec) -> Vocab {
        let mut labels: Vec<ActionQsr> = self
            .samples
            .iter()
            .filter_map(|s| s.action.as_ref().map(|a| spec.qsr(a)))
            .collect();
        labels.sort();
        labels.dedup();
        Vocab {
            spec: spec.clone(),
            labels,
        }
    }

    /// Indices of the labelled samples, thinned to at most `max_rows` by keeping every
    /// s-th one (s = ⌈labelled / max_rows⌉): consecutive frames are nearly identical, so a
    /// regular stride keeps the variety at a fraction of the cost. `max_rows = 0`: all.
    pub fn rows(&self, max_rows: usize) -> Vec<u32> {
        let labelled: Vec<u32> = (0..self.samples.len() as u32)
            .filter(|&i| self.samples[i as usize].action.is_some())
            .collect();
        if max_rows == 0 || labelled.len() <= max_rows {
            return labelled;
        }
        let stride = labelled.len().div_ceil(max_rows);
        labelled.into_iter().step_by(stride).collect()
    }

    /// The views of sample `i` and its `window` predecessors, current first.
    pub fn history(&self, i: u32, window: u8, out: &mut Vec<u32>) {
        out.clear();
        let mut j = i;
        out.push(j);
        for _ in 0..window {
            let p = self.samples[j as usize].prev;
            if p == NONE {
                break;
            }
            j = p;
            out.push(j);
        }
    }

    /// The one-frame encodings under `state` (its window ignored) of samples `rows` and of
    /// their predecessors up to `window` frames back: what [`table_from`](Self::table_from)
    /// assembles the table of any window up to `window` from, so that candidates which
    /// differ only in window and learner encode each frame once.
    pub fn frames(&self, state: &StateSpec, rows: &[u32], window: u8) -> Frames {
        let mut samples = Vec::with_capacity(rows.len() * (window as usize + 1));
        let mut hist = Vec::with_capacity(window as usize + 1);
        for &i in rows {
            self.history(i, window, &mut hist);
            samples.extend_from_slice(&hist);
        }
        samples.sort_unstable();
        samples.dedup();
        let frame = StateSpec {
            window: 0,
            ..state.clone()
        };
        let width = frame.width();
        let parts: Vec<Vec<f32>> = samples
            .par_chunks(4096)
            .map(|chunk| {
                let mut x = vec![0.0f32; chunk.len() * width];
                let mut buf = frame.buffer();
                for (r, &i) in chunk.iter().enumerate() {
                    let v = [&self.samples[i as usize].view];
                    frame.encode_with(&v, &mut buf, &mut x[r * width..(r + 1) * width]);
                }
                x
            })
            .collect();
        Frames {
            samples,
            width,
            window,
            x: parts.concat(),
        }
    }

    /// [`table`](Self::table) from the frame encodings `frames` of `state` (made by
    /// [`frames`](Self::frames) with the same representation, a window at least `state`'s,
    /// and rows including `rows`): the same table, each frame copied instead of encoded.
    pub fn table_from(
        &self,
        frames: &Frames,
        state: &StateSpec,
        vocab: &Vocab,
        rows: &[u32],
    ) -> Table {
        assert!(state.window <= frames.window, "frames of a shorter window");
        let fw = frames.width;
        let width = fw * (state.window as usize + 1);
        debug_assert_eq!(width, state.width());
        let mut t = Table {
            features: state.features(),
            x: vec![0.0f32; rows.len() * width],
            y: Vec::with_capacity(rows.len()),
            groups: Vec::with_capacity(rows.len()),
            classes: vocab.labels.len(),
        };
        let mut hist = Vec::with_capacity(state.window as usize + 1);
        for (r, &i) in rows.iter().enumerate() {
            self.history(i, state.window, &mut hist);
            let out = &mut t.x[r * width..(r + 1) * width];
            for (w, dst) in out.chunks_exact_mut(fw).enumerate() {
                // A missing earlier frame repeats the earliest one known (`encode_on`).
                let j = hist[w.min(hist.len() - 1)];
                let at = frames
                    .samples
                    .binary_search(&j)
                    .expect("frames hold the rows' histories");
                dst.copy_from_slice(&frames.x[at * fw..(at + 1) * fw]);
            }
            let s = &self.samples[i as usize];
            t.y.push(s.action.as_ref().map_or(UNLABELLED, |a| vocab.index(a)));
            t.groups.push(s.group);
        }
        t
    }

    /// Encodes samples `rows` with `state` and labels them with `vocab`.
    pub fn table(&self, state: &StateSpec, vocab: &Vocab, rows: &[u32]) -> Table {
        let width = state.width();
        let chunks: Vec<(Vec<f32>, Vec<u16>, Vec<u32>)> = rows
            .par_chunks(4096)
            .map(|chunk| {
                let mut x = vec![0.0f32; chunk.len() * width];
                let mut y = Vec::with_capacity(chunk.len());
                let mut g = Vec::with_capacity(chunk.len());
                let mut hist = Vec::with_capacity(state.window as usize + 1);
                let mut views: Vec<&UnitView> = Vec::with_capacity(state.window as usize + 1);
                let mut buf = state.buffer();
                for (r, &i) in chunk.iter().enumerate() {
                    self.history(i, state.window, &mut hist);
                    views.clear();
                    views.extend(hist.iter().map(|&j| &self.samples[j as usize].view));
                    state.encode_with(&views, &mut buf, &mut x[r * width..(r + 1) * width]);
                    let s = &self.samples[i as usize];
                    y.push(s.action.as_ref().map_or(UNLABELLED, |a| vocab.index(a)));
                    g.push(s.group);
                }
                (x, y, g)
            })
            .collect();
        let mut t = Table {
            features: state.features(),
            x: Vec::with_capacity(rows.len() * width),
            y: Vec::with_capacity(rows.len()),
            groups: Vec::with_capacity(rows.len()),
            classes: vocab.labels.len(),
        };
        for (x, y, g) in chunks {
            t.x.extend(x);
            t.y.extend(y);
            t.groups.extend(g);
        }
        t
    }
}

/// One-frame encodings of samples under one representation ([`Observed::frames`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Frames {
    /// The samples encoded, ascending.
    samples: Vec<u32>,
    /// Features of one frame.
    width: usize,
    /// The longest window whose histories are held.
    window: u8,
    /// Row-major encodings, one row per sample.
    x: Vec<f32>,
}

/// The label vocabulary: every action QSR seen, under one fixed [`ActionSpec`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vocab {
    pub spec: ActionSpec,
    pub labels: Vec<ActionQsr>,
}

impl Vocab {
    /// Index of a raw action's label, or [`UNLABELLED`] when it is not in the vocabulary.
    pub fn index(&self, a: &RawAction) -> u16 {
        let q = self.spec.qsr(a);
        self.labels
            .binary_search(&q)
            .map_or(UNLABELLED, |i| i as u16)
    }

    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Short names of the labels (ARFF class values).
    pub fn names(&self) -> Vec<String> {
        self.labels
            .iter()
            .map(|l| self.spec.short_name(l))
            .collect()
    }
}

/// Encoded samples, row-major: `x[r * width + f]` is feature f of row r (a categorical
/// code, exact in f32, or a number); `y[r]` the label; `groups[r]` the episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub features: Vec<Feature>,
    pub x: Vec<f32>,
    pub y: Vec<u16>,
    pub groups: Vec<u32>,
    pub classes: usize,
}

impl Table {
    pub fn width(&self) -> usize {
        self.features.len()
    }
    pub fn len(&self) -> usize {
        self.y.len()
    }
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }
    pub fn row(&self, r: usize) -> &[f32] {
        let w = self.width();
        &self.x[r * w..(r + 1) * w]
    }

    /// The table as a `learn::Dataset` (nominal attributes for categorical features, numeric
    /// ones otherwise, episodes as groups): what the learners fit on. Built column by column,
    /// once per representation (the folds of a cross-validation are row subsets of it).
    pub fn to_dataset(
        &self,
        class_values: Vec<String>,
    ) -> Result<crate::learn::Dataset, crate::learn::DatasetError> {
        use crate::learn::{Attribute, AttributeKind, Column, Dataset};
        let w = self.width();
        let n = self.len();
        let mut attributes = Vec::with_capacity(w);
        let mut columns = Vec::with_capacity(w);
        for feat in &self.features {
            if feat.card == 0 {
                attributes.push(Attribute {
                    name: feat.name.clone(),
                    kind: AttributeKind::Numeric,
                });
                columns.push(Column::Numeric(vec![0.0; n]));
            } else {
                attributes.push(Attribute {
                    name: feat.name.clone(),
                    kind: AttributeKind::Nominal((0..feat.card).map(|v| v.to_string()).collect()),
                });
                columns.push(Column::U8(vec![0; n]));
            }
        }
        // Transposed in blocks of rows, so that the rows read stay in cache while every
        // column takes its part (column by column, each read strode through the table).
        const BLOCK: usize = 64;
        for start in (0..n).step_by(BLOCK) {
            let rows = start..(start + BLOCK).min(n);
            for (f, col) in columns.iter_mut().enumerate() {
                match col {
                    Column::Numeric(c) => {
                        for r in rows.clone() {
                            c[r] = self.x[r * w + f] as f64;
                        }
                    }
                    Column::U8(c) => {
                        for r in rows.clone() {
                            c[r] = self.x[r * w + f] as u8;
                        }
                    }
                    Column::U16(_) => unreachable!("built as u8 or numeric above"),
                }
            }
        }
        let mut d = Dataset::from_columns(
            "qsrmicro",
            attributes,
            columns,
            "action",
            class_values,
            self.y.clone(),
        )?;
        d.set_groups(self.groups.clone())?;
        Ok(d)
    }
}
