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
    /// A liquid column along `axis` through `center`, `length` long, of radius
    /// `radius (1 + amplitude cos(2 pi s / wavelength))` at the distance `s` from the centre
    /// along the axis (a jet; a strip in 2D). A length that is a whole number of spacings tiles a
    /// periodic box of that length seamlessly.
    Cylinder {
        center: Vector<D>,
        radius: f64,
        axis: usize,
        length: f64,
        amplitude: f64,
        wavelength: f64,
    },
}

impl<const D: usize> Shape<D> {
    /// The shape's centre.
    pub fn center(&self) -> Vector<D> {
        match self {
            Shape::Rectangle { center, .. }
            | Shape::Circle { center, .. }
            | Shape::Ellipse { center, .. }
            | Shape::Cylinder { center, .. } => *center,
        }
    }

    /// Half-extent of the bounding box along each axis.
    pub fn half_extent(&self) -> Vector<D> {
        match self {
            Shape::Rectangle { size, .. } => size * 0.5,
            Shape::Circle { radius, .. } => Vector::<D>::repeat(*radius),
            Shape::Ellipse { semi_axes, .. } => *semi_axes,
            Shape::Cylinder {
                radius,
                axis,
                length,
                amplitude,
                ..
            } => {
                let mut h = Vector::<D>::repeat(radius * (1.0 + amplitude.abs()));
                h[*axis] = 0.5 * length;
                h
            }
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
            Shape::Cylinder {
                center,
                radius,
                axis,
                length,
                amplitude,
                wavelength,
            } => {
                let d = x - center;
                let s = d[*axis];
                let across = (0..D)
                    .filter(|a| a != axis)
                    .map(|a| d[a] * d[a])
                    .sum::<f64>();
                let r = radius
                    * (1.0 + amplitude * (2.0 * std::f64::consts::PI * s / wavelength).cos());
                s.abs() <= 0.5 * length && across.sqrt() <= r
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
            Shape::Cylinder { axis, length, .. } => {
                let half = self.half_extent();
                std::array::from_fn(|a| {
                    if a == *axis {
                        (length / dx).round().max(1.0) as usize
                    } else {
                        2 * ((half[a] / dx).ceil() as usize + 1)
                    }
                })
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

    /// A column of 40 spacings holds 40 layers, each a disc of the column's area; with a
    /// perturbation the layers' radii follow it.
    #[test]
    fn cylinder_lattice_has_whole_layers_and_follows_the_perturbation() {
        let (dx, r) = (0.1, 1.0);
        let plain = Shape::Cylinder {
            center: Vector::<3>::zeros(),
            radius: r,
            axis: 2,
            length: 4.0,
            amplitude: 0.0,
            wavelength: 4.0,
        };
        let pts = plain.lattice(dx);
        let layers: std::collections::BTreeSet<i64> =
            pts.iter().map(|x| (x[2] / dx).floor() as i64).collect();
        assert_eq!(layers.len(), 40);
        let area = pts.len() as f64 * dx * dx / 40.0;
        assert!(
            (area / (std::f64::consts::PI * r * r) - 1.0).abs() < 0.01,
            "{area}"
        );
        let wavy = Shape::Cylinder {
            center: Vector::<3>::zeros(),
            radius: r,
            axis: 2,
            length: 4.0,
            amplitude: 0.2,
            wavelength: 4.0,
        };
        let widest = |z0: f64| {
            wavy.lattice(dx)
                .iter()
                .filter(|x| (x[2] - z0).abs() < dx)
                .map(|x| x[0].hypot(x[1]))
                .fold(0.0, f64::max)
        };
        assert!(widest(0.0) > 1.1 && widest(2.0 - dx / 2.0) < 0.9);
    }
}
