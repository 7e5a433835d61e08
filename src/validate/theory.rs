//! Linear theory of the drop oscillation in 2D and 3D (Lamb; the dissipation method for the
//! damping): the analytic values that the oscillation, released-drop, higher-mode and sphere
//! studies and the tests hold the runs to.

/// `omega_n` of the 2D mode-`n` oscillation, `omega_n^2 = n (n^2 - 1) sigma / (rho R^3)`.
pub fn mode_omega(n: u32, sigma: f64, rho: f64, radius: f64) -> f64 {
    let n = n as f64;
    (n * (n * n - 1.0) * sigma / (rho * radius.powi(3))).sqrt()
}

/// Viscous damping rate of mode `n` in 2D, `gamma_n = 2 n (n - 1) nu / R^2`.
pub fn mode_gamma(n: u32, mu: f64, rho: f64, radius: f64) -> f64 {
    let n = n as f64;
    2.0 * n * (n - 1.0) * mu / (rho * radius * radius)
}

/// The damped period of mode `n`, `2 pi / sqrt(omega_n^2 - gamma_n^2)` (NaN when overdamped).
pub fn mode_damped_period(n: u32, sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    damped(
        mode_omega(n, sigma, rho, radius),
        mode_gamma(n, mu, rho, radius),
    )
}

/// `2 pi / sqrt(omega^2 - gamma^2)`, NaN when overdamped.
fn damped(omega: f64, gamma: f64) -> f64 {
    let w2 = omega * omega - gamma * gamma;
    if w2 > 0.0 {
        2.0 * std::f64::consts::PI / w2.sqrt()
    } else {
        f64::NAN
    }
}

/// `omega` of the 2D mode-2 oscillation, `omega^2 = 6 sigma / (rho R^3)`.
pub fn oscillation_omega(sigma: f64, rho: f64, radius: f64) -> f64 {
    mode_omega(2, sigma, rho, radius)
}

/// Viscous damping rate of mode 2 in 2D, `gamma = 4 nu / R^2`.
pub fn oscillation_gamma(mu: f64, rho: f64, radius: f64) -> f64 {
    mode_gamma(2, mu, rho, radius)
}

/// The damped period of mode 2, `2 pi / sqrt(omega^2 - gamma^2)` (NaN when overdamped).
pub fn damped_period(sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    mode_damped_period(2, sigma, mu, rho, radius)
}

/// `omega_l` of the mode-`l` oscillation of a sphere (Lamb),
/// `omega_l^2 = l (l - 1) (l + 2) sigma / (rho R^3)`: `8 sigma / (rho R^3)` for l = 2.
pub fn sphere_mode_omega(l: u32, sigma: f64, rho: f64, radius: f64) -> f64 {
    let l = l as f64;
    (l * (l - 1.0) * (l + 2.0) * sigma / (rho * radius.powi(3))).sqrt()
}

/// Viscous damping rate of a sphere's mode `l` (Lamb's dissipation method),
/// `gamma_l = (l - 1) (2 l + 1) nu / R^2`: `5 nu / R^2` for l = 2.
pub fn sphere_mode_gamma(l: u32, mu: f64, rho: f64, radius: f64) -> f64 {
    let l = l as f64;
    (l - 1.0) * (2.0 * l + 1.0) * mu / (rho * radius * radius)
}

/// The damped period of a sphere's mode `l`, `2 pi / sqrt(omega_l^2 - gamma_l^2)` (NaN when
/// overdamped).
pub fn sphere_mode_damped_period(l: u32, sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    damped(
        sphere_mode_omega(l, sigma, rho, radius),
        sphere_mode_gamma(l, mu, rho, radius),
    )
}
