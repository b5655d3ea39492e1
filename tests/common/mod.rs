//! The helpers every test module shares, one module each: scenarios, temporary folders and the
//! binary ([`fixtures`]); the one image comparison ([`golden`]); the process's one headless GPU
//! device ([`gpu`]); the kittest harness of the UI suites ([`kittest`]).

pub mod fixtures;
pub mod golden;
pub mod gpu;
pub mod kittest;
