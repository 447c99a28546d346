//! `fmu-pack --bench` packages the benchmark FMU without writing any modelDescription file
//! (before, it rewrote the tracked `modelDescription/NullController.xml`, even when the
//! packaging then failed), and `--check` compares every tracked file, that one included.

use std::process::Command;

#[test]
fn bench_writes_no_model_description() {
    let d = tempfile_dir();
    let xml = d.join("xml");
    let out = Command::new(env!("CARGO_BIN_EXE_fmu-pack"))
        .arg("--bench")
        .arg("--lib-dir")
        .arg(d.join("no-libs"))
        .arg("--xml-dir")
        .arg(&xml)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    // no cdylib there: packaging fails, and nothing was written to the XML folder
    assert!(!out.status.success());
    assert!(!xml.exists(), "--bench wrote into the XML folder");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn check_covers_the_bench_description_too() {
    let d = tempfile_dir();
    let repo_xml = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription");
    for f in [
        "BicopterController.xml",
        "BicopterPlant.xml",
        "NullController.xml",
    ] {
        std::fs::copy(repo_xml.join(f), d.join(f)).unwrap();
    }
    let check = || {
        Command::new(env!("CARGO_BIN_EXE_fmu-pack"))
            .arg("--check")
            .arg("--xml-dir")
            .arg(&d)
            .output()
            .unwrap()
    };
    assert!(check().status.success());
    std::fs::write(d.join("NullController.xml"), "stale").unwrap();
    let out = check();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("NullController.xml"));
    let _ = std::fs::remove_dir_all(&d);
}

fn tempfile_dir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "fmu-pack-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}
