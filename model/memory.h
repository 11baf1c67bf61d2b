#pragma once
// Drapery rebuilds whole meshes (snapshots, undo, fold rebuilds) many times a second. With
// glibc's defaults every such buffer above 128 KiB is a fresh mmap, and touching its pages costs
// more than the geometry work (measured: building a fold on the default skirt took 17.4 ms, 4.8 ms
// with the allocator keeping freed memory; see docs/NOTES.md). Call once at start-up.
namespace drapery {
void keepFreedMemoryForReuse();

// Where the kernel gives transparent huge pages only on request (the "madvise" mode, Debian's
// default), glibc asks for them only when the tunable glibc.malloc.hugetlb is set before the
// process starts. Without them a cold process touching a large mesh spends half its time in 4 KiB
// page faults (reading a 2-million-face OBJ: 3.2 s, 1.5 s with them; docs/NOTES.md). So the
// programs call this first thing in main: it runs the program again, once, with the tunable set
// (the same arguments and environment otherwise), and returns at once where that is not needed
// or cannot be done: the tunable already set, huge pages "always" or "never", not glibc on
// Linux, or DRAPERY_SMALL_PAGES=1 in the environment (to opt out).
void startWithHugePages(char** argv);
}  // namespace drapery
