//! The fuzzers' corpora (`fuzz/corpus/<target>`), replayed through the same harness the fuzz
//! targets run: seeds from `scenes/` and small real files, every input the fuzzers found
//! new coverage with, and every crash they found (named `regression-*`), which must now be
//! clean errors. A panic here fails the test.

#[path = "../../../fuzz/harness.rs"]
mod harness;

use std::path::Path;

fn replay(target: &str, run: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let data = std::fs::read(&p).unwrap();
        let r = std::panic::catch_unwind(|| run(&data));
        assert!(r.is_ok(), "{}: the harness panicked", p.display());
        n += 1;
    }
    assert!(n > 0, "{}: an empty corpus", dir.display());
}

#[test]
fn scene_corpus() {
    replay("scene", harness::scene);
}

#[test]
fn obj_corpus() {
    replay("obj", harness::obj);
}

#[test]
fn gltf_corpus() {
    replay("gltf", harness::gltf);
}

#[test]
fn image_corpus() {
    replay("image", harness::image);
}
