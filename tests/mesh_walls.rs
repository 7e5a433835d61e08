//! Walls from triangle meshes (`kind = "mesh"`, STL or OBJ, 3D): a mesh tank holds a column at
//! rest as the analytic wall of the same shape does, a sphere's mesh fills the shell under its
//! surface, and bad meshes are refused with one line naming the field.

#[allow(dead_code)]
mod support;

use meniscus::Vector;
use meniscus::case::{self, Case};
use meniscus::run::run;
use meniscus::walls::mesh::{box_mesh, write_stl};
use nalgebra::Vector3;
use std::path::PathBuf;
use support::{quiet, refused};

const RHO_G: f64 = 1000.0 * 9.81;

/// A folder of its own for a test's mesh files.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("meniscus-mesh-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 3D water column, dx = 0.01 m, shaped by `shape`, in the walls `walls`.
fn column(shape: &str, walls: &str) -> String {
    format!(
        r#"
dimension = 3
gravity = [0.0, 0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 0.01
shape = {shape}
{walls}
[time]
end = 0.3
[output]
vtk = false
"#
    )
}

fn case3(text: &str) -> Case<3> {
    case::parse(text).unwrap().validate::<3>("mesh").unwrap()
}

/// What a run of a column at rest gives: the final pressures, the largest speed over the run,
/// the worst relative hydrostatic error below 1.5 spacings of depth (`top` the surface height),
/// and the particles found in a wall at the end.
struct Rest {
    pressure: Vec<f64>,
    max_speed: f64,
    worst: f64,
    in_walls: usize,
}

fn at_rest(case: &Case<3>, name: &str, top: f64) -> Rest {
    let mut rest = Rest {
        pressure: Vec::new(),
        max_speed: 0.0,
        worst: 0.0,
        in_walls: 0,
    };
    run(case, &quiet(name), |sim, info| {
        rest.max_speed = rest.max_speed.max(sim.particles.max_speed());
        rest.in_walls = info.in_walls;
        if sim.step_count > 0 {
            rest.pressure = sim.particles.pressure.clone();
            for (x, p) in sim.particles.pos.iter().zip(&sim.particles.pressure) {
                let depth = top - x[2];
                if depth > 0.015 {
                    rest.worst = rest.worst.max((p - RHO_G * depth).abs() / (RHO_G * depth));
                }
            }
        }
    })
    .unwrap();
    rest
}

/// The boundary particles that some fluid particle has within the kernel support: the part of
/// a wall the fluid sees.
fn seen(case: &Case<3>) -> Vec<Vector<3>> {
    let walls = case.walls.as_ref().unwrap();
    let fluid = case.particles().pos;
    let support = 2.0 * case.h();
    let mut seen: Vec<Vector<3>> = walls
        .pos
        .iter()
        .filter(|w| fluid.iter().any(|x| (*x - **w).norm() < support))
        .copied()
        .collect();
    seen.sort_by(|a, b| {
        (0..3)
            .map(|i| a[i].total_cmp(&b[i]))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    seen
}

/// A tank from a 12-triangle STL box holds the 8 x 8 x 16 column exactly as `box_inside` does:
/// the fluid sees the same boundary particles, the pressure is hydrostatic within 1% and the
/// two runs agree to rounding.
#[test]
fn a_box_mesh_tank_holds_a_column_as_the_box_wall_does() {
    let dir = folder("tank");
    let (v, t) = box_mesh(Vector3::zeros(), Vector3::new(0.08, 0.08, 0.25));
    // Written in millimetres, as CAD files often are, and scaled on reading.
    let mm: Vec<_> = v.iter().map(|p| p * 1000.0).collect();
    let stl = dir.join("tank.stl");
    write_stl(&stl, &mm, &t).unwrap();
    let shape = r#"{ kind = "rectangle", center = [0.04, 0.04, 0.08], size = [0.08, 0.08, 0.16] }"#;
    let boxed = case3(&column(
        shape,
        "[[walls]]\nkind = \"box_inside\"\nmin = [0.0, 0.0, 0.0]\nmax = [0.08, 0.08, 0.25]",
    ));
    let meshed = case3(&column(
        shape,
        &format!(
            "[[walls]]\nkind = \"mesh\"\nfile = {:?}\nscale = 1.0e-3\ninside = true",
            stl.display()
        ),
    ));
    assert_eq!(seen(&boxed), seen(&meshed), "the fluid sees the same walls");
    let a = at_rest(&boxed, "mesh-tank-box", 0.155);
    let b = at_rest(&meshed, "mesh-tank-mesh", 0.155);
    eprintln!(
        "box: worst {:.3}%, max speed {:.2e}; mesh: worst {:.3}%, max speed {:.2e}",
        100.0 * a.worst,
        a.max_speed,
        100.0 * b.worst,
        b.max_speed
    );
    assert!(b.worst < 0.01, "pressure {:.3}% off", 100.0 * b.worst);
    assert!(
        b.max_speed < 1e-3 * (9.81f64 * 0.16).sqrt(),
        "{}",
        b.max_speed
    );
    assert_eq!(b.in_walls, 0);
    let differ = a
        .pressure
        .iter()
        .zip(&b.pressure)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(
        differ < 1e-6 * RHO_G * 0.16,
        "pressures differ by {differ} Pa"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A solid icosphere (5,120 triangles, a sphere of radius 0.15 m within 0.3 mm) as an obstacle:
/// its boundary particles fill the shell of the kernel support's depth under the sphere's
/// surface, on the lattice, as many as the shell's volume holds.
#[test]
fn an_icosphere_obstacle_fills_the_shell_under_the_sphere() {
    let dir = folder("sphere");
    let (radius, center) = (0.15, Vector3::new(0.0, 0.0, 0.1));
    let (v, t) = meniscus::walls::mesh::sphere_mesh(center, radius, 4);
    let path = dir.join("ball.stl");
    write_stl(&path, &v, &t).unwrap();
    let shape = r#"{ kind = "rectangle", center = [0.0, 0.0, 0.4], size = [0.06, 0.06, 0.06] }"#;
    let c = case3(&column(
        shape,
        &format!("[[walls]]\nkind = \"mesh\"\nfile = {:?}", path.display()),
    ));
    let walls = c.walls.as_ref().unwrap();
    // The quintic spline's support, 3 h, in whole spacings.
    let depth = 3.0 * c.h();
    let chord = 3e-4;
    for x in &walls.pos {
        let r = (x - Vector::<3>::new(center.x, center.y, center.z)).norm();
        assert!(
            r < radius + chord && r >= radius - depth - chord,
            "a boundary particle at radius {r}"
        );
    }
    let shell = 4.0 / 3.0 * std::f64::consts::PI * (radius.powi(3) - (radius - depth).powi(3));
    let expected = shell / 0.01f64.powi(3);
    let ratio = walls.len() as f64 / expected;
    eprintln!(
        "{} boundary particles, {expected:.0} in the shell's volume",
        walls.len()
    );
    assert!((ratio - 1.0).abs() < 0.03, "{ratio}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A missing file, a mesh with a hole, one not closed consistently, a mesh in 2D, a solid mesh
/// thinner than the kernel support and a bad scale: each one line naming the field.
#[test]
fn bad_meshes_are_refused_with_one_line() {
    let dir = folder("bad");
    let shape = r#"{ kind = "rectangle", center = [0.04, 0.04, 0.08], size = [0.08, 0.08, 0.16] }"#;
    let wall = |file: &std::path::Path, extra: &str| {
        column(
            shape,
            &format!(
                "[[walls]]\nkind = \"mesh\"\nfile = {:?}\ninside = true\n{extra}",
                file.display()
            ),
        )
    };
    let missing = refused::<3>(&wall(&dir.join("none.stl"), ""));
    assert!(
        missing.starts_with("walls[0].file: ") && missing.contains("cannot read"),
        "{missing}"
    );
    let (v, mut t) = box_mesh(Vector3::zeros(), Vector3::new(0.08, 0.08, 0.25));
    let good = dir.join("tank.stl");
    write_stl(&good, &v, &t).unwrap();
    let lid = t.pop().unwrap();
    let open = dir.join("open.stl");
    write_stl(&open, &v, &t).unwrap();
    let e = refused::<3>(&wall(&open, ""));
    assert!(
        e.starts_with("walls[0].file: ") && e.contains("not closed"),
        "{e}"
    );
    t.push([lid[0], lid[2], lid[1]]);
    let twisted = dir.join("twisted.stl");
    write_stl(&twisted, &v, &t).unwrap();
    let e = refused::<3>(&wall(&twisted, ""));
    assert!(e.contains("consistently oriented"), "{e}");
    let e = refused::<3>(&wall(&good, "scale = 0.0"));
    assert_eq!(e, "walls[0].scale = 0: must be a finite number > 0");
    // The tank as a solid overlaps the column.
    let e = refused::<3>(&column(
        shape,
        &format!("[[walls]]\nkind = \"mesh\"\nfile = {:?}", good.display()),
    ));
    assert!(e.starts_with("particles.shape overlaps walls[0]"), "{e}");
    // A plate 5 mm thick (h = 10 mm) under the column.
    let (pv, pt) = box_mesh(
        Vector3::new(-0.1, -0.1, -0.005),
        Vector3::new(0.2, 0.2, 0.0),
    );
    let plate = dir.join("plate.stl");
    write_stl(&plate, &pv, &pt).unwrap();
    let e = refused::<3>(&column(
        shape,
        &format!("[[walls]]\nkind = \"mesh\"\nfile = {:?}", plate.display()),
    ));
    assert!(e.starts_with("walls[0] is 5.000e-3 thick"), "{e}");
    let flat = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 0.01
shape = { kind = "rectangle", center = [0.1, 0.2], size = [0.2, 0.4] }
[[walls]]
kind = "mesh"
file = "tank.stl"
[time]
end = 1.0
"#;
    let e = refused::<2>(flat);
    assert_eq!(
        e,
        "walls[0]: a mesh is for dimension = 3 (in 2D use a polygon)"
    );
    std::fs::remove_dir_all(&dir).ok();
}
