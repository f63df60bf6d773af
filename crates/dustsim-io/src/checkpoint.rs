//! Checkpoint files: a [`WorldState`] and the scenario text it was run from, in a small binary
//! format from which a run resumes bit for bit.
//!
//! Layout (all integers and floats little-endian; every `f64` stored by its exact bits):
//!
//! | bytes | content |
//! |---|---|
//! | 11 | [`MAGIC`], `b"DUSTSIMCKPT"` |
//! | 4 | format version, `u32` ([`FORMAT_VERSION`]) |
//! | 8 | payload length in bytes, `u64` |
//! | payload | the run record, then the state (below) |
//! | 4 | CRC-32 (IEEE) of every byte before it, `u32` |
//!
//! The payload, in order: the scenario text as run (UTF-8 bytes with their length); from
//! version 3 the run's input files (a count, then per file its copy in the run folder and its
//! original path as UTF-8 strings with their lengths, the content length `u64` and CRC-32
//! `u32`); `time`, `step_count`,
//! `time_step`, `gravity`, `history_words`, `wall_slots`; the particle count, then each particle
//! array with its own length (`id`, `position`, `velocity`, `angular_velocity`, `force`,
//! `torque`, `radius`, `mass`, `inverse_mass`, `inverse_inertia`, `material`, and from
//! version 2 `clump`, `clump_offset`) and `next_id`; then `pairs`, `pair_history` and
//! `wall_history`, each with its length, then `mesh_slots` and `mesh_memory`; from version 2
//! the clump arrays (`position`, `velocity`, `orientation`, `angular_momentum`,
//! `angular_velocity`, `inertia`, `mass`, `density`, `force`, `torque`, `member_start`,
//! `members`); from version 4 the contacts the mesh limits dropped so far, three `u64`
//! (`triangle_candidates`, `contacts_per_mesh`, `contacts_per_particle`; read as zero from older
//! files); from version 5 `wall_touching` (its length, then one byte, 0 or 1, per particle and
//! wall surface) and the impact statistics: the number of kinds, then per kind `new_contacts`
//! (`u64`), the speed histogram and the energy histogram (each its length, then `u64` counts)
//! and `speed_sum`, `energy_sum` (`f64`). Lengths and counts are `u64`, a `DVec3` is three
//! `f64`, a quaternion four (x, y, z, w), a pair is two `u32`. Version 1 files (written before
//! clumps existed) are read as worlds without clumps. Files older than version 5 are read with
//! the impact statistics at zero, and with a wall surface touching where its history is not
//! zero (the pairs they store are those with history, taken as touching): a contact that
//! touched with no history then counts as an impact once more after the resume.
//!
//! [`write_checkpoint`] writes a temporary file beside the target, syncs it and renames it over
//! the target, so a crash mid-write leaves the previous checkpoint in place.
//! [`read_checkpoint`] checks the magic, version, length, checksum and the consistency of the
//! arrays before it returns anything, and never panics, whatever the bytes.
//!
//! A run folder keeps its last two checkpoints: [`save_run_checkpoint`] renames the latest
//! ([`CHECKPOINT`]) to [`PREVIOUS_CHECKPOINT`] before writing the new one, and
//! [`load_run_checkpoint`] falls back to the previous one, with the reason, when the latest
//! cannot be read.

use dustsim_core::body::ParticleId;
use dustsim_core::body::clumps::{ClumpArrays, ClumpSlices, Clumps};
use dustsim_core::body::{NO_CLUMP, ParticleArrays, ParticleSlices, Particles};
use dustsim_core::contact::impacts::{ENERGY_BINS, ImpactStatistics, KindImpacts, SPEED_BINS};
use dustsim_core::material::MaterialId;
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::pipeline::WorldState;
use dustsim_core::wall::DroppedContacts;
use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::run_folder::{ContentHash, InputFile};

/// The latest checkpoint of a run folder.
pub const CHECKPOINT: &str = "checkpoint.dsc";

/// Where [`write_checkpoint`] writes the latest checkpoint before renaming it into place (its
/// name and `.tmp`).
pub const TEMPORARY_CHECKPOINT: &str = "checkpoint.dsc.tmp";

/// The checkpoint before the latest, kept so that a damaged latest one loses one interval.
pub const PREVIOUS_CHECKPOINT: &str = "checkpoint.prev.dsc";

/// What a checkpoint holds beside the state: the scenario text the run was started from (every
/// default written out; it rebuilds the same world) and the input files it read.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RunRecord {
    /// The resolved scenario, TOML; file names in it are relative to the run folder.
    pub scenario: String,
    /// The input files (meshes, sphere lists, the scenario file) with their content hashes.
    pub inputs: Vec<InputFile>,
}

impl RunRecord {
    /// A record of `scenario` with no input files.
    pub fn new(scenario: impl Into<String>) -> Self {
        Self {
            scenario: scenario.into(),
            inputs: Vec::new(),
        }
    }
}

/// The first bytes of every checkpoint file.
pub const MAGIC: &[u8; 11] = b"DUSTSIMCKPT";

/// The format version this module writes, and the newest it reads.
pub const FORMAT_VERSION: u32 = 5;

/// Magic, version and payload length.
const HEADER_LEN: usize = MAGIC.len() + 4 + 8;

/// The trailing CRC-32.
const CHECKSUM_LEN: usize = 4;

/// Why a checkpoint could not be written or read. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The operating system refused an operation on the file.
    #[error("checkpoint {}: could not {action}: {source}", path.display())]
    Io {
        /// The file (or temporary file, or directory) concerned.
        path: PathBuf,
        /// What was being done, e.g. "create the temporary file".
        action: &'static str,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file ends before the header says it should.
    #[error("checkpoint {}: truncated: {found} bytes, expected {expected}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The length needed (the header's length, or the minimum when the header is cut).
        expected: u64,
        /// The length found.
        found: u64,
    },
    /// The file does not start with [`MAGIC`].
    #[error("{}: not a dustsim checkpoint (wrong magic bytes)", path.display())]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file's format version is not one this build reads.
    #[error(
        "checkpoint {}: format version {found} is not supported (this build reads version {supported})",
        path.display()
    )]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u32,
        /// The newest version this build reads.
        supported: u32,
    },
    /// The file is longer than its header says.
    #[error("checkpoint {}: {found} bytes, but the header says {expected}", path.display())]
    TrailingBytes {
        /// The file.
        path: PathBuf,
        /// The length the header gives.
        expected: u64,
        /// The length found.
        found: u64,
    },
    /// The checksum does not match the contents.
    #[error(
        "checkpoint {}: corrupt: checksum {computed:#010x} does not match the stored {stored:#010x}",
        path.display()
    )]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The checksum stored in the file.
        stored: u32,
        /// The checksum of the contents.
        computed: u32,
    },
    /// The checksum matches but the payload cannot be decoded (a writer bug, not damage).
    #[error("checkpoint {}: malformed payload: {reason}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What could not be decoded.
        reason: String,
    },
    /// The state's arrays disagree with each other (particle count, history sizes, pairs).
    #[error("checkpoint {}: inconsistent state: {reason}", path.display())]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// Which arrays disagree.
        reason: String,
    },
}

impl CheckpointError {
    /// The file the error concerns.
    pub fn path(&self) -> &Path {
        match self {
            Self::Io { path, .. }
            | Self::Truncated { path, .. }
            | Self::NotACheckpoint { path }
            | Self::UnsupportedVersion { path, .. }
            | Self::TrailingBytes { path, .. }
            | Self::Corrupt { path, .. }
            | Self::Malformed { path, .. }
            | Self::Inconsistent { path, .. } => path,
        }
    }
}

/// Writes `state` and its `record` (the scenario text as run, the inputs) to `path`,
/// atomically: the bytes go
/// to `<path>.tmp` in the same directory, which is synced and then renamed over `path`, and the
/// directory is synced (on Unix) so that the rename is durable. On any error `path` is left as
/// it was. A state whose arrays disagree is refused before anything is written.
pub fn write_checkpoint(
    path: &Path,
    state: &WorldState,
    record: &RunRecord,
) -> Result<(), CheckpointError> {
    check_consistency(state).map_err(|reason| CheckpointError::Inconsistent {
        path: path.to_path_buf(),
        reason,
    })?;
    let bytes = encode(state, record);
    let temporary = temporary_path(path)?;
    if let Err(error) = write_synced(&temporary, &bytes) {
        // Best effort: the temporary file is useless now, and `path` is untouched either way.
        let _ = fs::remove_file(&temporary);
        return Err(error);
    }
    if let Err(source) = fs::rename(&temporary, path) {
        let _ = fs::remove_file(&temporary);
        return Err(io_error(path, "rename the temporary file over it", source));
    }
    sync_directory(path)
}

/// Reads a checkpoint written by [`write_checkpoint`]: the state and its record.
pub fn read_checkpoint(path: &Path) -> Result<(WorldState, RunRecord), CheckpointError> {
    let bytes = fs::read(path).map_err(|source| io_error(path, "read it", source))?;
    let (version, payload) = check_envelope(path, &bytes)?;
    let (state, record) = decode_payload(payload, version).map_err(|error| match error {
        DecodeError::Malformed(reason) => CheckpointError::Malformed {
            path: path.to_path_buf(),
            reason,
        },
        DecodeError::Inconsistent(reason) => CheckpointError::Inconsistent {
            path: path.to_path_buf(),
            reason,
        },
    })?;
    check_consistency(&state).map_err(|reason| CheckpointError::Inconsistent {
        path: path.to_path_buf(),
        reason,
    })?;
    Ok((state, record))
}

/// Writes the checkpoint of the run folder `dir`: the latest becomes [`PREVIOUS_CHECKPOINT`]
/// (a rename), the new one is written atomically as [`CHECKPOINT`].
pub fn save_run_checkpoint(
    dir: &Path,
    state: &WorldState,
    record: &RunRecord,
) -> Result<(), CheckpointError> {
    let latest = dir.join(CHECKPOINT);
    if latest.exists() {
        let previous = dir.join(PREVIOUS_CHECKPOINT);
        fs::rename(&latest, &previous)
            .map_err(|e| io_error(&latest, "keep it as the previous checkpoint", e))?;
    }
    write_checkpoint(&latest, state, record)
}

/// A run's checkpoint as loaded by [`load_run_checkpoint`].
#[derive(Debug)]
pub struct LoadedCheckpoint {
    /// The state.
    pub state: WorldState,
    /// The scenario and inputs.
    pub record: RunRecord,
    /// The file read.
    pub path: PathBuf,
    /// Why the latest checkpoint was not used, when the previous one was.
    pub fallback_reason: Option<CheckpointError>,
}

/// Reads the latest checkpoint of the run folder `dir`, or, when that cannot be read (damaged,
/// missing after a crash between the rename and the write), the previous one. The error is the
/// latest's when neither can be read.
pub fn load_run_checkpoint(dir: &Path) -> Result<LoadedCheckpoint, CheckpointError> {
    let latest = dir.join(CHECKPOINT);
    let error = match read_checkpoint(&latest) {
        Ok((state, record)) => {
            return Ok(LoadedCheckpoint {
                state,
                record,
                path: latest,
                fallback_reason: None,
            });
        }
        Err(e) => e,
    };
    let previous = dir.join(PREVIOUS_CHECKPOINT);
    match read_checkpoint(&previous) {
        Ok((state, record)) => Ok(LoadedCheckpoint {
            state,
            record,
            path: previous,
            fallback_reason: Some(error),
        }),
        Err(_) => Err(error),
    }
}

fn io_error(path: &Path, action: &'static str, source: io::Error) -> CheckpointError {
    CheckpointError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// `<path>.tmp`, beside `path`.
fn temporary_path(path: &Path) -> Result<PathBuf, CheckpointError> {
    let Some(name) = path.file_name() else {
        let source = io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name");
        return Err(io_error(path, "name a temporary file", source));
    };
    let mut temporary: OsString = name.to_os_string();
    temporary.push(".tmp");
    Ok(path.with_file_name(temporary))
}

/// Creates (or truncates) `path`, writes `bytes` and syncs them to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut file =
        File::create(path).map_err(|e| io_error(path, "create the temporary file", e))?;
    file.write_all(bytes)
        .map_err(|e| io_error(path, "write the temporary file", e))?;
    file.sync_all()
        .map_err(|e| io_error(path, "sync the temporary file", e))
}

/// Syncs the directory holding `path`, so that a rename into it survives a crash.
#[cfg(unix)]
fn sync_directory(path: &Path) -> Result<(), CheckpointError> {
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    File::open(directory)
        .and_then(|dir| dir.sync_all())
        .map_err(|e| io_error(directory, "sync the directory", e))
}

/// Directories cannot be synced this way off Unix; the rename is still atomic.
#[cfg(not(unix))]
fn sync_directory(_path: &Path) -> Result<(), CheckpointError> {
    Ok(())
}

/// Checks magic, version, length and checksum; returns the version and the payload.
fn check_envelope<'a>(path: &Path, bytes: &'a [u8]) -> Result<(u32, &'a [u8]), CheckpointError> {
    let path_buf = || path.to_path_buf();
    let found = bytes.len() as u64;
    let truncated = |expected: usize| CheckpointError::Truncated {
        path: path_buf(),
        expected: expected as u64,
        found,
    };
    let magic_seen = bytes.len().min(MAGIC.len());
    if bytes[..magic_seen] != MAGIC[..magic_seen] {
        return Err(CheckpointError::NotACheckpoint { path: path_buf() });
    }
    let Some(header) = bytes.get(..HEADER_LEN) else {
        return Err(truncated(HEADER_LEN + CHECKSUM_LEN));
    };
    let mut reader = Reader::new(&header[MAGIC.len()..]);
    let (version, payload_len) = match (reader.u32(), reader.u64()) {
        (Ok(version), Ok(payload_len)) => (version, payload_len),
        _ => return Err(truncated(HEADER_LEN + CHECKSUM_LEN)),
    };
    if version == 0 || version > FORMAT_VERSION {
        return Err(CheckpointError::UnsupportedVersion {
            path: path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let expected = payload_len.saturating_add((HEADER_LEN + CHECKSUM_LEN) as u64);
    if found < expected {
        return Err(CheckpointError::Truncated {
            path: path_buf(),
            expected,
            found,
        });
    }
    if found > expected {
        return Err(CheckpointError::TrailingBytes {
            path: path_buf(),
            expected,
            found,
        });
    }
    let (covered, stored) = bytes.split_at(bytes.len() - CHECKSUM_LEN);
    let stored = Reader::new(stored)
        .u32()
        .map_err(|_| truncated(HEADER_LEN))?;
    let computed = crc32fast::hash(covered);
    if stored != computed {
        return Err(CheckpointError::Corrupt {
            path: path_buf(),
            stored,
            computed,
        });
    }
    Ok((version, &covered[HEADER_LEN..]))
}

/// The whole file: header, payload, checksum.
fn encode(state: &WorldState, record: &RunRecord) -> Vec<u8> {
    let payload = encode_payload(state, record);
    let mut out = Writer::default();
    out.bytes(MAGIC);
    out.u32(FORMAT_VERSION);
    out.u64(payload.len() as u64);
    out.bytes(&payload);
    let checksum = crc32fast::hash(&out.0);
    out.u32(checksum);
    out.0
}

fn encode_payload(state: &WorldState, record: &RunRecord) -> Vec<u8> {
    // Destructured, so that a field added to `WorldState`, `Particles` or `Clumps` (whose
    // every array `ParticleSlices` and `ClumpSlices` hold) fails to compile here instead of
    // being silently left out of the format.
    let WorldState {
        time,
        step_count,
        time_step,
        gravity,
        particles,
        clumps,
        history_words,
        pairs,
        pair_history,
        wall_slots,
        wall_history,
        wall_touching,
        mesh_slots,
        mesh_memory,
        dropped_contacts,
        impacts,
    } = state;
    let ParticleSlices {
        id,
        position,
        velocity,
        angular_velocity,
        force,
        torque,
        radius,
        mass,
        inverse_mass,
        inverse_inertia,
        material,
        clump,
        clump_offset,
        next_id,
    } = particles.arrays();
    let ClumpSlices {
        position: clump_position,
        velocity: clump_velocity,
        orientation,
        angular_momentum,
        angular_velocity: clump_angular_velocity,
        inertia,
        mass: clump_mass,
        density,
        force: clump_force,
        torque: clump_torque,
        member_start,
        members,
    } = clumps.arrays();
    let mut out = Writer::default();
    out.string(&record.scenario);
    out.list(&record.inputs, |o, input| {
        o.string(&input.copy.to_string_lossy());
        o.string(&input.original.to_string_lossy());
        o.u64(input.hash.len);
        o.u32(input.hash.crc32);
    });
    out.f64(*time);
    out.u64(*step_count);
    out.f64(*time_step);
    out.vec3(*gravity);
    out.len(*history_words);
    out.len(*wall_slots);
    out.len(particles.len());
    out.list(id, |o, x| o.u64(x.0));
    for vectors in [position, velocity, angular_velocity, force, torque] {
        out.list(vectors, |o, v| o.vec3(*v));
    }
    for scalars in [radius, mass, inverse_mass, inverse_inertia] {
        out.list(scalars, |o, x| o.f64(*x));
    }
    out.list(material, |o, m| o.u32(m.0));
    out.list(clump, |o, c| o.u32(*c));
    out.list(clump_offset, |o, v| o.vec3(*v));
    out.u64(next_id.0);
    out.list(pairs, |o, [i, j]| {
        o.u32(*i);
        o.u32(*j);
    });
    out.list(pair_history, |o, x| o.f64(*x));
    out.list(wall_history, |o, x| o.f64(*x));
    out.len(*mesh_slots);
    out.list(mesh_memory, |o, x| o.f64(*x));
    for vectors in [clump_position, clump_velocity] {
        out.list(vectors, |o, v| o.vec3(*v));
    }
    out.list(orientation, |o, q| {
        for x in q.to_array() {
            o.f64(x);
        }
    });
    for vectors in [angular_momentum, clump_angular_velocity, inertia] {
        out.list(vectors, |o, v| o.vec3(*v));
    }
    for scalars in [clump_mass, density] {
        out.list(scalars, |o, x| o.f64(*x));
    }
    for vectors in [clump_force, clump_torque] {
        out.list(vectors, |o, v| o.vec3(*v));
    }
    out.list(member_start, |o, k| o.u32(*k));
    out.list(members, |o, k| o.u32(*k));
    let DroppedContacts {
        triangle_candidates,
        contacts_per_mesh,
        contacts_per_particle,
    } = dropped_contacts;
    out.u64(*triangle_candidates);
    out.u64(*contacts_per_mesh);
    out.u64(*contacts_per_particle);
    out.list(wall_touching, |o, t| o.bytes(&[u8::from(*t)]));
    out.list(impacts.per_kind(), |o, kind| {
        let KindImpacts {
            new_contacts,
            speed_histogram,
            energy_histogram,
            speed_sum,
            energy_sum,
        } = kind;
        o.u64(*new_contacts);
        o.list(speed_histogram, |o, n| o.u64(*n));
        o.list(energy_histogram, |o, n| o.u64(*n));
        o.f64(*speed_sum);
        o.f64(*energy_sum);
    });
    out.0
}

/// One kind's impact statistics (format 5), its histograms checked to have this build's bins.
fn read_kind_impacts(r: &mut Reader<'_>) -> Result<KindImpacts, String> {
    let new_contacts = r.u64()?;
    let histogram = |r: &mut Reader<'_>, what: &str, bins: usize| {
        let counts = r.list(8, Reader::u64)?;
        if counts.len() == bins {
            Ok(counts)
        } else {
            Err(format!(
                "{what} histogram of {} bins, this build has {bins}",
                counts.len()
            ))
        }
    };
    let speed = histogram(r, "impact speed", SPEED_BINS)?;
    let energy = histogram(r, "impact energy", ENERGY_BINS)?;
    let mut kind = KindImpacts {
        new_contacts,
        speed_sum: r.f64()?,
        energy_sum: r.f64()?,
        ..KindImpacts::default()
    };
    kind.speed_histogram.copy_from_slice(&speed);
    kind.energy_histogram.copy_from_slice(&energy);
    Ok(kind)
}

/// Why a payload did not decode.
enum DecodeError {
    /// The bytes are not the format: the reason as text.
    Malformed(String),
    /// The bytes decode, but the particle or clump arrays disagree: the reason as text.
    Inconsistent(String),
}

impl From<String> for DecodeError {
    fn from(reason: String) -> Self {
        Self::Malformed(reason)
    }
}

/// The inverse of [`encode_payload`] for format `version`; the reason when the bytes do not
/// decode. The particle arrays, then the clump arrays, are checked to agree last, after every
/// byte has decoded (as the first of the consistency checks).
fn decode_payload(payload: &[u8], version: u32) -> Result<(WorldState, RunRecord), DecodeError> {
    let mut r = Reader::new(payload);
    let scenario = r.string("scenario")?;
    let inputs = if version >= 3 {
        r.list(8 + 8 + 8 + 4, |r| {
            Ok(InputFile {
                copy: PathBuf::from(r.string("input copy")?),
                original: PathBuf::from(r.string("input original")?),
                hash: ContentHash {
                    len: r.u64()?,
                    crc32: r.u32()?,
                },
            })
        })?
    } else {
        Vec::new()
    };
    let record = RunRecord { scenario, inputs };
    let time = r.f64()?;
    let step_count = r.u64()?;
    let time_step = r.f64()?;
    let gravity = r.vec3()?;
    let history_words = r.usize()?;
    let wall_slots = r.usize()?;
    let particle_count = r.usize()?;
    let with_clumps = version >= 2;
    let mut particles = ParticleArrays {
        id: r.list(8, |r| Ok(ParticleId(r.u64()?)))?,
        position: r.list(24, Reader::vec3)?,
        velocity: r.list(24, Reader::vec3)?,
        angular_velocity: r.list(24, Reader::vec3)?,
        force: r.list(24, Reader::vec3)?,
        torque: r.list(24, Reader::vec3)?,
        radius: r.list(8, Reader::f64)?,
        mass: r.list(8, Reader::f64)?,
        inverse_mass: r.list(8, Reader::f64)?,
        inverse_inertia: r.list(8, Reader::f64)?,
        material: r.list(4, |r| Ok(MaterialId(r.u32()?)))?,
        clump: if with_clumps {
            r.list(4, Reader::u32)?
        } else {
            Vec::new()
        },
        clump_offset: if with_clumps {
            r.list(24, Reader::vec3)?
        } else {
            Vec::new()
        },
        next_id: ParticleId(r.u64()?),
    };
    if !with_clumps {
        particles.clump = vec![NO_CLUMP; particles.position.len()];
        particles.clump_offset = vec![DVec3::ZERO; particles.position.len()];
    }
    if particles.position.len() != particle_count {
        return Err(format!(
            "particle count {particle_count} but {} positions",
            particles.position.len()
        )
        .into());
    }
    let pairs = r.list(8, |r| Ok([r.u32()?, r.u32()?]))?;
    let pair_history = r.list(8, Reader::f64)?;
    let wall_history = r.list(8, Reader::f64)?;
    let mesh_slots = r.usize()?;
    let mesh_memory = r.list(8, Reader::f64)?;
    let clumps = if with_clumps {
        ClumpArrays {
            position: r.list(24, Reader::vec3)?,
            velocity: r.list(24, Reader::vec3)?,
            orientation: r.list(32, |r| {
                Ok(DQuat::from_xyzw(r.f64()?, r.f64()?, r.f64()?, r.f64()?))
            })?,
            angular_momentum: r.list(24, Reader::vec3)?,
            angular_velocity: r.list(24, Reader::vec3)?,
            inertia: r.list(24, Reader::vec3)?,
            mass: r.list(8, Reader::f64)?,
            density: r.list(8, Reader::f64)?,
            force: r.list(24, Reader::vec3)?,
            torque: r.list(24, Reader::vec3)?,
            member_start: r.list(4, Reader::u32)?,
            members: r.list(4, Reader::u32)?,
        }
    } else {
        ClumpArrays::default()
    };
    let dropped_contacts = if version >= 4 {
        DroppedContacts {
            triangle_candidates: r.u64()?,
            contacts_per_mesh: r.u64()?,
            contacts_per_particle: r.u64()?,
        }
    } else {
        DroppedContacts::default()
    };
    let (wall_touching, impacts) = if version >= 5 {
        let touching = r.list(1, |r| match r.array::<1>()? {
            [0] => Ok(false),
            [1] => Ok(true),
            [b] => Err(format!("wall_touching holds {b}, not 0 or 1")),
        })?;
        let kinds = r.list(8, read_kind_impacts)?;
        (touching, ImpactStatistics::from_kinds(kinds))
    } else {
        // A surface with history touched; one without may have (then counted once more).
        let touching = if history_words == 0 {
            vec![false; particle_count.saturating_mul(wall_slots)]
        } else {
            wall_history
                .chunks(history_words)
                .map(|words| words.iter().any(|w| *w != 0.0))
                .collect()
        };
        (touching, ImpactStatistics::default())
    };
    if !r.rest().is_empty() {
        return Err(format!("{} unread bytes after the state", r.rest().len()).into());
    }
    let particles = Particles::from_arrays(particles)
        .map_err(|error| DecodeError::Inconsistent(error.to_string()))?;
    let clumps = Clumps::from_arrays(clumps)
        .map_err(|error| DecodeError::Inconsistent(error.to_string()))?;
    let state = WorldState {
        time,
        step_count,
        time_step,
        gravity,
        particles,
        clumps,
        history_words,
        pairs,
        pair_history,
        wall_slots,
        wall_history,
        wall_touching,
        mesh_slots,
        mesh_memory,
        dropped_contacts,
        impacts,
    };
    Ok((state, record))
}

/// Checks what the particles and clumps themselves cannot (their own arrays agree in length by
/// construction: `Particles::from_arrays`, `Clumps::from_arrays`): that the clumps' members are
/// particles and the particles' clumps are clumps, that the histories have the sizes
/// `history_words` and `wall_slots` give, and that the pairs are ascending with `i < j < n`;
/// the reason as text otherwise.
fn check_consistency(state: &WorldState) -> Result<(), String> {
    let p = &state.particles;
    let n = p.len();
    let n_clumps = state.clumps.len();
    let members = state.clumps.members();
    if let Some(k) = members.iter().find(|&&k| k as usize >= n) {
        return Err(format!("clump member {k} is not a particle (< {n})"));
    }
    if let Some(k) = p
        .clumps()
        .iter()
        .find(|&&k| k != NO_CLUMP && k as usize >= n_clumps)
    {
        return Err(format!(
            "particle clump index {k} is not a clump (< {n_clumps})"
        ));
    }
    let words = state.history_words;
    let expect_len = |name: &str, found: usize, factors: &[usize]| {
        let expected = factors
            .iter()
            .try_fold(1usize, |acc, f| acc.checked_mul(*f))
            .ok_or_else(|| format!("{name}: size overflows"))?;
        if found == expected {
            Ok(())
        } else {
            Err(format!("{name} has {found} words, expected {expected}"))
        }
    };
    expect_len(
        "pair_history",
        state.pair_history.len(),
        &[state.pairs.len(), words],
    )?;
    expect_len(
        "wall_history",
        state.wall_history.len(),
        &[n, state.wall_slots, words],
    )?;
    expect_len(
        "wall_touching",
        state.wall_touching.len(),
        &[n, state.wall_slots],
    )?;
    expect_len(
        "mesh_memory",
        state.mesh_memory.len(),
        &[n, state.mesh_slots, 4 + words],
    )?;
    if let Some([i, j]) = state.pairs.iter().find(|[i, j]| i >= j || *j as usize >= n) {
        return Err(format!("pair ({i}, {j}) is not i < j < {n}"));
    }
    if let Some(w) = state.pairs.windows(2).find(|w| w[0] >= w[1]) {
        return Err(format!("pairs {:?} and {:?} are not ascending", w[0], w[1]));
    }
    Ok(())
}

/// Appends little-endian values to a byte buffer.
#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn bytes(&mut self, bytes: &[u8]) {
        self.0.extend_from_slice(bytes);
    }

    fn u32(&mut self, x: u32) {
        self.bytes(&x.to_le_bytes());
    }

    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }

    /// A length or count, as `u64`.
    fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }

    fn string(&mut self, text: &str) {
        self.len(text.len());
        self.bytes(text.as_bytes());
    }

    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }

    fn vec3(&mut self, v: DVec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }

    /// The length, then each item.
    fn list<T>(&mut self, items: &[T], mut item: impl FnMut(&mut Self, &T)) {
        self.len(items.len());
        for x in items {
            item(self, x);
        }
    }
}

/// Reads little-endian values from a byte slice; every read checks the bytes are there.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    fn rest(&self) -> &'a [u8] {
        self.bytes
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if n > self.bytes.len() {
            return Err(format!("needs {n} more bytes, {} left", self.bytes.len()));
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.array().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, String> {
        self.array().map(u64::from_le_bytes)
    }

    fn usize(&mut self) -> Result<usize, String> {
        let x = self.u64()?;
        usize::try_from(x).map_err(|_| format!("{x} does not fit in usize"))
    }

    /// A list length, checked against the bytes left at `item_size` bytes per item, so that a
    /// bad length never triggers a huge allocation.
    fn len(&mut self, item_size: usize) -> Result<usize, String> {
        let n = self.usize()?;
        match n.checked_mul(item_size) {
            Some(size) if size <= self.bytes.len() => Ok(n),
            _ => Err(format!(
                "a list of {n} items of {item_size} bytes, but only {} bytes left",
                self.bytes.len()
            )),
        }
    }

    fn f64(&mut self) -> Result<f64, String> {
        self.u64().map(f64::from_bits)
    }

    /// A length, then that many UTF-8 bytes; `what` names it in the error.
    fn string(&mut self, what: &str) -> Result<String, String> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| format!("{what} is not UTF-8: {e}"))
    }

    fn vec3(&mut self) -> Result<DVec3, String> {
        Ok(DVec3::new(self.f64()?, self.f64()?, self.f64()?))
    }

    /// A length, then that many items of `item_size` bytes each.
    fn list<T>(
        &mut self,
        item_size: usize,
        mut item: impl FnMut(&mut Self) -> Result<T, String>,
    ) -> Result<Vec<T>, String> {
        let n = self.len(item_size)?;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            out.push(item(self)?);
        }
        Ok(out)
    }
}
