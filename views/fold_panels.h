#pragma once
// The Folds dock (every fold of the document: polarity, height, profile, editable or baked; select
// to highlight and edit, delete) and the Fold Shape dock (the profile editor with presets, control
// count, height, width and polarity). With no fold selected the shape panel edits the parameters
// of the next fold to be sketched.

#include <QWidget>

#include "folds/fold_builder.h"
#include "project_state.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSpinBox;

namespace drapery {

class ProfileEditor;

class FoldListPanel : public QWidget {
    Q_OBJECT
public:
    explicit FoldListPanel(QWidget* parent = nullptr);
    void setFolds(const std::vector<Fold>& folds);
    int32_t selectedFold() const;  // -1 when none
    void selectFold(int32_t id);
    QListWidget* list() const { return m_list; }

signals:
    void selectionChanged(int32_t id);
    void deleteRequested(int32_t id);

private:
    QListWidget* m_list;
    QPushButton* m_delete;
    bool m_updating = false;
};

class FoldShapePanel : public QWidget {
    Q_OBJECT
public:
    explicit FoldShapePanel(QWidget* parent = nullptr);

    // fold == nullptr: edit the parameters of new folds. scale: the model's default fold height
    // (sets the spin boxes' steps).
    void setTarget(const Fold* fold, double defaultHeight, double defaultWidth);
    int32_t targetFold() const { return m_target; }
    // The parameters new strokes get.
    const FoldParams& sketchParams() const { return m_sketch; }
    ProfileEditor* editor() const { return m_editor; }

signals:
    // A change of the selected fold (mergeKey 0: its own undo step).
    void foldEdited(int32_t id, const drapery::FoldParams& params, int mergeKey);

private:
    void showParams(const FoldParams& p);
    void apply(const FoldParams& p, int mergeKey);
    FoldParams current() const;

    ProfileEditor* m_editor;
    QLabel* m_title;
    QSpinBox* m_count;
    QDoubleSpinBox* m_height;
    QDoubleSpinBox* m_width;
    QComboBox* m_polarity;
    FoldParams m_sketch;
    FoldParams m_shown;
    int32_t m_target = -1;
    bool m_updating = false;
    bool m_sketchHeightChosen = false, m_sketchWidthChosen = false;
};

}  // namespace drapery
