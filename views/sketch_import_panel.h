#pragma once
// The Sketch Import dock: the imported drawing's placement (opacity, scale, shown or hidden), the
// extraction parameters, and the strokes found, each of which the user can flip or drop before
// Apply turns them into folds. The strokes are a pending choice, like the eraser's selection, not
// part of the document; the placement is (edits go out as signals the window turns into commands).

#include <QWidget>

#include "cloth_view.h"
#include "sketch/sketch_image.h"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSlider;

namespace drapery {

class SketchImportPanel : public QWidget {
    Q_OBJECT
public:
    explicit SketchImportPanel(QWidget* parent = nullptr);

    // Shows the document's overlay (without emitting edits).
    void setOverlay(const SketchOverlay& overlay, QSize imageSize);
    // New extraction results replace the pending strokes.
    void setStrokes(const SketchExtraction& extraction);
    void clearStrokes();
    const std::vector<ClothView::OverlayStroke>& strokes() const { return m_strokes; }
    // drop: drop or restore the stroke; otherwise flip its polarity.
    void toggleStroke(int index, bool drop);
    SketchExtractParams params() const;
    void setBusy(bool busy);

    QPushButton* applyButton() const { return m_apply; }
    QPushButton* findButton() const { return m_find; }
    QListWidget* strokeList() const { return m_list; }

signals:
    void placementEdited(const drapery::OverlayPlacement& placement);
    void visibilityEdited(bool visible);
    void strokesChanged();
    void findRequested();
    void applyRequested();
    void removeRequested();

private:
    void rebuildList();
    OverlayPlacement m_placement;
    std::vector<ClothView::OverlayStroke> m_strokes;
    std::vector<InkColour> m_inks;
    std::vector<double> m_lengths;
    QLabel* m_file;
    QLabel* m_summary;
    QCheckBox* m_visible;
    QSlider* m_opacity;
    QDoubleSpinBox* m_scale;
    QDoubleSpinBox* m_threshold;
    QDoubleSpinBox* m_minLength;
    QListWidget* m_list;
    QPushButton* m_find;
    QPushButton* m_flip;
    QPushButton* m_drop;
    QPushButton* m_apply;
    QPushButton* m_remove;
    QPushButton* m_reset;
};

}  // namespace drapery
