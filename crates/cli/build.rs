//! Gives the `ris-uav` binary and its tests an absolute
//! rpath to libtorch (passed on by the ris-uav facade's build script), so it runs
//! without LD_LIBRARY_PATH.

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_RIS_UAV_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_RIS_UAV_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib}");
    }
}
