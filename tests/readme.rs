//! The README's "Use it in your controller" loop is the doctest of `crates/control`'s
//! README (which `cargo test` runs): the two copies must not drift apart.

fn section(path: &str) -> String {
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    let start = text
        .find("## Use it in your controller")
        .unwrap_or_else(|| panic!("{path}: no 'Use it in your controller' section"));
    let rest = &text[start..];
    let open = rest.find("\n```\n").expect("a code block") + 5;
    let close = rest[open..].find("\n```").expect("its end") + open;
    rest[open..close].to_owned()
}

#[test]
fn the_readme_loop_is_the_tested_one() {
    let root = section("README.md");
    let tested = section("crates/control/README.md");
    assert!(root.contains("control::step(&model, &mut data"), "{root}");
    assert_eq!(
        root, tested,
        "README.md and crates/control/README.md differ"
    );
}
