#pragma once
// The Simulation dock: the paper's k-value and stretch-rate sliders with a Defaults button, then
// bending, damping, friction, gravity, wind (strength, direction, turbulence), the rest-shape
// choice, the run length and Run / Stop / Step. Every edit is reported with paramsEdited; a
// slider drag reports many and the caller's command merges them into one step.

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

class SimulationPanel : public QWidget {
    Q_OBJECT
public:
    explicit SimulationPanel(QWidget* parent = nullptr);

    void setParams(const ClothParams& params);
    const ClothParams& params() const { return m_params; }
    void setRunning(bool running);
    void setStatus(const QString& text);

    // The k slider maps [0, 1000] to k in [10, 100000] logarithmically.
    static double kFromSlider(int value);
    static int sliderFromK(double k);

signals:
    void paramsEdited(const drapery::ClothParams& params);
    void runRequested();
    void stopRequested();
    void stepRequested();

private:
    void edit(const std::function<void(ClothParams&)>& change);
    void show(const ClothParams& p);

    ClothParams m_params;
    QSlider* m_k;
    QLabel* m_kLabel;
    QSlider* m_stretch;
    QLabel* m_stretchLabel;
    QDoubleSpinBox* m_compression;
    QDoubleSpinBox* m_bend;
    QDoubleSpinBox* m_damping;
    QDoubleSpinBox* m_friction;
    QDoubleSpinBox* m_gravity;
    QDoubleSpinBox* m_windStrength;
    QDoubleSpinBox* m_windAzimuth;
    QDoubleSpinBox* m_windElevation;
    QDoubleSpinBox* m_turbulence;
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
