//! Generates prost's Rust types of `proto/onnx.proto` (the ONNX schema subset we write) into
//! `$OUT_DIR/onnx.rs`: protox parses the schema in pure Rust (no `protoc`), prost-build writes
//! the code.

fn main() {
    let proto = "proto/onnx.proto";
    println!("cargo:rerun-if-changed={proto}");
    let fds = protox::compile([proto], ["proto"]).expect("proto/onnx.proto parses");
    prost_build::Config::new()
        .compile_fds(fds)
        .expect("prost-build generates the ONNX types");
}
