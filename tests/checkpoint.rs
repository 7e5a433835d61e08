//! Checkpoint and restart: a run stopped and resumed writes the same diagnostics and frames as
//! the run that went through, bit for bit; a run killed at any moment leaves a readable
//! checkpoint; a checkpoint of another case, version or a damaged one is one line saying which.

use meniscus::case;
use meniscus::checkpoint;
use meniscus::run::{RunError, RunOptions, run};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A square patch relaxing under RBF surface tension: frames every 2e-4 s, steps of 6.5e-6 s.
const SQUARE: &str = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = 1.25e-4
shape = { kind = "rectangle", center = [0.0, 0.0], size = [2.0e-3, 2.0e-3] }
[surface_tension]
model = "rbf"
[time]
end = 1.0e-3
# Set, not left to its default of end / 100: the runs cut short here must take the same steps.
max_dt = 1.0e-5
[output]
every = 2.0e-4
"#;

/// A column at rest in a tank under gravity: the boundary particles carry a pressure.
const TANK: &str = r#"
dimension = 2
gravity = [0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 0.01
shape = { kind = "rectangle", center = [0.1, 0.1], size = [0.2, 0.2] }
[[walls]]
kind = "box_inside"
min = [0.0, 0.0]
max = [0.2, 0.4]
[time]
end = 0.08
max_dt = 8.0e-4
[output]
every = 0.02
"#;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("meniscus-ckpt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(out: &Path) -> RunOptions {
    RunOptions {
        out_dir: out.to_path_buf(),
        quiet: true,
        frames: true,
        checkpoints: true,
        ..Default::default()
    }
}

fn with_end(text: &str, end: &str) -> String {
    let line = text
        .lines()
        .find(|l| l.starts_with("end = "))
        .expect("an end time");
    text.replace(line, &format!("end = {end}"))
}

/// Runs `text` in `out` (resuming when asked) and returns the error, if any.
fn run_text(text: &str, out: &Path, resume: bool) -> Result<(), RunError> {
    let c = case::parse(text).unwrap().validate::<2>("case").unwrap();
    let o = RunOptions {
        resume,
        ..opts(out)
    };
    run(&c, &o, |_, _| {}).map(|_| ())
}

/// Every file of `a` is in `b` with the same bytes, and `b` has no other frame.
fn assert_same_outputs(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n != checkpoint::FILE)
        .collect();
    names.sort();
    assert!(names.iter().any(|n| n.ends_with(".vtu")), "frames written");
    for n in &names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap_or_default(),
        );
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let frames = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "vtu")
            })
            .count()
    };
    assert_eq!(frames(a), frames(b));
}

/// A run to a frame time, then resumed to the end, equals the run to the end, bit for bit:
/// a free drop with RBF surface tension, the same with the force held over several steps
/// (`time.force_interval`, so that the checkpoint falls inside an interval), and a column at
/// rest between walls.
#[test]
fn a_resumed_run_equals_the_run_that_went_through() {
    let held = SQUARE.replace("[time]\n", "[time]\nforce_interval = 0.7\n");
    for (name, text, mid) in [
        ("square", SQUARE, "6.0e-4"),
        ("square-held", held.as_str(), "6.0e-4"),
        ("tank", TANK, "0.04"),
    ] {
        let (a, b) = (dir(&format!("{name}-a")), dir(&format!("{name}-b")));
        run_text(text, &a, false).unwrap();
        run_text(&with_end(text, mid), &b, false).unwrap();
        // A run killed while writing leaves a partial temporary file beside the checkpoint.
        std::fs::write(b.join("checkpoint.tmp"), b"half a checkpoint").unwrap();
        run_text(text, &b, true).unwrap();
        assert_same_outputs(&a, &b);
    }
}

/// `stop` ends the run after the step under way with a checkpoint; the run resumed from it has
/// every row up to the stop equal, and the rest equal to the solver's tolerance (the stop falls
/// between frames, where the run that went through kept its neighbour lists and multigrid
/// hierarchy; see `checkpoint`).
#[test]
fn a_stopped_run_resumes_from_its_checkpoint() {
    let (a, b) = (dir("stop-a"), dir("stop-b"));
    run_text(SQUARE, &a, false).unwrap();
    let c = case::parse(SQUARE).unwrap().validate::<2>("case").unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let o = RunOptions {
        stop: Some(stop),
        ..opts(&b)
    };
    let e = run(&c, &o, |sim, _| {
        if sim.step_count == 37 {
            flag.store(true, Ordering::SeqCst);
        }
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            RunError::Stopped {
                step: 37,
                checkpoint: true,
                ..
            }
        ),
        "{e}"
    );
    run_text(SQUARE, &b, true).unwrap();
    let rows = |d: &Path| -> Vec<String> {
        std::fs::read_to_string(d.join("diagnostics.csv"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect()
    };
    let (ra, rb) = (rows(&a), rows(&b));
    assert_eq!(ra.len(), rb.len());
    assert_eq!(ra[..=37], rb[..=37]);
    let ke = |r: &str| r.split(',').nth(3).unwrap().parse::<f64>().unwrap();
    for (x, y) in ra[38..].iter().zip(&rb[38..]) {
        assert!((ke(x) - ke(y)).abs() <= 1e-8 * ke(x), "{x}\n{y}");
    }
}

fn meniscus() -> Command {
    Command::new(env!("CARGO_BIN_EXE_meniscus"))
}

/// Waits until `path` exists, for at most a minute.
fn wait_for(path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A run killed by SIGKILL at several moments, the first just as its first checkpoint lands,
/// resumes each time from a checkpoint that reads back, and ends with the outputs of the run
/// that went through.
#[test]
fn a_killed_run_resumes_with_the_same_outputs() {
    let text = with_end(SQUARE, "2.0e-3");
    let case_dir = dir("kill-case");
    std::fs::create_dir_all(&case_dir).unwrap();
    let case_path = case_dir.join("square.toml");
    std::fs::write(&case_path, &text).unwrap();
    let (a, b) = (dir("kill-a"), dir("kill-b"));
    let status = meniscus()
        .args(["run", case_path.to_str().unwrap(), "--quiet", "--out"])
        .arg(&a)
        .status()
        .unwrap();
    assert!(status.success());
    let final_rows = std::fs::read_to_string(a.join("diagnostics.csv"))
        .unwrap()
        .lines()
        .count();
    let mut kills = 0;
    for (k, delay_ms) in [0u64, 37, 211].into_iter().enumerate() {
        let mut cmd = meniscus();
        cmd.args(["run", case_path.to_str().unwrap(), "--quiet"]);
        if k == 0 {
            cmd.arg("--out").arg(&b);
        } else {
            cmd.arg("--resume").arg(&b);
        }
        let mut child = cmd.stderr(Stdio::null()).spawn().unwrap();
        if k == 0 {
            wait_for(&b.join(checkpoint::FILE));
        }
        std::thread::sleep(Duration::from_millis(delay_ms));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
        let rows = std::fs::read_to_string(b.join("diagnostics.csv"))
            .unwrap()
            .lines()
            .count();
        assert!(rows <= final_rows);
    }
    assert!(kills >= 1, "the run ended before it could be killed");
    let status = meniscus()
        .args(["run", case_path.to_str().unwrap(), "--quiet", "--resume"])
        .arg(&b)
        .status()
        .unwrap();
    assert!(status.success());
    assert_same_outputs(&a, &b);
}

/// SIGINT (Ctrl-C) ends the run with a checkpoint, exit status 130 and the command that resumes.
#[test]
fn ctrl_c_writes_a_checkpoint_and_says_how_to_resume() {
    let text = with_end(SQUARE, "2.0e-3").replace("every = 2.0e-4", "every = 1.0e-3");
    let out = dir("sigint");
    std::fs::create_dir_all(&out).unwrap();
    let case_path = out.join("square.toml");
    std::fs::write(&case_path, &text).unwrap();
    let child = meniscus()
        .args(["run", case_path.to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&out.join("diagnostics.csv"));
    std::thread::sleep(Duration::from_millis(300));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert!(err.contains("checkpoint written"), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let c = case::parse(&text).unwrap().validate::<2>("square").unwrap();
    let saved = checkpoint::read::<2>(&out.join(checkpoint::FILE), &c).unwrap();
    assert!(saved.step_count > 0 && saved.time < 2.0e-3);
    let resumed = meniscus()
        .args(["run", case_path.to_str().unwrap(), "--quiet", "--resume"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(resumed.success());
}

/// A checkpoint of another case, of another version or dimension, or a damaged or missing one:
/// one line saying which, and no panic.
#[test]
fn bad_checkpoints_are_one_line_naming_the_fault() {
    let out = dir("bad");
    run_text(SQUARE, &out, false).unwrap();
    let path = out.join(checkpoint::FILE);
    let good = std::fs::read(&path).unwrap();
    let square = case::parse(SQUARE).unwrap().validate::<2>("case").unwrap();
    assert!(checkpoint::read::<2>(&path, &square).is_ok());

    let message = |c: &meniscus::case::Case<2>| -> String {
        let e = checkpoint::read::<2>(&path, c).unwrap_err().to_string();
        assert!(!e.contains('\n'), "{e}");
        e
    };
    let other = case::parse(&SQUARE.replace("viscosity = 0.3", "viscosity = 0.2"))
        .unwrap()
        .validate::<2>("case")
        .unwrap();
    assert!(message(&other).contains("written for another case"));
    // The end time and the outputs may change.
    let later = case::parse(&with_end(SQUARE, "3.0e-3").replace("every = 2.0e-4", "every = 1e-4"))
        .unwrap()
        .validate::<2>("case")
        .unwrap();
    assert!(checkpoint::read::<2>(&path, &later).is_ok());
    let three = case::parse(
        &SQUARE
            .replace("dimension = 2", "dimension = 3")
            .replace("[0.0, 0.0]", "[0.0, 0.0, 0.0]")
            .replace("[2.0e-3, 2.0e-3]", "[1.0e-3, 1.0e-3, 1.0e-3]"),
    )
    .unwrap()
    .validate::<3>("case")
    .unwrap();
    let e = checkpoint::read::<3>(&path, &three)
        .unwrap_err()
        .to_string();
    assert!(e.contains("a 2D checkpoint, and the case is 3D"), "{e}");

    std::fs::write(&path, &good[..good.len() - 100]).unwrap();
    assert!(message(&square).contains("damaged"));
    std::fs::write(&path, b"x,y\n1,2\n").unwrap();
    assert!(message(&square).contains("not a meniscus checkpoint"));
    // Another version: the header says so, with a valid checksum.
    let version = env!("CARGO_PKG_VERSION");
    let mut bytes = good[..good.len() - 4].to_vec();
    let tag = format!("\"meniscus\":\"{version}\"");
    let at = bytes
        .windows(tag.len())
        .position(|w| w == tag.as_bytes())
        .expect("the header names the version");
    bytes[at + 12] = b'9';
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    assert!(message(&square).contains("run the case from the start"));
    std::fs::remove_file(&path).unwrap();
    assert!(message(&square).contains("no checkpoint here"));
}
