//! The shared library's SONAME (Linux): programs linked against it by any path record
//! `libasymbot_c.so`, found through the loader's search path or their rpath.

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libasymbot_c.so");
    }
}
