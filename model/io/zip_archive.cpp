#include "io/zip_archive.h"

#include <zip.h>

#include <algorithm>

#include "errors.h"

namespace drapery {

std::string encodeZip(const std::vector<ZipEntry>& entries) {
    zip_error_t err;
    zip_error_init(&err);
    zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &err);
    if (!buffer) throw FileWriteError("cannot create the archive in memory");
    zip_source_keep(buffer);
    zip_t* za = zip_open_from_source(buffer, ZIP_TRUNCATE, &err);
    if (!za) {
        zip_source_free(buffer);
        throw FileWriteError("cannot create the archive in memory");
    }
    for (const ZipEntry& e : entries) {
        const std::string& name = e.name;
        zip_source_t* src = zip_source_buffer(za, e.data.data(), e.data.size(), 0);
        if (!src || zip_file_add(za, name.c_str(), src, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) < 0) {
            if (src) zip_source_free(src);
            zip_discard(za);
            zip_source_free(buffer);
            throw FileWriteError("cannot add '" + name + "' to the archive");
        }
        zip_set_file_compression(za, zip_uint64_t(zip_name_locate(za, name.c_str(), 0)),
                                 e.deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, e.deflate ? 1 : 0);
    }
    if (zip_close(za) != 0) {
        zip_discard(za);
        zip_source_free(buffer);
        throw FileWriteError("cannot finish the archive");
    }
    std::string out;
    if (zip_source_open(buffer) == 0) {
        zip_source_seek(buffer, 0, SEEK_END);
        const zip_int64_t size = zip_source_tell(buffer);
        zip_source_seek(buffer, 0, SEEK_SET);
        out.resize(size_t(std::max<zip_int64_t>(size, 0)));
        const zip_int64_t got = zip_source_read(buffer, out.data(), zip_uint64_t(out.size()));
        zip_source_close(buffer);
        if (got != size) out.clear();
    }
    zip_source_free(buffer);
    if (out.empty()) throw FileWriteError("cannot read back the archive");
    return out;
}

}  // namespace drapery
