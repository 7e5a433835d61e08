//! A water column at rest whose container it does not fill to the lattice: side walls moved out
//! by a fraction of a spacing (2D and 3D), and a liquid cylinder in a round pipe, analytic and
//! as a 48-sided mesh. Each line: the largest speed and the particles inside a wall at 0.1, 0.2
//! and 0.3 s, or the step the run went unstable. A slump into gaps of about a spacing would reach
//! about `sqrt(2 g dx)` = 0.44 m/s and settle.
//!
//! `cargo run --release --example wall_gaps`

use meniscus::case;
use meniscus::run::{RunOptions, run};
use std::fmt::Write;

fn column(dimension: usize, gap: f64) -> String {
    let (g, shape, min, max) = if dimension == 2 {
        (
            "[0.0, -9.81]",
            r#"{ kind = "rectangle", center = [0.04, 0.08], size = [0.08, 0.16] }"#.to_string(),
            format!("[{}, 0.0]", -gap),
            format!("[{}, 0.25]", 0.08 + gap),
        )
    } else {
        (
            "[0.0, 0.0, -9.81]",
            r#"{ kind = "rectangle", center = [0.04, 0.04, 0.08], size = [0.08, 0.08, 0.16] }"#
                .to_string(),
            format!("[{}, {}, 0.0]", -gap, -gap),
            format!("[{}, {}, 0.25]", 0.08 + gap, 0.08 + gap),
        )
    };
    case_text(
        dimension,
        g,
        &shape,
        &format!("[[walls]]\nkind = \"box_inside\"\nmin = {min}\nmax = {max}"),
    )
}

fn case_text(dimension: usize, g: &str, shape: &str, walls: &str) -> String {
    format!(
        "dimension = {dimension}\ngravity = {g}\n[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\n\
         [particles]\nspacing = 0.01\nshape = {shape}\n{walls}\n[time]\nend = 0.3\n[output]\nvtk = false\n"
    )
}

/// The closed 48-sided prism of radius 0.045 m and height 0.3 m, as OBJ text.
fn pipe_obj() -> String {
    let (sides, height) = (48usize, 0.3);
    let corner = 0.045 / (std::f64::consts::PI / sides as f64).cos().sqrt();
    let mut obj = String::new();
    for z in [0.0, height] {
        writeln!(obj, "v 0 0 {z}").unwrap();
        for k in 0..sides {
            let a = 2.0 * std::f64::consts::PI * k as f64 / sides as f64;
            writeln!(obj, "v {} {} {z}", corner * a.cos(), corner * a.sin()).unwrap();
        }
    }
    let (b0, t0) = (1, sides + 2);
    for k in 0..sides {
        let (i, j) = (k + 1, (k + 1) % sides + 1);
        writeln!(obj, "f {b0} {} {}", b0 + j, b0 + i).unwrap();
        writeln!(obj, "f {t0} {} {}", t0 + i, t0 + j).unwrap();
        writeln!(obj, "f {} {} {}", b0 + i, b0 + j, t0 + j).unwrap();
        writeln!(obj, "f {} {} {}", b0 + i, t0 + j, t0 + i).unwrap();
    }
    obj
}

fn report<const D: usize>(name: &str, text: &str) {
    let c = case::parse(text)
        .unwrap()
        .validate::<D>(name)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let opts = RunOptions {
        out_dir: std::env::temp_dir().join(format!("meniscus-wall-gaps-{name}")),
        quiet: true,
        frames: false,
        ..Default::default()
    };
    let mut line = format!("{name:>34}:");
    let (mut max_speed, mut next) = (0.0f64, 0.1);
    let result = run(&c, &opts, |sim, info| {
        max_speed = max_speed.max(sim.particles.max_speed());
        if sim.time >= next - 1e-9 {
            write!(
                line,
                "  t {:.1} s: {max_speed:.2} m/s, {} in walls",
                sim.time, info.in_walls
            )
            .unwrap();
            next += 0.1;
        }
    });
    if let Err(e) = result {
        write!(line, "  {e}").unwrap();
    }
    println!("{line}");
}

fn main() {
    for gap in [0.0, 0.003, 0.01] {
        report::<2>(&format!("2D column, side gap {gap} m"), &column(2, gap));
    }
    for gap in [0.0, 0.003, 0.01] {
        report::<3>(&format!("3D column, side gap {gap} m"), &column(3, gap));
    }
    let cylinder = r#"{ kind = "cylinder", center = [0.0, 0.0, 0.08], radius = 0.04, axis = "z", length = 0.16 }"#;
    let g = "[0.0, 0.0, -9.81]";
    report::<3>(
        "3D pipe, analytic cylinder + floor",
        &case_text(
            3,
            g,
            cylinder,
            "[[walls]]\nkind = \"cylinder\"\ncenter = [0.0, 0.0, 0.0]\nradius = 0.045\naxis = [0.0, 0.0, 1.0]\ninside = true\nmin = [-0.1, -0.1, -0.03]\nmax = [0.1, 0.1, 0.3]\n[[walls]]\nkind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nmin = [-0.1, -0.1, -0.1]\nmax = [0.1, 0.1, 0.0]",
        ),
    );
    let path = std::env::temp_dir().join("meniscus-wall-gaps-pipe.obj");
    std::fs::write(&path, pipe_obj()).unwrap();
    report::<3>(
        "3D pipe, 48-sided mesh",
        &case_text(
            3,
            g,
            cylinder,
            &format!(
                "[[walls]]\nkind = \"mesh\"\nfile = {:?}\ninside = true",
                path.display()
            ),
        ),
    );
}
