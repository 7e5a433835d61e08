//! Fitting the runs' time series: the oscillation period from a damped sine, the exponent of the
//! period against sigma from a log-log line.

/// A damped sine `c + A exp(-g t) sin(w t + phi)` fitted to a signal.
#[derive(Clone, Copy, Debug)]
pub struct PeriodFit {
    /// `2 pi / w`.
    pub period: f64,
    /// `g`.
    pub damping: f64,
    pub amplitude: f64,
    pub offset: f64,
    /// RMS residual over the amplitude.
    pub relative_residual: f64,
    /// The period from the first and last zero crossings of `x - mean(x)`.
    pub crossing_period: f64,
    /// Zero crossings seen.
    pub crossings: usize,
}

/// Least-squares fit of `c + exp(-g t) (a sin w t + b cos w t)`: linear in `(c, a, b)` for each
/// `(w, g)`, which a Nelder-Mead search minimises from the zero-crossing estimate. `None` when the
/// signal crosses its mean fewer than three times (less than a period).
pub fn fit_damped_sine(t: &[f64], x: &[f64]) -> Option<PeriodFit> {
    let n = t.len().min(x.len());
    if n < 10 {
        return None;
    }
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let mut crossings = Vec::new();
    for k in 1..n {
        let (a, b) = (x[k - 1] - mean, x[k] - mean);
        if (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0) {
            let f = if a != b { a / (a - b) } else { 0.5 };
            crossings.push(t[k - 1] + f * (t[k] - t[k - 1]));
        }
    }
    if crossings.len() < 3 {
        return None;
    }
    let crossing_period =
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let lsq = |w: f64, g: f64| -> (f64, [f64; 3]) {
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        let mut r = nalgebra::Vector3::<f64>::zeros();
        let basis = |s: f64| {
            let e = (-g * s).exp();
            nalgebra::Vector3::new(1.0, e * (w * s).sin(), e * (w * s).cos())
        };
        for k in 0..n {
            let b = basis(t[k]);
            m += b * b.transpose();
            r += b * x[k];
        }
        let Some(coef) = m.lu().solve(&r) else {
            return (f64::INFINITY, [0.0; 3]);
        };
        let ss: f64 = (0..n)
            .map(|k| (x[k] - basis(t[k]).dot(&coef)).powi(2))
            .sum();
        (ss, [coef[0], coef[1], coef[2]])
    };
    let w0 = 2.0 * std::f64::consts::PI / crossing_period;
    let f = |p: [f64; 2]| {
        if p[0] > 0.0 {
            lsq(p[0], p[1]).0
        } else {
            f64::INFINITY
        }
    };
    let best = nelder_mead(f, [w0, 0.0], [0.05 * w0, 0.05 * w0], 400);
    let (ss, coef) = lsq(best[0], best[1]);
    let amplitude = coef[1].hypot(coef[2]);
    Some(PeriodFit {
        period: 2.0 * std::f64::consts::PI / best[0],
        damping: best[1],
        amplitude,
        offset: coef[0],
        relative_residual: (ss / n as f64).sqrt() / amplitude.max(1e-300),
        crossing_period,
        crossings: crossings.len(),
    })
}

/// Nelder-Mead minimisation in two variables.
fn nelder_mead(
    f: impl Fn([f64; 2]) -> f64,
    x0: [f64; 2],
    step: [f64; 2],
    iters: usize,
) -> [f64; 2] {
    let mut s = [x0, [x0[0] + step[0], x0[1]], [x0[0], x0[1] + step[1]]];
    let mut v = s.map(&f);
    let lerp =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    for _ in 0..iters {
        let mut idx = [0, 1, 2];
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        s = idx.map(|i| s[i]);
        v = idx.map(|i| v[i]);
        let size =
            (s[2][0] - s[0][0]).abs().max((s[1][0] - s[0][0]).abs()) / s[0][0].abs().max(1e-300);
        if size < 1e-10 {
            break;
        }
        let c = lerp(s[0], s[1], 0.5);
        let xr = lerp(c, s[2], -1.0);
        let fr = f(xr);
        if fr < v[0] {
            let xe = lerp(c, s[2], -2.0);
            let fe = f(xe);
            if fe < fr {
                (s[2], v[2]) = (xe, fe);
            } else {
                (s[2], v[2]) = (xr, fr);
            }
        } else if fr < v[1] {
            (s[2], v[2]) = (xr, fr);
        } else {
            let xc = if fr < v[2] {
                lerp(c, xr, 0.5)
            } else {
                lerp(c, s[2], 0.5)
            };
            let fc = f(xc);
            if fc < v[2].min(fr) {
                (s[2], v[2]) = (xc, fc);
            } else {
                for k in 1..3 {
                    s[k] = lerp(s[0], s[k], 0.5);
                    v[k] = f(s[k]);
                }
            }
        }
    }
    let k = (0..3).min_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap_or(0);
    s[k]
}

/// Least-squares slope of `ln y` against `ln x` over the finite, positive pairs (NaN with fewer
/// than two).
pub fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    sxy / sxx
}
