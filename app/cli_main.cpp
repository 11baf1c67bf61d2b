// drapery-cli: the same documents and commands as the editor, without a window.
//
//   drapery-cli VERB INPUT [-o OUTPUT] [options] [--json]
//
// INPUT is a mesh file, a .drapery project, or "default" / "default:NAME" (embedded models).
// Exit status: 0 success, 2 usage error, 3 invalid input or failed operation. Outputs are written
// atomically, so a failure never leaves a partial file.

#include "cli.h"
#include "memory.h"

int main(int argc, char** argv) {
    drapery::keepFreedMemoryForReuse();
    return drapery::runCli(argc, argv);
}
