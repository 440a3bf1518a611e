//! The process's allocator policy for large arrays.

/// Threshold from which glibc's `malloc` serves a block by a mapping of its own [bytes].
const MAPPED_FROM: i32 = 128 * 1024;

/// Makes every block of 128 KiB or more a mapping of its own, returned to the system when it
/// is freed, for the rest of the process (on glibc; elsewhere nothing). glibc starts with this
/// threshold but raises it to the largest block freed so far, after which the large arrays
/// that a neighbour-list rebuild allocates and frees come from the heap and leave holes in it
/// that stay resident: on the settled bed of 50 625 spheres, a peak resident memory of 21.3 MiB
/// instead of 19.7 after 5000 steps. Call it at the start of `main`, before other threads
/// exist.
pub fn map_large_blocks() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets a parameter of the allocator; with M_MMAP_THRESHOLD it takes
    // any value up to 32 MiB and fixes the threshold there. Called before other threads exist.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MAPPED_FROM);
    }
}
