//! Cases shared by the tests and the benches (included by path from `benches/`).

use meniscus::case::Case;

/// The paper's surface-tension fluid (rho = 1000, mu = 0.3, sigma = 0.05) with `model`, particles
/// `dx` apart filling `shape` (a TOML inline table), run to `end`.
pub fn droplet_case(model: &str, dx: f64, shape: &str, end: f64) -> Case<2> {
    meniscus::validate::drop_case(model, shape, dx, end, 0.3)
}

/// A square `side` wide about the origin, as a case's `shape`.
pub fn square(side: f64) -> String {
    format!(r#"{{ kind = "rectangle", center = [0.0, 0.0], size = [{side:e}, {side:e}] }}"#)
}

/// A circle of `radius` about the origin, as a case's `shape`.
#[allow(dead_code)] // the benches use only squares
pub fn circle(radius: f64) -> String {
    format!(r#"{{ kind = "circle", center = [0.0, 0.0], radius = {radius:e} }}"#)
}
