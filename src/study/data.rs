//! The training-data study (the thesis's Figure 6.35): how well the learned agent plays
//! after seeing a fraction of the expert's episodes — the first p % of them, or the 5 %
//! chosen by the thesis's ranking, episodes with the most not-yet-seen QSR states first.

use crate::learn::lbo::features::StateSpec;
use crate::learn::lbo::observed::{NONE, Observed};
use std::collections::{HashMap, HashSet};

/// The samples of the given episodes (their `group` indices), renumbered 0.. in the
/// order given, with the temporal links (`prev`) kept.
pub fn subset(o: &Observed, episodes: &[u32]) -> Observed {
    let new_group: HashMap<u32, u32> = episodes
        .iter()
        .enumerate()
        .map(|(i, &g)| (g, i as u32))
        .collect();
    let mut index = vec![NONE; o.samples.len()];
    let mut samples = Vec::new();
    for (i, s) in o.samples.iter().enumerate() {
        if let Some(&g) = new_group.get(&s.group) {
            index[i] = samples.len() as u32;
            let mut t = s.clone();
            t.group = g;
            t.prev = if s.prev == NONE {
                NONE
            } else {
                index[s.prev as usize]
            };
            samples.push(t);
        }
    }
    Observed {
        samples,
        episodes: episodes.len() as u32,
        sources: o.sources.clone(),
    }
}

/// Every episode, ordered greedily by how many QSR states (under `state`, window 0) it
/// adds to those of the episodes before it; ties go to the earlier episode.
pub fn rank_by_new_states(o: &Observed, state: &StateSpec) -> Vec<u32> {
    let mut one = state.clone();
    one.window = 0;
    let width = one.width();
    let mut x = vec![0f32; width];
    let mut per_episode: Vec<HashSet<u64>> = vec![HashSet::new(); o.episodes as usize];
    for s in &o.samples {
        one.encode(&[&s.view], &mut x);
        // FNV-1a over the codes' bits: a state key.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in &x {
            for b in v.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        if let Some(set) = per_episode.get_mut(s.group as usize) {
            set.insert(h);
        }
    }
    let mut seen: HashSet<u64> = HashSet::new();
    let mut left: Vec<u32> = (0..o.episodes).collect();
    let mut order = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let (pos, _) = left
            .iter()
            .enumerate()
            .map(|(i, &g)| {
                let new = per_episode[g as usize]
                    .iter()
                    .filter(|k| !seen.contains(*k))
                    .count();
                (i, new)
            })
            .fold((0, usize::MAX), |best, (i, n)| {
                if best.1 == usize::MAX || n > best.1 {
                    (i, n)
                } else {
                    best
                }
            });
        let g = left.remove(pos);
        seen.extend(per_episode[g as usize].iter().copied());
        order.push(g);
    }
    order
}
