#pragma once
// The Simulation dock: the paper's k-value and stretch-rate sliders with a Defaults button, then
// bending, damping, friction, gravity, wind (strength, direction, turbulence), the rest-shape
// choice, the run length and Run / Stop / Step. Bound to a Document: every edit is pushed as a
// command (a slider drag's many edits merge into one step) and the panel follows the document's
// changes. The ranges come from the parameter table (cloth_param_table.h).

#include <QWidget>

#include "project_state.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;

namespace drapery {

class Document;

class SimulationPanel : public QWidget {
    Q_OBJECT
public:
    explicit SimulationPanel(QWidget* parent = nullptr);

    // The panel shows this document's parameters and pushes its edits as commands onto it.
    void setDocument(Document* doc);
    const ClothParams& params() const;
    void setRunning(bool running);
    void setStatus(const QString& text);

    // The k slider maps [0, 1000] to k in [10, 100000] logarithmically.
    static double kFromSlider(int value);
    static int sliderFromK(double k);

signals:
    void runRequested();
    void stopRequested();
    void stepRequested();

private:
    void connectEdits(QPushButton* defaults);
    void edit(const std::function<void(ClothParams&)>& change);
    void show(const ClothParams& p);

    Document* m_doc = nullptr;
    QMetaObject::Connection m_changed, m_replaced;
    QSlider* m_k;
    QDoubleSpinBox* m_kValue;
    QSlider* m_stretch;
    QDoubleSpinBox* m_stretchValue;
    QDoubleSpinBox* m_compression;
    QDoubleSpinBox* m_bend;
    QDoubleSpinBox* m_damping;
    QDoubleSpinBox* m_friction;
    QDoubleSpinBox* m_gravity;
    QDoubleSpinBox* m_windStrength;
    QDoubleSpinBox* m_windAzimuth;
    QDoubleSpinBox* m_windElevation;
    QDoubleSpinBox* m_turbulence;
    QDoubleSpinBox* m_thickness;
    QCheckBox* m_selfCollision;
    QCheckBox* m_restFromStored;
    QLabel* m_restLabel;
    QComboBox* m_units;
    QSpinBox* m_steps;
    QPushButton* m_run;
    QPushButton* m_stop;
    QPushButton* m_step;
    QLabel* m_status;
    bool m_updating = false;
};

}  // namespace drapery
