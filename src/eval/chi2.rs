//! Pearson's chi-square goodness-of-fit test with its p-value (the regularized upper
//! incomplete gamma function, by its series or its continued fraction) and the Sidak
//! correction for many tests at once.

/// A chi-square test's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chi2 {
    pub statistic: f64,
    /// Cells compared less one (the counts' total is fixed).
    pub dof: usize,
    /// P(X >= statistic) for X chi-square with `dof` degrees of freedom.
    pub p: f64,
    /// How many of the input cells had expected counts below the minimum and were pooled.
    pub pooled: usize,
}

/// Pearson's statistic of observed against expected counts (equal totals). Cells expected
/// below `min_expected` are pooled, smallest first, into cells of at least that expectation
/// (a remainder joins the last pooled cell, or the smallest regular one); a count observed
/// where nothing is expected at all makes the statistic infinite.
pub fn chi2_test(observed: &[f64], expected: &[f64], min_expected: f64) -> Chi2 {
    assert_eq!(observed.len(), expected.len());
    let mut order: Vec<usize> = (0..expected.len()).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let mut cells: Vec<(f64, f64)> = Vec::new();
    let (mut po, mut pe, mut pooled) = (0.0, 0.0, 0);
    let mut impossible = false;
    for &i in &order {
        let (o, e) = (observed[i], expected[i].max(0.0));
        impossible |= e == 0.0 && o > 0.0;
        if e >= min_expected {
            cells.push((o, e));
            continue;
        }
        pooled += 1;
        po += o;
        pe += e;
        if pe >= min_expected {
            cells.push((po, pe));
            (po, pe) = (0.0, 0.0);
        }
    }
    if pe > 0.0 || po > 0.0 {
        // A remainder below the minimum joins the smallest cell kept (the last pool, else
        // the smallest regular cell: `order` is ascending).
        let at = cells.iter().enumerate().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map(|(i, _)| i);
        match at {
            Some(i) => {
                cells[i].0 += po;
                cells[i].1 += pe;
            }
            None => cells.push((po, pe)),
        }
    }
    let statistic = if impossible { f64::INFINITY } else { cells.iter().map(|&(o, e)| (o - e) * (o - e) / e).sum() };
    let dof = cells.len().saturating_sub(1);
    Chi2 { statistic, dof, p: chi2_sf(statistic, dof as f64), pooled }
}

/// The chi-square distribution's survival function P(X >= x), k degrees of freedom.
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x == f64::INFINITY {
        return 0.0;
    }
    if k <= 0.0 {
        return if x > 0.0 { 0.0 } else { 1.0 };
    }
    gamma_q(0.5 * k, 0.5 * x)
}

/// The per-test level that keeps the family-wise level `alpha` over `tests` independent tests
/// (Sidak): 1 - (1 - alpha)^(1/tests).
pub fn sidak(alpha: f64, tests: usize) -> f64 {
    -((-alpha).ln_1p() / tests.max(1) as f64).exp_m1()
}

/// Q(a, x) = Gamma(a, x) / Gamma(a), the regularized upper incomplete gamma function: the
/// series of P below x < a + 1, Lentz's continued fraction of Q above (Numerical Recipes 6.2).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = (a * x.ln() - x - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut sum, mut term, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..100_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * front).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let (mut c, mut d) = (1.0 / tiny, 1.0 / b);
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            d = if d.abs() < tiny { tiny } else { d };
            c = b + an / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).min(1.0)
    }
}

/// ln Gamma(x), x > 0: Lanczos (g = 7, 9 terms), with the reflection below 1/2.
pub fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_survival_function_has_the_tabulated_values() {
        for (x, k, p) in [
            (3.841_458_820_694_124, 1.0, 0.05),
            (18.307_038_053_275_146, 10.0, 0.05),
            (100.0, 100.0, 0.481_191_684_527_957),
            (6.634_896_601_021_214, 1.0, 0.01),
            (2.0, 2.0, (-1.0f64).exp()),
        ] {
            let got = chi2_sf(x, k);
            assert!((got / p - 1.0).abs() < 1e-9, "sf({x}, {k}) = {got}, want {p}");
        }
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
        assert_eq!(chi2_sf(f64::INFINITY, 3.0), 0.0);
    }

    #[test]
    fn sidak_keeps_the_family_level() {
        let a = sidak(0.01, 60);
        assert!(((1.0 - a).powi(60) - 0.99).abs() < 1e-12);
        assert_eq!(sidak(0.05, 1), 0.05);
    }

    #[test]
    fn pooling_merges_small_cells_and_counts_them() {
        let c = chi2_test(&[10.0, 10.0, 1.0, 2.0, 3.0, 0.0], &[10.0, 10.0, 1.0, 2.0, 3.0, 0.5], 5.0);
        // 0.5 + 1 + 2 + 3 = 6.5 pools into one cell: three cells, two degrees of freedom.
        assert_eq!((c.dof, c.pooled), (2, 4));
        assert!(c.statistic.abs() < 0.1);
        assert_eq!(chi2_test(&[5.0, 6.0], &[11.0, 0.0], 5.0).statistic, f64::INFINITY);
    }
}
