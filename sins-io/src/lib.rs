//! # sins-io
//!
//! The file formats of the workspace, above the algorithm crates: the algorithm crates take and
//! give typed values; this crate reads and writes them.
//!
//! ## Conventions
//!
//! * **Trust rules.** A reader refuses what it cannot read exactly: an error names the file, and
//!   for a format error the line and the key or field ([`Error`]); nothing is guessed, nothing
//!   is dropped silently. Every float written is in its shortest round-trip form, so that it
//!   reads back to the same `f64`.
//! * **Units** are SI unless the key names another (`temperature_c`, `latitude_deg`, …).
//!
//! ## The parts
//!
//! | file | read | write | docs |
//! |---|---|---|---|
//! | the node table (calibration -> compensation) | [`read_node_table`], [`parse_node_table`], [`read_calibration_table`], [`parse_calibration_table`] | [`node_table_json`] | temperature.md §3.2 |
//! | a turntable calibration session | [`SessionFile`] ([`SiteSpec`], [`PointSpec`], [`RunSpec`]) | — | the format in [`SessionFile`] |
//! | a MEMS session by hand (imucal CSV and sections) | [`read_ferraris_session`], [`parse_ferraris_session`] | — | — |
//! | errors | [`Error`], [`Result`] | | |
//!
//! The IMU logs (increments CSV, PSINS text), the GNSS CSV, `CONFIG.json`, `INIT.json` and the
//! trajectory writers are still in `sins_model::io` and `sins_nav::integrate`; they move here next.
//!
//! ```
//! use sins_tempcomp::{CloseNodes, ParameterSet};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../sins-tempcomp/examples/data/nodes.json");
//! let table = sins_io::read_node_table(path, ParameterSet::PAPER, CloseNodes::Refuse)?;
//! assert_eq!(table.len(), 6);
//! let calibration = sins_io::read_calibration_table(path)?;
//! assert_eq!(calibration.nodes.len(), 6);
//! # Ok::<(), sins_io::Error>(())
//! ```

mod calibration_session;
mod error;
mod imucal;
mod node_table;

pub use calibration_session::{PointSpec, RunSpec, SessionFile, SiteSpec};
pub use error::{Error, Result};
pub use imucal::{parse_ferraris_session, read_ferraris_session};
pub use node_table::{
    node_table_json, parse_calibration_table, parse_node_table, read_calibration_table,
    read_node_table,
};
