#pragma once
// File → Export Image: the current view as PNG or JPEG at any size up to 8192 pixels on a side
// (PNG optionally transparent), its fold lines as SVG, or its layers for painting programs as
// OpenRaster (.ora; optionally also as PNG files in a folder). The pictures are rendered here, on
// the GUI thread, as OpenGL needs; splitting, encoding and the atomic writes are a job
// (commands/job.h).

#include <QDialog>
#include <QSize>

#include "job.h"

class QCheckBox;
class QLineEdit;
class QSpinBox;

namespace drapery {

class ClothView;
class Document;

// Throws InvalidInputError for a name that is not .png, .jpg, .svg or .ora, a size out of range
// or a failed render, before any job exists. layerFolder: with .ora, the layers also as PNG
// files in the folder beside it named after it ("picture.ora": "picture layers").
Job makeImageExportJob(ClothView* view, const Document& doc, const QString& path, const QSize& size,
                       bool transparent, bool layerFolder = false);

// "picture.ora" → "picture layers" beside it.
QString layerFolderFor(const QString& oraPath);

// One dialog for the whole export: the file first (its type follows its name; Browse picks it),
// then the size, the proportions and the transparency. It opens at the last file exported.
class ExportImageDialog : public QDialog {
    Q_OBJECT
public:
    ExportImageDialog(const QString& path, const QSize& viewSize, QWidget* parent);
    QString path() const;
    QSize imageSize() const;
    bool transparent() const;
    bool layerFolder() const;

private:
    QLineEdit* m_path;
    QSpinBox* m_width;
    QSpinBox* m_height;
    QCheckBox* m_keepAspect;
    QCheckBox* m_transparent;
    QCheckBox* m_layerFolder;
};

}  // namespace drapery
