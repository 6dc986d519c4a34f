//! Menu-style enums (observer, primaries, transfer, gamut strategy, integration method) share one
//! text form: `Display` writes the command-line `id()`, `FromStr` accepts exactly one of the ids
//! in `ALL` and otherwise lists them all.

use thiserror::Error;

/// A name that is none of a choice's ids.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("unknown {what} `{given}`; expected one of {}", .expected.join(", "))]
pub struct UnknownChoice {
    /// What is being chosen (`gamut strategy`, `observer`, …).
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// Every valid id, in menu order.
    pub expected: Vec<&'static str>,
}

/// Implements `Display` and `FromStr` for an enum with `const ALL: [Self; N]` and
/// `fn id(self) -> &'static str`; `$what` names the choice in the error message.
macro_rules! named_choice {
    ($ty:ty, $what:literal) => {
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.id())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::core::choice::UnknownChoice;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$ty>::ALL.into_iter().find(|v| v.id() == s).ok_or_else(|| $crate::core::choice::UnknownChoice {
                    what: $what,
                    given: s.to_string(),
                    expected: <$ty>::ALL.iter().map(|v| v.id()).collect(),
                })
            }
        }
    };
}

pub(crate) use named_choice;
