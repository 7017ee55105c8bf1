//! `examples/extend.rs` runs to the end (its seams of our own play whole
//! episodes and a sweep without an error).

#[path = "../examples/extend.rs"]
mod extend;

#[test]
fn the_extension_example_runs() {
    extend::main().expect("examples/extend.rs fails");
}
