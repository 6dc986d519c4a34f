//! The memory limit every reader takes: one figure for all formats ([`crate::core::source::OpenOptions::max_memory`]),
//! each reader refusing a file whose decoded size would exceed it before allocating its pixels.

/// Half of the machine's physical memory (from `/proc/meminfo`), or 4 GiB when unknown.
pub fn default_max_memory() -> u64 {
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        text.lines().find(|l| l.starts_with("MemTotal:"))?.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    total_kib.map_or(4 << 30, |kib| kib * 1024 / 2)
}
