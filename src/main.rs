//! The `pushrod` command: parse arguments, run, map the result to an exit code.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    match pushrod::cli::run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("pushrod: {error}");
            ExitCode::from(2)
        }
    }
}

/// The system allocator, except that an allocation the system cannot satisfy ends the
/// process with a one-line message and exit code 2, like any other input the tool cannot
/// run, instead of Rust's default abort (SIGABRT, exit code 134). Inputs whose needs are
/// known beforehand are refused before anything is written (`validate` and `run` check a
/// study's records against the available memory); this is the backstop for the rest. The
/// tool makes no fallible allocations (`try_reserve`), so no caller is denied a failure it
/// could have handled. What was written before stays consistent: outputs are renamed into
/// place when complete, and a study's stored records let `--resume` continue it.
struct ExitOnExhaustion;

// SAFETY: every method forwards to `System` with the same arguments; the only addition is
// what happens when `System` returns null, which never returns.
unsafe impl GlobalAlloc for ExitOnExhaustion {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            exhausted(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            exhausted(layout.size());
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            exhausted(new_size);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: ExitOnExhaustion = ExitOnExhaustion;

/// Say that memory ran out and exit with code 2, without allocating (the message is
/// formatted into a buffer on the stack; standard error is unbuffered).
#[cold]
fn exhausted(size: usize) -> ! {
    let mut buffer = [0u8; 256];
    let mut line = std::io::Cursor::new(&mut buffer[..]);
    let _ = writeln!(
        line,
        "pushrod: out of memory: an allocation of {size} bytes failed; give the run more \
         memory or make it smaller (a study continues with --resume)"
    );
    let end = line.position() as usize;
    let _ = std::io::stderr().write_all(&buffer[..end]);
    std::process::exit(2)
}
