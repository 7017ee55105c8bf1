//! Gives the fuzz binaries an absolute rpath to the libtorch that torch-sys
//! linked against (passed on by ris-uav-ppo's build script): cargo-fuzz sets
//! RUSTFLAGS, which replaces the relative rpaths of `.cargo/config.toml`.

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_RIS_UAV_PPO_LIBTORCH_LIB");
    if let Ok(lib) = std::env::var("DEP_RIS_UAV_PPO_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg-bins=-Wl,-rpath,{lib}");
    }
}
