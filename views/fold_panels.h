#pragma once
// The Folds dock (every fold of the document: polarity, height, profile, editable or baked; select
// to highlight and edit, delete) and the Fold Shape dock (the profile editor with presets, control
// count, height, width and polarity). With no fold selected the shape panel edits the parameters
// of the next fold to be sketched.

#include <QWidget>

#include "folds/fold_builder.h"
#include "project_state.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSpinBox;

namespace drapery {

class Document;
class ProfileEditor;

class FoldListPanel : public QWidget {
    Q_OBJECT
public:
    explicit FoldListPanel(QWidget* parent = nullptr);
    // The panel lists this document's folds, following its changes.
    void setDocument(Document* doc);
    void setFolds(const std::vector<Fold>& folds);
    // Deletes the selected fold (one undo step); false when none is selected or it is refused.
    bool deleteSelected();
    int32_t selectedFold() const;  // -1 when none
    void selectFold(int32_t id);
    QListWidget* list() const { return m_list; }

signals:
    void selectionChanged(int32_t id);
    void failed(const QString& title, const QString& message);

private:
    Document* m_doc = nullptr;
    QMetaObject::Connection m_changed, m_replaced;
    QListWidget* m_list;
    QPushButton* m_delete;
    bool m_updating = false;
};

class FoldShapePanel : public QWidget {
    Q_OBJECT
public:
    explicit FoldShapePanel(QWidget* parent = nullptr);

    // Edits of a selected fold are pushed onto this document as commands; the panel follows its
    // changes.
    void setDocument(Document* doc);
    // The fold to edit (-1: the parameters of new folds).
    void setTargetFold(int32_t id);
    int32_t targetFold() const { return m_target; }
    // The parameters new strokes get.
    const FoldParams& sketchParams() const { return m_sketch; }
    ProfileEditor* editor() const { return m_editor; }

signals:
    void failed(const QString& title, const QString& message);

private:
    void refresh();
    void saveSketchShape() const;
    void restoreSketchShape();
    void showParams(const FoldParams& p);
    void apply(const FoldParams& p, int mergeKey);
    FoldParams current() const;

    Document* m_doc = nullptr;
    QMetaObject::Connection m_changed, m_replaced;
    ProfileEditor* m_editor;
    QLabel* m_title;
    QSpinBox* m_count;
    QDoubleSpinBox* m_height;
    QDoubleSpinBox* m_width;
    QSpinBox* m_taper;
    QCheckBox* m_pressureWidth;
    QComboBox* m_polarity;
    FoldParams m_sketch;
    FoldParams m_shown;
    int32_t m_target = -1;
    bool m_updating = false;
    bool m_sketchHeightChosen = false, m_sketchWidthChosen = false;
    bool m_widthTyped = false;  // the width box holds an edit not yet applied
};

}  // namespace drapery
