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
    // A huge fixed step with a low speed bound makes the run stop.
    let text = text.replace("end = 5.0e-3", "end = 5.0e-3\nfixed_dt = 5e-4")
        + "\n[numerics]\nmax_speed = 0.7\n";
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
