//! Choices for reading an OpenEXR file: which layer, and how much memory it may take.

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

/// Half of the machine's physical memory (from `/proc/meminfo`), or 4 GiB when unknown.
pub fn default_max_memory() -> u64 {
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        text.lines().find(|l| l.starts_with("MemTotal:"))?.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    total_kib.map_or(4 << 30, |kib| kib * 1024 / 2)
}
