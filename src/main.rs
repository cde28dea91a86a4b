fn main() {
    restore_sigpipe();
    std::process::exit(pdamp::cli::main());
}

/// Output piped into `head` or a closed pager ends pdamp quietly, as it does a C program,
/// instead of a panic in `print!` (Rust ignores SIGPIPE by default).
fn restore_sigpipe() {
    #[cfg(unix)]
    {
        extern "C" {
            fn signal(signum: i32, handler: usize) -> usize;
        }
        const SIGPIPE: i32 = 13;
        const SIG_DFL: usize = 0;
        // SAFETY: setting a signal's disposition to its default, before any thread starts.
        unsafe {
            signal(SIGPIPE, SIG_DFL);
        }
    }
}
