#pragma once
// Zip archives written in memory (libzip): projects (.drapery) and OpenRaster pictures (.ora).

#include <string>
#include <string_view>
#include <vector>

namespace drapery {

struct ZipEntry {
    std::string name;
    std::string_view data;  // must outlive encodeZip
    // Deflated at zlib's fastest level, or stored as is (images are compressed already; an
    // OpenRaster file's first entry, its mimetype, must be stored).
    bool deflate = true;
};

// The archive's bytes, entries in the order given. Throws FileWriteError.
std::string encodeZip(const std::vector<ZipEntry>& entries);

}  // namespace drapery
