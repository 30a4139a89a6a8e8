//! Directions in Brood War's unit: 1/256 of a full circle, in integer arithmetic so every
//! platform computes the same headings and velocities, bit for bit.
//!
//! Direction 0 points east and directions grow clockwise on screen (y down), so a
//! direction `d` is the angle `d · 2π / 256` of BWAPI's `getAngle`.

/// sin(i · 2π/256) · 65536 for i in 0..=64 (a quarter circle).
const QUARTER_SINE: [i32; 65] = [
    0, 1608, 3216, 4821, 6424, 8022, 9616, 11204, 12785, 14359, 15924, 17479, 19024, 20557, 22078,
    23586, 25080, 26558, 28020, 29466, 30893, 32303, 33692, 35062, 36410, 37736, 39040, 40320,
    41576, 42806, 44011, 45190, 46341, 47464, 48559, 49624, 50660, 51665, 52639, 53581, 54491,
    55368, 56212, 57022, 57798, 58538, 59244, 59914, 60547, 61145, 61705, 62228, 62714, 63162,
    63572, 63944, 64277, 64571, 64827, 65043, 65220, 65358, 65457, 65516, 65536,
];

/// sin(i · 2π/256) · 65536 for every direction i in 0..256, unfolded from the quarter
/// table at compile time (one lookup instead of four cases).
const SINE: [i32; 256] = {
    let mut t = [0; 256];
    let mut d = 0;
    while d < 256 {
        t[d] = match d {
            0..=64 => QUARTER_SINE[d],
            65..=128 => QUARTER_SINE[128 - d],
            129..=192 => -QUARTER_SINE[d - 128],
            _ => -QUARTER_SINE[256 - d],
        };
        d += 1;
    }
    t
};

/// Sine of direction `d` (1/256 circle), scaled by 65536.
pub fn sin65536(d: i32) -> i32 {
    // d & 255 is d.rem_euclid(256) for every i32 (two's complement).
    SINE[(d & 255) as usize]
}

/// Cosine of direction `d` (1/256 circle), scaled by 65536.
pub fn cos65536(d: i32) -> i32 {
    sin65536(d + 64)
}

/// tan((a + ½) · 2π/256) · 65536 for a in 0..32: the ratios min/max at which the
/// nearest direction within an octant steps from a to a + 1.
const OCTANT_STEPS: [i64; 32] = [
    804, 2414, 4026, 5644, 7268, 8901, 10545, 12202, 13874, 15564, 17273, 19005, 20762, 22546,
    24360, 26208, 28093, 30018, 31986, 34002, 36071, 38196, 40382, 42636, 44963, 47369, 49863,
    52451, 55144, 57950, 60880, 63947,
];

/// Width of the buckets of `STEP_BUCKETS`: `OCTANT_STEPS` entries are more than 1024
/// apart, so a bucket holds at most one of them.
const BUCKET_SHIFT: u32 = 10;

/// Per bucket b of quotients q (q >> `BUCKET_SHIFT` == b, q in 0..65536): how many
/// `OCTANT_STEPS` entries lie below the bucket, and the entry inside it (`i64::MAX`
/// when none), so that the number of entries ≤ q is one lookup and one comparison.
const STEP_BUCKETS: [(i32, i64); 64] = {
    let mut t = [(0, i64::MAX); 64];
    let mut b = 0;
    while b < 64 {
        let lo = (b as i64) << BUCKET_SHIFT;
        let hi = lo + (1 << BUCKET_SHIFT);
        let mut k = 0;
        while k < 32 {
            if OCTANT_STEPS[k] < lo {
                t[b].0 += 1;
            } else if OCTANT_STEPS[k] < hi {
                t[b].1 = OCTANT_STEPS[k];
            }
            k += 1;
        }
        b += 1;
    }
    t
};

/// The number of `OCTANT_STEPS` entries t with t · max < min · 65536, for
/// 0 ≤ min ≤ max and max > 0: for integers that is t ≤ q = ⌊(min · 65536 − 1) / max⌋
/// (none when min is 0), and q < 65536 indexes `STEP_BUCKETS`. One division instead of
/// a binary search of five multiplications and comparisons.
fn steps_below(min: i64, max: i64) -> i32 {
    if min == 0 {
        return 0;
    }
    let q = ((min * 65536 - 1) as u64 / max as u64) as i64;
    let (below, inside) = STEP_BUCKETS[(q >> BUCKET_SHIFT) as usize];
    below + i32::from(inside <= q)
}

/// The nearest direction (0..256) of the vector (dx, dy), y down; 0 for the null vector.
///
/// Integer only: the octant from the signs and the larger axis, then the angle within it
/// from the ratio min/max against the table of half-step tangents (`steps_below`).
pub fn direction_of(dx: i64, dy: i64) -> i32 {
    if dx == 0 && dy == 0 {
        return 0;
    }
    let (ax, ay) = (dx.abs(), dy.abs());
    let (min, max) = if ax >= ay { (ay, ax) } else { (ax, ay) };
    let k = steps_below(min, max);
    // Angle from the x axis within the first quadrant, 0..=64.
    let a = if ax >= ay { k } else { 64 - k };
    let d = match (dx >= 0, dy >= 0) {
        (true, true) => a,
        (false, true) => 128 - a,
        (false, false) => 128 + a,
        (true, false) => 256 - a,
    };
    d.rem_euclid(256)
}

/// Signed difference `to − from` in directions, in −128..128.
pub fn direction_delta(from: i32, to: i32) -> i32 {
    (to - from + 128).rem_euclid(256) - 128
}

/// Turns `from` towards `to` by at most `rate` directions; returns the new direction.
pub fn turn_towards(from: i32, to: i32, rate: i32) -> i32 {
    let delta = direction_delta(from, to);
    let step = delta.clamp(-rate, rate);
    (from + step).rem_euclid(256)
}

/// `d · 2π / 256` for every direction d in 0..256, worked out at compile time with the
/// same operations as at run time (IEEE multiplication and division are correctly
/// rounded either way, so every entry is the same bits).
const RADIANS: [f64; 256] = {
    let mut t = [0.0; 256];
    let mut d = 0;
    while d < 256 {
        t[d] = d as f64 * std::f64::consts::TAU / 256.0;
        d += 1;
    }
    t
};

/// A direction in radians (0..2π), as BWAPI's `getAngle` reports it.
pub fn to_radians(d: i32) -> f64 {
    // d & 255 is d.rem_euclid(256) for every i32 (two's complement).
    RADIANS[(d & 255) as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cardinal_directions() {
        assert_eq!(direction_of(10, 0), 0);
        assert_eq!(direction_of(0, 10), 64);
        assert_eq!(direction_of(-10, 0), 128);
        assert_eq!(direction_of(0, -10), 192);
        assert_eq!(direction_of(10, 10), 32);
        assert_eq!(direction_of(-10, -10), 160);
        assert_eq!(cos65536(0), 65536);
        assert_eq!(sin65536(64), 65536);
        assert_eq!(cos65536(128), -65536);
        assert_eq!(sin65536(192), -65536);
    }

    /// `steps_below` is the binary search over `OCTANT_STEPS` it replaces.
    #[test]
    fn steps_below_is_the_table_search() {
        let search =
            |min: i64, max: i64| OCTANT_STEPS.partition_point(|&t| t * max < min * 65536) as i32;
        for max in 1..=700i64 {
            for min in 0..=max {
                assert_eq!(steps_below(min, max), search(min, max), "{min}/{max}");
            }
        }
        // Large vectors (1/256 px across a big map) and every threshold's neighbours.
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..200_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let max = (x >> 40) as i64 % (1 << 23) + 1;
            let min = (x >> 8) as i64 % (max + 1);
            assert_eq!(steps_below(min, max), search(min, max), "{min}/{max}");
        }
        for &t in &OCTANT_STEPS {
            for max in [65536i64, 65537, 100_003, 1 << 22, (1 << 23) - 1] {
                let m = t * max / 65536;
                for min in m.saturating_sub(2)..=(m + 2).min(max) {
                    assert_eq!(steps_below(min, max), search(min, max), "{min}/{max}");
                }
            }
        }
    }

    #[test]
    fn direction_round_trips_through_sine_table() {
        for d in 0..256 {
            let (c, s) = (cos65536(d) as i64, sin65536(d) as i64);
            assert_eq!(direction_of(c, s), d, "direction {d}");
        }
    }

    #[test]
    fn radians_table_is_the_run_time_arithmetic() {
        for d in -600..600i32 {
            let x = std::hint::black_box(d).rem_euclid(256) as f64;
            let expected = x * std::hint::black_box(std::f64::consts::TAU) / 256.0;
            assert_eq!(to_radians(d).to_bits(), expected.to_bits(), "direction {d}");
        }
    }

    #[test]
    fn turning_takes_the_short_way_and_stops_on_target() {
        assert_eq!(direction_delta(250, 4), 10);
        assert_eq!(direction_delta(4, 250), -10);
        assert_eq!(turn_towards(0, 100, 20), 20);
        assert_eq!(turn_towards(0, 200, 20), 236);
        assert_eq!(turn_towards(10, 15, 20), 15);
    }
}
