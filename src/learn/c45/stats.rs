//! Pessimistic error estimate of C4.5 (Weka's `Stats.addErrs`) and the inverse of the standard
//! normal distribution it needs (Cephes `ndtri`, which Weka's `Statistics.normalInverse` follows).

/// Extra errors to add to `e` observed errors out of `n` (weighted) rows for the upper limit of
/// the binomial confidence interval at confidence factor `cf` (C4.5's pessimistic pruning).
///
/// `cf` is an `f32` because J48 stores it as a Java `float`: `1 − cf` is done in `f32` before
/// widening for the z-score, and the `e = 0` base case widens `cf` to `f64`, as Weka does.
pub fn add_errs(n: f64, e: f64, cf: f32) -> f64 {
    // Weka leaves the estimate unmodified above 0.5 (it warns); so do we.
    if cf > 0.5 {
        return 0.0;
    }
    // Low end: the normal approximation fails; exact base case for e = 0, then interpolate.
    if e < 1.0 {
        let base = n * (1.0 - (cf as f64).powf(1.0 / n));
        if e == 0.0 {
            return base;
        }
        return base + e * (add_errs(n, 1.0, cf) - base);
    }
    // High end: linear between N − 0.5 and N because of the continuity correction.
    if e + 0.5 >= n {
        return (n - e).max(0.0);
    }
    let z = normal_inverse((1.0f32 - cf) as f64);
    let f = (e + 0.5) / n;
    let r =
        (f + (z * z) / (2.0 * n) + z * ((f / n) - (f * f / n) + (z * z / (4.0 * n * n))).sqrt())
            / (1.0 + (z * z) / n);
    (r * n) - e
}

/// The z for which the standard normal CDF equals `y` (Cephes `ndtri`: rational approximations
/// on the central part and on the two tails).
pub fn normal_inverse(y0: f64) -> f64 {
    const S2PI: f64 = 2.506_628_274_631_000_5; // sqrt(2π)
    const EXP_M2: f64 = 0.135_335_283_236_612_7; // exp(−2)
    const P0: [f64; 5] = [
        -5.996_335_010_141_079e1,
        9.800_107_541_859_997e1,
        -5.667_628_574_690_703e1,
        1.393_126_093_872_796_8e1,
        -1.239_165_838_673_812_6,
    ];
    const Q0: [f64; 8] = [
        1.954_488_583_381_417_6,
        4.676_279_128_988_815,
        8.636_024_213_908_905e1,
        -2.254_626_878_541_193_7e2,
        2.002_602_123_800_606_6e2,
        -8.203_722_561_683_334e1,
        1.590_562_251_262_117e1,
        -1.183_316_211_213_3,
    ];
    const P1: [f64; 9] = [
        4.055_448_923_059_624,
        3.152_510_945_998_938_6e1,
        5.716_281_922_464_213e1,
        4.408_050_738_932_008e1,
        1.468_495_619_288_580_2e1,
        2.186_633_068_507_902_7,
        -1.402_560_791_713_545e-1,
        -3.504_246_268_278_482e-2,
        -8.574_567_851_546_854e-4,
    ];
    const Q1: [f64; 8] = [
        1.577_998_832_564_667_4e1,
        4.539_076_351_288_792e1,
        4.131_720_382_546_72e1,
        1.504_253_856_929_075e1,
        2.504_649_462_083_094,
        -1.421_829_228_547_877_9e-1,
        -3.808_064_076_915_783e-2,
        -9.332_594_808_954_574e-4,
    ];
    const P2: [f64; 9] = [
        3.237_748_917_769_46,
        6.915_228_890_689_842,
        3.938_810_252_924_744,
        1.333_034_608_158_075_4,
        2.014_853_895_491_790_8e-1,
        1.237_166_348_178_200_2e-2,
        3.015_815_535_082_354e-4,
        2.658_069_746_867_375_3e-6,
        6.239_745_391_849_833e-9,
    ];
    const Q2: [f64; 8] = [
        6.024_270_393_647_42,
        3.679_835_638_561_608_7,
        1.377_020_994_890_813_3,
        2.162_369_935_944_966_3e-1,
        1.342_040_060_885_431_9e-2,
        3.280_144_646_821_277_4e-4,
        2.892_478_647_453_806_8e-6,
        6.790_194_080_099_813e-9,
    ];
    fn polevl(x: f64, c: &[f64]) -> f64 {
        c[1..].iter().fold(c[0], |a, &k| a * x + k)
    }
    fn p1evl(x: f64, c: &[f64]) -> f64 {
        c[1..].iter().fold(x + c[0], |a, &k| a * x + k)
    }
    if y0 <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if y0 >= 1.0 {
        return f64::INFINITY;
    }
    let mut code = true;
    let mut y = y0;
    if y > 1.0 - EXP_M2 {
        y = 1.0 - y;
        code = false;
    }
    if y > EXP_M2 {
        y -= 0.5;
        let y2 = y * y;
        let x = y + y * (y2 * polevl(y2, &P0) / p1evl(y2, &Q0));
        return x * S2PI;
    }
    let x = (-2.0 * y.ln()).sqrt();
    let x0 = x - x.ln() / x;
    let z = 1.0 / x;
    let x1 = if x < 8.0 {
        z * polevl(z, &P1) / p1evl(z, &Q1)
    } else {
        z * polevl(z, &P2) / p1evl(z, &Q2)
    };
    let x = x0 - x1;
    if code { -x } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_values_match_weka_bit_for_bit() {
        assert_eq!(
            normal_inverse((1.0f32 - 0.25f32) as f64),
            0.6744897501960816
        );
        assert_eq!(
            normal_inverse((1.0f32 - 0.27f32) as f64),
            0.6128130487022316
        );
        assert_eq!(normal_inverse((1.0f32 - 0.1f32) as f64), 1.281551429692279);
        assert!((normal_inverse(0.5)).abs() < 1e-15);
        assert!((normal_inverse(0.975) - 1.959963984540054).abs() < 1e-12);
        assert!((normal_inverse(1e-20) + 9.262340089798408).abs() < 1e-9);
    }
}
