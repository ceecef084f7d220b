//! UR's Real-Time Data Exchange protocol, version 2 (TCP 30004): the codec both sides share
//! (corvid's client here, the simulated controller in `sim`), the field table, and recipes.
//!
//! ```text
//! package = size u16 (whole package, header included) | type u8 | payload      (big-endian)
//! ```
//!
//! Decoding borrows from the receive buffer (no copies, no allocation): a [`Package`] points into
//! the bytes it came from, and a [`Recipe`] reads a data package's fields at fixed offsets.
//! Whether a package is a request or a reply depends on who sent it, so decoding takes the
//! [`Direction`].

pub mod client;
pub mod codec;
pub mod fields;
pub mod recipe;

pub use client::{DataView, RtdeClient, RtdeError};
pub use codec::{CodecError, Direction, MAX_PACKAGE, Package, PackageType, Writer, decode};
pub use fields::{FieldDirection, ValueType, lookup};
pub use recipe::{Recipe, RecipeError, Value};
