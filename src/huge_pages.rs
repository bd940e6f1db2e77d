//! Buffers of many megabytes asked of the kernel in 2 MiB pages.
//!
//! A render of a 1.19M-triangle character decodes 49 MB of attributes and indices, and
//! projects 10 MB of vertices, into fresh memory. The kernel hands fresh memory out a 4 kB
//! page at a time, a page fault each: over 10,000 faults, with the clearing of each page, the
//! bookkeeping of each and the trap in and out of the kernel (a third of the process's time
//! was the kernel's). [`vec_with_capacity`] and [`advise`] mark the whole 2 MiB pages inside a
//! big buffer with `madvise(MADV_HUGEPAGE)` before anything is written to it, so that a fault
//! maps 2 MiB at once: the render's faults halve (20,600 to 10,300) and it takes 9% less
//! time, medians of 31 runs (see the performance page of the docs).
//!
//! This is only a hint. What the buffer holds, and everything computed from it, is the same
//! whatever the kernel does with it; a kernel whose transparent huge pages are turned off
//! (`/sys/kernel/mm/transparent_hugepage/enabled` set to `never`, the operator's switch) or
//! that has no 2 MiB page free at the time ignores it. The buffers marked are filled
//! completely, so the hint makes no memory resident that would not have been; buffers under
//! [`MIN_BYTES`] are left alone, and so is every other system.

/// The size of the pages asked for (x86-64's and 4 kB-page AArch64's huge page).
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// The smallest buffer that is marked: below it, a 2 MiB page would often not fit inside it.
pub(crate) const MIN_BYTES: usize = 4 << 20;

/// A new list with room for `n` values, marked for huge pages when it is at least
/// [`MIN_BYTES`] long.
pub(crate) fn vec_with_capacity<T>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    advise(&mut v);
    v
}

/// Marks the whole huge pages inside `v`'s allocation (its capacity, not only its length) for
/// huge pages, when the allocation is at least [`MIN_BYTES`] long; pages already written stay
/// as they are.
pub(crate) fn advise<T>(v: &mut Vec<T>) {
    let bytes = v.capacity().saturating_mul(std::mem::size_of::<T>());
    if bytes < MIN_BYTES {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        let start = v.as_mut_ptr() as usize;
        let (from, to) = (
            start.next_multiple_of(HUGE_PAGE),
            (start + bytes) / HUGE_PAGE * HUGE_PAGE,
        );
        if from < to {
            // SAFETY: `from..to` lies inside the allocation `v` owns, and MADV_HUGEPAGE only
            // changes how the kernel backs those pages, never what they hold: the call cannot
            // change any value the program reads. Its result is a hint's and is ignored.
            unsafe {
                libc::madvise(from as *mut libc::c_void, to - from, libc::MADV_HUGEPAGE);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marked_lists_hold_what_is_written_to_them() {
        // Big enough to be marked, of an odd size at an arbitrary address.
        let n = MIN_BYTES / 12 + 12_345;
        let mut v: Vec<[f32; 3]> = vec_with_capacity(n);
        assert!(v.capacity() >= n && v.is_empty());
        v.extend((0..n).map(|i| [i as f32, -(i as f32), 0.5]));
        assert!(v
            .iter()
            .enumerate()
            .all(|(i, e)| *e == [i as f32, -(i as f32), 0.5]));
        // Marking a list already written keeps its values.
        let mut w: Vec<u32> = (0..(MIN_BYTES as u32)).collect();
        advise(&mut w);
        assert!(w.iter().enumerate().all(|(i, &x)| x == i as u32));
        // Small lists are left alone and work as any list does.
        let mut s: Vec<u8> = vec_with_capacity(10);
        s.push(7);
        assert_eq!(s, [7]);
    }
}
