#pragma once
// File → Export Image: the current view as PNG or JPEG at any size up to 8192 pixels on a side
// (PNG optionally transparent), or its fold lines as SVG. The picture is rendered here, on the
// GUI thread, as OpenGL needs; encoding and the atomic write are a job (commands/job.h).

#include <QDialog>
#include <QSize>

#include "job.h"

class QCheckBox;
class QLineEdit;
class QSpinBox;

namespace drapery {

class ClothView;
class Document;

// Throws InvalidInputError for a name that is not .png, .jpg or .svg, a size out of range or a
// failed render, before any job exists.
Job makeImageExportJob(ClothView* view, const Document& doc, const QString& path, const QSize& size,
                       bool transparent);

// One dialog for the whole export: the file first (its type follows its name; Browse picks it),
// then the size, the proportions and the transparency. It opens at the last file exported.
class ExportImageDialog : public QDialog {
    Q_OBJECT
public:
    ExportImageDialog(const QString& path, const QSize& viewSize, QWidget* parent);
    QString path() const;
    QSize imageSize() const;
    bool transparent() const;

private:
    QLineEdit* m_path;
    QSpinBox* m_width;
    QSpinBox* m_height;
    QCheckBox* m_keepAspect;
    QCheckBox* m_transparent;
};

}  // namespace drapery
