//! Checkpoint files: bit-exact round trips, resuming from a file, and every kind of damaged file
//! rejected with its own error and without a panic.

use dustsim_core::body::clumps::{ClumpArrays, Clumps};
use dustsim_core::body::{NO_CLUMP, ParticleArrays, ParticleId, Particles};
use dustsim_core::contact::impacts::{
    ENERGY_BINS, ImpactStatistics, KindImpacts, SPEED_BINS, energy_bin, speed_bin,
};
use dustsim_core::material::MaterialId;
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldState};
use dustsim_core::wall::DroppedContacts;
use dustsim_io::checkpoint::{
    CHECKPOINT, CheckpointError, FORMAT_VERSION, MAGIC, PREVIOUS_CHECKPOINT, RunRecord,
    load_run_checkpoint, read_checkpoint, save_run_checkpoint, write_checkpoint,
};
use dustsim_io::run_folder::{ContentHash, InputFile};
use dustsim_testers::scene::{small_drum, small_filled_drum};
use proptest::prelude::*;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

/// Steps before the checkpoint: enough for pair and wall contacts to carry history.
const SETTLING_STEPS: u64 = 6000;

/// Steps after it.
const MORE_STEPS: u64 = 2000;

const SCENARIO: &str = "# drum, 4 rad/s\nwall cylinder r=0.03 m\nµ = 0.3 (UTF-8 kept)\n";

fn empty_drum() -> World<Law> {
    small_drum(Law::default()).unwrap()
}

fn filled_drum() -> World<Law> {
    small_filled_drum(Law::default()).unwrap()
}

/// A fresh, empty directory for one test.
fn scratch_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("dustsim-checkpoint-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn bits3(v: &[DVec3]) -> Vec<u64> {
    v.iter()
        .flat_map(|x| x.to_array().map(f64::to_bits))
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every f64 of the state compared by its bits.
fn assert_bitwise_equal(a: &WorldState, b: &WorldState) {
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    assert_eq!(a.time_step.to_bits(), b.time_step.to_bits());
    assert_eq!(bits3(&[a.gravity]), bits3(&[b.gravity]));
    let (p, q) = (&a.particles, &b.particles);
    assert_eq!(bits3(p.positions()), bits3(q.positions()));
    assert_eq!(bits3(p.velocities()), bits3(q.velocities()));
    assert_eq!(bits3(p.angular_velocities()), bits3(q.angular_velocities()));
    assert_eq!(bits3(p.forces()), bits3(q.forces()));
    assert_eq!(bits3(p.torques()), bits3(q.torques()));
    assert_eq!(bits(p.radii()), bits(q.radii()));
    assert_eq!(bits(p.masses()), bits(q.masses()));
    assert_eq!(bits(p.inverse_masses()), bits(q.inverse_masses()));
    assert_eq!(bits(p.inverse_inertias()), bits(q.inverse_inertias()));
    assert_eq!(bits(&a.pair_history), bits(&b.pair_history));
    assert_eq!(bits(&a.wall_history), bits(&b.wall_history));
    assert_eq!(a.wall_touching, b.wall_touching);
    let sums = |s: &WorldState| -> Vec<u64> {
        s.impacts
            .per_kind()
            .iter()
            .flat_map(|k| [k.speed_sum.to_bits(), k.energy_sum.to_bits()])
            .collect()
    };
    assert_eq!(sums(a), sums(b));
    assert_eq!(a.impacts, b.impacts);
    assert_eq!(p.clumps(), q.clumps());
    assert_eq!(bits3(p.clump_offsets()), bits3(q.clump_offsets()));
    let (c, d) = (&a.clumps, &b.clumps);
    assert_eq!(bits3(c.positions()), bits3(d.positions()));
    assert_eq!(bits3(c.angular_momenta()), bits3(d.angular_momenta()));
    let quat_bits = |q: &[DQuat]| -> Vec<u64> {
        q.iter()
            .flat_map(|x| x.to_array().map(f64::to_bits))
            .collect()
    };
    assert_eq!(quat_bits(c.orientations()), quat_bits(d.orientations()));
    assert_eq!(c, d);
}

/// A small hand-made state, exercising every field, for the byte-level tests.
fn small_state() -> WorldState {
    let v = |a: f64, b: f64, c: f64| DVec3::new(a, b, c);
    WorldState {
        time: 0.125,
        step_count: 7,
        time_step: 1e-6,
        gravity: v(0.0, 0.0, -9.81),
        particles: Particles::from_arrays(ParticleArrays {
            id: vec![ParticleId(4), ParticleId(9), ParticleId(11)],
            position: vec![v(0.1, 0.2, 0.3), v(-0.0, 1e-300, 5.0), v(1.0, 2.0, 3.0)],
            velocity: vec![v(1.0, -1.0, 0.5); 3],
            angular_velocity: vec![v(f64::MIN_POSITIVE, 0.0, -2.0); 3],
            force: vec![v(0.0, 0.0, -1e-3); 3],
            torque: vec![v(1e-9, 2e-9, 3e-9); 3],
            radius: vec![0.0012345, 0.0023456, 0.0019],
            mass: vec![1e-5, 2e-5, 3e-5],
            inverse_mass: vec![1e5, 5e4, 3.3e4],
            inverse_inertia: vec![1e9, 2e9, 3e9],
            material: vec![MaterialId(0), MaterialId(1), MaterialId(1)],
            clump: vec![NO_CLUMP, 0, 0],
            clump_offset: vec![v(0.0, 0.0, 0.0), v(-1e-3, 0.0, 0.0), v(1e-3, 0.0, 0.0)],
            next_id: ParticleId(12),
        })
        .expect("one entry per particle in every array"),
        clumps: Clumps::from_arrays(ClumpArrays {
            position: vec![v(1.0, 2.0, 3.0)],
            velocity: vec![v(0.1, 0.0, -0.2)],
            orientation: vec![DQuat::from_xyzw(0.0, 0.6, 0.0, 0.8)],
            angular_momentum: vec![v(1e-9, -2e-9, 3e-9)],
            angular_velocity: vec![v(1.0, -2.0, 0.5)],
            inertia: vec![v(1e-10, 2e-10, 2e-10)],
            mass: vec![5e-5],
            density: vec![950.0],
            force: vec![v(0.0, 0.0, -5e-4)],
            torque: vec![v(1e-8, 0.0, 0.0)],
            member_start: vec![0, 2],
            members: vec![1, 2],
        })
        .expect("one entry per clump in every array"),
        history_words: 2,
        pairs: vec![[0, 1], [1, 2]],
        pair_history: vec![1e-7, -2e-7, f64::EPSILON, 0.0],
        wall_slots: 1,
        wall_history: vec![0.5, -0.5, 0.0, 0.0, 1e-6, 2e-6],
        // (As a version 4 file's history gives it: touching where the history is not zero.)
        wall_touching: vec![true, false, true],
        mesh_slots: 1,
        mesh_memory: vec![
            0.0,
            0.0,
            0.0,
            1.0,
            1e-7,
            2e-7, //
            u32::MAX as f64,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0, //
            0.0,
            0.6,
            0.8,
            0.0,
            -3e-7,
            0.0,
        ],
        dropped_contacts: DroppedContacts {
            triangle_candidates: 12,
            contacts_per_mesh: 3,
            contacts_per_particle: 1,
        },
        impacts: small_impacts(),
    }
}

/// Impact statistics of two kinds (pairs and one wall), with counts and sums.
fn small_impacts() -> ImpactStatistics {
    let mut pairs = KindImpacts::default();
    for (v, m) in [(-0.25, 1e-5), (-3e-5, 2e-5), (-12.0, 1e-5)] {
        pairs.record(v, m);
    }
    let mut wall = KindImpacts::default();
    wall.record(-0.1, 3e-5);
    assert_eq!(pairs.speed_histogram[speed_bin(0.25)], 1);
    assert_eq!(wall.energy_histogram[energy_bin(0.5 * 3e-5 * 0.01)], 1);
    ImpactStatistics::from_kinds(vec![pairs, wall])
}

/// Bytes of what version 5 added at the end of the payload of [`small_state`]: the wall
/// touching flags (length and one byte per particle and surface) and the impact statistics (the
/// kind count, and per kind the count, two histograms with their lengths, two sums).
const V5_BYTES: usize = (8 + 3) + 8 + 2 * (8 + (8 + 8 * SPEED_BINS) + (8 + 8 * ENERGY_BINS) + 16);

/// Bytes of the dropped-contact counts at the end of a version 4 payload (three `u64`).
const DROPPED_BYTES: usize = 24;

/// The payload of `file` (a version 5 checkpoint of [`small_state`]) as version 4 wrote it:
/// without the wall touching flags and the impact statistics at the end.
fn v4_payload(file: &[u8]) -> Vec<u8> {
    file[MAGIC.len() + 12..file.len() - 4 - V5_BYTES].to_vec()
}

/// The payload of `file` (a version 5 checkpoint of [`small_state`]) as version 3 wrote it:
/// without the dropped-contact counts either.
fn v3_payload(file: &[u8]) -> Vec<u8> {
    let v4 = v4_payload(file);
    v4[..v4.len() - DROPPED_BYTES].to_vec()
}

/// [`small_state`] as a file older than version 5 reads: no impact statistics (and the wall
/// touching flags from the history, as `small_state` has them).
fn small_state_before_v5() -> WorldState {
    WorldState {
        impacts: ImpactStatistics::default(),
        ..small_state()
    }
}

/// A checkpoint of format `version` around `payload`, with a correct checksum.
fn file_of_version(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&version.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    bytes.extend_from_slice(&[0; 4]);
    reseal(&mut bytes);
    bytes
}

/// The bytes of a valid checkpoint of [`small_state`].
fn small_file() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let dir = scratch_dir("small-file");
        let path = dir.join("small.ckpt");
        write_checkpoint(&path, &small_state(), &RunRecord::new(SCENARIO)).unwrap();
        let bytes = fs::read(&path).unwrap();
        let _ = fs::remove_dir_all(&dir);
        bytes
    })
}

/// Writes `bytes` to a file in `dir` and reads it as a checkpoint.
fn read_bytes(dir: &Path, bytes: &[u8]) -> Result<(WorldState, RunRecord), CheckpointError> {
    let path = dir.join("input.ckpt");
    fs::write(&path, bytes).unwrap();
    read_checkpoint(&path)
}

/// Recomputes the trailing checksum of `bytes` (to build files that are wrong inside but
/// undamaged).
fn reseal(bytes: &mut [u8]) {
    let at = bytes.len() - 4;
    let checksum = crc32fast::hash(&bytes[..at]);
    bytes[at..].copy_from_slice(&checksum.to_le_bytes());
}

#[test]
fn a_real_state_round_trips_bit_for_bit() {
    let dir = scratch_dir("round-trip");
    let mut world = filled_drum();
    // The pellets reach each other and the wall after some 5000 steps.
    world.run_steps(SETTLING_STEPS).unwrap();
    let state = world.snapshot().unwrap();
    assert!(!state.pairs.is_empty(), "the state must hold pair history");
    assert!(
        state.wall_history.iter().any(|w| *w != 0.0),
        "and wall history"
    );
    assert!(
        state.impacts.total_new_contacts(0) > 0 && state.wall_touching.contains(&true),
        "and impacts, and walls touched"
    );

    let path = dir.join("drum.ckpt");
    write_checkpoint(&path, &state, &RunRecord::new(SCENARIO)).unwrap();
    let (read, metadata) = read_checkpoint(&path).unwrap();
    assert_eq!(read, state);
    assert_bitwise_equal(&read, &state);
    assert_eq!(metadata.scenario, SCENARIO);
    assert!(
        !path.with_file_name("drum.ckpt.tmp").exists(),
        "no temporary file is left behind"
    );

    // Writing the read state again gives the same bytes.
    let again = dir.join("again.ckpt");
    write_checkpoint(&again, &read, &metadata).unwrap();
    assert_eq!(fs::read(&path).unwrap(), fs::read(&again).unwrap());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_world_resumed_from_a_file_continues_bit_for_bit() {
    let dir = scratch_dir("resume");
    let mut original = filled_drum();
    original.run_steps(SETTLING_STEPS).unwrap();
    let path = dir.join("drum.ckpt");
    let state = original.snapshot().unwrap();
    assert!(!state.pairs.is_empty(), "the state must hold pair history");
    write_checkpoint(&path, &state, &RunRecord::new(SCENARIO)).unwrap();
    original.run_steps(MORE_STEPS).unwrap();

    let (state, _) = read_checkpoint(&path).unwrap();
    let mut resumed = empty_drum();
    resumed.restore(state).unwrap();
    resumed.run_steps(MORE_STEPS).unwrap();

    let (a, b) = (original.particles(), resumed.particles());
    assert_eq!(bits3(a.positions()), bits3(b.positions()));
    assert_eq!(bits3(a.velocities()), bits3(b.velocities()));
    assert_eq!(bits3(a.angular_velocities()), bits3(b.angular_velocities()));
    assert_eq!(original.time().to_bits(), resumed.time().to_bits());
    assert_eq!(original.step_count(), resumed.step_count());
    assert_eq!(original.wall_loads(), resumed.wall_loads());
    // The whole state, contact history included, byte for byte.
    let (end_a, end_b) = (dir.join("a.ckpt"), dir.join("b.ckpt"));
    write_checkpoint(
        &end_a,
        &original.snapshot().unwrap(),
        &RunRecord::new(SCENARIO),
    )
    .unwrap();
    write_checkpoint(
        &end_b,
        &resumed.snapshot().unwrap(),
        &RunRecord::new(SCENARIO),
    )
    .unwrap();
    assert_eq!(fs::read(&end_a).unwrap(), fs::read(&end_b).unwrap());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_small_state_round_trips_bit_for_bit() {
    let dir = scratch_dir("small-round-trip");
    let (read, metadata) = read_bytes(&dir, small_file()).unwrap();
    assert_eq!(read, small_state());
    assert_bitwise_equal(&read, &small_state());
    assert_eq!(metadata.scenario, SCENARIO);
    // -0.0 == 0.0, so `==` alone would not see a lost sign.
    assert!(read.particles.positions()[1].x.is_sign_negative());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_flipped_byte_is_reported_as_corrupt() {
    let dir = scratch_dir("flip");
    let mut bytes = small_file().to_vec();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    let error = read_bytes(&dir, &bytes).unwrap_err();
    assert!(
        matches!(error, CheckpointError::Corrupt { .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("corrupt"), "{error}");
    assert!(error.to_string().contains("input.ckpt"), "{error}");
    // Every byte, checksum included, is covered.
    for at in 0..bytes.len() {
        let mut flipped = small_file().to_vec();
        flipped[at] ^= 0x01;
        assert!(read_bytes(&dir, &flipped).is_err(), "byte {at}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_truncated_file_is_reported_as_truncated() {
    let dir = scratch_dir("truncate");
    let bytes = small_file();
    for len in [0, 5, bytes.len() / 2, bytes.len() - 1] {
        let error = read_bytes(&dir, &bytes[..len]).unwrap_err();
        assert!(
            matches!(error, CheckpointError::Truncated { found, .. } if found == len as u64),
            "length {len}: {error:?}"
        );
        assert!(error.to_string().contains("truncated"), "{error}");
    }
    // Every other length is rejected too.
    for len in 0..bytes.len() {
        assert!(read_bytes(&dir, &bytes[..len]).is_err(), "length {len}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn wrong_magic_and_other_files_are_not_checkpoints() {
    let dir = scratch_dir("magic");
    let mut bytes = small_file().to_vec();
    bytes[0] = b'X';
    for input in [&bytes[..], b"{\"not\": \"a checkpoint\"}", b"X"] {
        let error = read_bytes(&dir, input).unwrap_err();
        assert!(
            matches!(error, CheckpointError::NotACheckpoint { .. }),
            "{error:?}"
        );
        assert!(error.to_string().contains("not a dustsim checkpoint"));
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_newer_version_names_both_versions() {
    let dir = scratch_dir("version");
    let mut bytes = small_file().to_vec();
    let newer = FORMAT_VERSION + 1;
    bytes[MAGIC.len()..MAGIC.len() + 4].copy_from_slice(&newer.to_le_bytes());
    let error = read_bytes(&dir, &bytes).unwrap_err();
    assert!(
        matches!(error, CheckpointError::UnsupportedVersion { found, supported, .. }
            if found == newer && supported == FORMAT_VERSION),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(message.contains(&format!("version {newer}")), "{message}");
    assert!(
        message.contains(&format!("version {FORMAT_VERSION}")),
        "{message}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_version_1_file_reads_as_a_world_without_clumps() {
    // Version 1 is version 3 without the input list (after the scenario), the particles'
    // `clump` and `clump_offset` lists and the clump section: cut them out of a clump-free
    // state's version 3 file.
    let dir = scratch_dir("version-1");
    let mut state = small_state();
    let n = state.particles.len();
    let mut arrays = state.particles.into_arrays();
    arrays.clump = vec![NO_CLUMP; n];
    arrays.clump_offset = vec![DVec3::ZERO; n];
    state.particles = Particles::from_arrays(arrays).unwrap();
    state.clumps = Clumps::default();
    let path = dir.join("v2.ckpt");
    write_checkpoint(&path, &state, &RunRecord::new(SCENARIO)).unwrap();
    let payload = &v3_payload(&fs::read(&path).unwrap());
    let scenario_end = 8 + SCENARIO.len();
    let inputs_end = scenario_end + 8;
    // scenario, inputs, 6 scalars and the count, id, 5 vector lists, 4 scalar lists, material.
    let clump_lists =
        inputs_end + 64 + 8 + (8 + 8 * n) + 5 * (8 + 24 * n) + 4 * (8 + 8 * n) + (8 + 4 * n);
    let clump_lists_end = clump_lists + (8 + 4 * n) + (8 + 24 * n);
    // 11 empty clump lists and member_start = [0].
    let clump_section = 11 * 8 + 8 + 4;
    let mut v1_payload = payload[..scenario_end].to_vec();
    v1_payload.extend_from_slice(&payload[inputs_end..clump_lists]);
    v1_payload.extend_from_slice(&payload[clump_lists_end..payload.len() - clump_section]);
    let v1 = file_of_version(1, &v1_payload);
    let (read, metadata) = read_bytes(&dir, &v1).unwrap();
    // (Version 1 to 3 files count no dropped contacts, version 1 to 4 no impacts.)
    state.dropped_contacts = DroppedContacts::default();
    state.impacts = ImpactStatistics::default();
    assert_eq!(read, state);
    assert_eq!(metadata.scenario, SCENARIO);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_clump_member_that_is_not_a_particle_is_rejected() {
    let dir = scratch_dir("bad-member");
    // The last clump member is the last u32 before the dropped-contact counts.
    let mut bytes = small_file().to_vec();
    let at = bytes.len() - 8 - DROPPED_BYTES - V5_BYTES;
    bytes[at..at + 4].copy_from_slice(&7u32.to_le_bytes());
    reseal(&mut bytes);
    let error = read_bytes(&dir, &bytes).unwrap_err();
    assert!(
        matches!(error, CheckpointError::Inconsistent { .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("clump member 7"), "{error}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn trailing_bytes_are_rejected() {
    let dir = scratch_dir("trailing");
    let mut bytes = small_file().to_vec();
    bytes.push(0);
    let error = read_bytes(&dir, &bytes).unwrap_err();
    assert!(
        matches!(error, CheckpointError::TrailingBytes { .. }),
        "{error:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn arrays_that_disagree_with_the_particle_count_are_rejected() {
    let dir = scratch_dir("inconsistent");
    // Particles with one radius too few cannot be put together: the array is named.
    let mut arrays = small_state().particles.into_arrays();
    arrays.radius.pop();
    let error = Particles::from_arrays(arrays).unwrap_err();
    assert_eq!(error.to_string(), "radius has 2 entries for 3 particles");

    // Writing a state whose wall history disagrees with the particle count is refused, and
    // nothing is written.
    let mut state = small_state();
    state.wall_history.pop();
    let path = dir.join("bad.ckpt");
    let error = write_checkpoint(&path, &state, &RunRecord::new("")).unwrap_err();
    assert!(
        matches!(error, CheckpointError::Inconsistent { .. }),
        "{error:?}"
    );
    assert!(!path.exists());

    // A file with an intact checksum but one radius too few is refused on reading: drop the
    // last radius, shorten its list and the payload by 8 bytes, and reseal.
    let mut bytes = small_file().to_vec();
    let radius = small_state().particles.radii().to_vec();
    let first = radius[0].to_bits().to_le_bytes();
    let at = bytes
        .windows(8)
        .position(|w| w == first)
        .expect("the first radius is in the file");
    bytes[at - 8..at].copy_from_slice(&2u64.to_le_bytes());
    bytes.drain(at + 16..at + 24);
    let payload_at = MAGIC.len() + 4;
    let payload_len = u64::from_le_bytes(bytes[payload_at..payload_at + 8].try_into().unwrap());
    bytes[payload_at..payload_at + 8].copy_from_slice(&(payload_len - 8).to_le_bytes());
    reseal(&mut bytes);
    let error = read_bytes(&dir, &bytes).unwrap_err();
    assert!(
        matches!(&error, CheckpointError::Inconsistent { reason, .. } if reason.contains("radius")),
        "{error:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_write_leaves_good_checkpoints_alone() {
    let dir = scratch_dir("failed-write");
    let good = dir.join("good.ckpt");
    write_checkpoint(&good, &small_state(), &RunRecord::new(SCENARIO)).unwrap();
    let before = fs::read(&good).unwrap();

    let missing = dir.join("no-such-directory").join("x.ckpt");
    let error = write_checkpoint(&missing, &small_state(), &RunRecord::new(SCENARIO)).unwrap_err();
    assert!(matches!(error, CheckpointError::Io { .. }), "{error:?}");
    assert!(error.path().starts_with(dir.join("no-such-directory")));

    // The rename fails when the target is a directory; the temporary file is cleaned up.
    let occupied = dir.join("occupied.ckpt");
    fs::create_dir(&occupied).unwrap();
    let error = write_checkpoint(&occupied, &small_state(), &RunRecord::new(SCENARIO)).unwrap_err();
    assert!(matches!(error, CheckpointError::Io { .. }), "{error:?}");
    assert!(!dir.join("occupied.ckpt.tmp").exists());

    assert_eq!(fs::read(&good).unwrap(), before);
    assert_eq!(read_checkpoint(&good).unwrap().0, small_state());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_stale_temporary_file_does_not_matter() {
    // As if a previous write crashed after creating the temporary file.
    let dir = scratch_dir("stale");
    let path = dir.join("run.ckpt");
    write_checkpoint(&path, &small_state(), &RunRecord::new("first")).unwrap();
    fs::write(dir.join("run.ckpt.tmp"), b"half a checkp").unwrap();
    assert_eq!(read_checkpoint(&path).unwrap().1.scenario, "first");

    let mut later = small_state();
    later.step_count += 1;
    write_checkpoint(&path, &later, &RunRecord::new("second")).unwrap();
    let (state, metadata) = read_checkpoint(&path).unwrap();
    assert_eq!((state, metadata.scenario.as_str()), (later, "second"));
    assert!(!dir.join("run.ckpt.tmp").exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let dir = scratch_dir("missing");
    let path = dir.join("absent.ckpt");
    let error = read_checkpoint(&path).unwrap_err();
    assert!(matches!(error, CheckpointError::Io { .. }), "{error:?}");
    assert_eq!(error.path(), path);
    assert!(error.to_string().contains("absent.ckpt"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn input_records_round_trip() {
    let dir = scratch_dir("inputs");
    let path = dir.join("run.ckpt");
    let record = RunRecord {
        scenario: SCENARIO.to_string(),
        inputs: vec![
            InputFile {
                copy: PathBuf::from("inputs/drum.stl"),
                original: PathBuf::from("/home/µser/drum.stl"),
                hash: ContentHash {
                    len: 684,
                    crc32: 0xdead_beef,
                },
            },
            InputFile {
                copy: PathBuf::from("inputs/2-drum.stl"),
                original: PathBuf::from("/tmp/other/drum.stl"),
                hash: ContentHash::of(b"solid x"),
            },
        ],
    };
    write_checkpoint(&path, &small_state(), &record).unwrap();
    let (state, read) = read_checkpoint(&path).unwrap();
    assert_eq!(state, small_state());
    assert_eq!(read, record);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_version_2_file_reads_with_no_inputs() {
    // Version 2 is version 3 without the input list after the scenario.
    let dir = scratch_dir("version-2");
    let path = dir.join("v4.ckpt");
    write_checkpoint(&path, &small_state(), &RunRecord::new(SCENARIO)).unwrap();
    let payload = &v3_payload(&fs::read(&path).unwrap());
    let scenario_end = 8 + SCENARIO.len();
    let mut v2_payload = payload[..scenario_end].to_vec();
    v2_payload.extend_from_slice(&payload[scenario_end + 8..]);
    let (read, record) = read_bytes(&dir, &file_of_version(2, &v2_payload)).unwrap();
    let mut expected = small_state_before_v5();
    expected.dropped_contacts = DroppedContacts::default();
    assert_eq!(read, expected);
    assert_eq!(record, RunRecord::new(SCENARIO));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_version_3_file_reads_with_no_dropped_contacts() {
    // Version 3 is version 4 without the dropped-contact counts at the end.
    let dir = scratch_dir("version-3");
    let path = dir.join("v5.ckpt");
    write_checkpoint(&path, &small_state(), &RunRecord::new(SCENARIO)).unwrap();
    let v5 = fs::read(&path).unwrap();
    let v4 = file_of_version(4, &v4_payload(&v5));
    let (read, _) = read_bytes(&dir, &v4).unwrap();
    assert_eq!(read.dropped_contacts.total(), 16);
    let v3 = file_of_version(3, &v3_payload(&v5));
    let (read, record) = read_bytes(&dir, &v3).unwrap();
    let mut expected = small_state_before_v5();
    expected.dropped_contacts = DroppedContacts::default();
    assert_eq!(read, expected);
    assert_eq!(record, RunRecord::new(SCENARIO));
    // A version 3 header on a version 4 payload leaves the counts unread: refused.
    let mislabelled = file_of_version(3, &v4[MAGIC.len() + 12..v4.len() - 4]);
    assert!(read_bytes(&dir, &mislabelled).is_err());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_version_4_file_reads_with_impacts_at_zero_and_touching_walls_from_their_history() {
    // Version 4 is version 5 without the wall touching flags and the impact statistics.
    let dir = scratch_dir("version-4");
    let path = dir.join("v5.ckpt");
    let mut state = small_state();
    // Flags other than the history gives, so that the version 5 file is seen to keep them.
    state.wall_touching = vec![true, true, false];
    write_checkpoint(&path, &state, &RunRecord::new(SCENARIO)).unwrap();
    let v5 = fs::read(&path).unwrap();
    let (read, _) = read_bytes(&dir, &v5).unwrap();
    assert_eq!(read, state);
    assert_eq!(read.impacts.total_new_contacts(0), 3);
    let (read, record) = read_bytes(&dir, &file_of_version(4, &v4_payload(&v5))).unwrap();
    assert_eq!(read.wall_touching, vec![true, false, true]);
    assert_eq!(read.impacts.kinds(), 0);
    assert_eq!(read, small_state_before_v5());
    assert_eq!(record, RunRecord::new(SCENARIO));
    // A version 4 header on a version 5 payload leaves the new parts unread: refused.
    let mislabelled = file_of_version(4, &v5[MAGIC.len() + 12..v5.len() - 4]);
    assert!(read_bytes(&dir, &mislabelled).is_err());
    // A flag that is neither 0 nor 1 is refused.
    let mut bad = v5.clone();
    let flags_at = bad.len() - 4 - V5_BYTES + 8;
    assert_eq!(bad[flags_at..flags_at + 3], [1, 1, 0]);
    bad[flags_at + 1] = 2;
    reseal(&mut bad);
    let error = read_bytes(&dir, &bad).unwrap_err();
    assert!(
        matches!(error, CheckpointError::Malformed { .. }),
        "{error:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_world_restored_from_a_version_4_state_starts_its_impacts_at_zero() {
    let mut world = filled_drum();
    world.run_steps(SETTLING_STEPS).unwrap();
    assert!(world.impacts().all_new_contacts() > 0);
    let mut state = world.snapshot().unwrap();
    state.impacts = ImpactStatistics::default();
    let mut resumed = empty_drum();
    resumed.restore(state).unwrap();
    assert_eq!(resumed.impacts(), &ImpactStatistics::new(2));
    // Statistics of another world's kinds are refused.
    let mut state = world.snapshot().unwrap();
    state.impacts = ImpactStatistics::new(5);
    assert!(empty_drum().restore(state).is_err());
}

#[test]
fn a_damaged_latest_checkpoint_falls_back_to_the_previous_one() {
    let dir = scratch_dir("fallback");
    let first = small_state();
    let mut second = small_state();
    second.step_count += 100;
    save_run_checkpoint(&dir, &first, &RunRecord::new("first")).unwrap();
    assert!(!dir.join(PREVIOUS_CHECKPOINT).exists());
    save_run_checkpoint(&dir, &second, &RunRecord::new("second")).unwrap();
    let loaded = load_run_checkpoint(&dir).unwrap();
    assert_eq!(
        (loaded.state, loaded.fallback_reason.is_none()),
        (second, true)
    );
    // Damage the latest: one flipped byte in the middle.
    let latest = dir.join(CHECKPOINT);
    let mut bytes = fs::read(&latest).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    fs::write(&latest, &bytes).unwrap();
    let loaded = load_run_checkpoint(&dir).unwrap();
    assert_eq!(loaded.state, first);
    assert_eq!(loaded.record.scenario, "first");
    assert_eq!(loaded.path, dir.join(PREVIOUS_CHECKPOINT));
    let reason = loaded.fallback_reason.expect("the reason is given");
    assert!(
        matches!(reason, CheckpointError::Corrupt { .. }),
        "{reason}"
    );
    // Both damaged: the latest's error.
    fs::write(dir.join(PREVIOUS_CHECKPOINT), b"DUSTSIMCKPT").unwrap();
    let error = load_run_checkpoint(&dir).unwrap_err();
    assert!(matches!(error, CheckpointError::Corrupt { .. }), "{error}");
    // A crash between the rename and the write leaves only the previous one.
    fs::remove_file(&latest).unwrap();
    save_run_checkpoint(&dir, &first, &RunRecord::new("first")).unwrap();
    fs::rename(&latest, dir.join(PREVIOUS_CHECKPOINT)).unwrap();
    assert_eq!(load_run_checkpoint(&dir).unwrap().state, first);
    let _ = fs::remove_dir_all(&dir);
}

/// A header claiming `payload.len()` bytes, the payload, and a correct checksum.
fn sealed(payload: &[u8]) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    bytes.extend_from_slice(&[0; 4]);
    reseal(&mut bytes);
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let dir = scratch_dir("random");
        prop_assert!(read_bytes(&dir, &bytes).is_err());
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn random_bytes_after_a_valid_header_never_panic(
        payload in proptest::collection::vec(any::<u8>(), 0..512),
    ) {
        let dir = scratch_dir("random-header");
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&payload);
        prop_assert!(read_bytes(&dir, &bytes).is_err());
        let _ = fs::remove_dir_all(&dir);
    }

    /// Garbage with a valid envelope reaches the payload decoder, which must fail cleanly.
    #[test]
    fn random_sealed_payloads_never_panic(
        payload in proptest::collection::vec(any::<u8>(), 0..512),
    ) {
        let dir = scratch_dir("random-sealed");
        let _ = read_bytes(&dir, &sealed(&payload));
        let _ = fs::remove_dir_all(&dir);
    }

    /// A valid payload with random bytes written over a stretch of it, then resealed.
    #[test]
    fn resealed_mutations_never_panic(
        at in any::<prop::sample::Index>(),
        patch in proptest::collection::vec(any::<u8>(), 1..16),
    ) {
        let dir = scratch_dir("resealed");
        let file = small_file();
        let mut payload = file[MAGIC.len() + 12..file.len() - 4].to_vec();
        let start = at.index(payload.len());
        let end = (start + patch.len()).min(payload.len());
        payload[start..end].copy_from_slice(&patch[..end - start]);
        let _ = read_bytes(&dir, &sealed(&payload));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn any_single_byte_mutation_is_rejected(
        at in any::<prop::sample::Index>(),
        flip in 1u8..=255,
    ) {
        let dir = scratch_dir("mutation");
        let mut bytes = small_file().to_vec();
        let at = at.index(bytes.len());
        bytes[at] ^= flip;
        let result = read_bytes(&dir, &bytes);
        prop_assert!(result.is_err(), "byte {} ^ {:#04x} was accepted", at, flip);
        let _ = fs::remove_dir_all(&dir);
    }
}
