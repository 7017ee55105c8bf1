//! Gives this crate's tests, examples and doc tests an absolute rpath to the
//! libtorch that torch-sys linked against, so they run without LD_LIBRARY_PATH.

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_TCH_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_TCH_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib}");
        // Re-exported as DEP_RIS_UAV_PPO_LIBTORCH_LIB for crates built on this one.
        println!("cargo:libtorch_lib={lib}");
    }
}
