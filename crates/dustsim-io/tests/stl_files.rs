//! STL files: a generated drum written and read back is the same mesh (to f32 precision); ASCII
//! STL reads with a unit scale; broken files (truncated, NaN coordinates, zero-area triangles,
//! not STL) give a clear error, not a panic.

use std::path::PathBuf;

use dustsim_core::math::DVec3;
use dustsim_io::stl::{Placement, StlError, read_stl, write_stl};
use dustsim_testers::geometry::Drum;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dustsim-stl-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const ASCII_TETRAHEDRON: &str = "solid t
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 10 0
  vertex 10 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 10 0 0
  vertex 0 0 10
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 10
  vertex 0 10 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 10 0 0
  vertex 0 10 0
  vertex 0 0 10
 endloop
endfacet
endsolid t
";

#[test]
fn generated_drum_round_trips_through_binary_stl() {
    let dir = scratch("drum");
    let mesh = Drum::en15051().mesh().unwrap();
    let path = dir.join("en15051.stl");
    write_stl(&path, &mesh).unwrap();
    let (back, report) = read_stl(&path, &Placement::default()).unwrap();
    assert_eq!(back.triangles.len(), mesh.triangles.len());
    assert_eq!(back.vertices.len(), mesh.vertices.len(), "{report:?}");
    assert!((back.area() / mesh.area() - 1.0).abs() < 1e-6);
}

#[test]
fn ascii_stl_in_millimetres_is_scaled_and_placed() {
    let dir = scratch("ascii");
    let path = dir.join("t.stl");
    std::fs::write(&path, ASCII_TETRAHEDRON).unwrap();
    let placement = Placement {
        scale: 1e-3,
        translation: DVec3::Z,
        ..Placement::default()
    };
    let (mesh, report) = read_stl(&path, &placement).unwrap();
    assert_eq!(mesh.vertices.len(), 4);
    assert_eq!(report.open_edges, 0);
    let (lo, hi) = mesh.bounds();
    assert!(
        (lo - DVec3::new(0.0, 0.0, 1.0)).length() < 1e-9
            && (hi - DVec3::new(0.01, 0.01, 1.01)).length() < 1e-9
    );
}

#[test]
fn broken_files_give_clear_errors() {
    let dir = scratch("broken");
    let good = dir.join("good.stl");
    write_stl(&good, &Drum::en15051().mesh().unwrap()).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    for cut in [0, 40, 84, 100, bytes.len() - 7] {
        let path = dir.join(format!("cut{cut}.stl"));
        std::fs::write(&path, &bytes[..cut]).unwrap();
        let e = read_stl(&path, &Placement::default()).expect_err("a truncated file is refused");
        let message = e.to_string();
        assert!(message.contains("cut"), "{e}");
        // Says what is wrong, not "failed to fill whole buffer".
        assert!(
            [
                "empty",
                "shorter than the 84-byte header",
                "truncated: its header announces"
            ]
            .iter()
            .any(|m| message.contains(m)),
            "{message}"
        );
    }
    let nan = dir.join("nan.stl");
    std::fs::write(
        &nan,
        ASCII_TETRAHEDRON.replacen("vertex 0 10 0", "vertex 0 nan 0", 1),
    )
    .unwrap();
    let e = read_stl(&nan, &Placement::default()).expect_err("NaN is refused");
    assert!(e.to_string().contains("nan.stl"), "{e}");
    let flat = dir.join("flat.stl");
    std::fs::write(
        &flat,
        ASCII_TETRAHEDRON.replacen(
            "vertex 0 10 0\n  vertex 10 0 0",
            "vertex 5 0 0\n  vertex 10 0 0",
            1,
        ),
    )
    .unwrap();
    match read_stl(&flat, &Placement::default()) {
        Err(StlError::Mesh { source, .. }) => {
            assert!(source.to_string().contains("zero area"), "{source}")
        }
        other => panic!("expected a zero-area error, got {other:?}"),
    }
    let text = dir.join("text.stl");
    std::fs::write(&text, "this is not an STL file at all").unwrap();
    let e = read_stl(&text, &Placement::default()).unwrap_err();
    assert!(e.to_string().contains("not ASCII STL"), "{e}");
    assert!(matches!(
        read_stl(&dir.join("missing.stl"), &Placement::default()),
        Err(StlError::Read { .. })
    ));
}

/// The bytes of the EN 15051 drum as binary STL, and the tetrahedron as ASCII STL.
fn sample_files() -> &'static [Vec<u8>; 2] {
    static FILES: std::sync::OnceLock<[Vec<u8>; 2]> = std::sync::OnceLock::new();
    FILES.get_or_init(|| {
        let dir = scratch("samples");
        let good = dir.join("drum.stl");
        write_stl(&good, &Drum::en15051().mesh().unwrap()).unwrap();
        [
            std::fs::read(&good).unwrap(),
            ASCII_TETRAHEDRON.as_bytes().to_vec(),
        ]
    })
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]

    /// Any truncation of a binary or ASCII STL file is refused with the file's name, or (for an
    /// ASCII file cut between facets) read as a smaller mesh; never a panic.
    #[test]
    fn truncated_files_never_panic(which in 0usize..2, at in proptest::prelude::any::<proptest::sample::Index>()) {
        let bytes = &sample_files()[which];
        let cut = at.index(bytes.len());
        let dir = scratch("prop-cut");
        let path = dir.join("cut.stl");
        std::fs::write(&path, &bytes[..cut]).unwrap();
        if let Err(e) = read_stl(&path, &Placement::default()) {
            proptest::prop_assert!(e.to_string().contains("cut.stl"), "{}", e);
        }
    }

    /// Random bytes written over a stretch of a valid file: an error naming the file or a
    /// checked mesh with finite vertices; never a panic.
    #[test]
    fn damaged_files_never_panic(
        which in 0usize..2,
        at in proptest::prelude::any::<proptest::sample::Index>(),
        patch in proptest::collection::vec(proptest::prelude::any::<u8>(), 1..12),
    ) {
        let mut bytes = sample_files()[which].clone();
        let start = at.index(bytes.len());
        let end = (start + patch.len()).min(bytes.len());
        bytes[start..end].copy_from_slice(&patch[..end - start]);
        let dir = scratch("prop-flip");
        let path = dir.join("damaged.stl");
        std::fs::write(&path, &bytes).unwrap();
        match read_stl(&path, &Placement::default()) {
            Err(e) => proptest::prop_assert!(e.to_string().contains("damaged.stl"), "{}", e),
            Ok((mesh, _)) => proptest::prop_assert!(mesh.vertices.iter().all(|v| v.is_finite())),
        }
    }
}
