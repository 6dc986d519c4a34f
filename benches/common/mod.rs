//! Criterion settings shared by every bench: short runs (the machines are shared; the reports
//! compare ratios measured in the same run) and no plots.

use std::time::Duration;

use criterion::Criterion;

/// Ten samples after a short warm-up, two seconds of measurement per benchmark.
pub fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        // Criterion's plots need a system font, which headless CI machines often lack.
        .without_plots()
}
