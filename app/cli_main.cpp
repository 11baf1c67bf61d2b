// drapery-cli: the same documents and commands as the editor, without a window.
//
//   drapery-cli VERB INPUT [-o OUTPUT] [options] [--json]
//
// INPUT is a mesh file, a .drapery project, or "default" / "default:NAME" (embedded models).
// Exit status: 0 success, 2 usage error, 3 invalid input or failed operation. Outputs are written
// atomically, so a failure never leaves a partial file.

#include "cli.h"
#include "gl_format.h"
#include "memory.h"

#include <QApplication>

#include <cstdlib>
#include <cstring>
#include <iostream>

int main(int argc, char** argv) {
    drapery::keepFreedMemoryForReuse();
    // render draws with OpenGL, which needs a display (X or Wayland; xvfb-run provides one).
    if (argc > 1 && std::strcmp(argv[1], "render") == 0) {
        if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
            std::cerr << "drapery-cli: render needs a display for OpenGL; run it under xvfb-run "
                         "(xvfb-run -a drapery-cli render ...)\n";
            return 3;
        }
        drapery::setDefaultGlFormat();
        QApplication app(argc, argv);
        return drapery::runCli(argc, argv);
    }
    return drapery::runCli(argc, argv);
}
