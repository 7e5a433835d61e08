//! The command line, as a user runs it.

use std::process::Command;

fn meniscus() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_meniscus"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("meniscus-cli-{name}-{}", std::process::id()))
}

#[test]
fn run_writes_frames_series_and_diagnostics() {
    let dir = tmp("run");
    let case = dir.join("case.toml");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("cases/free_drop.toml").unwrap();
    std::fs::write(&case, text.replace("end = 5.0e-3", "end = 5.0e-4")).unwrap();
    let out = dir.join("out");
    let status = meniscus()
        .args([
            "run",
            case.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let pvd = std::fs::read_to_string(out.join("case.pvd")).unwrap();
    let frames = pvd.matches("<DataSet").count();
    assert!(frames >= 3, "{pvd}");
    let vtu = std::fs::read_to_string(out.join("case_00001.vtu")).unwrap();
    for field in [
        "velocity",
        "pressure",
        "density",
        "free_surface",
        "curvature",
    ] {
        assert!(
            vtu.contains(&format!("Name=\"{field}\"")),
            "missing {field}"
        );
    }
    let csv = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert!(
        csv.starts_with("step,time,dt,kinetic_energy,max_speed,center_pressure,ppe_iterations")
    );
    assert!(csv.lines().count() > 10);
}

#[test]
fn a_bad_case_file_is_one_line_naming_the_field() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("cases/free_drop.toml").unwrap();
    for (from, to, expect) in [
        ("viscosity = 0.1", "viscosity = -0.1", "fluid.viscosity"),
        (
            "viscosity = 0.1",
            "viscosity = 0.1\nviscosty = 1",
            "viscosty",
        ),
        ("spacing = 1.2e-4\n", "", "spacing"),
    ] {
        let case = dir.join("bad.toml");
        std::fs::write(&case, text.replace(from, to)).unwrap();
        let out = meniscus()
            .args(["run", case.to_str().unwrap(), "--quiet"])
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(expect), "`{err}` should name `{expect}`");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn an_unstable_run_names_the_quantity_and_keeps_its_frames() {
    let dir = tmp("unstable");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("cases/free_drop.toml").unwrap();
    // A huge fixed step with the explicit viscous term (unstable there) and a low speed bound
    // makes the run stop.
    let text = text.replace("end = 5.0e-3", "end = 5.0e-3\nfixed_dt = 5e-4")
        + "\n[numerics]\nmax_speed = 0.7\nviscosity_solver = \"explicit\"\n";
    let case = dir.join("unstable.toml");
    std::fs::write(&case, text).unwrap();
    let out_dir = dir.join("out");
    let out = meniscus()
        .args([
            "run",
            case.to_str().unwrap(),
            "--quiet",
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("max speed") && err.contains("step"), "{err}");
    let pvd = std::fs::read_to_string(out_dir.join("unstable.pvd")).unwrap();
    assert!(pvd.contains("unstable_00000.vtu"));
}

#[test]
fn reconstruct_reports_curvature_of_a_circle_and_names_bad_lines() {
    let dir = tmp("reconstruct");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("id,x,y\n");
    let r = 20.0;
    for i in -22..22 {
        for j in -22..22 {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            if x.hypot(y) <= r {
                csv.push_str(&format!("{},{x},{y}\n", i * 100 + j));
            }
        }
    }
    let input = dir.join("circle.csv");
    std::fs::write(&input, &csv).unwrap();
    let out = dir.join("rec.csv");
    let fit = dir.join("fit.json");
    let status = meniscus()
        .args([
            "reconstruct",
            "--particles",
            input.to_str().unwrap(),
            "--spacing",
            "1",
        ])
        .args([
            "--out",
            out.to_str().unwrap(),
            "--fit-info",
            fit.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "x,y,c_sph,c_rbf,nx,ny,kappa,band,unresolved"
    );
    let (mut n, mut sum) = (0, 0.0);
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
        if f[7] == 1.0 {
            n += 1;
            sum += f[6];
            // The outward normal points away from the centre.
            assert!(f[4] * f[0] + f[5] * f[1] > 0.0);
        }
    }
    let mean = sum / n as f64;
    assert!(
        n > 50 && (mean * r - 1.0).abs() < 0.02,
        "{n} band particles, mean kappa {mean}"
    );
    let info = std::fs::read_to_string(&fit).unwrap();
    assert!(info.contains("\"points\"") && info.contains("\"solver\": \"adaptive\""));

    // The global fit reports the rho (input units) and the polynomial degree scipy needs.
    let status = meniscus()
        .args(["reconstruct", "--particles", input.to_str().unwrap()])
        .args(["--spacing", "1", "--solver", "global"])
        .args(["--out", out.to_str().unwrap()])
        .args(["--fit-info", fit.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    let rho = info["rho"].as_f64().unwrap();
    assert!((rho / 1e7 - 1.0).abs() < 1e-6, "rho {rho}");
    assert_eq!(info["degree"].as_u64(), Some(2));

    std::fs::write(&input, csv.replace("5.5,", "five,")).unwrap();
    let o = meniscus()
        .args([
            "reconstruct",
            "--particles",
            input.to_str().unwrap(),
            "--spacing",
            "1",
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("line") && err.contains("not a number"),
        "{err}"
    );

    // The same set twice over: coincident particles, named by their lines.
    let body: String = csv.lines().skip(1).map(|l| format!("{l}\n")).collect();
    std::fs::write(&input, format!("{csv}{body}")).unwrap();
    let o = meniscus()
        .args(["reconstruct", "--particles", input.to_str().unwrap()])
        .args(["--spacing", "1", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("coincident") && err.lines().count() == 1,
        "{err}"
    );
}
