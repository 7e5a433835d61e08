//! Checkpoints: the complete state of a run in one file, from which `meniscus run --resume`
//! continues.
//!
//! A checkpoint holds every per-particle field of [`Particles`], the boundary particles'
//! pressure, the time and step count, and where the run's outputs stood (the frame schedule, the
//! frames written, the length of `diagnostics.csv`). The step's other state, its neighbour lists'
//! Verlet candidates, the multigrid hierarchy and its buffers ([`crate::solver::Workspace`]), is
//! not saved: the run drops it at every checkpoint instead, so that the run that goes on and
//! the run resumed from the file start the next step from the same state and agree bit for bit
//! (on the same machine and thread count). Dropping it costs one neighbour search and one
//! multigrid build per checkpoint.
//!
//! The file is written to a temporary name, synced and renamed over the last one, so that a run
//! killed while writing leaves the previous checkpoint whole; a CRC-32 over the whole file tells
//! a damaged one.
//!
//! Layout: the magic line `meniscus checkpoint\n`, the header's length (`u64`, little endian),
//! the header as JSON, the arrays as little-endian `f64` (`u32` for ids, `u8` for flags), and the
//! CRC-32 of everything before it.

use crate::Vector;
use crate::case::Case;
use crate::particles::Particles;
use crate::solver::Simulation;
use serde::{Deserialize, Serialize};
use std::fs;
use std::io::{self, Write};
use std::path::Path;

/// The checkpoint's file name in a run's output folder.
pub const FILE: &str = "checkpoint.bin";

const MAGIC: &[u8] = b"meniscus checkpoint\n";
/// Bumped whenever the layout or the meaning of a field changes.
const FORMAT: u32 = 2;

/// Where a run's outputs stood at a checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct RunState {
    /// The time of the next frame.
    pub next_frame: f64,
    /// Frames counted by the schedule so far (written or not).
    pub frame_count: usize,
    /// The frames written: time and file name, in order.
    pub frames: Vec<(f64, String)>,
    /// The length of `diagnostics.csv` in bytes.
    pub diagnostics_bytes: u64,
}

/// A checkpoint that could not be read or does not belong to the case.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: cannot read the checkpoint: {error}")]
    Io { path: String, error: io::Error },
    #[error("{path}: {why}")]
    Invalid { path: String, why: String },
}

#[derive(Serialize, Deserialize)]
struct Header {
    format: u32,
    meniscus: String,
    case: String,
    fingerprint: String,
    dimension: usize,
    particles: usize,
    boundary_particles: usize,
    /// `f64` values as their bits, so that JSON cannot round them.
    time: u64,
    step: usize,
    mass: u64,
    next_frame: u64,
    frame_count: usize,
    frames: Vec<(u64, String)>,
    diagnostics_bytes: u64,
    /// The time of the surface force's last evaluation, as bits (none before the first step).
    force_time: Option<u64>,
    force_evaluations: usize,
}

/// What identifies a case for a resume: everything that shapes its physics. The end time, the
/// largest step (which defaults to a hundredth of the end time) and the outputs (frame interval,
/// fields, checkpoint interval) are left out, so that a run can be resumed with a later end, as
/// queue-limited runs are.
pub fn fingerprint<const D: usize>(case: &Case<D>) -> String {
    let mut c = case.clone();
    c.end_time = 0.0;
    c.time_stepping.max = 0.0;
    c.output_every = 0.0;
    c.checkpoint_every = 0;
    c.vtk = false;
    c.fields.clear();
    c.surface = false;
    format!("{:08x}", crc32fast::hash(format!("{c:?}").as_bytes()))
}

/// Writes the checkpoint of `sim` (a run of `case` whose outputs stand at `run`) to `path`.
pub fn write<const D: usize>(
    path: &Path,
    sim: &Simulation<D>,
    case: &Case<D>,
    run: &RunState,
) -> io::Result<()> {
    let p = &sim.particles;
    let wall_pressure: &[f64] = sim.walls.as_ref().map_or(&[], |w| &w.pressure);
    let header = Header {
        format: FORMAT,
        meniscus: env!("CARGO_PKG_VERSION").to_string(),
        case: case.name.clone(),
        fingerprint: fingerprint(case),
        dimension: D,
        particles: p.len(),
        boundary_particles: wall_pressure.len(),
        time: sim.time.to_bits(),
        step: sim.step_count,
        mass: p.mass.to_bits(),
        next_frame: run.next_frame.to_bits(),
        frame_count: run.frame_count,
        frames: run
            .frames
            .iter()
            .map(|(t, f)| (t.to_bits(), f.clone()))
            .collect(),
        diagnostics_bytes: run.diagnostics_bytes,
        force_time: sim.force_time.map(f64::to_bits),
        force_evaluations: sim.force_evaluations,
    };
    let json = serde_json::to_vec(&header).map_err(io::Error::other)?;
    let n = p.len();
    let mut b = Vec::with_capacity(64 + json.len() + n * (8 * (6 * D + 5) + 5));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(json.len() as u64).to_le_bytes());
    b.extend_from_slice(&json);
    let vectors = |b: &mut Vec<u8>, v: &[Vector<D>]| {
        for x in v {
            for a in 0..D {
                b.extend_from_slice(&x[a].to_le_bytes());
            }
        }
    };
    let scalars = |b: &mut Vec<u8>, v: &[f64]| {
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
    };
    vectors(&mut b, &p.pos);
    vectors(&mut b, &p.vel);
    scalars(&mut b, &p.pressure);
    scalars(&mut b, &p.pressure_rate);
    scalars(&mut b, &p.density);
    b.extend(p.free_surface.iter().map(|&f| f as u8));
    scalars(&mut b, &p.curvature);
    vectors(&mut b, &p.normal);
    vectors(&mut b, &p.surface_accel);
    scalars(&mut b, &p.surface_jump);
    for id in &p.id {
        b.extend_from_slice(&id.to_le_bytes());
    }
    scalars(&mut b, wall_pressure);
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());

    let tmp = path.with_extension("tmp");
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(&b)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)?;
    // The rename itself reaches the disk only with the folder's entry.
    if let Some(dir) = path.parent()
        && let Ok(d) = fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// A checkpoint read back: the state to put into a simulation built from its case.
#[derive(Clone, Debug)]
pub struct Checkpoint<const D: usize> {
    /// Every particle field.
    pub particles: Particles<D>,
    /// The boundary particles' pressure.
    pub wall_pressure: Vec<f64>,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step_count: usize,
    /// When the surface force the particles carry was evaluated.
    pub force_time: Option<f64>,
    /// Evaluations of the surface force so far.
    pub force_evaluations: usize,
    /// Where the outputs stood.
    pub run: RunState,
}

impl<const D: usize> Checkpoint<D> {
    /// Puts the saved state into `sim`, a simulation just built from the checkpoint's case, and
    /// drops its workspace as the checkpointed run did.
    pub fn restore(self, sim: &mut Simulation<D>) {
        sim.particles = self.particles;
        if let Some(w) = sim.walls.as_mut() {
            w.pressure = self.wall_pressure;
        }
        sim.time = self.time;
        sim.step_count = self.step_count;
        sim.force_time = self.force_time;
        sim.force_evaluations = self.force_evaluations;
        sim.workspace = Default::default();
    }
}

/// Reads the checkpoint at `path` and checks that it was written by this version for `case`.
pub fn read<const D: usize>(path: &Path, case: &Case<D>) -> Result<Checkpoint<D>, CheckpointError> {
    let name = path.display().to_string();
    let invalid = |why: String| CheckpointError::Invalid {
        path: name.clone(),
        why,
    };
    let bytes = fs::read(path).map_err(|error| match error.kind() {
        io::ErrorKind::NotFound => invalid(
            "no checkpoint here: name the output folder of a run that wrote one (output.checkpoint_every > 0)".into(),
        ),
        _ => CheckpointError::Io {
            path: name.clone(),
            error,
        },
    })?;
    if !bytes.starts_with(MAGIC) {
        return Err(invalid("not a meniscus checkpoint".into()));
    }
    if bytes.len() < MAGIC.len() + 12 {
        return Err(invalid("truncated: the file ends in its header".into()));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    let crc = u32::from_le_bytes(tail.try_into().expect("4 bytes"));
    if crc32fast::hash(body) != crc {
        return Err(invalid(
            "damaged: its checksum does not match (truncated or overwritten)".into(),
        ));
    }
    let mut r = Reader {
        b: &body[MAGIC.len()..],
    };
    let json_len = r.u64().ok_or_else(|| invalid("truncated header".into()))? as usize;
    let json = r
        .take(json_len)
        .ok_or_else(|| invalid("truncated header".into()))?;
    let h: Header =
        serde_json::from_slice(json).map_err(|e| invalid(format!("unreadable header: {e}")))?;
    let version = env!("CARGO_PKG_VERSION");
    if h.format != FORMAT || h.meniscus != version {
        return Err(invalid(format!(
            "written by meniscus {} (checkpoint format {}); this is meniscus {version} (format {FORMAT}): run the case from the start",
            h.meniscus, h.format
        )));
    }
    if h.dimension != D {
        return Err(invalid(format!(
            "a {}D checkpoint, and the case is {D}D",
            h.dimension
        )));
    }
    let want = fingerprint(case);
    if h.case != case.name || h.fingerprint != want {
        return Err(invalid(format!(
            "written for another case (\"{}\", {} particles, fingerprint {}); this case is \"{}\" (fingerprint {want}): a resume may change only time.end, time.max_dt and [output]",
            h.case, h.particles, h.fingerprint, case.name
        )));
    }
    let n_walls = case.walls.as_ref().map_or(0, |w| w.len());
    if h.boundary_particles != n_walls {
        return Err(invalid(format!(
            "{} boundary particles, and the case has {n_walls}",
            h.boundary_particles
        )));
    }
    let n = h.particles;
    let short = || invalid("truncated: fewer particle values than its header says".into());
    let pos = r.vectors::<D>(n).ok_or_else(short)?;
    let vel = r.vectors::<D>(n).ok_or_else(short)?;
    let pressure = r.scalars(n).ok_or_else(short)?;
    let pressure_rate = r.scalars(n).ok_or_else(short)?;
    let density = r.scalars(n).ok_or_else(short)?;
    let free_surface = r
        .take(n)
        .ok_or_else(short)?
        .iter()
        .map(|&f| f != 0)
        .collect();
    let curvature = r.scalars(n).ok_or_else(short)?;
    let normal = r.vectors::<D>(n).ok_or_else(short)?;
    let surface_accel = r.vectors::<D>(n).ok_or_else(short)?;
    let surface_jump = r.scalars(n).ok_or_else(short)?;
    let id = r
        .take(4 * n)
        .ok_or_else(short)?
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
        .collect();
    let wall_pressure = r.scalars(n_walls).ok_or_else(short)?;
    if !r.b.is_empty() {
        return Err(invalid(format!(
            "{} bytes more than its header says",
            r.b.len()
        )));
    }
    Ok(Checkpoint {
        particles: Particles {
            pos,
            vel,
            pressure,
            pressure_rate,
            density,
            free_surface,
            curvature,
            normal,
            surface_accel,
            surface_jump,
            id,
            mass: f64::from_bits(h.mass),
            rho0: case.density,
        },
        wall_pressure,
        time: f64::from_bits(h.time),
        step_count: h.step,
        force_time: h.force_time.map(f64::from_bits),
        force_evaluations: h.force_evaluations,
        run: RunState {
            next_frame: f64::from_bits(h.next_frame),
            frame_count: h.frame_count,
            frames: h
                .frames
                .into_iter()
                .map(|(t, f)| (f64::from_bits(t), f))
                .collect(),
            diagnostics_bytes: h.diagnostics_bytes,
        },
    })
}

/// Little-endian values off the front of a byte slice; `None` where it runs out.
struct Reader<'a> {
    b: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.b.len() < n {
            return None;
        }
        let (head, rest) = self.b.split_at(n);
        self.b = rest;
        Some(head)
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    fn scalars(&mut self, n: usize) -> Option<Vec<f64>> {
        let bytes = self.take(n.checked_mul(8)?)?;
        Some(
            bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect(),
        )
    }

    fn vectors<const D: usize>(&mut self, n: usize) -> Option<Vec<Vector<D>>> {
        let flat = self.scalars(n.checked_mul(D)?)?;
        Some(
            flat.chunks_exact(D)
                .map(Vector::<D>::from_column_slice)
                .collect(),
        )
    }
}
