//! A uniform spatial grid over the units, rebuilt once per frame (a counting sort into
//! flat arrays: no allocation in steady state), so collision and target queries only look
//! at nearby units: near-linear in the number of units.

/// Cell edge in pixels.
pub const CELL: i32 = 64;

/// With at most this many units, queries scan every unit instead (faster than cells).
const SMALL: usize = 24;

/// Unit slots bucketed by the cell of their centre at the start of the frame.
#[derive(Clone, Debug, Default)]
pub struct SpatialGrid {
    cols: i32,
    rows: i32,
    /// Slots of cell c are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
    /// (x, y, slot) of every unit inserted since the last build, pixels.
    pending: Vec<(i32, i32, u32)>,
    /// Every slot inserted (for small worlds).
    all: Vec<u32>,
    /// Fill positions while building.
    cursor: Vec<u32>,
}

impl SpatialGrid {
    /// A grid covering a map of `width × height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        let cols = (width as i32).div_euclid(CELL) + 1;
        let rows = (height as i32).div_euclid(CELL) + 1;
        SpatialGrid {
            cols,
            rows,
            start: vec![0; (cols * rows + 1) as usize],
            ..Default::default()
        }
    }

    fn cell_of(&self, x: i32, y: i32) -> (i32, i32) {
        (
            x.div_euclid(CELL).clamp(0, self.cols - 1),
            y.div_euclid(CELL).clamp(0, self.rows - 1),
        )
    }

    /// Empties the grid (keeping capacity).
    pub fn clear(&mut self) {
        self.pending.clear();
        self.all.clear();
    }

    /// Adds unit slot `slot` at pixel (x, y); call [`SpatialGrid::build`] before querying.
    pub fn insert(&mut self, slot: u32, x: i32, y: i32) {
        self.pending.push((x, y, slot));
        self.all.push(slot);
    }

    /// Sorts the inserted slots into their cells.
    pub fn build(&mut self) {
        if self.all.len() <= SMALL {
            return;
        }
        // Cells are worked out here, not on insert: small worlds never need them.
        for e in self.pending.iter_mut() {
            let (cx, cy) = (
                e.0.div_euclid(CELL).clamp(0, self.cols - 1),
                e.1.div_euclid(CELL).clamp(0, self.rows - 1),
            );
            e.0 = cy * self.cols + cx;
        }
        self.start.iter_mut().for_each(|s| *s = 0);
        for &(c, _, _) in &self.pending {
            self.start[c as usize + 1] += 1;
        }
        for c in 1..self.start.len() {
            self.start[c] += self.start[c - 1];
        }
        self.items.clear();
        self.items.resize(self.pending.len(), 0);
        // Fill from the back of each cell so slots keep their order within a cell.
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[1..]);
        for &(c, _, s) in self.pending.iter().rev() {
            self.cursor[c as usize] -= 1;
            self.items[self.cursor[c as usize] as usize] = s;
        }
    }

    /// Calls `f` with every slot whose cell overlaps the pixel rectangle
    /// [x0, x1] × [y0, y1] (in a small world: every slot).
    pub fn for_each_in(&self, x0: i32, y0: i32, x1: i32, y1: i32, mut f: impl FnMut(u32)) {
        if self.all.len() <= SMALL {
            for &s in &self.all {
                f(s);
            }
            return;
        }
        let (cx0, cy0) = self.cell_of(x0, y0);
        let (cx1, cy1) = self.cell_of(x1, y1);
        for cy in cy0..=cy1 {
            let row = (cy * self.cols) as usize;
            let (a, b) = (
                self.start[row + cx0 as usize] as usize,
                self.start[row + cx1 as usize + 1] as usize,
            );
            for &s in &self.items[a..b] {
                f(s);
            }
        }
    }
}
