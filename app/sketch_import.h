#pragma once
// Importing a drawing (File → Import Sketch Image, the Sketch Import dock and the Place Sketch
// Image tool): the image becomes the document's overlay (one undo step), its strokes are found by
// a background job and shown over the view, the user places the drawing and flips or drops
// strokes, and Apply builds the kept strokes as folds through the current camera (one step).
// The panel's placement and visibility edits become overlay commands here.

#include <QObject>
#include <QStringList>
#include <functional>
#include <memory>
#include <vector>

#include "folds/fold_builder.h"

namespace drapery {

class BackgroundJobs;
class ClothView;
class Document;
class OverlayTool;
class SketchImportPanel;

class SketchImport : public QObject {
    Q_OBJECT
public:
    SketchImport(Document* doc, ClothView* view, SketchImportPanel* panel, OverlayTool* tool,
                 BackgroundJobs* jobs, QObject* parent = nullptr);
    // Where the parameters of the folds Apply builds come from (the Fold Shape panel).
    void setParamsSource(std::function<FoldParams()> source) { m_params = std::move(source); }

    // False, with failed(), for a file that is not a usable image; the document is unchanged.
    bool importImage(const QString& path);
    // Finds the strokes again in the current overlay with the panel's parameters.
    bool findStrokes();
    // Builds the pending, not dropped strokes as folds (one step); false when refused.
    bool apply();
    void removeImage();

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);
    // An image was imported: the dock should show.
    void imported();
    // Apply built folds; problems lists the strokes it could not use.
    void applied(const QString& summary, const QStringList& problems);
    // Whether there is a drawing to place (the Place Sketch Image tool's action).
    void availabilityChanged(bool available);

private:
    void sync();
    bool extract(std::shared_ptr<const std::vector<uint8_t>> bytes, const QString& name);

    Document* m_doc;
    ClothView* m_view;
    SketchImportPanel* m_panel;
    BackgroundJobs* m_jobs;
    std::function<FoldParams()> m_params;
};

}  // namespace drapery
