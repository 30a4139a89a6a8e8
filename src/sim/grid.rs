//! A uniform spatial grid over the units, rebuilt once per frame, so collision and target
//! queries only look at nearby units (near-linear in the number of units).

/// Cell edge in pixels.
pub const CELL: i32 = 64;

/// Unit slots bucketed by the cell of their centre at the start of the frame.
#[derive(Clone, Debug, Default)]
pub struct SpatialGrid {
    cols: i32,
    rows: i32,
    cells: Vec<Vec<u32>>,
}

impl SpatialGrid {
    /// A grid covering a map of `width × height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        let cols = (width as i32).div_euclid(CELL) + 1;
        let rows = (height as i32).div_euclid(CELL) + 1;
        SpatialGrid {
            cols,
            rows,
            cells: vec![Vec::new(); (cols * rows) as usize],
        }
    }

    fn cell_of(&self, x: i32, y: i32) -> (i32, i32) {
        (
            x.div_euclid(CELL).clamp(0, self.cols - 1),
            y.div_euclid(CELL).clamp(0, self.rows - 1),
        )
    }

    /// Empties every cell (keeping their capacity: no allocation in steady state).
    pub fn clear(&mut self) {
        for c in &mut self.cells {
            c.clear();
        }
    }

    /// Adds unit slot `slot` at pixel (x, y).
    pub fn insert(&mut self, slot: u32, x: i32, y: i32) {
        let (cx, cy) = self.cell_of(x, y);
        self.cells[(cy * self.cols + cx) as usize].push(slot);
    }

    /// Calls `f` with every slot whose cell overlaps the pixel rectangle
    /// [x0, x1] × [y0, y1].
    pub fn for_each_in(&self, x0: i32, y0: i32, x1: i32, y1: i32, mut f: impl FnMut(u32)) {
        let (cx0, cy0) = self.cell_of(x0, y0);
        let (cx1, cy1) = self.cell_of(x1, y1);
        for cy in cy0..=cy1 {
            for cx in cx0..=cx1 {
                for &s in &self.cells[(cy * self.cols + cx) as usize] {
                    f(s);
                }
            }
        }
    }
}
