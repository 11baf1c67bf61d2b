// drapery-modelgen OUTDIR: writes every default model as OUTDIR/NAME.drapery. The build runs it
// to produce the models it embeds, so the embedded files always match their generator.

#include <exception>
#include <iostream>

#include "default_models.h"
#include "default_project.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: drapery-modelgen OUTDIR\n";
        return 2;
    }
    try {
        for (const auto& name : drapery::defaultModelNames()) {
            const auto data = drapery::makeDefaultProject(name);
            drapery::saveProject(std::string(argv[1]) + "/" + name + ".drapery", data.mesh,
                                 data.state);
        }
    } catch (const std::exception& e) {
        std::cerr << "drapery-modelgen: " << e.what() << "\n";
        return 3;
    }
    return 0;
}
