//! The `rotorfault` binary: a thin shell over [`rotorfault::cli`].

// A signature database is tens of thousands of small vectors, allocated on every diagnosis;
// mimalloc allocates and faults in their pages faster than the system allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    rotorfault::cli::main()
}
