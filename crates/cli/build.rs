//! Gives `ris-uav-torch` and the tests an absolute rpath to libtorch (passed on
//! by the ris-uav facade's build script), so they run without LD_LIBRARY_PATH.
//! `ris-uav` itself does not link libtorch.

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_RIS_UAV_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_RIS_UAV_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg-bin=ris-uav-torch=-Wl,-rpath,{lib}");
        println!("cargo:rustc-link-arg-tests=-Wl,-rpath,{lib}");
    }
}
