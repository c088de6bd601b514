//! Facade of `multipoint`: re-exports the crates and runs scenario files end to end.
