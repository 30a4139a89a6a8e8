//! QSRlib's cardinal directions (`cardir`) between box centres, y axis **up**:
//! the direction of o1 as seen from o2, one of s, sw, w, nw, n, ne, e, se, or eq.

use super::rcc::BoxF;

/// The eight labels in QSRlib's order, starting at south and going clockwise on a y-up
/// plane (counted from the +y axis towards +x with `atan2(dx, dy)`).
pub const LABELS: [&str; 8] = ["s", "sw", "w", "nw", "n", "ne", "e", "se"];

/// The cardinal direction of box a with respect to box b, from their centres:
/// dx = x_b − x_a, dy = y_b − y_a; `eq` when both are 0; otherwise
/// a = degrees(atan2(dx, dy)) + 22.5 (+ 360 if negative) and the label is
/// LABELS[⌊a / 45⌋].
pub fn cardir(a: &BoxF, b: &BoxF) -> &'static str {
    let (ax, ay) = ((a.x1 + a.x2) / 2.0, (a.y1 + a.y2) / 2.0);
    let (bx, by) = ((b.x1 + b.x2) / 2.0, (b.y1 + b.y2) / 2.0);
    let (dx, dy) = (bx - ax, by - ay);
    if dx == 0.0 && dy == 0.0 {
        return "eq";
    }
    let mut deg = dx.atan2(dy).to_degrees() + 22.5;
    if deg < 0.0 {
        deg += 360.0;
    }
    LABELS[((deg / 45.0).floor() as usize) % 8]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> BoxF {
        BoxF::new(x, y, x, y)
    }

    #[test]
    fn directions_with_y_up() {
        // o1 below o2 (y up): o1 is south of o2.
        assert_eq!(cardir(&p(0.0, 0.0), &p(0.0, 5.0)), "s");
        assert_eq!(cardir(&p(0.0, 5.0), &p(0.0, 0.0)), "n");
        assert_eq!(cardir(&p(5.0, 0.0), &p(0.0, 0.0)), "e");
        assert_eq!(cardir(&p(0.0, 0.0), &p(5.0, 0.0)), "w");
        assert_eq!(cardir(&p(0.0, 0.0), &p(5.0, 5.0)), "sw");
        assert_eq!(cardir(&p(5.0, 5.0), &p(0.0, 0.0)), "ne");
        assert_eq!(cardir(&p(1.0, 1.0), &p(1.0, 1.0)), "eq");
    }
}
