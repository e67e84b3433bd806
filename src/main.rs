//! The `rotorfault` binary: a thin shell over [`rotorfault::cli`].

fn main() -> std::process::ExitCode {
    rotorfault::cli::main()
}
