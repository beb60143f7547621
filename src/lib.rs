//! dempipe: the 2D Distinct Element Method for rock and sand fracturing, with versioned archives.
//!
//! Modules in the order data flows through them:
//! cli -> config -> pack -> scene (asking scenes, one module per laboratory test) -> state /
//! neighbor / physics -> protocol -> integrate -> run (the loop, and which stages are stale) ->
//! record (the recorders) -> archive -> analyse and export (which read archives only); sweep and
//! calibrate run many pipelines as child processes; stats (the least-squares fits)
//! and gauge (the four-particle strain gauge) are leaves both sides share.

pub mod analyse;
pub mod archive;
pub mod calibrate;
pub mod cli;
pub mod config;
pub mod export;
pub mod flow;
pub mod gauge;
pub mod integrate;
pub mod neighbor;
pub mod pack;
pub mod physics;
pub mod progress;
pub mod protocol;
pub mod record;
pub mod run;
pub mod scene;
pub mod scenes;
pub mod state;
pub mod stats;
pub mod sweep;
pub mod team;
