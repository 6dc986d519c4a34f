//! Choices for reading an OpenEXR file: which layer, and how much memory it may take (the
//! format-neutral limit of [`crate::core::formats::memory_limit`]).

use crate::core::formats::memory_limit::default_max_memory;

/// Choices for reading.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Which layer (channel prefix, or part name) to read when there are several.
    pub layer: Option<String>,
    /// Refuse files whose decoded size would exceed this many bytes.
    pub max_memory: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self { layer: None, max_memory: default_max_memory() }
    }
}
