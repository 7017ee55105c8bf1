//! glibc malloc tuning for training: [`MALLOC_TUNING`] and
//! [`reexec_with_malloc_tuning`].
//!
//! libtorch frees and re-allocates activation-sized buffers (128 KiB and up)
//! every minibatch. With glibc's defaults those are served by `mmap`, or the
//! heap's top is handed back to the kernel, so every update pays page faults.
//! Raising the mmap and trim thresholds keeps them on the heap ([docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md),
//! "Performance", has the measured speed-up). glibc reads the variables only
//! when a process starts, so a program that wants them re-executes itself.

/// The glibc malloc settings that keep libtorch's per-minibatch buffers on the
/// heap: the mmap threshold (256 MiB), the trim threshold (1 GiB) and the top
/// pad (64 MiB). The one definition the CLI, the examples and the benches use.
pub const MALLOC_TUNING: [(&str, &str); 3] = [
    ("MALLOC_MMAP_THRESHOLD_", "268435456"),
    ("MALLOC_TRIM_THRESHOLD_", "1073741824"),
    ("MALLOC_TOP_PAD_", "67108864"),
];

/// Re-executes the running program, with the same arguments, with
/// [`MALLOC_TUNING`] added to its environment, so glibc starts with them. Does
/// nothing (returns) when any of the three variables is already set (your own
/// values win, and the re-executed program finds them set), on platforms other
/// than Linux with glibc, or when the re-execution fails (the program then runs
/// untuned).
///
/// Call it first thing in `main`, before starting threads or doing work that
/// must not happen twice: on success this call does not return, the program
/// starts over.
///
/// ```no_run
/// // First thing in `main`:
/// ris_uav_ppo::reexec_with_malloc_tuning();
/// // ... then build the environments and train.
/// ```
pub fn reexec_with_malloc_tuning() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use std::os::unix::process::CommandExt;
        if MALLOC_TUNING
            .iter()
            .any(|(k, _)| std::env::var_os(k).is_some())
        {
            return;
        }
        if let Ok(exe) = std::env::current_exe() {
            let mut args = std::env::args_os();
            let mut command = std::process::Command::new(exe);
            if let Some(arg0) = args.next() {
                command.arg0(arg0);
            }
            // `exec` only returns on failure; then run untuned.
            let _ = command.args(args).envs(MALLOC_TUNING).exec();
        }
    }
}
