//! Conceptual neighbourhoods: for each calculus, the graph of relations that can follow
//! each other under continuous motion, its all-pairs shortest-path table, and the
//! conceptual-neighbourhood (CN) distance between two QSR tuples that deployment uses to
//! rank sampled points and targets.

/// The all-pairs shortest-path lengths of one relation set's neighbourhood graph.
///
/// Relations are indexed `0..n`; the table is precomputed once (n ≤ 255), so a distance
/// is one array read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Neighbourhood {
    n: usize,
    dist: Vec<u8>,
}

/// Marks a pair with no path in an unconnected graph before it is closed.
const UNREACHABLE: u8 = u8::MAX;

impl Neighbourhood {
    /// The neighbourhood of `n` relations with the given undirected edges.
    ///
    /// # Panics
    /// If `n` is 0 or above 254, an edge names a relation ≥ `n`, or the graph is not
    /// connected (a CN distance must be finite). These are programming errors in the
    /// calculus tables, not user input.
    pub fn from_edges(n: usize, edges: &[(usize, usize)]) -> Self {
        assert!(
            n > 0 && n < UNREACHABLE as usize,
            "neighbourhood of {n} relations"
        );
        let mut dist = vec![UNREACHABLE; n * n];
        for i in 0..n {
            dist[i * n + i] = 0;
        }
        for &(a, b) in edges {
            assert!(a < n && b < n, "edge ({a}, {b}) outside 0..{n}");
            if a != b {
                dist[a * n + b] = 1;
                dist[b * n + a] = 1;
            }
        }
        // Floyd–Warshall: the graphs are small (≤ 81 QTC_C states).
        for k in 0..n {
            for i in 0..n {
                let dik = dist[i * n + k];
                if dik == UNREACHABLE {
                    continue;
                }
                for j in 0..n {
                    let dkj = dist[k * n + j];
                    if dkj == UNREACHABLE {
                        continue;
                    }
                    let via = dik.saturating_add(dkj);
                    if via < dist[i * n + j] {
                        dist[i * n + j] = via;
                    }
                }
            }
        }
        assert!(
            dist.iter().all(|&d| d != UNREACHABLE),
            "neighbourhood graph of {n} relations is not connected"
        );
        Neighbourhood { n, dist }
    }

    /// A path 0 – 1 – … – (n−1): ordered relations such as rings and health bins.
    pub fn path(n: usize) -> Self {
        let edges: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        Self::from_edges(n, &edges)
    }

    /// A cycle: relation k next to k ± 1 (mod n).
    pub fn cycle(n: usize) -> Self {
        let mut edges: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        if n > 2 {
            edges.push((n - 1, 0));
        }
        Self::from_edges(n, &edges)
    }

    /// The same neighbourhood with one extra relation `n` ("no relation", e.g. an empty
    /// slot) at distance max(1, diameter) from every other relation. This keeps the
    /// distance a metric: d(x, y) ≤ diameter ≤ d(x, empty) + d(empty, y).
    pub fn with_empty(&self) -> Self {
        let n = self.n + 1;
        assert!(n < UNREACHABLE as usize);
        let e = self.diameter().max(1) as u8;
        let mut dist = vec![e; n * n];
        for i in 0..self.n {
            dist[i * n..i * n + self.n].copy_from_slice(&self.dist[i * self.n..(i + 1) * self.n]);
        }
        dist[n * n - 1] = 0;
        Neighbourhood { n, dist }
    }

    /// Number of relations.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the set is empty (never: constructors require n ≥ 1).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Shortest-path length between relations `a` and `b`.
    #[inline]
    pub fn distance(&self, a: usize, b: usize) -> u32 {
        self.dist[a * self.n + b] as u32
    }

    /// Whether `a` and `b` are conceptual neighbours (distance 1).
    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        self.distance(a, b) == 1
    }

    /// The longest shortest path.
    pub fn diameter(&self) -> u32 {
        self.dist.iter().copied().max().unwrap_or(0) as u32
    }

    /// The raw row-major table (n × n).
    pub fn table(&self) -> &[u8] {
        &self.dist
    }
}

/// The CN distance between two QSR tuples with the same layout: the sum over features
/// of each feature's shortest-path length, optionally weighted.
///
/// All tables are concatenated into one flat array so a distance is one pass over the
/// tuple with one read per feature.
#[derive(Clone, Debug, PartialEq)]
pub struct TupleMetric {
    table: Vec<u8>,
    /// Per feature: offset of its table in `table`, and its number of relations.
    feats: Vec<(u32, u32)>,
    /// Number of relations of each feature.
    cards: Vec<u8>,
    weights: Option<Vec<f32>>,
}

impl TupleMetric {
    /// A metric over tuples whose feature i has the neighbourhood `features[i]`.
    pub fn new(features: &[Neighbourhood]) -> Self {
        let mut table = Vec::new();
        let mut feats = Vec::with_capacity(features.len());
        let mut cards = Vec::with_capacity(features.len());
        for f in features {
            feats.push((table.len() as u32, f.len() as u32));
            cards.push(f.len() as u8);
            table.extend_from_slice(f.table());
        }
        TupleMetric {
            table,
            feats,
            cards,
            weights: None,
        }
    }

    /// The same metric with per-feature weights (used by [`Self::weighted_distance`]).
    ///
    /// # Errors
    /// If the number of weights differs from the number of features, or a weight is
    /// negative or not finite.
    pub fn with_weights(mut self, weights: Vec<f32>) -> Result<Self, String> {
        if weights.len() != self.feats.len() {
            return Err(format!(
                "{} weights for {} features",
                weights.len(),
                self.feats.len()
            ));
        }
        if let Some((i, w)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !w.is_finite() || **w < 0.0)
        {
            return Err(format!("weight {i} is {w}: weights must be finite and ≥ 0"));
        }
        self.weights = Some(weights);
        Ok(self)
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        self.feats.len()
    }

    /// Whether the metric has no features.
    pub fn is_empty(&self) -> bool {
        self.feats.is_empty()
    }

    /// Number of relations of each feature.
    pub fn cardinalities(&self) -> &[u8] {
        &self.cards
    }

    /// Unweighted CN distance: Σ shortest-path length per feature.
    ///
    /// Both tuples must have [`Self::len`] values (extra values are ignored), each below
    /// its feature's cardinality (checked in debug builds; an out-of-range value reads
    /// another feature's table, or panics past the end).
    #[inline]
    pub fn distance(&self, a: &[u8], b: &[u8]) -> u32 {
        debug_assert_eq!(a.len(), self.feats.len());
        debug_assert_eq!(b.len(), self.feats.len());
        let mut sum = 0u32;
        for ((&(off, n), &x), &y) in self.feats.iter().zip(a).zip(b) {
            debug_assert!((x as u32) < n && (y as u32) < n);
            sum += self.table[(off + x as u32 * n + y as u32) as usize] as u32;
        }
        sum
    }

    /// A query for ranking many candidates against one tuple `a` (the predicted
    /// action or state): each feature's table row for `a` is copied out once into a
    /// 256-entry row (indexed by any `u8`, so no bounds checks), and each candidate costs
    /// one read per feature.
    pub fn query(&self, a: &[u8]) -> CnQuery {
        debug_assert_eq!(a.len(), self.feats.len());
        let rows = self
            .feats
            .iter()
            .zip(a)
            .map(|(&(off, n), &x)| {
                let mut row = [0u8; 256];
                let start = (off + x as u32 * n) as usize;
                row[..n as usize].copy_from_slice(&self.table[start..start + n as usize]);
                row
            })
            .collect();
        CnQuery { rows }
    }

    /// Weighted CN distance: Σ wᵢ · shortest-path length (the plain distance when no
    /// weights were set).
    #[inline]
    pub fn weighted_distance(&self, a: &[u8], b: &[u8]) -> f32 {
        let Some(w) = &self.weights else {
            return self.distance(a, b) as f32;
        };
        let mut sum = 0f32;
        for (((&(off, n), &x), &y), &wi) in self.feats.iter().zip(a).zip(b).zip(w) {
            sum += wi * self.table[(off + x as u32 * n + y as u32) as usize] as f32;
        }
        sum
    }
}

/// The CN distances from one fixed tuple (see [`TupleMetric::query`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CnQuery {
    /// Per feature: the distance from the fixed tuple's value to each value (values at
    /// or above the feature's cardinality read 0).
    rows: Vec<[u8; 256]>,
}

impl CnQuery {
    /// The CN distance from the fixed tuple to `b` (same contract as
    /// [`TupleMetric::distance`]).
    #[inline]
    pub fn distance(&self, b: &[u8]) -> u32 {
        self.rows
            .iter()
            .zip(b)
            .map(|(row, &y)| row[y as usize] as u32)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_cycle_and_empty_distances() {
        let p = Neighbourhood::path(5);
        assert_eq!(p.distance(0, 4), 4);
        assert_eq!(p.distance(3, 1), 2);
        assert_eq!(p.diameter(), 4);
        let c = Neighbourhood::cycle(8);
        assert_eq!(c.distance(0, 7), 1);
        assert_eq!(c.distance(1, 5), 4);
        assert_eq!(c.distance(6, 1), 3);
        let e = p.with_empty();
        assert_eq!(e.len(), 6);
        assert_eq!(e.distance(5, 0), 4);
        assert_eq!(e.distance(2, 5), 4);
        assert_eq!(e.distance(5, 5), 0);
        assert_eq!(e.distance(0, 4), 4);
    }

    #[test]
    fn tuple_metric_sums_and_weights() {
        let m = TupleMetric::new(&[Neighbourhood::path(3), Neighbourhood::cycle(4)]);
        assert_eq!(m.distance(&[0, 0], &[2, 3]), 2 + 1);
        assert_eq!(m.distance(&[1, 2], &[1, 2]), 0);
        let q = m.query(&[0, 0]);
        assert_eq!(q.distance(&[2, 3]), 3);
        assert_eq!(q.distance(&[0, 2]), 2);
        assert_eq!(q.distance(&[0, 0]), 0);
        let w = m.clone().with_weights(vec![0.5, 2.0]).unwrap();
        assert_eq!(w.weighted_distance(&[0, 0], &[2, 3]), 0.5 * 2.0 + 2.0);
        assert!(m.clone().with_weights(vec![1.0]).is_err());
        assert!(m.with_weights(vec![1.0, -1.0]).is_err());
    }

    #[test]
    #[should_panic(expected = "not connected")]
    fn disconnected_graph_is_rejected() {
        Neighbourhood::from_edges(3, &[(0, 1)]);
    }
}
