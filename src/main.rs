/// The interpreter and the parser recurse on nesting; their own limits
/// (`geo::limits`) keep within this stack, which is reserved, not committed.
const STACK_BYTES: usize = 512 << 20;

fn main() {
    // `harmesh ... | head` must end quietly, as command-line tools do, not panic
    // on a closed pipe: restore the default SIGPIPE action Rust replaces.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // before any other thread starts, so that every thread inherits the mask
    harmesh::cleanup::install_signal_thread();
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let code = std::thread::Builder::new()
        .name("harmesh".into())
        .stack_size(STACK_BYTES)
        .spawn(move || harmesh::cli::run(args))
        .expect("start the main thread")
        .join()
        .unwrap_or(101);
    std::process::exit(code);
}
