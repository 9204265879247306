//! `dexgrasp`: the command-line program, a thin layer over the library.

mod cli;

fn main() -> std::process::ExitCode {
    // Die quietly when the reader of our output goes away (`dexgrasp … | head`),
    // as command-line tools do, instead of panicking on a broken pipe.
    // SAFETY: called before any other thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    cli::main()
}
