#include "memory.h"

#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#include <unistd.h>

#include <fstream>
#include <string>
#endif

namespace drapery {

void startWithHugePages(char** argv) {
#if defined(__GLIBC__) && defined(__linux__)
    if (std::getenv("DRAPERY_SMALL_PAGES")) return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    const std::string have = tunables ? tunables : "";
    if (have.find("glibc.malloc.hugetlb") != std::string::npos) return;
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    if (!std::getline(mode, line) || line.find("[madvise]") == std::string::npos) return;
    const std::string wanted = (have.empty() ? "" : have + ":") + "glibc.malloc.hugetlb=1";
    if (setenv("GLIBC_TUNABLES", wanted.c_str(), 1) != 0) return;
    execv("/proc/self/exe", argv);
    // Not run again (no /proc, say): carry on as we are, without the tunable in children.
    if (tunables)
        setenv("GLIBC_TUNABLES", tunables, 1);
    else
        unsetenv("GLIBC_TUNABLES");
#else
    (void)argv;
#endif
}

void keepFreedMemoryForReuse() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's upper limit for this setting
    mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
#endif
}

}  // namespace drapery
