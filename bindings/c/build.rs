//! Writes include/mdlc.h from src/lib.rs with cbindgen (cbindgen.toml), so that the header in the
//! repository is the one of the library built.

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    println!("cargo:rerun-if-changed=src/lib.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    let config = cbindgen::Config::from_file(format!("{dir}/cbindgen.toml")).expect("cbindgen.toml reads");
    let header = cbindgen::Builder::new().with_crate(&dir).with_config(config).generate().expect("cbindgen reads src/lib.rs");
    let path = format!("{dir}/include/mdlc.h");
    let mut text = Vec::new();
    header.write(&mut text);
    // Written only when it changed: an unchanged header keeps its time stamp.
    if std::fs::read(&path).ok().as_deref() != Some(&text[..]) {
        std::fs::write(&path, &text).expect("include/mdlc.h is writable");
    }
}
