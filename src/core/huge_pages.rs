//! Large buffers backed by transparent huge pages where Linux gives them only on request
//! (`/sys/kernel/mm/transparent_hugepage/enabled` set to `madvise`, as on the machines
//! docs/performance.md measures; with `always` the advice changes nothing): the kernel then
//! maps such a buffer 2 MiB at a time, one page fault where there would be 512, and the faults
//! are most of the cost of memory written for the first time (a virtual machine's more than
//! most). The XYZ image of a streamed file is the buffer this is for: filled once with the blank
//! pixel, then written row by row from every worker (docs/performance.md, issue 22).

/// The size of an x86-64 or AArch64 transparent huge page (the PMD size with 4 KiB pages).
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// `len` copies of `value`, in memory the kernel is asked to back with huge pages before any of
/// it is written. Elsewhere than Linux, or where the advice is refused, the same vector.
///
/// ```
/// let image = spectone::core::huge_pages::filled(1 << 20, [0.5f32; 3]);
/// assert_eq!(image.len(), 1 << 20);
/// assert!(image.iter().all(|p| *p == [0.5; 3]));
/// ```
pub fn filled<T: Clone>(len: usize, value: T) -> Vec<T> {
    let mut buffer = Vec::with_capacity(len);
    advise_huge_pages(buffer.spare_capacity_mut());
    buffer.resize(len, value);
    buffer
}

/// Asks for huge pages for the whole 2 MiB pages that lie inside `memory`.
#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(memory: &mut [T]) {
    let start = memory.as_mut_ptr() as usize;
    let end = start + std::mem::size_of_val(memory);
    let (first, last) = (start.next_multiple_of(HUGE_PAGE), end / HUGE_PAGE * HUGE_PAGE);
    if first < last {
        // SAFETY: [first, last) lies inside `memory`, which this process owns and has not shared;
        // MADV_HUGEPAGE only marks how the range is to be mapped and keeps its contents. A
        // refusal (a kernel without transparent huge pages) leaves the memory as it was, so the
        // result is not needed.
        let _ = unsafe { libc::madvise(first as *mut libc::c_void, last - first, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages<T>(_memory: &mut [T]) {}
