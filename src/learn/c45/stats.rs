//! Pessimistic error estimate of C4.5 (Weka's `Stats.addErrs`) and the inverse of the standard
//! normal distribution it needs (Cephes `ndtri`, as Weka's `Statistics.normalInverse`).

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

/// The z for which the standard normal CDF equals `y`, as Weka's `Statistics.normalInverse`
/// computes it: Cephes `ndtri` (rational approximations on the central part and the tails),
/// with `sqrt(2π)` computed at run time as Weka does (the Cephes literal is one ulp larger).
#[allow(clippy::excessive_precision)]
pub fn normal_inverse(y0: f64) -> f64 {
    // Cephes' published coefficients, written with all their digits.
    const EXP_M2: f64 = 0.13533528323661269189; // exp(−2)
    const P0: [f64; 5] = [
        -5.99633501014107895267E1,
        9.80010754185999661536E1,
        -5.66762857469070293439E1,
        1.39312609387279679503E1,
        -1.23916583867381258016E0,
    ];
    const Q0: [f64; 8] = [
        1.95448858338141759834E0,
        4.67627912898881538453E0,
        8.63602421390890590575E1,
        -2.25462687854119370527E2,
        2.00260212380060660359E2,
        -8.20372256168333339912E1,
        1.59056225126211695515E1,
        -1.18331621121330003142E0,
    ];
    const P1: [f64; 9] = [
        4.05544892305962419923E0,
        3.15251094599893866154E1,
        5.71628192246421288162E1,
        4.40805073893200834700E1,
        1.46849561928858024014E1,
        2.18663306850790267539E0,
        -1.40256079171354495875E-1,
        -3.50424626827848203418E-2,
        -8.57456785154685413611E-4,
    ];
    const Q1: [f64; 8] = [
        1.57799883256466749731E1,
        4.53907635128879210584E1,
        4.13172038254672030440E1,
        1.50425385692907503408E1,
        2.50464946208309415979E0,
        -1.42182922854787788574E-1,
        -3.80806407691578277194E-2,
        -9.33259480895457427372E-4,
    ];
    const P2: [f64; 9] = [
        3.23774891776946035970E0,
        6.91522889068984211695E0,
        3.93881025292474443415E0,
        1.33303460815807542389E0,
        2.01485389549179081538E-1,
        1.23716634817820021358E-2,
        3.01581553508235416007E-4,
        2.65806974686737550832E-6,
        6.23974539184983293730E-9,
    ];
    const Q2: [f64; 8] = [
        6.02427039364742014255E0,
        3.67983563856160859403E0,
        1.37702099489081330271E0,
        2.16236993594496635890E-1,
        1.34204006088543189037E-2,
        3.28014464682127739104E-4,
        2.89247864745380683936E-6,
        6.79019408009981274425E-9,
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
    let s2pi = (2.0 * std::f64::consts::PI).sqrt();
    let mut negate = true;
    let mut y = y0;
    if y > 1.0 - EXP_M2 {
        y = 1.0 - y;
        negate = false;
    }
    if y > EXP_M2 {
        y -= 0.5;
        let y2 = y * y;
        let x = y + y * (y2 * polevl(y2, &P0) / p1evl(y2, &Q0));
        return x * s2pi;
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
    if negate { -x } else { x }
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
        assert_eq!(normal_inverse(1.0), f64::INFINITY);
    }
}
