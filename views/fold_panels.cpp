#include "fold_panels.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

#include "document.h"
#include "fold_commands.h"
#include "profile_editor.h"

namespace drapery {

namespace {
// Merge keys for spin-box edits: consecutive changes of the same value merge into one step.
constexpr int kHeightMergeKey = -1;
constexpr int kTaperMergeKey = -2;
}  // namespace

FoldListPanel::FoldListPanel(QWidget* parent)
    : QWidget(parent),
      m_list(new QListWidget(this)),
      m_delete(new QPushButton(tr("Delete Fold"), this)) {
    setObjectName("FoldListPanel");
    m_list->setObjectName("FoldList");
    m_delete->setObjectName("DeleteFold");
    m_delete->setEnabled(false);
    m_delete->setToolTip(tr("Remove the selected fold and give back the surface it replaced"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addWidget(m_list);
    layout->addWidget(m_delete);
    // The selection, not the current row: a mouse click makes the row current before it selects
    // it, so the current-row signal came while nothing was selected yet and a clicked fold
    // never reached the shape panel (the arrow keys do both at once).
    connect(m_list, &QListWidget::itemSelectionChanged, this, [this] {
        m_delete->setEnabled(selectedFold() >= 0);
        if (!m_updating) emit selectionChanged(selectedFold());
    });
    connect(m_delete, &QPushButton::clicked, this, &FoldListPanel::deleteSelected);
}

void FoldListPanel::setDocument(Document* doc) {
    disconnect(m_changed);
    disconnect(m_replaced);
    m_doc = doc;
    if (!doc) return;
    m_changed = connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & (Document::Folds | Document::Topology)) setFolds(m_doc->state().folds);
    });
    m_replaced =
        connect(doc, &Document::replaced, this, [this] { setFolds(m_doc->state().folds); });
    setFolds(doc->state().folds);
}

bool FoldListPanel::deleteSelected() {
    const int32_t id = selectedFold();
    if (!m_doc || id < 0) return false;
    try {
        m_doc->undoStack()->push(makeDeleteFoldCommand(m_doc, id).release());
        return true;
    } catch (const std::exception& e) {
        emit failed(tr("Cannot delete the fold"), QString::fromStdString(e.what()));
        return false;
    }
}

void FoldListPanel::setFolds(const std::vector<Fold>& folds) {
    const int32_t keep = selectedFold();
    m_updating = true;
    m_list->clear();
    for (const Fold& f : folds) {
        const QString state = f.editable() ? tr("editable") : tr("baked");
        auto* item = new QListWidgetItem(tr("%1 · %2 · h %3 · %4 · %5")
                                             .arg(f.id)
                                             .arg(f.convex ? tr("convex") : tr("concave"))
                                             .arg(f.height, 0, 'g', 3)
                                             .arg(QString::fromStdString(f.profile.preset))
                                             .arg(state));
        QString tip = tr("Fold %1: width %2, taper %3%")
                          .arg(f.id)
                          .arg(f.width > 0 ? QString::number(f.width, 'g', 3) : tr("mesh density"))
                          .arg(int(std::lround(f.taper * 100)));
        if (f.editable())
            tip += tr("; %1 vertices on its ridge, %2 moved by it")
                       .arg(f.chain.size())
                       .arg(f.band.size());
        else
            tip += tr("; baked by %1: its shape is part of the cloth and can no longer be edited")
                       .arg(f.bakedBy.empty() ? tr("an edit") : QString::fromStdString(f.bakedBy));
        if (!f.strokePressure.empty()) tip += tr("; drawn with pen pressure");
        item->setToolTip(tip);
        item->setData(Qt::UserRole, f.id);
        item->setForeground(f.convex ? QColor(170, 30, 30) : QColor(30, 60, 170));
        m_list->addItem(item);
    }
    m_updating = false;
    selectFold(keep);
    if (selectedFold() != keep) emit selectionChanged(selectedFold());
}

int32_t FoldListPanel::selectedFold() const {
    const auto* item = m_list->currentItem();
    return item && item->isSelected() ? item->data(Qt::UserRole).toInt() : -1;
}

void FoldListPanel::selectFold(int32_t id) {
    const bool was = m_updating;
    m_updating = true;
    m_list->setCurrentRow(-1);
    for (int i = 0; i < m_list->count(); ++i)
        if (m_list->item(i)->data(Qt::UserRole).toInt() == id) m_list->setCurrentRow(i);
    m_updating = was;
    m_delete->setEnabled(selectedFold() >= 0);
}

FoldShapePanel::FoldShapePanel(QWidget* parent)
    : QWidget(parent),
      m_editor(new ProfileEditor(this)),
      m_title(new QLabel(this)),
      m_count(new QSpinBox(this)),
      m_height(new QDoubleSpinBox(this)),
      m_width(new QDoubleSpinBox(this)),
      m_taper(new QSpinBox(this)),
      m_pressureWidth(new QCheckBox(tr("Pen pressure sets the width too"), this)),
      m_polarity(new QComboBox(this)) {
    setObjectName("FoldShapePanel");
    restoreSketchShape();
    m_count->setObjectName("ControlCount");
    m_count->setRange(1, 8);
    m_count->setToolTip(
        tr("Points of the cross-section between the ridge and the base (the paper's n_c)"));
    m_height->setObjectName("FoldHeight");
    m_height->setDecimals(4);
    m_height->setRange(0.0001, 1e4);
    m_width->setObjectName("FoldWidth");
    m_width->setDecimals(4);
    m_width->setRange(0, 1e4);
    m_width->setSpecialValueText(tr("Mesh density"));
    m_width->setToolTip(
        tr("Width across the fold, base to base. The cloth under a fold narrower than eight of "
           "its edges is refined there so the cross-section shows. 'Mesh density': two edges."));
    m_taper->setObjectName("FoldTaper");
    m_taper->setRange(0, 50);
    m_taper->setSuffix(tr(" %"));
    m_taper->setSpecialValueText(tr("Blunt"));
    m_taper->setToolTip(
        tr("Each end of an open fold rises to its full height and width over "
           "this share of the stroke; 0 gives blunt ends"));
    m_pressureWidth->setObjectName("PressureWidth");
    m_pressureWidth->setToolTip(
        tr("With a tablet pen, pressure scales the fold's height; checked, its width as well"));
    m_polarity->setObjectName("Polarity");
    m_polarity->addItems({tr("Convex (lift)"), tr("Concave (push)")});

    auto* presets = new QHBoxLayout;
    for (const char* name : {"triangle", "round", "slim"}) {
        auto* b =
            new QPushButton(QString(name).replace(0, 1, QString(name).left(1).toUpper()), this);
        b->setObjectName(QString("Preset_%1").arg(name));
        presets->addWidget(b);
        const std::string preset = name;
        connect(b, &QPushButton::clicked, this, [this, preset] {
            FoldParams p = current();
            p.profile = profilePreset(preset, m_count->value());
            apply(p, 0);
        });
    }
    auto* form = new QFormLayout;
    form->addRow(tr("Control points"), m_count);
    form->addRow(tr("Height"), m_height);
    form->addRow(tr("Width"), m_width);
    form->addRow(tr("Taper"), m_taper);
    form->addRow(tr("Polarity"), m_polarity);
    form->addRow(m_pressureWidth);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addWidget(m_title);
    layout->addWidget(m_editor, 1);
    layout->addLayout(presets);
    layout->addLayout(form);

    connect(m_editor, &ProfileEditor::profileEdited, this,
            [this](const FoldProfile& profile, int key) {
                FoldParams p = current();
                p.profile = profile;
                apply(p, key);
            });
    connect(m_count, qOverload<int>(&QSpinBox::valueChanged), this, [this](int n) {
        if (m_updating) return;
        FoldParams p = current();
        const std::string preset = p.profile.preset == "custom" ? "triangle" : p.profile.preset;
        p.profile = profilePreset(preset, n);
        apply(p, 0);
    });
    connect(m_height, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double h) {
        if (m_updating) return;
        FoldParams p = current();
        p.height = h;
        apply(p, kHeightMergeKey);
    });
    connect(m_width, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] {
        if (!m_updating) m_widthTyped = true;
    });
    // Only a width typed for the fold now shown: the box also finishes editing when the focus
    // leaves it because another fold (or none) was selected, and its old value went to that one.
    connect(m_width, &QDoubleSpinBox::editingFinished, this, [this] {
        if (m_updating || !m_widthTyped || m_width->value() == m_shown.width) return;
        m_widthTyped = false;
        FoldParams p = current();
        p.width = m_width->value();
        apply(p, 0);
    });
    connect(m_taper, qOverload<int>(&QSpinBox::valueChanged), this, [this](int percent) {
        if (m_updating) return;
        FoldParams p = current();
        p.taper = percent / 100.0;
        apply(p, kTaperMergeKey);
    });
    connect(m_pressureWidth, &QCheckBox::toggled, this, [this](bool on) {
        if (m_updating) return;
        FoldParams p = current();
        p.pressureWidth = on;
        apply(p, 0);
    });
    connect(m_polarity, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
        if (m_updating) return;
        FoldParams p = current();
        p.convex = i == 0;
        apply(p, 0);
    });
    refresh();
}

void FoldShapePanel::setDocument(Document* doc) {
    disconnect(m_changed);
    disconnect(m_replaced);
    m_doc = doc;
    m_target = -1;
    if (doc) {
        m_changed = connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
            if (c & (Document::Folds | Document::Topology)) refresh();
        });
        m_replaced = connect(doc, &Document::replaced, this, [this] {
            m_target = -1;
            refresh();
        });
    }
    refresh();
}

void FoldShapePanel::setTargetFold(int32_t id) {
    m_target = id;
    refresh();
}

FoldParams FoldShapePanel::current() const {
    return m_shown;
}

void FoldShapePanel::refresh() {
    const Fold* fold = nullptr;
    if (m_doc)
        for (const Fold& f : m_doc->state().folds)
            if (f.id == m_target) fold = &f;
    const double defaultHeight = m_doc ? defaultFoldHeight(m_doc->mesh()) : 0.01;
    const double defaultWidth = m_doc ? defaultFoldWidth(m_doc->mesh()) : 0.03;
    m_height->setSingleStep(std::max(1e-4, defaultHeight / 10));
    m_width->setSingleStep(std::max(1e-4, defaultWidth / 10));
    // New folds follow the model's size until the user picks a height or width of their own.
    if (!m_sketchHeightChosen) m_sketch.height = defaultHeight;
    if (!m_sketchWidthChosen) m_sketch.width = defaultWidth;
    if (fold) {
        m_target = fold->id;
        m_title->setText(fold->editable() ? tr("Fold %1").arg(fold->id)
                                          : tr("Fold %1 (baked by %2: no longer editable)")
                                                .arg(fold->id)
                                                .arg(fold->bakedBy.empty()
                                                         ? tr("an edit")
                                                         : QString::fromStdString(fold->bakedBy)));
        m_title->setWordWrap(true);
        showParams(foldParams(*fold));
        setEnabled(fold->editable());
    } else {
        m_target = -1;
        m_title->setText(tr("New folds"));
        showParams(m_sketch);
        setEnabled(true);
    }
}

void FoldShapePanel::showParams(const FoldParams& p) {
    m_updating = true;
    m_shown = p;
    m_widthTyped = false;
    m_editor->setProfile(p.profile);
    m_editor->setConvex(p.convex);
    m_count->setValue(int(p.profile.controls.size()));
    m_height->setValue(p.height);
    m_width->setValue(p.width);
    m_taper->setValue(int(std::lround(p.taper * 100)));
    m_pressureWidth->setChecked(p.pressureWidth);
    m_polarity->setCurrentIndex(p.convex ? 0 : 1);
    m_updating = false;
}

// The shape of new folds is the user's, like a brush: it stays from one session to the next
// (settings "sketch/profile", "sketch/controls", "sketch/convex"); the height and width follow
// each model's size unless chosen.
void FoldShapePanel::saveSketchShape() const {
    QSettings settings;
    settings.setValue("sketch/profile", QString::fromStdString(m_sketch.profile.preset));
    QVariantList controls;
    for (const auto& c : m_sketch.profile.controls) controls << c[0] << c[1];
    settings.setValue("sketch/controls", controls);
    settings.setValue("sketch/convex", m_sketch.convex);
    settings.setValue("sketch/taper", m_sketch.taper);
    settings.setValue("sketch/pressureWidth", m_sketch.pressureWidth);
}

void FoldShapePanel::restoreSketchShape() {
    const QSettings settings;
    m_sketch.profile = profilePreset("triangle", 2);
    m_sketch.convex = settings.value("sketch/convex", true).toBool();
    bool ok = false;
    const double taper = settings.value("sketch/taper", kDefaultFoldTaper).toDouble(&ok);
    m_sketch.taper = ok && taper >= 0 && taper <= 0.5 ? taper : kDefaultFoldTaper;
    m_sketch.pressureWidth = settings.value("sketch/pressureWidth", false).toBool();
    const QVariantList controls = settings.value("sketch/controls").toList();
    std::vector<std::array<double, 2>> points;
    for (int i = 0; i + 1 < controls.size(); i += 2) {
        bool ok1 = false, ok2 = false;
        const double r1 = controls[i].toDouble(&ok1), r2 = controls[i + 1].toDouble(&ok2);
        // A damaged setting gives the default.
        if (!ok1 || !ok2 || !std::isfinite(r1) || !std::isfinite(r2)) return;
        points.push_back({r1, r2});
    }
    if (points.empty() || points.size() > 8) return;
    m_sketch.profile.controls = points;
    m_sketch.profile.preset = settings.value("sketch/profile", "custom").toString().toStdString();
}

void FoldShapePanel::apply(const FoldParams& p, int mergeKey) {
    if (m_target < 0) {
        if (p.height != m_sketch.height) m_sketchHeightChosen = true;
        if (p.width != m_sketch.width) m_sketchWidthChosen = true;
        m_sketch = p;
        showParams(p);
        saveSketchShape();
        return;
    }
    m_shown = p;
    try {
        m_doc->undoStack()->push(makeEditFoldCommand(m_doc, m_target, p, mergeKey).release());
    } catch (const std::exception& e) {
        emit failed(tr("Cannot edit the fold"), QString::fromStdString(e.what()));
        refresh();  // show the fold as it still is
    }
}

}  // namespace drapery
