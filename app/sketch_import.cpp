#include "sketch_import.h"

#include <QFileInfo>

#include "background_jobs.h"
#include "cloth_view.h"
#include "document.h"
#include "errors.h"
#include "fold_commands.h"
#include "settings_commands.h"
#include "sketch/sketch_image.h"
#include "sketch_import_panel.h"
#include "tools/overlay_tool.h"

namespace drapery {

SketchImport::SketchImport(Document* doc, ClothView* view, SketchImportPanel* panel,
                           OverlayTool* tool, BackgroundJobs* jobs, QObject* parent)
    : QObject(parent), m_doc(doc), m_view(view), m_panel(panel), m_jobs(jobs) {
    auto edit = [this](const QString& text, const std::function<void(SketchOverlay&)>& change) {
        if (m_doc->state().overlay.empty()) return;
        SketchOverlay o = m_doc->state().overlay;
        change(o);
        m_doc->undoStack()->push(new SetOverlayCommand(m_doc, text, std::move(o)));
    };
    connect(panel, &SketchImportPanel::placementEdited, this, [edit](const OverlayPlacement& p) {
        edit(tr("Place sketch image"), [&](SketchOverlay& o) { o.placement = p; });
    });
    connect(panel, &SketchImportPanel::visibilityEdited, this, [edit](bool on) {
        edit(on ? tr("Show sketch image") : tr("Hide sketch image"),
             [&](SketchOverlay& o) { o.visible = on; });
    });
    connect(tool, &OverlayTool::strokeClicked, panel, &SketchImportPanel::toggleStroke);
    connect(panel, &SketchImportPanel::strokesChanged, this,
            [this] { m_view->setOverlayStrokes(m_panel->strokes()); });
    connect(panel, &SketchImportPanel::findRequested, this, &SketchImport::findStrokes);
    connect(panel, &SketchImportPanel::applyRequested, this, &SketchImport::apply);
    connect(panel, &SketchImportPanel::removeRequested, this, &SketchImport::removeImage);
    connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & Document::Overlay) sync();
    });
    connect(doc, &Document::replaced, this, [this] {
        m_panel->clearStrokes();
        m_view->setOverlayStrokes({});
        sync();
        if (!m_doc->state().overlay.empty()) emit imported();
    });
}

void SketchImport::sync() {
    const SketchOverlay& o = m_doc->state().overlay;
    m_panel->setOverlay(o, m_view->overlayImageSize());
    if (o.empty()) {
        m_view->setOverlayStrokes({});
        if (m_view->tool() == ToolId::Overlay) m_view->setTool(ToolId::Navigate);
    }
    emit availabilityChanged(!o.empty());
}

bool SketchImport::extract(std::shared_ptr<const std::vector<uint8_t>> bytes, const QString& name) {
    // Decoding and tracing a large photo takes a moment: a job does it while the window goes on.
    const SketchExtractParams params = m_panel->params();
    auto found = std::make_shared<SketchExtraction>();
    Job job;
    job.title = tr("Finding strokes in %1").arg(name);
    job.work = [bytes, params, found](JobControl&) {
        const DecodedSketch d = decodeSketchImage(*bytes, params.maxWorkingSide);
        *found = extractSketchStrokes(d.image, params, d.originalWidth, d.originalHeight);
    };
    job.finish = [this, found, name, image = bytes] {
        if (m_doc->state().overlay.image != image)
            throw InvalidInputError("the sketch image was replaced while its strokes were found");
        m_panel->setStrokes(*found);
        m_view->setOverlayStrokes(m_panel->strokes());
        if (found->strokes.empty())
            throw InvalidInputError(tr("No strokes were found in %1: the page looks empty, or the "
                                       "ink is too faint. Lower the ink threshold and press Find "
                                       "Strokes.")
                                        .arg(name)
                                        .toStdString());
        return JobResult{nullptr, tr("%1 strokes found in %2: place the drawing over the cloth "
                                     "(K), then Apply as Folds")
                                      .arg(found->strokes.size())
                                      .arg(name)};
    };
    job.after = [this](bool) { m_panel->setBusy(false); };
    m_panel->setBusy(true);
    if (m_jobs->start(std::move(job), m_doc)) return true;
    m_panel->setBusy(false);
    return false;
}

bool SketchImport::importImage(const QString& path) {
    const QString name = QFileInfo(path).fileName();
    std::shared_ptr<const std::vector<uint8_t>> bytes;
    try {
        auto data = std::make_shared<std::vector<uint8_t>>(readImageFile(path.toStdString()));
        checkSketchImageHeader(*data);
        bytes = std::move(data);
    } catch (const std::exception& e) {
        emit failed(tr("Cannot import the sketch"),
                    tr("%1: %2").arg(name, QString::fromStdString(e.what())));
        return false;
    }
    SketchOverlay overlay;
    overlay.image = bytes;
    overlay.name = name.toStdString();
    overlay.placement.opacity =
        m_doc->state().overlay.empty() ? 0.5 : m_doc->state().overlay.placement.opacity;
    m_panel->clearStrokes();
    m_view->setOverlayStrokes({});
    m_doc->undoStack()->push(new ReplaceOverlayCommand(m_doc, tr("Import sketch image"), overlay));
    if (m_view->overlayImageSize().isEmpty()) {
        // The header looked right but the pixels do not decode: take the step back.
        m_doc->undoStack()->undo();
        emit failed(tr("Cannot import the sketch"),
                    tr("%1 is damaged or in an unsupported variant").arg(name));
        return false;
    }
    emit imported();
    m_view->setTool(ToolId::Overlay);
    extract(bytes, name);
    return true;
}

bool SketchImport::findStrokes() {
    const SketchOverlay& o = m_doc->state().overlay;
    if (o.empty()) return false;
    return extract(o.image, QString::fromStdString(o.name));
}

bool SketchImport::apply() {
    if (m_view->overlayImageSize().isEmpty()) return false;
    std::vector<ImportStroke> strokes;
    for (const auto& s : m_panel->strokes()) {
        if (s.dropped) continue;
        ImportStroke is;
        is.convex = s.convex;
        for (const auto& p : s.points) {
            const QPointF q = m_view->overlayToView(p);
            is.screen.push_back({q.x(), q.y()});
        }
        strokes.push_back(std::move(is));
    }
    ImportSketchReport report;
    try {
        m_doc->undoStack()->push(
            makeImportSketchCommand(m_doc, strokes, m_view->camera(), m_view->width(),
                                    m_view->height(), m_params ? m_params() : FoldParams{}, &report)
                .release());
    } catch (const std::exception& e) {
        emit failed(tr("Cannot import the sketch"), QString::fromStdString(e.what()));
        return false;
    }
    m_panel->clearStrokes();
    m_view->setOverlayStrokes({});
    QStringList problems;
    for (const std::string& p : report.problems) problems << QString::fromStdString(p);
    QString summary =
        tr("Imported %1 of %2 strokes as folds").arg(report.foldIds.size()).arg(strokes.size());
    if (!problems.empty()) summary += tr("; not used: %1").arg(problems.join("; "));
    emit applied(summary, problems);
    return true;
}

void SketchImport::removeImage() {
    if (m_doc->state().overlay.empty()) return;
    m_doc->undoStack()->push(
        new ReplaceOverlayCommand(m_doc, tr("Remove sketch image"), SketchOverlay{}));
}

}  // namespace drapery
