#include "embedded_models.h"

#include <QFile>

#include "errors.h"

namespace drapery {

QStringList embeddedModelNames() {
    return {"skirt", "curtain"};
}

ProjectData loadEmbeddedModel(const QString& name) {
    if (!embeddedModelNames().contains(name))
        throw InvalidInputError("unknown default model '" + name.toStdString() +
                                "' (choose skirt or curtain)");
    QFile file(":/models/" + name + ".drapery");
    if (!file.open(QIODevice::ReadOnly))
        throw FileFormatError("the embedded model '" + name.toStdString() + "' is missing");
    const QByteArray bytes = file.readAll();
    return decodeProject(std::string_view(bytes.constData(), size_t(bytes.size())),
                         "embedded model " + name.toStdString());
}

}  // namespace drapery
