#include "simulation_panel.h"

#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

#include "cloth_param_table.h"
#include "document.h"
#include "mesh/mesh_stats.h"
#include "settings_commands.h"

namespace drapery {

double SimulationPanel::kFromSlider(int v) {
    return std::pow(10.0, 1.0 + 4.0 * v / 1000.0);
}
int SimulationPanel::sliderFromK(double k) {
    return int(
        std::lround(std::clamp((std::log10(std::max(k, 1e-9)) - 1.0) / 4.0, 0.0, 1.0) * 1000));
}

namespace {
// A spin box over a parameter's whole range in the table (an open end one step inside it), with
// the table's explanation as its tooltip.
QDoubleSpinBox* paramSpin(QWidget* parent, const char* key, const char* name, double step,
                          int decimals) {
    const ClothParamSpec& spec = clothParam(key);
    const double tick = std::pow(10.0, -decimals);
    auto* s = new QDoubleSpinBox(parent);
    s->setObjectName(name);
    s->setRange(spec.minOpen ? spec.min + tick : spec.min,
                spec.maxOpen ? spec.max - tick : spec.max);
    s->setSingleStep(step);
    s->setDecimals(decimals);
    QString tip = QObject::tr(spec.tooltip);
    if (*spec.unit) tip += QString(" (%1)").arg(spec.unit);
    s->setToolTip(tip);
    s->setKeyboardTracking(false);
    return s;
}

// A typed field beside a slider: fixed width (its widest value), so its text never resizes the
// dock under the pointer.
void fixWidth(QDoubleSpinBox* s) {
    s->setFixedWidth(s->sizeHint().width());
    s->setButtonSymbols(QAbstractSpinBox::NoButtons);
}

QDoubleSpinBox* spin(QWidget* parent, const char* name, double lo, double hi, double step,
                     int decimals, const QString& tip) {
    auto* s = new QDoubleSpinBox(parent);
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setSingleStep(step);
    s->setDecimals(decimals);
    s->setToolTip(tip);
    s->setKeyboardTracking(false);
    return s;
}
}  // namespace

SimulationPanel::SimulationPanel(QWidget* parent) : QWidget(parent) {
    setObjectName("SimulationPanel");
    m_k = new QSlider(Qt::Horizontal, this);
    m_k->setObjectName("KSlider");
    m_k->setRange(0, 1000);
    m_k->setToolTip(tr("Spring stiffness (k-value): larger is harder to deform"));
    m_kValue = paramSpin(this, "k", "KValue", 10, 1);
    fixWidth(m_kValue);
    m_stretch = new QSlider(Qt::Horizontal, this);
    m_stretch->setObjectName("StretchSlider");
    m_stretch->setRange(0, 500);  // s = 1 + v / 1000
    m_stretch->setToolTip(
        tr("Stretch rate s: no spring grows longer than s times its rest length (Provot)"));
    m_stretchValue = paramSpin(this, "stretchRate", "StretchValue", 0.005, 3);
    fixWidth(m_stretchValue);
    auto* defaults = new QPushButton(tr("Defaults"), this);
    defaults->setObjectName("SpringDefaults");
    m_compression = paramSpin(this, "compressionLimit", "Compression", 0.01, 2);
    m_bend = paramSpin(this, "bend", "Bend", 5, 1);
    m_damping = paramSpin(this, "damping", "Damping", 0.01, 3);
    m_friction = paramSpin(this, "friction", "Friction", 0.05, 2);
    m_gravity = spin(this, "Gravity", 0, 100, 0.5, 2, tr("Downward acceleration, m/s²"));
    m_windStrength = paramSpin(this, "windStrength", "WindStrength", 0.5, 2);
    m_windAzimuth = spin(this, "WindAzimuth", -180, 180, 15, 0,
                         tr("Wind direction around the vertical, degrees (0: +x)"));
    m_windElevation = spin(this, "WindElevation", -90, 90, 15, 0,
                           tr("Wind direction above the horizon, degrees"));
    m_turbulence = paramSpin(this, "turbulence", "Turbulence", 0.05, 2);
    m_thickness = paramSpin(this, "thickness", "Thickness", 0.001, 4);
    m_thickness->setSpecialValueText(tr("Auto (¼ edge)"));
    m_selfCollision = new QCheckBox(tr("Self-collision"), this);
    m_selfCollision->setObjectName("SelfCollision");
    m_selfCollision->setToolTip(
        tr("Keep the cloth from passing through itself (and pull apart where it already does)"));
    m_restFromStored = new QCheckBox(tr("Rest shape from the stored rest mesh"), this);
    m_restFromStored->setObjectName("RestFromStored");
    m_restLabel = new QLabel(this);
    m_restLabel->setWordWrap(true);
    m_units = new QComboBox(this);
    m_units->setObjectName("Units");
    m_units->setToolTip(tr(
        "The unit the mesh is modelled in: the simulation runs in metres, so a mesh in "
        "millimetres hangs as the same cloth in metres would. Guessed from the size on import."));
    for (const LengthUnit& u : lengthUnits())
        m_units->addItem(tr("%1 (%2)").arg(tr(u.name), u.symbol), u.metres);
    m_steps = new QSpinBox(this);
    m_steps->setObjectName("Steps");
    m_steps->setRange(int(clothParam("steps").min), int(clothParam("steps").max));
    m_steps->setToolTip(tr("Frames (1/60 s each) one Run simulates; Stop ends it early"));
    m_run = new QPushButton(tr("Run"), this);
    m_run->setObjectName("Run");
    m_stop = new QPushButton(tr("Stop"), this);
    m_stop->setObjectName("Stop");
    m_step = new QPushButton(tr("Step"), this);
    m_step->setObjectName("Step");
    m_status = new QLabel(this);
    m_status->setObjectName("SimulationStatus");
    m_status->setWordWrap(true);

    auto* kRow = new QHBoxLayout;
    kRow->addWidget(m_k, 1);
    kRow->addWidget(m_kValue);
    auto* sRow = new QHBoxLayout;
    sRow->addWidget(m_stretch, 1);
    sRow->addWidget(m_stretchValue);
    auto* form = new QFormLayout;
    form->addRow(tr("k-value"), kRow);
    form->addRow(tr("Stretch rate"), sRow);
    form->addRow(QString(), defaults);
    form->addRow(tr("Compression limit"), m_compression);
    form->addRow(tr("Bending"), m_bend);
    form->addRow(tr("Damping"), m_damping);
    form->addRow(tr("Friction"), m_friction);
    form->addRow(tr("Gravity"), m_gravity);
    form->addRow(tr("Wind"), m_windStrength);
    form->addRow(tr("Wind azimuth"), m_windAzimuth);
    form->addRow(tr("Wind elevation"), m_windElevation);
    form->addRow(tr("Turbulence"), m_turbulence);
    form->addRow(tr("Thickness"), m_thickness);
    form->addRow(QString(), m_selfCollision);
    form->addRow(tr("Frames per run"), m_steps);
    form->addRow(tr("Mesh units"), m_units);
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(m_run);
    buttons->addWidget(m_stop);
    buttons->addWidget(m_step);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addLayout(form);
    layout->addWidget(m_restFromStored);
    layout->addWidget(m_restLabel);
    layout->addLayout(buttons);
    layout->addWidget(m_status);
    layout->addStretch(1);
    connectEdits(defaults);
    show(ClothParams{});
    setRunning(false);
}

// Every control's change becomes an edit of the document's parameters.
void SimulationPanel::connectEdits(QPushButton* defaults) {
    connect(m_k, &QSlider::valueChanged, this,
            [this](int v) { edit([v](ClothParams& p) { p.k = kFromSlider(v); }); });
    connect(m_stretch, &QSlider::valueChanged, this,
            [this](int v) { edit([v](ClothParams& p) { p.stretchRate = 1.0 + v / 1000.0; }); });
    connect(defaults, &QPushButton::clicked, this, [this] {
        edit([](ClothParams& p) {
            const ClothParams d;
            p.k = d.k;
            p.stretchRate = d.stretchRate;
        });
    });
    auto bindSpin = [this](QDoubleSpinBox* s, std::function<void(ClothParams&, double)> set) {
        connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this, set](double v) { edit([&](ClothParams& p) { set(p, v); }); });
    };
    bindSpin(m_kValue, [](ClothParams& p, double v) { p.k = v; });
    bindSpin(m_stretchValue, [](ClothParams& p, double v) { p.stretchRate = v; });
    bindSpin(m_compression, [](ClothParams& p, double v) { p.compressionLimit = v; });
    bindSpin(m_bend, [](ClothParams& p, double v) { p.bend = v; });
    bindSpin(m_damping, [](ClothParams& p, double v) { p.damping = v; });
    bindSpin(m_friction, [](ClothParams& p, double v) { p.friction = v; });
    bindSpin(m_gravity, [](ClothParams& p, double v) { p.gravity = Vec3(0, -v, 0); });
    bindSpin(m_windStrength, [](ClothParams& p, double v) { p.windStrength = v; });
    auto direction = [this](ClothParams& p) {
        const double az = m_windAzimuth->value() * M_PI / 180,
                     el = m_windElevation->value() * M_PI / 180;
        p.windDirection =
            Vec3(std::cos(el) * std::cos(az), std::sin(el), -std::cos(el) * std::sin(az));
    };
    bindSpin(m_windAzimuth, [direction](ClothParams& p, double) { direction(p); });
    bindSpin(m_windElevation, [direction](ClothParams& p, double) { direction(p); });
    bindSpin(m_turbulence, [](ClothParams& p, double v) { p.turbulence = v; });
    bindSpin(m_thickness, [](ClothParams& p, double v) { p.thickness = v; });
    connect(m_selfCollision, &QCheckBox::toggled, this,
            [this](bool on) { edit([on](ClothParams& p) { p.selfCollision = on; }); });
    connect(m_restFromStored, &QCheckBox::toggled, this,
            [this](bool on) { edit([on](ClothParams& p) { p.restFromStoredMesh = on; }); });
    connect(m_units, qOverload<int>(&QComboBox::activated), this, [this](int index) {
        const double metres = m_units->itemData(index).toDouble();
        edit([metres](ClothParams& p) { p.metresPerUnit = metres; });
    });
    connect(m_steps, qOverload<int>(&QSpinBox::valueChanged), this,
            [this](int v) { edit([v](ClothParams& p) { p.steps = v; }); });
    connect(m_run, &QPushButton::clicked, this, &SimulationPanel::runRequested);
    connect(m_stop, &QPushButton::clicked, this, &SimulationPanel::stopRequested);
    connect(m_step, &QPushButton::clicked, this, &SimulationPanel::stepRequested);
}

void SimulationPanel::edit(const std::function<void(ClothParams&)>& change) {
    if (m_updating || !m_doc) return;
    ClothParams p = m_doc->state().cloth;
    change(p);
    if (p == m_doc->state().cloth) return;
    try {
        // Consecutive edits of one control merge into one step (same step name).
        m_doc->undoStack()->push(
            new SetClothParamsCommand(m_doc, tr("Change simulation settings"), p));
    } catch (const std::exception& e) {
        setStatus(QString::fromStdString(e.what()));
        show(m_doc->state().cloth);
    }
}

void SimulationPanel::setDocument(Document* doc) {
    disconnect(m_changed);
    disconnect(m_replaced);
    m_doc = doc;
    if (!doc) return;
    m_changed = connect(doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & Document::Settings) show(m_doc->state().cloth);
    });
    m_replaced = connect(doc, &Document::replaced, this, [this] { show(m_doc->state().cloth); });
    show(doc->state().cloth);
}

const ClothParams& SimulationPanel::params() const {
    static const ClothParams defaults;
    return m_doc ? m_doc->state().cloth : defaults;
}

void SimulationPanel::show(const ClothParams& p) {
    m_updating = true;
    m_k->setValue(sliderFromK(p.k));
    m_kValue->setValue(p.k);
    m_stretch->setValue(int(std::lround((p.stretchRate - 1.0) * 1000)));
    m_stretchValue->setValue(p.stretchRate);
    m_compression->setValue(p.compressionLimit);
    m_bend->setValue(p.bend);
    m_damping->setValue(p.damping);
    m_friction->setValue(p.friction);
    m_gravity->setValue(-p.gravity[1]);
    m_windStrength->setValue(p.windStrength);
    const Vec3 d = p.windDirection.norm() > 0 ? p.windDirection.normalized() : Vec3(1, 0, 0);
    m_windAzimuth->setValue(std::atan2(-d[2], d[0]) * 180 / M_PI);
    m_windElevation->setValue(std::asin(std::clamp(d[1], -1.0, 1.0)) * 180 / M_PI);
    m_turbulence->setValue(p.turbulence);
    m_thickness->setValue(p.thickness);
    m_selfCollision->setChecked(p.selfCollision);
    m_restFromStored->setChecked(p.restFromStoredMesh);
    m_restLabel->setText(
        p.restFromStoredMesh
            ? tr("Active: rest lengths from the stored rest mesh (sketched folds relax away).")
            : tr("Active: rest lengths from the current mesh (sketched folds keep their shape)."));
    m_steps->setValue(p.steps);
    // The known units (filled once, so a refresh does not close an open list), and a unit from a
    // project that is none of them (feet, say) as one more item.
    const int knownUnits = int(lengthUnits().size());
    while (m_units->count() > knownUnits) m_units->removeItem(m_units->count() - 1);
    if (const LengthUnit* known = findLengthUnit(p.metresPerUnit)) {
        m_units->setCurrentIndex(int(known - lengthUnits().data()));
    } else {
        m_units->addItem(tr("%1 m").arg(p.metresPerUnit, 0, 'g', 6), p.metresPerUnit);
        m_units->setCurrentIndex(m_units->count() - 1);
    }
    m_updating = false;
}

void SimulationPanel::setRunning(bool running) {
    m_run->setEnabled(!running);
    m_step->setEnabled(!running);
    m_stop->setEnabled(running);
    m_restFromStored->setEnabled(!running);
    m_units->setEnabled(!running);  // fixed for a run, as the masses are
}

void SimulationPanel::setStatus(const QString& text) {
    m_status->setText(text);
}

}  // namespace drapery
