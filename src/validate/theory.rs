//! Linear theory of the 2D mode-2 drop oscillation: the analytic values that the oscillation and
//! released-drop studies and the tests hold the runs to.

/// `omega` of the 2D mode-2 oscillation, `omega^2 = 6 sigma / (rho R^3)`.
pub fn oscillation_omega(sigma: f64, rho: f64, radius: f64) -> f64 {
    (6.0 * sigma / (rho * radius.powi(3))).sqrt()
}

/// Viscous damping rate of mode 2 in 2D, `gamma = 4 nu / R^2`.
pub fn oscillation_gamma(mu: f64, rho: f64, radius: f64) -> f64 {
    4.0 * mu / (rho * radius * radius)
}

/// The damped period `2 pi / sqrt(omega^2 - gamma^2)` (NaN when overdamped).
pub fn damped_period(sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    let w = oscillation_omega(sigma, rho, radius);
    let g = oscillation_gamma(mu, rho, radius);
    let w2 = w * w - g * g;
    if w2 > 0.0 {
        2.0 * std::f64::consts::PI / w2.sqrt()
    } else {
        f64::NAN
    }
}
