#include "image_export.h"

#include <QBuffer>
#include <QCheckBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QImage>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <algorithm>
#include <cmath>

#include "cloth_view.h"
#include "document.h"
#include "errors.h"
#include "geometry/line_art.h"
#include "io/atomic_file.h"
#include "io/open_raster.h"

namespace drapery {

namespace {
constexpr int kMaxSide = 8192, kMinDialogSide = 16;
}  // namespace

QString layerFolderFor(const QString& oraPath) {
    const QFileInfo info(oraPath);
    return info.dir().filePath(info.completeBaseName() + " layers");
}

Job makeImageExportJob(ClothView* view, const Document& doc, const QString& path, const QSize& size,
                       bool transparent, bool layerFolder) {
    const QString ext = QFileInfo(path).suffix().toLower();
    if (ext != "png" && ext != "jpg" && ext != "jpeg" && ext != "svg" && ext != "ora")
        throw InvalidInputError("choose a .png, .jpg, .svg or .ora file name");
    if (size.width() < 1 || size.height() < 1 || size.width() > kMaxSide ||
        size.height() > kMaxSide)
        throw InvalidInputError("an image is 1 to 8192 pixels on a side");
    const std::string target = path.toStdString();
    const QString name = QFileInfo(path).fileName();
    auto summary = std::make_shared<QString>();
    Job job;
    job.title = QObject::tr("Exporting %1").arg(name);
    job.cancellable = false;
    // The pictures are drawn here, on the GUI thread (OpenGL's): seconds at 8K in software GL.
    struct Busy {
        Busy() { QGuiApplication::setOverrideCursor(Qt::WaitCursor); }
        ~Busy() { QGuiApplication::restoreOverrideCursor(); }
    } const busy;
    if (ext == "ora") {
        auto renders = std::make_shared<LayerRenders>(view->renderLayerPictures(size));
        const std::string folder = layerFolder ? layerFolderFor(path).toStdString() : "";
        job.work = [renders, target, folder, summary, name](JobControl&) {
            const size_t n = writeLayers(std::move(*renders), target, folder);
            *summary =
                QObject::tr("Exported %1 (%2 layers%3)")
                    .arg(name)
                    .arg(n)
                    .arg(folder.empty() ? QString() : QObject::tr(", and each as a PNG file"));
        };
    } else if (ext == "svg") {
        // The line-art layer (outlines, creases, fold ridges by polarity) as vectors to trace.
        const LineArtParams params = lineArtParams(doc.state().render);
        job.work = [mesh = doc.mesh(), folds = doc.state().folds, camera = view->camera(), size,
                    params, target, summary, name](JobControl&) {
            const auto paths =
                visibleLineArt(mesh, folds, camera, size.width(), size.height(), params);
            atomicWriteFile(target, lineArtSvg(paths, size.width(), size.height()));
            *summary =
                QObject::tr("Exported the fold lines to %1 (%2 paths)").arg(name).arg(paths.size());
        };
    } else {
        const QImage image = view->renderImage(size, transparent && ext == "png");
        job.work = [image, png = ext == "png", target](JobControl&) {
            QByteArray bytes;
            QBuffer buffer(&bytes);
            buffer.open(QIODevice::WriteOnly);
            if (!image.save(&buffer, png ? "PNG" : "JPEG", png ? -1 : 92))
                throw FileWriteError("the image could not be encoded");
            atomicWriteFile(target, bytes.toStdString());
        };
        *summary =
            QObject::tr("Exported %1 (%2 x %3)").arg(name).arg(size.width()).arg(size.height());
    }
    job.finish = [summary] { return JobResult{nullptr, *summary}; };
    return job;
}

ExportImageDialog::ExportImageDialog(const QString& path, const QSize& viewSize, QWidget* parent)
    : QDialog(parent),
      m_path(new QLineEdit(path, this)),
      m_width(new QSpinBox(this)),
      m_height(new QSpinBox(this)),
      m_keepAspect(new QCheckBox(tr("Keep the view's proportions"), this)),
      m_transparent(new QCheckBox(tr("Transparent background (PNG)"), this)),
      m_layerFolder(
          new QCheckBox(tr("Each layer also as a PNG file, in a folder (OpenRaster)"), this)) {
    setWindowTitle(tr("Export Image"));
    m_path->setObjectName("ExportPath");
    m_path->setMinimumWidth(360);
    auto* browse = new QPushButton(tr("Browse…"), this);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString chosen = QFileDialog::getSaveFileName(
            this, tr("Export image"), m_path->text(),
            tr("PNG image (*.png);;JPEG image (*.jpg *.jpeg);;SVG fold lines (*.svg);;"
               "OpenRaster layers for painting programs (*.ora)"));
        if (!chosen.isEmpty()) m_path->setText(chosen);
    });
    for (QSpinBox* s : {m_width, m_height}) s->setRange(kMinDialogSide, kMaxSide);
    m_width->setValue(std::min(kMaxSide, viewSize.width() * 2));
    m_height->setValue(std::min(kMaxSide, viewSize.height() * 2));
    m_keepAspect->setChecked(true);
    const double aspect = double(viewSize.width()) / std::max(1, viewSize.height());
    connect(m_width, qOverload<int>(&QSpinBox::valueChanged), this, [this, aspect](int w) {
        if (!m_keepAspect->isChecked()) return;
        const QSignalBlocker block(m_height);
        m_height->setValue(std::clamp(int(std::lround(w / aspect)), kMinDialogSide, kMaxSide));
    });
    connect(m_height, qOverload<int>(&QSpinBox::valueChanged), this, [this, aspect](int h) {
        if (!m_keepAspect->isChecked()) return;
        const QSignalBlocker block(m_width);
        m_width->setValue(std::clamp(int(std::lround(h * aspect)), kMinDialogSide, kMaxSide));
    });
    auto* file = new QHBoxLayout;
    file->addWidget(m_path, 1);
    file->addWidget(browse);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* form = new QFormLayout(this);
    form->addRow(tr("File"), file);
    form->addRow(tr("Width"), m_width);
    form->addRow(tr("Height"), m_height);
    form->addRow(m_keepAspect);
    form->addRow(m_transparent);
    m_layerFolder->setObjectName("ExportLayerFolder");
    form->addRow(m_layerFolder);
    // Each option applies to one kind of file.
    const auto follow = [this] {
        const QString ext = QFileInfo(m_path->text().trimmed()).suffix().toLower();
        m_transparent->setEnabled(ext.isEmpty() || ext == "png");
        m_layerFolder->setEnabled(ext == "ora");
    };
    connect(m_path, &QLineEdit::textChanged, this, follow);
    follow();
    form->addRow(buttons);
}

QString ExportImageDialog::path() const {
    QString p = m_path->text().trimmed();
    if (!p.isEmpty() && QFileInfo(p).suffix().isEmpty()) p += ".png";
    return p;
}

QSize ExportImageDialog::imageSize() const {
    return {m_width->value(), m_height->value()};
}

bool ExportImageDialog::transparent() const {
    return m_transparent->isChecked() && m_transparent->isEnabled();
}

bool ExportImageDialog::layerFolder() const {
    return m_layerFolder->isChecked() && m_layerFolder->isEnabled();
}

}  // namespace drapery
