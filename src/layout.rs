//! Initial particle layouts: shapes filled with a Cartesian lattice.

use crate::Vector;

/// A region to fill with particles.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape<const D: usize> {
    /// Axis-aligned box (a rectangle in 2D).
    Rectangle { center: Vector<D>, size: Vector<D> },
    /// Ball (a circle in 2D).
    Circle { center: Vector<D>, radius: f64 },
    /// Axis-aligned ellipsoid with the given semi-axes.
    Ellipse {
        center: Vector<D>,
        semi_axes: Vector<D>,
    },
}

impl<const D: usize> Shape<D> {
    /// The shape's centre.
    pub fn center(&self) -> Vector<D> {
        match self {
            Shape::Rectangle { center, .. }
            | Shape::Circle { center, .. }
            | Shape::Ellipse { center, .. } => *center,
        }
    }

    /// Half-extent of the bounding box along each axis.
    pub fn half_extent(&self) -> Vector<D> {
        match self {
            Shape::Rectangle { size, .. } => size * 0.5,
            Shape::Circle { radius, .. } => Vector::<D>::repeat(*radius),
            Shape::Ellipse { semi_axes, .. } => *semi_axes,
        }
    }

    /// True when `x` lies inside the shape.
    pub fn contains(&self, x: &Vector<D>) -> bool {
        match self {
            Shape::Rectangle { center, size } => {
                (0..D).all(|a| (x[a] - center[a]).abs() <= 0.5 * size[a])
            }
            Shape::Circle { center, radius } => (x - center).norm() <= *radius,
            Shape::Ellipse { center, semi_axes } => {
                (0..D)
                    .map(|a| ((x[a] - center[a]) / semi_axes[a]).powi(2))
                    .sum::<f64>()
                    <= 1.0
            }
        }
    }

    /// Lattice points of spacing `dx` filling the shape, placed at `center + (k + 1/2) dx` so that
    /// the layout is mirror-symmetric about the centre in every axis. A rectangle holds
    /// `round(size / dx)` points per axis.
    pub fn lattice(&self, dx: f64) -> Vec<Vector<D>> {
        let center = self.center();
        let counts: [usize; D] = match self {
            Shape::Rectangle { size, .. } => {
                std::array::from_fn(|a| (size[a] / dx).round().max(1.0) as usize)
            }
            _ => {
                let half = self.half_extent();
                std::array::from_fn(|a| 2 * ((half[a] / dx).ceil() as usize + 1))
            }
        };
        let total: usize = counts.iter().product();
        let mut out = Vec::new();
        for lin in 0..total {
            let mut rem = lin;
            let mut x = center;
            for a in 0..D {
                let k = rem % counts[a];
                rem /= counts[a];
                x[a] += (k as f64 - 0.5 * (counts[a] as f64 - 1.0)) * dx;
            }
            if matches!(self, Shape::Rectangle { .. }) || self.contains(&x) {
                out.push(x);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_lattice_has_the_circle_area_and_is_symmetric() {
        let dx = 0.05;
        let r = 1.0;
        let shape = Shape::Circle {
            center: Vector::<2>::new(0.3, -0.2),
            radius: r,
        };
        let pts = shape.lattice(dx);
        let area = pts.len() as f64 * dx * dx;
        assert!((area / (std::f64::consts::PI * r * r) - 1.0).abs() < 0.01);
        let c = pts.iter().fold(Vector::<2>::zeros(), |s, x| s + x) / pts.len() as f64;
        assert!((c - shape.center()).norm() < 1e-12);
    }

    #[test]
    fn rectangle_lattice_counts() {
        let shape = Shape::Rectangle {
            center: Vector::<3>::zeros(),
            size: Vector::<3>::new(1.0, 0.5, 0.25),
        };
        assert_eq!(shape.lattice(0.125).len(), 8 * 4 * 2);
    }
}
