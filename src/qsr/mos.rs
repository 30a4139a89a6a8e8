//! QSRlib's moving-or-stationary (`mos`): whether an object's centre moved more than the
//! quantisation factor q between two time stamps.

/// `m` if the Euclidean distance between (x0, y0) and (x1, y1) exceeds q, else `s`.
pub fn mos(x0: f64, y0: f64, x1: f64, y1: f64, q: f64) -> &'static str {
    if ((x0 - x1).powi(2) + (y0 - y1).powi(2)).sqrt() > q {
        "m"
    } else {
        "s"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_means_more_than_q() {
        assert_eq!(mos(0.0, 0.0, 0.0, 0.0, 0.0), "s");
        assert_eq!(mos(0.0, 0.0, 0.0, 1.0, 0.0), "m");
        assert_eq!(mos(0.0, 0.0, 0.0, 2.0, 2.0), "s");
        assert_eq!(mos(0.0, 0.0, 3.0, 4.0, 4.9), "m");
    }
}
