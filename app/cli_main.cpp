// drapery-cli: the same documents and commands as the editor, without a window.
//
//   drapery-cli VERB INPUT [-o OUTPUT] [options] [--json]
//
// INPUT is a mesh file, a .drapery project, or "default" / "default:NAME" (embedded models).
// Exit status: 0 success, 2 usage error, 3 invalid input or failed operation. Outputs are written
// atomically, so a failure never leaves a partial file.

#include <QApplication>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli.h"
#include "gl_format.h"
#include "memory.h"

namespace {

// render to .svg draws its lines without OpenGL.
bool writesSvg(int argc, char** argv) {
    for (int i = 1; i + 1 < argc; ++i)
        if (std::strcmp(argv[i], "-o") == 0 || std::strcmp(argv[i], "--output") == 0) {
            const std::string out = argv[i + 1];
            return out.size() > 4 && (out.compare(out.size() - 4, 4, ".svg") == 0 ||
                                      out.compare(out.size() - 4, 4, ".SVG") == 0);
        }
    return false;
}

// Whether an argument names a file large enough for huge pages to pay for running again
// (drapery::startWithHugePages, about 0.2 s): 16 MB, some 200,000 faces of OBJ.
bool namesALargeFile(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        std::error_code ec;
        if (std::filesystem::file_size(argv[i], ec) >= (uintmax_t(16) << 20) && !ec) return true;
    }
    return false;
}

}  // namespace

int main(int argc, char** argv) {
    if (namesALargeFile(argc, argv)) drapery::startWithHugePages(argv);
    drapery::keepFreedMemoryForReuse();
    // render draws with OpenGL, which needs a display (X or Wayland; xvfb-run provides one).
    if (argc > 1 && std::strcmp(argv[1], "render") == 0 && !writesSvg(argc, argv)) {
        if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
            std::cerr << "drapery-cli: render needs a display for OpenGL; run it under xvfb-run "
                         "(xvfb-run -a drapery-cli render ...)\n";
            return 3;
        }
        drapery::setDefaultGlFormat();
        // Only the program name: Qt would take our --style for its widget style.
        int qtArgc = 1;
        QApplication app(qtArgc, argv);
        return drapery::runCli(argc, argv);
    }
    return drapery::runCli(argc, argv);
}
