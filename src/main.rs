//! The `spectone` binary: everything happens in the library's `cli` module.

fn main() -> std::process::ExitCode {
    spectone::cli::main()
}
