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
        assert!(e.to_string().contains("cut"), "{e}");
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
    assert!(read_stl(&text, &Placement::default()).is_err());
    assert!(matches!(
        read_stl(&dir.join("missing.stl"), &Placement::default()),
        Err(StlError::Read { .. })
    ));
}
