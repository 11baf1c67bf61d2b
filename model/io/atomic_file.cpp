#include "io/atomic_file.h"

#include "errors.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

namespace drapery {

namespace {

std::string systemReason(int err) { return std::strerror(err); }

// Hook for the crash-safety test: when DRAPERY_SAVE_CRASH_AT names a stage, the process dies
// there with SIGKILL semantics (_exit without cleanup), as a power cut would.
void crashPoint(const char* stage) {
    static const char* target = std::getenv("DRAPERY_SAVE_CRASH_AT");
    if (target && std::strcmp(target, stage) == 0) _exit(137);
}

void writeAll(int fd, std::string_view bytes, const std::string& tmp) {
    size_t done = 0;
    while (done < bytes.size()) {
        const size_t chunk = std::min<size_t>(bytes.size() - done, 1 << 20);
        ssize_t n = ::write(fd, bytes.data() + done, chunk);
        if (n < 0) {
            if (errno == EINTR) continue;
            int err = errno;
            ::close(fd);
            ::unlink(tmp.c_str());
            throw FileWriteError("could not write " + tmp + ": " + systemReason(err));
        }
        done += size_t(n);
        if (done > bytes.size() / 2) crashPoint("half-written");
    }
}

}  // namespace

void atomicWriteFile(const std::string& path, std::string_view bytes,
                     const AtomicWriteOptions& options) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    fs::path dir = target.parent_path();
    if (dir.empty()) dir = ".";
    std::string tmpl = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
    int fd = ::mkstemp(tmpl.data());
    if (fd < 0) {
        throw FileWriteError("could not save " + path + ": " + systemReason(errno) +
                             " (is the folder writable?)");
    }
    const std::string tmp = tmpl;
    ::fchmod(fd, 0644);
    crashPoint("opened");
    writeAll(fd, bytes, tmp);
    if (::fsync(fd) != 0) {
        int err = errno;
        ::close(fd);
        ::unlink(tmp.c_str());
        throw FileWriteError("could not flush " + path + " to disk: " + systemReason(err));
    }
    if (::close(fd) != 0) {
        int err = errno;
        ::unlink(tmp.c_str());
        throw FileWriteError("could not save " + path + ": " + systemReason(err));
    }
    crashPoint("written");
    if (options.keepBackup && fs::exists(target)) {
        const std::string backup = path + "~";
        ::unlink(backup.c_str());
        if (::link(path.c_str(), backup.c_str()) != 0) {
            std::error_code ec;
            fs::copy_file(target, backup, fs::copy_options::overwrite_existing, ec);
        }
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        int err = errno;
        ::unlink(tmp.c_str());
        throw FileWriteError("could not replace " + path + ": " + systemReason(err));
    }
    crashPoint("renamed");
    int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

std::string readWholeFile(const std::string& path, size_t maxBytes) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw FileFormatError(path + ": no such file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw FileFormatError(path + ": cannot read (" + ec.message() + ")");
    if (size > maxBytes)
        throw FileFormatError(path + ": file is too large (" + std::to_string(size) + " bytes)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileFormatError(path + ": cannot open for reading");
    std::string bytes(size, '\0');
    in.read(bytes.data(), std::streamsize(size));
    if (size_t(in.gcount()) != size) throw FileFormatError(path + ": read failed");
    return bytes;
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

}  // namespace drapery
