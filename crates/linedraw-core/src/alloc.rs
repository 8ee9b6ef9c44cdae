//! [`HugePages`]: the system allocator, with large blocks mapped whole in transparent huge
//! pages (2 MiB) on Linux.
//!
//! A prepared mesh is a few dozen arrays of megabytes to gigabytes, filled once and read in
//! scattered order (each vertex's faces). With 4 KiB pages, filling them costs one page fault
//! per 4 KiB (about 3 µs each on a virtual machine: 0.7 ms a megabyte, as much as the work
//! that fills them) and reading them a TLB miss per scattered read. On Linux, `HugePages`
//! maps every block of at least [`HugePages::MAPPED_FROM`] bytes itself: its length rounded
//! up to whole huge pages, at an address aligned to one, advised `MADV_HUGEPAGE` before it is
//! first touched, so that where the kernel gives huge pages on request
//! (`/sys/kernel/mm/transparent_hugepage/enabled` set to `madvise`, the usual default, or
//! `always`) the block takes one fault per 2 MiB. Growing such a block within its huge pages
//! moves nothing; beyond them the kernel moves its pages (`mremap`), copying nothing. The
//! rounding costs under 2 MiB a block (a block of 1 MiB takes 2 MiB once touched). Smaller
//! blocks, and every block on other systems, are the system allocator's. A program (not a
//! library or an extension module, whose host owns its allocator's settings) may also call
//! [`tune_heap`] first, so that with glibc those smaller blocks come from its one main heap
//! alone, for every thread, the first 16 MiB of it in huge pages, and freed ones stay there to
//! be used again: by default glibc maps each block from 128 KiB apart and unmaps it when
//! freed, and gives each thread a heap of its own that grows a few 4 KiB pages at a time, so
//! that every such array (a mesh of 100k vertices has dozens of them) is faulted in afresh,
//! one 4 KiB page at a time. [`zeros_written`] makes an array of zeros for a first pass that
//! reads before it writes (counts and sums).
//! A library does not choose the allocator: the binaries opt in, as `linedraw` does:
//!
//! ```
//! #[global_allocator]
//! static ALLOC: linedraw_core::alloc::HugePages = linedraw_core::alloc::HugePages;
//!
//! fn main() {
//!     linedraw_core::alloc::tune_heap();
//!     let big = vec![1u32; 8 << 20]; // 32 MiB, mapped in huge pages
//!     assert_eq!(big.iter().map(|&x| x as u64).sum::<u64>(), 8 << 20);
//! }
//! ```

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, mapping blocks of at least [`HugePages::MAPPED_FROM`] bytes whole in
/// transparent huge pages on Linux (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

impl HugePages {
    /// The smallest block mapped in huge pages, bytes (half a huge page: a smaller block would
    /// more than double its memory).
    pub const MAPPED_FROM: usize = 1 << 20;
}

/// Whether a block of `layout` is mapped by [`HugePages`] itself (else it is `System`'s).
#[inline]
fn mapped(layout: Layout) -> bool {
    cfg!(target_os = "linux")
        && layout.size() >= HugePages::MAPPED_FROM
        && layout.align() <= huge::PAGE
}

/// Blocks mapped whole in huge pages (Linux).
#[cfg(target_os = "linux")]
mod huge {
    use libc::{
        MADV_HUGEPAGE, MAP_ANONYMOUS, MAP_FAILED, MAP_PRIVATE, MREMAP_FIXED, MREMAP_MAYMOVE,
        PROT_READ, PROT_WRITE, c_void,
    };

    /// A huge page, bytes.
    pub const PAGE: usize = 2 << 20;

    /// The mapping's length for a block of `size` bytes: whole huge pages.
    #[inline]
    pub fn len(size: usize) -> usize {
        size.next_multiple_of(PAGE)
    }

    /// A fresh mapping of [`len`]`(size)` zero bytes, aligned to a huge page and advised
    /// `MADV_HUGEPAGE`; null if the system has no memory for it.
    pub fn map(size: usize) -> *mut u8 {
        let len = len(size);
        let Some(over) = len.checked_add(PAGE) else {
            return std::ptr::null_mut();
        };
        // SAFETY: an anonymous private mapping of fresh memory, at an address of the
        // kernel's choosing; the parts outside the aligned range are unmapped at once.
        unsafe {
            let p = libc::mmap(
                std::ptr::null_mut(),
                over,
                PROT_READ | PROT_WRITE,
                MAP_PRIVATE | MAP_ANONYMOUS,
                -1,
                0,
            );
            if p == MAP_FAILED {
                return std::ptr::null_mut();
            }
            let start = p as usize;
            let aligned = start.next_multiple_of(PAGE);
            if aligned > start {
                libc::munmap(p, aligned - start);
            }
            let tail = start + over - (aligned + len);
            if tail > 0 {
                libc::munmap((aligned + len) as *mut c_void, tail);
            }
            // A failure (huge pages off) leaves the block in small pages: ignored.
            libc::madvise(aligned as *mut c_void, len, MADV_HUGEPAGE);
            aligned as *mut u8
        }
    }

    /// Unmaps the block at `ptr` of `size` bytes, from [`map`] or [`remap`].
    ///
    /// # Safety
    /// `ptr` was returned by [`map`] or [`remap`] for `size` and is not used after.
    pub unsafe fn unmap(ptr: *mut u8, size: usize) {
        // SAFETY: the caller's contract: the whole mapping is this block's.
        unsafe { libc::munmap(ptr as *mut c_void, len(size)) };
    }

    /// The block at `ptr` of `old` bytes, resized to `new` bytes (both mapped sizes): the same
    /// block where its huge pages hold `new` (the pages past it unmapped where it shrinks),
    /// else its pages moved by the kernel into a fresh aligned mapping (nothing copied); null,
    /// the block untouched, if the system has no memory.
    ///
    /// # Safety
    /// `ptr` was returned by [`map`] or [`remap`] for `old`.
    pub unsafe fn remap(ptr: *mut u8, old: usize, new: usize) -> *mut u8 {
        let (old_len, new_len) = (len(old), len(new));
        if new_len <= old_len {
            if new_len < old_len {
                // SAFETY: the caller's contract: the pages past `new_len` are this block's.
                unsafe { libc::munmap(ptr.add(new_len) as *mut c_void, old_len - new_len) };
            }
            return ptr;
        }
        let target = map(new);
        if target.is_null() {
            return target;
        }
        // SAFETY: the caller's contract: `[ptr, ptr + old_len)` is this block's mapping; the
        // kernel moves it onto `target`, a fresh mapping of `new_len` bytes that it replaces.
        unsafe {
            let q = libc::mremap(
                ptr as *mut c_void,
                old_len,
                new_len,
                MREMAP_MAYMOVE | MREMAP_FIXED,
                target as *mut c_void,
            );
            if q == MAP_FAILED {
                libc::munmap(target as *mut c_void, new_len);
                return std::ptr::null_mut();
            }
            q as *mut u8
        }
    }
}

/// The most free memory [`tune_heap`] lets glibc keep at the top of one of its heaps, bytes.
pub const HEAP_KEPT: usize = 16 << 20;

/// Sets glibc's heap for the blocks below [`HugePages::MAPPED_FROM`] (a program calls it once,
/// first thing, before it starts a thread; it changes the whole process's `malloc`):
/// - glibc maps none of them itself (`M_MMAP_THRESHOLD` at `MAPPED_FROM`; by default it maps
///   each block from 128 KiB apart and unmaps it when freed, so a later one of that size is
///   faulted in again at about 2–3 µs a 4 KiB page on a virtual machine), and keeps up to
///   [`HEAP_KEPT`] bytes free at a heap's top before giving them back (`M_TRIM_THRESHOLD`), so
///   that the arrays of one preparation stage reuse the pages of the last (on Igea, 134k
///   vertices and arrays of 0.5 MiB, the page faults of `linedraw info` 4.15k → 2.95k);
/// - every thread takes its blocks from the one main heap (`M_ARENA_MAX` 1: by default each
///   new thread gets a heap of its own, which grows a few pages at a time), and the main
///   heap's first [`HEAP_KEPT`] bytes are made at once and advised `MADV_HUGEPAGE`, so that
///   the preparation's arrays of a mesh below a few hundred thousand vertices, made on the
///   worker threads, fault in 2 MiB at a time (Igea's `linedraw info`: page faults 2.7k →
///   0.7k, the kernel's time 15–16 → 9–10 ms a run, peak 34.3 → 36.3 MB). The cost of one heap, a
///   lock taken by each block the threads' own caches do not hold, is small where blocks are
///   few and large, as here (per-frame work allocates nothing).
///
/// Nothing on other systems.
pub fn tune_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes glibc's settings, under its own lock; the block taken
    // from the heap is freed at once, and `madvise` changes no memory's contents (only whether
    // its pages may be huge ones).
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
        libc::mallopt(libc::M_TRIM_THRESHOLD, HEAP_KEPT as i32);
        // The heap grown by a block just under what it keeps free (taken from the heap, not
        // mapped apart, while the threshold is above it), advised, and given back to the heap.
        let grown = HEAP_KEPT - huge::PAGE;
        libc::mallopt(libc::M_MMAP_THRESHOLD, HEAP_KEPT as i32);
        let p = libc::malloc(grown) as usize;
        libc::mallopt(libc::M_MMAP_THRESHOLD, HugePages::MAPPED_FROM as i32);
        if p != 0 {
            let (start, end) = (
                p.next_multiple_of(huge::PAGE),
                (p + grown) & !(huge::PAGE - 1),
            );
            if end > start {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
            libc::free(p as *mut libc::c_void);
        }
    }
}

/// `n` zeros in fresh memory written before it is read, for an array whose first pass reads
/// each element before writing it (counts, sums: `a[i] += x`). A zeroed allocation
/// (`vec![0; n]`) leaves fresh pages untouched, and where the first touch of a page is a read
/// Linux maps the shared zero page there, then on the first write faults again to give the
/// page its own memory and flushes the stale mapping from every core the process runs on (an
/// interprocessor interrupt on a virtual machine): two faults and a TLB shootdown a page
/// instead of one fault. Writing the zeros first costs a pass of stores, made in parallel
/// (runs of 64 KiB), so that the first touch of a large array's fresh pages, costly on a virtual
/// machine, is shared by the threads as the pass that reads it would share it. On Igea's
/// `linedraw info` the vertex → corner counts made most of such faults (238 → 46 with them
/// made by this), and the kernel's time of a run 19–25 → 15–16 ms.
pub fn zeros_written<T: Copy + Default + Send>(n: usize) -> Vec<T> {
    use rayon::prelude::*;
    let mut v: Vec<T> = Vec::with_capacity(n);
    let run = ((64 << 10) / std::mem::size_of::<T>().max(1)).max(1);
    v.spare_capacity_mut()[..n]
        .par_chunks_mut(run)
        .for_each(|c| c.fill(std::mem::MaybeUninit::new(T::default())));
    // SAFETY: the first `n` elements were all written just above.
    unsafe { v.set_len(n) };
    v
}

/// Stand-ins where blocks are never mapped (`mapped` is false off Linux).
#[cfg(not(target_os = "linux"))]
mod huge {
    pub const PAGE: usize = 0;
    pub fn map(_: usize) -> *mut u8 {
        unreachable!("no block is mapped off Linux")
    }
    pub unsafe fn unmap(_: *mut u8, _: usize) {
        unreachable!("no block is mapped off Linux")
    }
    pub unsafe fn remap(_: *mut u8, _: usize, _: usize) -> *mut u8 {
        unreachable!("no block is mapped off Linux")
    }
}

// SAFETY: a block goes back to where it came from: a mapped layout ([`mapped`]) to the
// kernel, any other to `System`, decided by the layout alone, which the caller gives back
// unchanged (or as `realloc` made it); mapped blocks are aligned to a huge page, so to any
// alignment up to one.
unsafe impl GlobalAlloc for HugePages {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if mapped(layout) {
            return huge::map(layout.size());
        }
        // SAFETY: the caller's contract is System's.
        unsafe { System.alloc(layout) }
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if mapped(layout) {
            // Fresh anonymous memory reads zero.
            return huge::map(layout.size());
        }
        // SAFETY: the caller's contract is System's.
        unsafe { System.alloc_zeroed(layout) }
    }

    #[inline]
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if mapped(layout) {
            // SAFETY: a mapped layout's block came from `huge::map` or `huge::remap`.
            return unsafe { huge::unmap(ptr, layout.size()) };
        }
        // SAFETY: `ptr` came from System with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    #[inline]
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract: `new_size` with `layout.align()` is a valid layout.
        let new = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        match (mapped(layout), mapped(new)) {
            // SAFETY: a mapped block, resized to another mapped size.
            (true, true) => unsafe { huge::remap(ptr, layout.size(), new_size) },
            // SAFETY: as `dealloc`, and the caller's contract on `new_size` is System's.
            (false, false) => unsafe { System.realloc(ptr, layout, new_size) },
            // Across the threshold: a new block, the smaller size copied, the old one freed.
            _ => unsafe {
                // SAFETY: `new` is non-zero sized (the caller's contract); both blocks are
                // live and distinct while the bytes are copied.
                let q = self.alloc(new);
                if !q.is_null() {
                    std::ptr::copy_nonoverlapping(ptr, q, layout.size().min(new_size));
                    self.dealloc(ptr, layout);
                }
                q
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every element of `zeros_written` is zero, however its length falls on its parallel
    /// runs of 64 KiB (none, one, part of one, several and a part).
    #[test]
    fn zeros_written_are_zeros_of_the_length_asked() {
        for n in [0, 1, 7, 16_384, 16_385, 1 << 20, 3 * 16_384 + 5] {
            let v = zeros_written::<u32>(n);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|&x| x == 0), "n = {n}");
            let w = zeros_written::<[f32; 3]>(n);
            assert_eq!(w.len(), n);
            assert!(
                w.iter().all(|x| x.iter().all(|&c| c.to_bits() == 0)),
                "n = {n}"
            );
        }
    }

    /// Blocks below, at and above the threshold keep what is written to them through growing
    /// and shrinking reallocations (within their huge pages, beyond them, and across the
    /// threshold both ways), zeroed blocks read zero, mapped blocks are aligned to a huge
    /// page, and freeing them is accepted.
    #[test]
    fn blocks_round_trip_through_alloc_realloc_and_free() {
        let a = HugePages;
        let from = HugePages::MAPPED_FROM;
        for size in [64, from - 8, from, from + 8, 3 << 22] {
            let layout = Layout::from_size_align(size, 16).unwrap();
            // SAFETY: non-zero sizes; every pointer is used within its block and freed with
            // the layout it has at that point.
            unsafe {
                let z = a.alloc_zeroed(layout);
                assert!(!z.is_null());
                assert!(std::slice::from_raw_parts(z, size).iter().all(|&b| b == 0));
                if cfg!(target_os = "linux") && size >= from {
                    assert_eq!(z as usize % huge::PAGE, 0, "size {size}");
                }
                a.dealloc(z, layout);
                let p = a.alloc(layout);
                assert!(!p.is_null());
                for i in (0..size).step_by(4099) {
                    *p.add(i) = (i % 251) as u8;
                }
                let (mut q, mut at, mut kept) = (p, size, size);
                for to in [size + 1, 2 * size, 5 * size, size, from / 2, size] {
                    q = a.realloc(q, Layout::from_size_align(at, 16).unwrap(), to);
                    assert!(!q.is_null());
                    kept = kept.min(to);
                    if cfg!(target_os = "linux") && to >= from {
                        assert_eq!(q as usize % huge::PAGE, 0, "size {size} -> {to}");
                    }
                    for i in (0..kept).step_by(4099) {
                        assert_eq!(*q.add(i), (i % 251) as u8, "size {size} -> {to}, byte {i}");
                    }
                    at = to;
                }
                a.dealloc(q, Layout::from_size_align(at, 16).unwrap());
            }
        }
    }
}
