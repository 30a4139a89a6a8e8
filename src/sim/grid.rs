//! A spatial index over the units, rebuilt once per frame (a counting sort into horizontal
//! bands, then each band sorted by x; flat arrays, no allocation in steady state), so
//! collision and target queries only look at nearby units: near-linear in the number of
//! units.
//!
//! A query visits, in each band its rectangle overlaps, exactly the units whose centre x
//! lies in the rectangle's x range (a binary search, then a contiguous run), so it sees
//! fewer far-away units than square cells would and costs one slice per band.

/// Band height in pixels.
pub const CELL: i32 = 32;

/// With at most this many units, queries scan every unit instead (faster than bands).
const SMALL: usize = 24;

/// One indexed unit: its centre x at the start of the frame (pixels) and its slot.
#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    x: i32,
    slot: u32,
}

/// Unit slots bucketed by the band of their centre at the start of the frame.
#[derive(Clone, Debug, Default)]
pub struct SpatialGrid {
    rows: i32,
    /// Entries of band r are `items[start[r]..start[r + 1]]`, sorted by x.
    start: Vec<u32>,
    items: Vec<Entry>,
    /// (band, entry) of every unit inserted since the last build.
    pending: Vec<(u32, Entry)>,
    /// Every slot inserted (for small worlds).
    all: Vec<u32>,
    /// Fill positions while building.
    cursor: Vec<u32>,
}

impl SpatialGrid {
    /// An index covering a map of `width × height` pixels.
    pub fn new(_width: u32, height: u32) -> Self {
        let rows = (height as i32).div_euclid(CELL) + 1;
        SpatialGrid {
            rows,
            start: vec![0; (rows + 1) as usize],
            ..Default::default()
        }
    }

    fn row_of(&self, y: i32) -> i32 {
        y.div_euclid(CELL).clamp(0, self.rows - 1)
    }

    /// Empties the index (keeping capacity).
    pub fn clear(&mut self) {
        self.pending.clear();
        self.all.clear();
    }

    /// Adds unit slot `slot` at pixel (x, y); call [`SpatialGrid::build`] before querying.
    pub fn insert(&mut self, slot: u32, x: i32, y: i32) {
        let r = self.row_of(y);
        self.pending.push((r as u32, Entry { x, slot }));
        self.all.push(slot);
    }

    /// Sorts the inserted slots into their bands, each by x.
    pub fn build(&mut self) {
        if self.all.len() <= SMALL {
            return;
        }
        self.start.fill(0);
        for &(r, _) in &self.pending {
            self.start[r as usize + 1] += 1;
        }
        for r in 1..self.start.len() {
            self.start[r] += self.start[r - 1];
        }
        self.items.clear();
        self.items.resize(self.pending.len(), Entry::default());
        self.cursor.clear();
        self.cursor
            .extend_from_slice(&self.start[..self.start.len() - 1]);
        for &(r, e) in &self.pending {
            let c = &mut self.cursor[r as usize];
            self.items[*c as usize] = e;
            *c += 1;
        }
        for r in 0..self.rows as usize {
            let (a, b) = (self.start[r] as usize, self.start[r + 1] as usize);
            self.items[a..b].sort_unstable_by_key(|e| (e.x, e.slot));
        }
    }

    /// Calls `f` with every slot whose centre (at build time) lies in a band overlapping
    /// [y0, y1] and at an x in [x0, x1], pixels (in a small world: every slot). The
    /// order of the calls is unspecified.
    pub fn for_each_in(&self, x0: i32, y0: i32, x1: i32, y1: i32, mut f: impl FnMut(u32)) {
        if self.all.len() <= SMALL {
            for &s in &self.all {
                f(s);
            }
            return;
        }
        let (r0, r1) = (self.row_of(y0), self.row_of(y1));
        for r in r0..=r1 {
            let band =
                &self.items[self.start[r as usize] as usize..self.start[r as usize + 1] as usize];
            let k = band.partition_point(|e| e.x < x0);
            for e in &band[k..] {
                if e.x > x1 {
                    break;
                }
                f(e.slot);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_finds_exactly_the_centres_in_range() {
        let mut g = SpatialGrid::new(1000, 1000);
        g.clear();
        let pts: Vec<(i32, i32)> = (0..200)
            .map(|i| ((i * 37) % 1000, (i * 91) % 1000))
            .collect();
        for (s, &(x, y)) in pts.iter().enumerate() {
            g.insert(s as u32, x, y);
        }
        g.build();
        let (x0, y0, x1, y1) = (300, 250, 520, 470);
        let mut got = Vec::new();
        g.for_each_in(x0, y0, x1, y1, |s| got.push(s));
        got.sort_unstable();
        // Bands are CELL px tall: rows overlapping [y0, y1] are included whole.
        let (b0, b1) = (
            y0.div_euclid(CELL) * CELL,
            (y1.div_euclid(CELL) + 1) * CELL - 1,
        );
        let want: Vec<u32> = (0..pts.len() as u32)
            .filter(|&s| {
                let (x, y) = pts[s as usize];
                x >= x0 && x <= x1 && y >= b0 && y <= b1
            })
            .collect();
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }
}
