//! `alloc::tune_heap` on glibc, in a process of its own with no test harness (`harness =
//! false`): the settings must be made before any thread starts, and the count of mapped
//! blocks is the whole process's. Prints each check; a failed one panics (a non-zero exit).

fn main() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        linedraw_core::alloc::tune_heap();
        blocks_below_the_huge_page_threshold_come_from_the_heap();
        every_thread_takes_its_blocks_from_the_main_heap_in_huge_pages();
    }
}

/// Blocks below the huge-page threshold come from the heap, not from mappings of their own;
/// larger ones than the heap holds are mapped (the system allocator's, in this binary).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn blocks_below_the_huge_page_threshold_come_from_the_heap() {
    use linedraw_core::alloc::HugePages;
    // The blocks glibc has mapped apart, now.
    // SAFETY: `mallinfo2` only reads glibc's counters.
    let mapped = || unsafe { libc::mallinfo2() }.hblks;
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
    // A block the heap's free top cannot hold is mapped (glibc maps a block from the
    // threshold only where the top of the heap is too small for it; `HugePages` maps those
    // blocks itself, before glibc sees them).
    let big = std::hint::black_box(vec![1u8; 2 * linedraw_core::alloc::HEAP_KEPT]);
    assert_eq!(mapped(), before + 1);
    drop((small, big));
    println!("ok: blocks below the huge-page threshold come from the heap");
}

/// A block made on a new thread lies in the main heap (below the program break, not in a heap
/// of the thread's own), in a mapping advised for huge pages (`hg` among its flags in
/// `/proc/self/smaps`) that holds at least the heap's kept bytes less two huge pages.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn every_thread_takes_its_blocks_from_the_main_heap_in_huge_pages() {
    use linedraw_core::alloc::HEAP_KEPT;
    let at = std::thread::spawn(|| {
        let block = std::hint::black_box(vec![1u8; 256 << 10]);
        block.as_ptr() as usize
    })
    .join()
    .unwrap();
    // SAFETY: `sbrk(0)` only reads the program break.
    let program_break = unsafe { libc::sbrk(0) } as usize;
    assert!(
        at < program_break,
        "a thread's block at {at:#x} is above the program break {program_break:#x}: a heap of its own"
    );
    let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
    // Each mapping: its range, then its fields, the last of them `VmFlags`.
    let mut advised = None;
    let mut range = (0usize, 0usize);
    for line in smaps.lines() {
        let first = line.split_whitespace().next().unwrap_or("");
        if let Some((a, b)) = first.split_once('-')
            && let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
        {
            range = (a, b);
        } else if let Some(flags) = line.strip_prefix("VmFlags:")
            && flags.split_whitespace().any(|f| f == "hg")
            && range.1 <= program_break
            && range.1 > range.0
        {
            advised = Some(range);
        }
    }
    let (a, b) = advised.expect("no mapping of the main heap is advised for huge pages");
    assert!(
        b - a >= HEAP_KEPT - 2 * (2 << 20),
        "the heap's advised part is {} bytes",
        b - a
    );
    println!("ok: every thread takes its blocks from the main heap, in huge pages");
}
