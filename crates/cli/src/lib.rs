//! The part of the `ris-uav` command-line tool that needs no libtorch: the
//! shared arguments and output, and the subcommands that use only the physics,
//! the solvers and the simulator (`presets`, `preset`, `link-budget`,
//! `channel`, `optimise`, `simulate`). Both binaries of this package use it:
//! `ris-uav`, which starts without loading libtorch, and `ris-uav-torch`, the
//! libtorch half that `ris-uav` hands `train`, `evaluate`, `reproduce` and
//! `merge` to (docs/architecture.md, "The command-line tool").

pub mod args;
pub mod channel;
pub mod jsonl;
pub mod link_budget;
pub mod optimise;
pub mod output;
pub mod presets;
mod request_reader;
pub mod simulate;
pub mod summary;
