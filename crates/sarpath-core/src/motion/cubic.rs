//! The real roots of a cubic (the slope of a stretch's squared speed).

/// The real roots of c0 x^3 + c1 x^2 + c2 x + c3 (None where fewer): the
/// cubic's where c0 is not zero (to rounding of the coefficients' size),
/// else the quadratic's or the line's. Each root of the cubic is polished
/// by Newton's method on the polynomial itself.
pub fn real_roots(c: [f64; 4]) -> [Option<f64>; 3] {
    let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if c[0].abs() > 1e-12 * scale.max(1e-300) {
        let roots = monic(c[1] / c[0], c[2] / c[0], c[3] / c[0]);
        return roots.map(|r| r.map(|x| polish(&c, x)));
    }
    let (b, cc, d) = (c[1], c[2], c[3]);
    if b.abs() > 0.0 {
        let disc = cc * cc - 4.0 * b * d;
        if disc < 0.0 {
            return [None, None, None];
        }
        let s = disc.sqrt();
        return [Some((-cc + s) / (2.0 * b)), Some((-cc - s) / (2.0 * b)), None];
    }
    [(cc != 0.0).then(|| -d / cc), None, None]
}

/// The real roots of x^3 + a x^2 + b x + c (trigonometric form where there
/// are three, Cardano's where one).
fn monic(a: f64, b: f64, c: f64) -> [Option<f64>; 3] {
    let q = (a * a - 3.0 * b) / 9.0;
    let r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
    let shift = a / 3.0;
    if r * r < q * q * q {
        let theta = (r / (q * q * q).sqrt()).clamp(-1.0, 1.0).acos();
        let m = -2.0 * q.sqrt();
        let tau = std::f64::consts::TAU;
        return [0.0, tau, -tau].map(|k| Some(m * ((theta + k) / 3.0).cos() - shift));
    }
    let big = -r.signum() * (r.abs() + (r * r - q * q * q).max(0.0).sqrt()).cbrt();
    let small = if big != 0.0 { q / big } else { 0.0 };
    [Some(big + small - shift), None, None]
}

fn polish(c: &[f64; 4], mut x: f64) -> f64 {
    for _ in 0..3 {
        let f = ((c[0] * x + c[1]) * x + c[2]) * x + c[3];
        let df = (3.0 * c[0] * x + 2.0 * c[1]) * x + c[2];
        if df == 0.0 || !f.is_finite() {
            break;
        }
        let next = x - f / df;
        if !next.is_finite() {
            break;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(r: [Option<f64>; 3]) -> Vec<f64> {
        let mut v: Vec<f64> = r.into_iter().flatten().collect();
        v.sort_by(f64::total_cmp);
        v
    }

    #[test]
    fn three_one_and_fewer_roots() {
        // (x - 1)(x - 2)(x + 3) = x^3 - 7x + 6
        let r = sorted(real_roots([1.0, 0.0, -7.0, 6.0]));
        assert_eq!(r.len(), 3);
        for (x, want) in r.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((x - want).abs() < 1e-12);
        }
        // x^3 + x + 1: one real root near -0.6823
        let r = sorted(real_roots([1.0, 0.0, 1.0, 1.0]));
        assert_eq!(r.len(), 1);
        assert!((r[0] + 0.682_327_803_828_019_3).abs() < 1e-12);
        // a quadratic and a line
        assert_eq!(sorted(real_roots([0.0, 1.0, 0.0, -4.0])), vec![-2.0, 2.0]);
        assert_eq!(sorted(real_roots([0.0, 0.0, 2.0, -1.0])), vec![0.5]);
        assert!(sorted(real_roots([0.0, 0.0, 0.0, 1.0])).is_empty());
    }
}
