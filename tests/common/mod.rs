//! Cases shared by the tests and the benches (included by path from `benches/`).

use meniscus::case::{self, Case};

/// The paper's surface-tension fluid (rho = 1000, mu = 0.3, sigma = 0.05) with `model`, particles
/// `dx` apart filling `shape` (a TOML inline table), run to `end`.
pub fn droplet_case(model: &str, dx: f64, shape: &str, end: f64) -> Case<2> {
    let text = format!(
        r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = {dx:e}
shape = {shape}
[surface_tension]
model = "{model}"
[time]
end = {end:e}
"#
    );
    case::parse(&text)
        .unwrap()
        .validate::<2>("droplet")
        .unwrap()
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
