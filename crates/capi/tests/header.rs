//! `include/multipoint.h` is what cbindgen generates from this crate today: a change to
//! the C API that did not regenerate the header fails here. `MULTIPOINT_BLESS=1 cargo
//! test -p multipoint-capi --test header` rewrites it (review the diff).

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml"))
        .expect("crates/capi/cbindgen.toml reads");
    let bindings = cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let header = crate_dir.join("../../include/multipoint.h");
    if std::env::var_os("MULTIPOINT_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(header.parent().unwrap()).unwrap();
        std::fs::write(&header, &generated).unwrap();
        return;
    }
    let committed = std::fs::read(&header).unwrap_or_default();
    if committed != generated {
        let (a, b) = (
            String::from_utf8_lossy(&committed),
            String::from_utf8_lossy(&generated),
        );
        let first = a
            .lines()
            .zip(b.lines())
            .position(|(x, y)| x != y)
            .unwrap_or(a.lines().count().min(b.lines().count()));
        panic!(
            "include/multipoint.h is out of date (first difference at line {}): regenerate it with \
             MULTIPOINT_BLESS=1 cargo test -p multipoint-capi --test header",
            first + 1
        );
    }
}
