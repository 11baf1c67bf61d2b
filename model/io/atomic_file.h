#pragma once
// Atomic file replacement: write a temporary file beside the target, flush it to disk, rename it
// over the target and flush the directory, so a crash at any point leaves either the old file or
// the complete new one. POSIX only; no Qt, so the CLI and the algorithm tests share it.

#include <string>
#include <string_view>

namespace drapery {

struct AtomicWriteOptions {
    // Keep the previous version as "<path>~" (a hard link, so it costs no copy). The old backup
    // is replaced by a rename, so one exists at every instant of the save.
    bool keepBackup = false;
};

// A symbolic link at `path` is written through: its target gets the content (and the backup
// sits beside the target). Throws FileWriteError with the system's reason (read-only folder, disk
// full, ...); on failure the target is untouched and the temporary file removed.
void atomicWriteFile(const std::string& path, std::string_view bytes,
                     const AtomicWriteOptions& options = {});

// Reads a whole file. Throws FileFormatError if it cannot be opened or is larger than maxBytes.
std::string readWholeFile(const std::string& path, size_t maxBytes);

// The lower-case extension with its dot (".obj"), or "" when there is none.
std::string lowerExtension(const std::string& path);

}  // namespace drapery
