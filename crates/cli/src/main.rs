//! The `multipoint` command line.

fn main() {}
