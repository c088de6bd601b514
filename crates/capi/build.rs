//! The shared library's soname: the install script names the file `libmultipoint.so.0`
//! (with `libmultipoint.so` beside it), and a program linked against it records this name.

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" || os == "android" || os.ends_with("bsd") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libmultipoint.so.0");
    }
}
