//! The reconstructed interface beside the frames: a `.vtp` per frame in its own `.pvd` series,
//! readable as VTK point data, on the drop's circle; and `reconstruct --surface` in 2D and 3D.

use meniscus::case;
use meniscus::particle_files;
use meniscus::run::{RunOptions, run};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A drop of R/dx = 10 at rest, three frames.
fn drop_case(model: &str, surface: bool) -> String {
    format!(
        r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = 1.0e-4
shape = {{ kind = "circle", center = [0.0, 0.0], radius = 1.0e-3 }}
[surface_tension]
model = "{model}"
[time]
end = 2.0e-5
[output]
every = 1.0e-5
surface = {surface}
"#
    )
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("meniscus-surface-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_in(text: &str, out: &Path) {
    let c = case::parse(text).unwrap().validate::<2>("case").unwrap();
    let opts = RunOptions {
        out_dir: out.to_path_buf(),
        quiet: true,
        frames: true,
        ..Default::default()
    };
    run(&c, &opts, |_, _| {}).unwrap();
}

/// The vertices of a surface file, read back as VTK XML point data.
fn vertices(path: &Path) -> Vec<[f64; 2]> {
    let set = particle_files::read(path, &[]).unwrap();
    assert_eq!(set.dim, 2, "z = 0 everywhere");
    set.points.iter().map(|p| [p[0], p[1]]).collect()
}

#[test]
fn every_frame_of_a_drop_has_its_interface_on_the_circle() {
    for model in ["rbf", "morris"] {
        let out = dir(model);
        run_in(&drop_case(model, true), &out);
        let frames = std::fs::read_to_string(out.join("case.pvd")).unwrap();
        let surfaces = std::fs::read_to_string(out.join("case_surface.pvd")).unwrap();
        let n = frames.matches("<DataSet").count();
        assert!(n >= 3, "{frames}");
        assert_eq!(surfaces.matches("<DataSet").count(), n, "{surfaces}");
        for k in 0..n {
            let file = format!("case_surface_{k:05}.vtp");
            assert!(surfaces.contains(&file), "{surfaces}");
            let v = vertices(&out.join(&file));
            // A quarter-spacing contour of a circle 20 spacings across.
            assert!(v.len() > 200, "{} vertices", v.len());
            for p in &v {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                assert!((r - 1.0e-3).abs() < 0.3e-4, "{model}: r = {r:e} in {file}");
            }
        }
        let text = std::fs::read_to_string(out.join("case_surface_00002.vtp")).unwrap();
        let kappa: Vec<f64> = text
            .split("Name=\"curvature\" format=\"ascii\">")
            .nth(1)
            .unwrap()
            .split("</DataArray>")
            .next()
            .unwrap()
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let mean = kappa.iter().sum::<f64>() / kappa.len() as f64;
        assert!((mean * 1.0e-3 - 1.0).abs() < 0.03, "mean curvature {mean}");
    }
}

#[test]
fn no_surface_without_surface_tension_or_when_switched_off() {
    for (model, surface) in [("none", true), ("rbf", false)] {
        let out = dir(&format!("off-{model}"));
        run_in(&drop_case(model, surface), &out);
        assert!(out.join("case_00000.vtu").exists());
        assert!(!out.join("case_surface.pvd").exists(), "{model}, {surface}");
        assert!(!out.join("case_surface_00000.vtp").exists());
    }
}

/// `meniscus reconstruct --particles input --spacing 1 --out out --surface surface`, which must
/// succeed.
fn reconstruct_with_surface(input: &Path, out: &Path, surface: &Path) {
    let done = Command::new(env!("CARGO_BIN_EXE_meniscus"))
        .args(["reconstruct", "--spacing", "1", "--particles"])
        .arg(input)
        .arg("--out")
        .arg(out)
        .arg("--surface")
        .arg(surface)
        .output()
        .unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
}

#[test]
fn reconstruct_writes_the_surface_of_a_particle_set() {
    let out = dir("cli");
    std::fs::create_dir_all(&out).unwrap();
    let mut csv = String::from("x,y\n");
    for i in -12i32..12 {
        for j in -12i32..12 {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            if x * x + y * y < 100.0 {
                csv.push_str(&format!("{x},{y}\n"));
            }
        }
    }
    let input = out.join("disc.csv");
    std::fs::write(&input, &csv).unwrap();
    let surface = out.join("disc.vtp");
    reconstruct_with_surface(&input, &out.join("disc_out.csv"), &surface);
    let v = vertices(&surface);
    assert!(v.len() > 200);
    for p in &v {
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        assert!((r - 10.0).abs() < 0.3, "r = {r}");
    }

    let ball = out.join("ball.csv");
    let mut csv = String::from("x,y,z\n");
    for i in -7i32..7 {
        for j in -7i32..7 {
            for k in -7i32..7 {
                let (x, y, z) = (i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
                if x * x + y * y + z * z < 36.0 {
                    csv.push_str(&format!("{x},{y},{z}\n"));
                }
            }
        }
    }
    std::fs::write(&ball, csv).unwrap();
    let surface = out.join("ball.vtp");
    reconstruct_with_surface(&ball, &out.join("ball_out.csv"), &surface);
    let text = std::fs::read_to_string(&surface).unwrap();
    let polys: usize = text
        .split("NumberOfPolys=\"")
        .nth(1)
        .and_then(|t| t.split('"').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(polys > 500, "{polys} triangles");
    let set = particle_files::read(&surface, &[]).unwrap();
    assert_eq!(set.dim, 3);
    for p in &set.points {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!((r - 6.0).abs() < 0.4, "r = {r}");
    }
}
