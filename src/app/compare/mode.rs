//! Which of the two images of a comparison the view shows, or how it shows both.

/// What the view shows while comparing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompareMode {
    /// The image A.
    #[default]
    A,
    /// The reference B.
    B,
    /// A left of a line the user drags, B right of it.
    Wipe,
    /// The error map of the metric as a heat map.
    Difference,
}

impl CompareMode {
    /// Every mode, in the selector's order.
    pub const ALL: [CompareMode; 4] = [CompareMode::A, CompareMode::B, CompareMode::Wipe, CompareMode::Difference];

    /// The selector's label.
    pub fn label(self) -> &'static str {
        match self {
            CompareMode::A => "A",
            CompareMode::B => "B",
            CompareMode::Wipe => "wipe",
            CompareMode::Difference => "difference",
        }
    }
}
