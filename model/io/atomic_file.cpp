#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "errors.h"

namespace drapery {

namespace {

std::string systemReason(int err) {
    return std::strerror(err);
}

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

// A save holds an exclusive flock on its temporary file until the rename; the kernel drops it
// when the process dies. So a temporary file of this target that can be locked belongs to a
// save that crashed (power cut, kill -9), and goes.
void removeStaleTemporaries(const std::filesystem::path& dir, const std::string& name) {
    const std::string prefix = "." + name + ".";
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string entry = it->path().filename().string();
        if (entry.size() != prefix.size() + 6 || entry.compare(0, prefix.size(), prefix) != 0)
            continue;
        const int fd = ::open(it->path().c_str(), O_RDONLY | O_NOFOLLOW);
        if (fd < 0) continue;
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0) ::unlink(it->path().c_str());
        ::close(fd);
    }
}

// Where a save to `path` writes: through symbolic links (as editors do), so the link stays a link
// and its target gets the new content. A dangling link names the file to create.
std::filesystem::path resolveLinks(const std::string& path) {
    namespace fs = std::filesystem;
    fs::path p(path);
    for (int hops = 0;; ++hops) {
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
        if (hops == 40)
            throw FileWriteError("could not save " + path + ": too many levels of symbolic links");
        const fs::path next = fs::read_symlink(p, ec);
        if (ec) throw FileWriteError("could not save " + path + ": " + ec.message());
        p = next.is_absolute() ? next : p.parent_path() / next;
    }
}

// Makes "<path>~" the file now at `path`, without a moment in which no backup exists: the new
// backup is linked (or copied) under a temporary name first and renamed over the old one.
void replaceBackup(const std::filesystem::path& target) {
    namespace fs = std::filesystem;
    const std::string backup = target.string() + "~";
    const std::string part =
        target.parent_path().empty()
            ? "." + target.filename().string() + "~.part"
            : (target.parent_path() / ("." + target.filename().string() + "~.part")).string();
    ::unlink(part.c_str());  // left by a save that died here; the backup itself is intact
    if (::link(target.c_str(), part.c_str()) != 0) {
        std::error_code ec;
        fs::copy_file(target, part, fs::copy_options::overwrite_existing, ec);
        if (ec) return;  // no backup this time; the old one stays
    }
    crashPoint("backup-linked");
    if (::rename(part.c_str(), backup.c_str()) != 0) ::unlink(part.c_str());
}

}  // namespace

void atomicWriteFile(const std::string& requested, std::string_view bytes,
                     const AtomicWriteOptions& options) {
    namespace fs = std::filesystem;
    const fs::path target = resolveLinks(requested);
    const std::string path = target.string();
    fs::path dir = target.parent_path();
    if (dir.empty()) dir = ".";
    removeStaleTemporaries(dir, target.filename().string());
    std::string tmpl = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
    int fd = ::mkstemp(tmpl.data());
    if (fd < 0) {
        throw FileWriteError("could not save " + path + ": " + systemReason(errno) +
                             " (is the folder writable?)");
    }
    const std::string tmp = tmpl;
    ::flock(fd, LOCK_EX);  // see removeStaleTemporaries
    ::fchmod(fd, 0644);
    crashPoint("opened");
    writeAll(fd, bytes, tmp);
    if (::fsync(fd) != 0) {
        int err = errno;
        ::close(fd);
        ::unlink(tmp.c_str());
        throw FileWriteError("could not flush " + path + " to disk: " + systemReason(err));
    }
    crashPoint("written");
    std::error_code ec;
    if (options.keepBackup && fs::is_regular_file(target, ec)) replaceBackup(target);
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        int err = errno;
        ::unlink(tmp.c_str());
        ::close(fd);
        throw FileWriteError("could not replace " + path + ": " + systemReason(err));
    }
    // Closed only now, so the temporary file stayed locked until it had its real name; the data
    // is already on disk (fsync above).
    ::close(fd);
    crashPoint("renamed");
    int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

std::string readWholeFile(const std::string& path, size_t maxBytes) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw FileFormatError(path + ": is a folder, not a file");
    if (!std::filesystem::is_regular_file(path, ec)) throw FileFormatError(path + ": no such file");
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
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext;
}

}  // namespace drapery
