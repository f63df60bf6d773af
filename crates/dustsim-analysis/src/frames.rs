//! `frames.bin`: the state of every particle (body) at a fine interval, for the metrics, the
//! pictures and `dustsim analyse`.
//!
//! Layout (little-endian): the 16-byte magic `DUSTSIM-FRAMES\0\0`, a `u32` format version, a `u32`
//! header length, the header as JSON ([`FramesHeader`]), then fixed-size records, one per frame:
//! `u64` step, `f64` time (s), `f64` drum rotation angle (rad, positive in the direction of
//! rotation; 0 without a drum), one `u64` per impact kind (new contacts since the start), then
//! per body its centre of mass (3 x `f32`, m), velocity (3 x `f32`, m/s) and orientation (4 x
//! `f32`, quaternion x, y, z, w; the identity for spheres) and, in format 2 when the header's
//! `angular_velocity` is set, its angular velocity (3 x `f32`, rad/s). Fixed-size records let a
//! resumed run cut the file at the resume step exactly. Format 1 files (no angular velocity)
//! are read, and a resumed run goes on writing them in their own layout.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;

use dustsim_core::math::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::tester::DrumSpec;

/// The file's first bytes.
pub const MAGIC: &[u8; 16] = b"DUSTSIM-FRAMES\0\0";
/// The format version this code writes (it reads 1 and 2).
pub const VERSION: u32 = 2;

/// A particle shape: its spheres in the body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyShape {
    /// The scenario's name of the shape.
    pub name: String,
    /// Member spheres: centre in the body frame (m) and radius (m). A sphere shape has one
    /// member at the origin with its mean radius; each body's own radius is in
    /// [`FramesHeader::size`].
    pub members: Vec<[f64; 4]>,
    /// Whether the shape is a single sphere (its radius per body is `size / 2`).
    pub sphere: bool,
}

/// What the records describe: the bodies, the drum, the impact kinds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FramesHeader {
    /// The shapes the bodies are made of.
    pub shapes: Vec<BodyShape>,
    /// Shape index of each body.
    pub shape: Vec<u32>,
    /// Mass of each body, kg.
    pub mass: Vec<f64>,
    /// Volume-equivalent diameter of each body, m.
    pub size: Vec<f64>,
    /// Group of each body: the fill it came from (index into `groups`).
    pub group: Vec<u32>,
    /// Names of the groups (the fills: their placement, or "fill N").
    pub groups: Vec<String>,
    /// The id of each body's first sphere (its own id, or a clump's first member's), by which
    /// a resumed run finds the bodies again; empty in files from before removals existed. A
    /// body removed during the run (`[[remove]]`) has NaN in every field of its later records.
    #[serde(default)]
    pub body_ids: Vec<u64>,
    /// Names of the impact kinds whose cumulative counts each record holds (e.g.
    /// "particle-particle", then one per wall).
    pub impact_kinds: Vec<String>,
    /// The drum tester, when the run has one.
    pub drum: Option<DrumSpec>,
    /// The slump test, when the run is one.
    #[serde(default)]
    pub slump: Option<crate::heap::SlumpSpec>,
    /// The bulk density test, when the run is one.
    #[serde(default)]
    pub bulk: Option<crate::bulk::BulkSpec>,
    /// The drop test, when the run is one.
    #[serde(default)]
    pub drop: Option<crate::drop_test::DropSpec>,
    /// The tilting plate test, when the run is one.
    #[serde(default)]
    pub tilt: Option<crate::tilt::TiltSpec>,
    /// Gravity, m/s^2.
    pub gravity: [f64; 3],
    /// Names of the run's walls, in the order of the CSV's wall columns.
    pub walls: Vec<String>,
    /// The thresholds of the drum metrics the run asked for.
    #[serde(default)]
    pub metrics: crate::tester::MetricSettings,
    /// Whether each body's record ends with its angular velocity (format 2; files of format 1
    /// have none).
    #[serde(default)]
    pub angular_velocity: bool,
}

impl FramesHeader {
    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.shape.len()
    }

    /// Bytes of one body in a record.
    pub fn body_len(&self) -> usize {
        if self.angular_velocity { 52 } else { 40 }
    }

    /// Bytes of one record.
    pub fn record_len(&self) -> usize {
        24 + 8 * self.impact_kinds.len() + self.body_len() * self.bodies()
    }

    /// The member spheres of body `b` at centre `x` and orientation `q`: (centre, radius).
    pub fn spheres_of(&self, b: usize, x: DVec3, q: DQuat) -> impl Iterator<Item = (DVec3, f64)> {
        let shape = &self.shapes[self.shape[b] as usize];
        let own_radius = shape.sphere.then(|| 0.5 * self.size[b]);
        shape.members.iter().map(move |m| {
            let r = own_radius.unwrap_or(m[3]);
            (x + q * DVec3::new(m[0], m[1], m[2]), r)
        })
    }
}

/// One frame: the state of every body at one step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Step number.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// Drum rotation angle, rad (positive in the direction of rotation).
    pub drum_angle: f64,
    /// New contacts since the start, per impact kind.
    pub impacts: Vec<u64>,
    /// Centre of mass of each body, m.
    pub position: Vec<DVec3>,
    /// Velocity of each body's centre of mass, m/s.
    pub velocity: Vec<DVec3>,
    /// Orientation of each body.
    pub orientation: Vec<DQuat>,
    /// Angular velocity of each body, rad/s (zero in files without it).
    pub angular_velocity: Vec<DVec3>,
}

/// Problems reading or writing frames.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// The operating system's error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// Not a frames file, or a version this code does not read.
    #[error("{path}: {what}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        what: String,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> FramesError + '_ {
    move |source| FramesError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn encode_header(header: &FramesHeader) -> Vec<u8> {
    let json = serde_json::to_vec(header).expect("the header serialises");
    let mut out = Vec::with_capacity(24 + json.len());
    out.extend_from_slice(MAGIC);
    let version: u32 = if header.angular_velocity { 2 } else { 1 };
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    out
}

/// Appends frames to `frames.bin`.
pub struct FramesWriter {
    file: BufWriter<File>,
    header: FramesHeader,
    buffer: Vec<u8>,
}

impl FramesWriter {
    /// A new file with `header` and no frames (an existing file is replaced).
    pub fn create(path: &Path, header: FramesHeader) -> Result<Self, FramesError> {
        let mut file = BufWriter::new(File::create(path).map_err(io_error(path))?);
        file.write_all(&encode_header(&header))
            .map_err(io_error(path))?;
        Ok(Self {
            file,
            header,
            buffer: Vec::new(),
        })
    }

    /// An existing file continued after `step`: frames after it are cut (a resumed run writes
    /// them again), so that the file is that of an uninterrupted run. The header must equal
    /// `header` (same bodies and kinds); a file that cannot be continued is an error.
    pub fn resume(path: &Path, header: FramesHeader, step: u64) -> Result<Self, FramesError> {
        let reader = FramesReader::open(path)?;
        if reader.header != header {
            return Err(FramesError::Format {
                path: path.display().to_string(),
                what: "describes other bodies than this run's".into(),
            });
        }
        let start = reader.data_start;
        let record = header.record_len() as u64;
        let count = reader.len();
        drop(reader);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io_error(path))?;
        let mut keep = 0;
        let mut step_bytes = [0u8; 8];
        while keep < count {
            file.seek(SeekFrom::Start(start + keep * record))
                .map_err(io_error(path))?;
            file.read_exact(&mut step_bytes).map_err(io_error(path))?;
            if u64::from_le_bytes(step_bytes) > step {
                break;
            }
            keep += 1;
        }
        file.set_len(start + keep * record)
            .map_err(io_error(path))?;
        file.seek(SeekFrom::End(0)).map_err(io_error(path))?;
        Ok(Self {
            file: BufWriter::new(file),
            header,
            buffer: Vec::new(),
        })
    }

    /// The header.
    pub fn header(&self) -> &FramesHeader {
        &self.header
    }

    /// Appends one frame. `state` gives each body's centre, velocity and orientation (its
    /// angular velocity recorded as zero).
    pub fn append(
        &mut self,
        step: u64,
        time: f64,
        drum_angle: f64,
        impacts: &[u64],
        state: impl Iterator<Item = (DVec3, DVec3, DQuat)>,
    ) -> std::io::Result<()> {
        self.append_bodies(
            step,
            time,
            drum_angle,
            impacts,
            state.map(|(x, v, q)| (x, v, q, DVec3::ZERO)),
        )
    }

    /// Appends one frame. `state` gives each body's centre, velocity, orientation and angular
    /// velocity (left out when the header has no angular velocity).
    pub fn append_bodies(
        &mut self,
        step: u64,
        time: f64,
        drum_angle: f64,
        impacts: &[u64],
        state: impl Iterator<Item = (DVec3, DVec3, DQuat, DVec3)>,
    ) -> std::io::Result<()> {
        let spin = self.header.angular_velocity;
        assert_eq!(impacts.len(), self.header.impact_kinds.len());
        let b = &mut self.buffer;
        b.clear();
        b.extend_from_slice(&step.to_le_bytes());
        b.extend_from_slice(&time.to_le_bytes());
        b.extend_from_slice(&drum_angle.to_le_bytes());
        for n in impacts {
            b.extend_from_slice(&n.to_le_bytes());
        }
        for (x, v, q, w) in state {
            for c in [x.x, x.y, x.z, v.x, v.y, v.z, q.x, q.y, q.z, q.w] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
            if spin {
                for c in [w.x, w.y, w.z] {
                    b.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
        }
        assert_eq!(b.len(), self.header.record_len(), "one state per body");
        self.file.write_all(b)
    }

    /// Writes what is buffered to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// Reads `frames.bin`.
pub struct FramesReader {
    file: BufReader<File>,
    path: String,
    /// What the records describe.
    pub header: FramesHeader,
    data_start: u64,
    count: u64,
}

impl FramesReader {
    /// Opens a file and reads its header. A last record cut short (a run killed while writing
    /// it) is not counted.
    pub fn open(path: &Path) -> Result<Self, FramesError> {
        let name = path.display().to_string();
        let format = |what: &str| FramesError::Format {
            path: name.clone(),
            what: what.into(),
        };
        let mut file = BufReader::new(File::open(path).map_err(io_error(path))?);
        let mut head = [0u8; 24];
        file.read_exact(&mut head)
            .map_err(|_| format("too short for a frames file"))?;
        if &head[..16] != MAGIC {
            return Err(format("not a dustsim frames file"));
        }
        let version = u32::from_le_bytes(head[16..20].try_into().unwrap());
        if !(1..=VERSION).contains(&version) {
            return Err(format(&format!(
                "frames format {version}; this dustsim reads formats 1 to {VERSION}"
            )));
        }
        let len = u32::from_le_bytes(head[20..24].try_into().unwrap()) as usize;
        let mut json = vec![0u8; len];
        file.read_exact(&mut json)
            .map_err(|_| format("the header is cut short"))?;
        let header: FramesHeader = serde_json::from_slice(&json)
            .map_err(|e| format(&format!("the header is not valid: {e}")))?;
        if header.angular_velocity != (version >= 2) {
            return Err(format(&format!(
                "a format {version} file whose header {} angular velocities",
                if header.angular_velocity {
                    "has"
                } else {
                    "lacks"
                }
            )));
        }
        let data_start = 24 + len as u64;
        let total = file.get_ref().metadata().map_err(io_error(path))?.len();
        let count = total.saturating_sub(data_start) / header.record_len() as u64;
        Ok(Self {
            file,
            path: name,
            header,
            data_start,
            count,
        })
    }

    /// Number of whole frames.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether there is no frame.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Frame `k` (0-based) into `frame` (its vectors are reused).
    pub fn read_into(&mut self, k: u64, frame: &mut Frame) -> Result<(), FramesError> {
        let record = self.header.record_len();
        let io = |source| FramesError::Io {
            path: self.path.clone(),
            source,
        };
        self.file
            .seek(SeekFrom::Start(self.data_start + k * record as u64))
            .map_err(io)?;
        let mut bytes = vec![0u8; record];
        self.file
            .read_exact(&mut bytes)
            .map_err(|source| FramesError::Io {
                path: self.path.clone(),
                source,
            })?;
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
        let f32_at = |i: usize| f32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as f64;
        frame.step = u64_at(0);
        frame.time = f64::from_bits(u64_at(8));
        frame.drum_angle = f64::from_bits(u64_at(16));
        let kinds = self.header.impact_kinds.len();
        frame.impacts.clear();
        frame.impacts.extend((0..kinds).map(|k| u64_at(24 + 8 * k)));
        let n = self.header.bodies();
        frame.position.clear();
        frame.velocity.clear();
        frame.orientation.clear();
        frame.angular_velocity.clear();
        let base = 24 + 8 * kinds;
        let (body, spin) = (self.header.body_len(), self.header.angular_velocity);
        for b in 0..n {
            let at = |c: usize| f32_at(base + body * b + 4 * c);
            frame.position.push(DVec3::new(at(0), at(1), at(2)));
            frame.velocity.push(DVec3::new(at(3), at(4), at(5)));
            frame
                .orientation
                .push(DQuat::from_xyzw(at(6), at(7), at(8), at(9)));
            frame.angular_velocity.push(if spin {
                DVec3::new(at(10), at(11), at(12))
            } else {
                DVec3::ZERO
            });
        }
        Ok(())
    }

    /// Every frame, in order.
    pub fn read_all(&mut self) -> Result<Vec<Frame>, FramesError> {
        (0..self.count)
            .map(|k| {
                let mut f = Frame::default();
                self.read_into(k, &mut f).map(|()| f)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> FramesHeader {
        FramesHeader {
            shapes: vec![BodyShape {
                name: "ball".into(),
                members: vec![[0.0, 0.0, 0.0, 0.001]],
                sphere: true,
            }],
            shape: vec![0, 0],
            mass: vec![1e-3, 2e-3],
            size: vec![0.002, 0.003],
            group: vec![0, 0],
            groups: vec!["fill 1".into()],
            body_ids: Vec::new(),
            impact_kinds: vec!["particle-particle".into(), "plate".into()],
            drum: None,
            slump: None,
            bulk: None,
            drop: None,
            tilt: None,
            angular_velocity: false,
            gravity: [0.0, 0.0, -9.81],
            walls: vec!["plate".into()],
            metrics: Default::default(),
        }
    }

    fn state(step: u64) -> Vec<(DVec3, DVec3, DQuat)> {
        let s = step as f64;
        vec![
            (DVec3::new(s, 0.5, -0.25), DVec3::X, DQuat::IDENTITY),
            (
                DVec3::new(0.0, s, 1.0),
                -DVec3::Z * s,
                DQuat::from_rotation_x(0.5),
            ),
        ]
    }

    #[test]
    fn frames_read_back_and_a_resume_cuts_after_its_step() {
        let dir = std::env::temp_dir().join(format!("dustsim-frames-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("frames.bin");
        let mut w = FramesWriter::create(&path, header()).unwrap();
        for step in [0u64, 10, 20, 30] {
            w.append(
                step,
                step as f64 * 1e-3,
                0.1 * step as f64,
                &[step, 2 * step],
                state(step).into_iter(),
            )
            .unwrap();
        }
        drop(w);
        let mut r = FramesReader::open(&path).unwrap();
        assert_eq!(r.len(), 4);
        let frames = r.read_all().unwrap();
        assert_eq!(frames[2].step, 20);
        assert_eq!(frames[2].time, 0.02);
        assert_eq!(frames[2].drum_angle, 2.0);
        assert_eq!(frames[2].impacts, vec![20, 40]);
        assert_eq!(frames[2].position[1], DVec3::new(0.0, 20.0, 1.0));
        assert_eq!(frames[2].velocity[1], DVec3::new(0.0, 0.0, -20.0));
        assert!((frames[2].orientation[1].x - (0.25f64).sin()).abs() < 1e-7);

        // A resume at step 15 keeps frames 0 and 10, and goes on.
        let mut w = FramesWriter::resume(&path, header(), 15).unwrap();
        w.append(20, 0.02, 2.0, &[20, 40], state(20).into_iter())
            .unwrap();
        drop(w);
        let frames = FramesReader::open(&path).unwrap().read_all().unwrap();
        assert_eq!(
            frames.iter().map(|f| f.step).collect::<Vec<_>>(),
            vec![0, 10, 20]
        );

        // A record cut short is not read; another header is refused.
        let len = std::fs::metadata(&path).unwrap().len();
        let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.set_len(len - 7).unwrap();
        assert_eq!(FramesReader::open(&path).unwrap().len(), 2);
        let mut other = header();
        other.mass[0] = 5.0;
        assert!(FramesWriter::resume(&path, other, 15).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn format_two_records_the_angular_velocities_and_format_one_is_still_read() {
        let dir = std::env::temp_dir().join(format!("dustsim-frames-v2-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (one, two) = (dir.join("one.bin"), dir.join("two.bin"));
        let spinning = FramesHeader {
            angular_velocity: true,
            ..header()
        };
        let mut w = FramesWriter::create(&two, spinning.clone()).unwrap();
        let w_of = |s: u64| DVec3::new(1.0, -2.0, 0.5 * s as f64);
        w.append_bodies(
            3,
            0.003,
            0.0,
            &[0, 0],
            state(3).into_iter().map(|(x, v, q)| (x, v, q, w_of(3))),
        )
        .unwrap();
        drop(w);
        let bytes = std::fs::read(&two).unwrap();
        assert_eq!(u32::from_le_bytes(bytes[16..20].try_into().unwrap()), 2);
        let frames = FramesReader::open(&two).unwrap().read_all().unwrap();
        assert_eq!(frames[0].angular_velocity, vec![w_of(3); 2]);
        assert_eq!(spinning.record_len(), header().record_len() + 2 * 12);
        // A format 1 file: 40 bytes per body, the angular velocities zero.
        let mut w = FramesWriter::create(&one, header()).unwrap();
        w.append_bodies(
            3,
            0.003,
            0.0,
            &[0, 0],
            state(3).into_iter().map(|(x, v, q)| (x, v, q, w_of(3))),
        )
        .unwrap();
        drop(w);
        let bytes = std::fs::read(&one).unwrap();
        assert_eq!(u32::from_le_bytes(bytes[16..20].try_into().unwrap()), 1);
        let frames = FramesReader::open(&one).unwrap().read_all().unwrap();
        assert_eq!(frames[0].angular_velocity, vec![DVec3::ZERO; 2]);
        assert_eq!(
            frames[0].position,
            state(3).iter().map(|s| s.0).collect::<Vec<_>>()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
