//! `generated/` must be exactly what the emitter produces from `specs/`.

use std::path::Path;

#[test]
fn generated_crate_matches_the_specs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let files = gyrodyn_emit::generated_sources(&root.join("specs"), &gyrodyn_emit::Limits::default())
        .unwrap_or_else(|e| panic!("{}", e.message));
    let dir = root.join("generated/src");
    let mut stale = Vec::new();
    for (name, text) in &files {
        let on_disk = std::fs::read_to_string(dir.join(name)).unwrap_or_default();
        if &on_disk != text {
            stale.push(name.clone());
        }
    }
    let mut extra: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".rs") && !files.iter().any(|(f, _)| f == n))
        .collect();
    extra.sort();
    assert!(
        stale.is_empty() && extra.is_empty(),
        "generated/ is out of date (changed: {stale:?}; no longer generated: {extra:?}).\nRefresh it with:\n    {}\nand review the diff (it removes the files it generated from a spec that is gone; delete by hand any other file listed as no longer generated).",
        gyrodyn_emit::REFRESH_COMMAND
    );
}
