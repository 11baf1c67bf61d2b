#include "default_project.h"

#include "default_models.h"

namespace drapery {

ProjectData makeDefaultProject(const std::string& name) {
    DefaultModel model = makeDefaultModel(name);
    ProjectData data{std::move(model.mesh), {}};
    data.state.colliders = std::move(model.colliders);
    return data;
}

}  // namespace drapery
