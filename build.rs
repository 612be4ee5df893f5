//! With the `embree` feature: link against the Embree 4 that scripts/setup_embree.sh put in
//! third_party/embree/lib, and find it there at run time (rpath).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_EMBREE").is_some() {
        let dir = std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").unwrap())
            .join("third_party/embree/lib");
        if !dir.join("libembree4.so").exists() {
            println!(
                "cargo:warning=the embree feature needs {}: run scripts/setup_embree.sh",
                dir.display()
            );
        }
        println!("cargo:rustc-link-search=native={}", dir.display());
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
    }
}
