#pragma once
// A default model as a complete project: the generated mesh with its pins and bodies.

#include "io/project_io.h"

namespace drapery {

// Throws InvalidInputError for an unknown name (see defaultModelNames()).
ProjectData makeDefaultProject(const std::string& name);

}  // namespace drapery
