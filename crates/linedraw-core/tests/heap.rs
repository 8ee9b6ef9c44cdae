//! `alloc::tune_heap` on glibc: blocks below the huge-page threshold come from the heap, not
//! from mappings of their own (its own test binary: the count of mapped blocks is the whole
//! process's).

#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn tuned_heap_maps_only_blocks_from_the_huge_page_threshold() {
    use linedraw_core::alloc::{HugePages, tune_heap};
    // The blocks glibc has mapped apart, now.
    // SAFETY: `mallinfo2` only reads glibc's counters.
    let mapped = || unsafe { libc::mallinfo2() }.hblks;
    tune_heap();
    let before = mapped();
    // Below the threshold (glibc's default maps each of these apart, from 128 KiB).
    let small: Vec<Vec<u8>> = [256 << 10, 512 << 10, HugePages::MAPPED_FROM - 4096]
        .iter()
        .map(|&n| std::hint::black_box(vec![1u8; n]))
        .collect();
    assert_eq!(
        mapped(),
        before,
        "blocks below the threshold were mapped apart"
    );
    // At and above it: mapped (the system allocator's, in this test binary).
    let big = std::hint::black_box(vec![1u8; 2 * HugePages::MAPPED_FROM]);
    assert_eq!(mapped(), before + 1);
    drop((small, big));
}
