//! spectone: spectral images to displayable colour.
//!
//! ```text
//! L(x, y, λ) ──(exact bin weights, or closed form)──▶ XYZ ──(k)──▶ X₀Y₀Z₀ ──(matrix)──▶ RGB
//!            ──(gamut strategy)──▶ [0,1]³ ──(transfer)──▶ 8/16-bit PNG, JPEG, or the viewer
//! ```
//!
//! [`core`] has no GUI dependency and is tested on its own (`cargo test --no-default-features`);
//! `app` (feature `gui`) is the egui viewer, which runs the core on a worker thread.

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod core;
