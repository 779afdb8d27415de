fn main() {
    // `harmesh ... | head` must end quietly, as command-line tools do, not panic
    // on a closed pipe: restore the default SIGPIPE action Rust replaces.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let args: Vec<String> = std::env::args().collect();
    std::process::exit(harmesh::cli::run(args));
}
