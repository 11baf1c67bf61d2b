#pragma once
// The default cloth models embedded in the binaries (resources/models/*.drapery, written by
// `drapery-cli generate`), shared by the editor and the CLI.

#include <QStringList>

#include "io/project_io.h"

namespace drapery {

QStringList embeddedModelNames();  // "skirt" first: the default
// Throws InvalidInputError for an unknown name, FileFormatError if the resource is damaged.
ProjectData loadEmbeddedModel(const QString& name);

}  // namespace drapery
