//! [`HugePages`]: the system allocator, asking Linux for transparent huge pages (2 MiB) on
//! large blocks.
//!
//! A prepared mesh is a few dozen arrays of hundreds of megabytes, filled once and read in
//! scattered order (each vertex's faces). With 4 KiB pages, filling them costs one page fault
//! per 4 KiB and reading them a TLB miss per scattered read. Where the kernel gives huge pages
//! only on request (`/sys/kernel/mm/transparent_hugepage/enabled` set to `madvise`, the usual
//! default), `HugePages` requests them (`madvise(MADV_HUGEPAGE)`) for every block of at least
//! [`HugePages::THRESHOLD`] bytes, before its memory is first touched. Elsewhere (other
//! systems, or huge pages `never` or `always`) it is the system allocator and nothing more.
//! A library does not choose the allocator: the binaries opt in, as `linedraw` does:
//!
//! ```
//! #[global_allocator]
//! static ALLOC: linedraw_core::alloc::HugePages = linedraw_core::alloc::HugePages;
//!
//! fn main() {
//!     let big = vec![1u32; 8 << 20]; // 32 MiB, advised before it is first written
//!     assert_eq!(big.iter().map(|&x| x as u64).sum::<u64>(), 8 << 20);
//! }
//! ```

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, advising the kernel to back blocks of at least
/// [`HugePages::THRESHOLD`] bytes with transparent huge pages (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

impl HugePages {
    /// The smallest block advised, bytes (two huge pages: smaller blocks gain little and the
    /// partly used huge page at each end would cost memory).
    pub const THRESHOLD: usize = 4 << 20;
}

/// A huge page, bytes.
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// Advises the whole huge pages inside `[ptr, ptr + size)`.
#[inline]
fn advise(ptr: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if !ptr.is_null() && size >= HugePages::THRESHOLD {
        let start = (ptr as usize).next_multiple_of(HUGE_PAGE);
        let end = (ptr as usize + size) & !(HUGE_PAGE - 1);
        if end > start {
            // SAFETY: the range lies inside a block this allocator just handed out; the
            // advice changes how it is backed, never its contents. A failure (huge pages
            // off) leaves the block as it was, so the result is ignored.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, size);
}

// SAFETY: every block comes from `System` and goes back to it with the same layout; the
// advice allocates nothing.
unsafe impl GlobalAlloc for HugePages {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is System's.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`. Fresh pages from the kernel are zero and left untouched by the
        // system allocator, so the advice still comes before their first use.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    #[inline]
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from System with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    #[inline]
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `dealloc`, and the caller's contract on `new_size` is System's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        advise(p, new_size);
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blocks above and below the threshold keep what is written to them through a growing
    /// and a shrinking reallocation, zeroed blocks read zero, and freeing them is accepted.
    #[test]
    fn blocks_round_trip_through_alloc_realloc_and_free() {
        let a = HugePages;
        for size in [64, HugePages::THRESHOLD - 8, HugePages::THRESHOLD, 3 << 22] {
            let layout = Layout::from_size_align(size, 16).unwrap();
            // SAFETY: non-zero sizes; every pointer is used within its block and freed with
            // the layout it has at that point.
            unsafe {
                let z = a.alloc_zeroed(layout);
                assert!(!z.is_null());
                assert!(std::slice::from_raw_parts(z, size).iter().all(|&b| b == 0));
                a.dealloc(z, layout);
                let p = a.alloc(layout);
                assert!(!p.is_null());
                for i in (0..size).step_by(4099) {
                    *p.add(i) = (i % 251) as u8;
                }
                let q = a.realloc(p, layout, 2 * size);
                let q = a.realloc(q, Layout::from_size_align(2 * size, 16).unwrap(), size);
                for i in (0..size).step_by(4099) {
                    assert_eq!(*q.add(i), (i % 251) as u8, "size {size}, byte {i}");
                }
                a.dealloc(q, layout);
            }
        }
    }
}
