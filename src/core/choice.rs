//! Menu-style enums (observer, primaries, transfer, gamut strategy, integration method) share one
//! text form: `Display` writes the command-line `id()`, `FromStr` accepts exactly one of the ids
//! in `ALL` and otherwise lists them all.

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
            type Err = String;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$ty>::ALL.into_iter().find(|v| v.id() == s).ok_or_else(|| {
                    let names: Vec<&str> = <$ty>::ALL.iter().map(|v| v.id()).collect();
                    format!("unknown {} `{s}`; expected one of {}", $what, names.join(", "))
                })
            }
        }
    };
}

pub(crate) use named_choice;
