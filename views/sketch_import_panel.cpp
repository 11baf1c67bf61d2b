#include "sketch_import_panel.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>

namespace drapery {

SketchImportPanel::SketchImportPanel(QWidget* parent)
    : QWidget(parent),
      m_file(new QLabel(this)),
      m_summary(new QLabel(this)),
      m_visible(new QCheckBox(tr("Show drawing"), this)),
      m_opacity(new QSlider(Qt::Horizontal, this)),
      m_scale(new QDoubleSpinBox(this)),
      m_threshold(new QDoubleSpinBox(this)),
      m_minLength(new QDoubleSpinBox(this)),
      m_list(new QListWidget(this)),
      m_find(new QPushButton(tr("Find Strokes"), this)),
      m_flip(new QPushButton(tr("Flip"), this)),
      m_drop(new QPushButton(tr("Drop / Restore"), this)),
      m_apply(new QPushButton(tr("Apply as Folds"), this)),
      m_remove(new QPushButton(tr("Remove Drawing"), this)),
      m_reset(new QPushButton(tr("Reset Placement"), this)) {
    setObjectName("SketchImportPanel");
    m_file->setWordWrap(true);
    m_summary->setWordWrap(true);
    m_opacity->setRange(0, 100);
    m_opacity->setObjectName("OverlayOpacity");
    m_scale->setRange(0.01, 100);
    m_scale->setDecimals(3);
    m_scale->setSingleStep(0.02);
    m_scale->setObjectName("OverlayScale");
    const SketchExtractParams defaults;
    m_threshold->setRange(0.01, 0.95);
    m_threshold->setDecimals(2);
    m_threshold->setSingleStep(0.01);
    m_threshold->setValue(defaults.threshold);
    m_threshold->setToolTip(
        tr("Least ink darkness counted as a stroke (0–1); lower it for faint pencil"));
    m_minLength->setRange(0, 50);
    m_minLength->setDecimals(1);
    m_minLength->setSuffix(tr(" %"));
    m_minLength->setValue(defaults.minStrokeLength * 100);
    m_minLength->setToolTip(
        tr("Strokes shorter than this share of the image diagonal are ignored"));
    m_list->setObjectName("SketchStrokes");
    m_list->setToolTip(
        tr("Click a stroke in the view (Overlay tool) to flip it; right click drops it"));
    m_apply->setObjectName("ApplySketch");
    m_apply->setDefault(true);

    auto* form = new QFormLayout;
    form->addRow(m_visible);
    form->addRow(tr("Opacity"), m_opacity);
    form->addRow(tr("Scale"), m_scale);
    form->addRow(m_reset);
    form->addRow(tr("Ink threshold"), m_threshold);
    form->addRow(tr("Shortest stroke"), m_minLength);
    auto* strokeButtons = new QHBoxLayout;
    strokeButtons->addWidget(m_flip);
    strokeButtons->addWidget(m_drop);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(m_file);
    layout->addLayout(form);
    layout->addWidget(m_find);
    layout->addWidget(m_summary);
    layout->addWidget(m_list, 1);
    layout->addLayout(strokeButtons);
    layout->addWidget(m_apply);
    layout->addWidget(m_remove);

    connect(m_visible, &QCheckBox::toggled, this, &SketchImportPanel::visibilityEdited);
    connect(m_opacity, &QSlider::valueChanged, this, [this](int v) {
        m_placement.opacity = v / 100.0;
        emit placementEdited(m_placement);
    });
    connect(m_scale, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        m_placement.scale = v;
        emit placementEdited(m_placement);
    });
    connect(m_reset, &QPushButton::clicked, this, [this] {
        OverlayPlacement p;
        p.opacity = m_placement.opacity;
        emit placementEdited(p);
    });
    connect(m_find, &QPushButton::clicked, this, &SketchImportPanel::findRequested);
    connect(m_apply, &QPushButton::clicked, this, &SketchImportPanel::applyRequested);
    connect(m_remove, &QPushButton::clicked, this, &SketchImportPanel::removeRequested);
    connect(m_flip, &QPushButton::clicked, this, [this] {
        if (m_list->currentRow() >= 0) toggleStroke(m_list->currentRow(), false);
    });
    connect(m_drop, &QPushButton::clicked, this, [this] {
        if (m_list->currentRow() >= 0) toggleStroke(m_list->currentRow(), true);
    });
    connect(m_list, &QListWidget::itemDoubleClicked, this,
            [this](QListWidgetItem* item) { toggleStroke(m_list->row(item), false); });
    setOverlay({}, {});
}

void SketchImportPanel::setOverlay(const SketchOverlay& overlay, QSize imageSize) {
    m_placement = overlay.placement;
    const QSignalBlocker b1(m_visible), b2(m_opacity), b3(m_scale);
    m_visible->setChecked(overlay.visible);
    m_opacity->setValue(int(std::lround(overlay.placement.opacity * 100)));
    m_scale->setValue(overlay.placement.scale);
    const bool has = !overlay.empty();
    if (!has)
        m_file->setText(
            tr("No drawing. File → Import Sketch Image… brings in a scan or photo of folds "
               "drawn in red (convex), blue (concave) or pencil."));
    else if (imageSize.isEmpty())
        m_file->setText(tr("%1 cannot be decoded").arg(QString::fromStdString(overlay.name)));
    else
        m_file->setText(tr("%1 · %2 × %3 pixels")
                            .arg(QString::fromStdString(overlay.name))
                            .arg(imageSize.width())
                            .arg(imageSize.height()));
    for (QWidget* w : std::initializer_list<QWidget*>{m_visible, m_opacity, m_scale, m_reset,
                                                      m_threshold, m_minLength, m_find, m_remove})
        w->setEnabled(has);
    if (!has) clearStrokes();
}

void SketchImportPanel::setStrokes(const SketchExtraction& ex) {
    m_strokes.clear();
    m_inks.clear();
    m_lengths.clear();
    for (const SketchStroke& s : ex.strokes) {
        m_strokes.push_back({s.points, s.convex, false});
        m_inks.push_back(s.ink);
        m_lengths.push_back(s.length);
    }
    rebuildList();
}

void SketchImportPanel::clearStrokes() {
    m_strokes.clear();
    m_inks.clear();
    m_lengths.clear();
    rebuildList();
}

void SketchImportPanel::toggleStroke(int index, bool drop) {
    if (index < 0 || index >= int(m_strokes.size())) return;
    auto& s = m_strokes[size_t(index)];
    if (drop)
        s.dropped = !s.dropped;
    else
        s.convex = !s.convex;
    rebuildList();
    m_list->setCurrentRow(index);
    emit strokesChanged();
}

SketchExtractParams SketchImportPanel::params() const {
    SketchExtractParams p;
    p.threshold = m_threshold->value();
    p.minStrokeLength = m_minLength->value() / 100.0;
    return p;
}

void SketchImportPanel::setBusy(bool busy) {
    m_find->setEnabled(!busy);
    m_apply->setEnabled(!busy && !m_strokes.empty());
}

void SketchImportPanel::rebuildList() {
    const int row = m_list->currentRow();
    m_list->clear();
    int used = 0, concave = 0;
    for (size_t i = 0; i < m_strokes.size(); ++i) {
        const auto& s = m_strokes[i];
        const QString ink = m_inks[i] == InkColour::Red    ? tr("red")
                            : m_inks[i] == InkColour::Blue ? tr("blue")
                                                           : tr("dark");
        auto* item = new QListWidgetItem(tr("%1. %2 · %3 ink · %4 px%5")
                                             .arg(i + 1)
                                             .arg(s.convex ? tr("convex") : tr("concave"))
                                             .arg(ink)
                                             .arg(std::lround(m_lengths[i]))
                                             .arg(s.dropped ? tr(" · dropped") : QString()),
                                         m_list);
        item->setForeground(s.dropped  ? QColor(120, 120, 120)
                            : s.convex ? QColor(190, 20, 20)
                                       : QColor(20, 60, 200));
        if (!s.dropped) {
            ++used;
            concave += s.convex ? 0 : 1;
        }
    }
    if (row >= 0 && row < m_list->count()) m_list->setCurrentRow(row);
    m_summary->setText(m_strokes.empty()
                           ? QString()
                           : tr("%1 strokes found; %2 to apply (%3 convex, %4 concave)")
                                 .arg(m_strokes.size())
                                 .arg(used)
                                 .arg(used - concave)
                                 .arg(concave));
    m_apply->setEnabled(used > 0);
    m_flip->setEnabled(!m_strokes.empty());
    m_drop->setEnabled(!m_strokes.empty());
}

}  // namespace drapery
