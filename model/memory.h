#pragma once
// Drapery rebuilds whole meshes (snapshots, undo, fold rebuilds) many times a second. With
// glibc's defaults every such buffer above 128 KiB is a fresh mmap, and touching its pages costs
// more than the geometry work (measured: building a fold on the default skirt took 17.4 ms, 4.8 ms
// with the allocator keeping freed memory; see docs/NOTES.md). Call once at start-up.
namespace drapery {
void keepFreedMemoryForReuse();
}
