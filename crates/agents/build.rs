//! Gives this crate's tests, examples, benches and doc tests an absolute rpath to libtorch
//! (passed on by ris-uav-ppo's build script), so they run without LD_LIBRARY_PATH.

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_RIS_UAV_PPO_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_RIS_UAV_PPO_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib}");
    }
}
