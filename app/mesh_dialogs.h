#pragma once
// Dialogs of the Mesh menu: Remesh… and Smooth…. They only collect parameters; the main window
// runs the command.

#include <QDialog>

#include "geometry/remeshing.h"
#include "geometry/smoothing.h"

class QDoubleSpinBox;
class QSpinBox;
class QRadioButton;
class QLabel;
class QComboBox;
class QCheckBox;

namespace drapery {

class ClothMesh;

class RemeshDialog : public QDialog {
    Q_OBJECT
public:
    RemeshDialog(const ClothMesh& mesh, QWidget* parent = nullptr);
    RemeshParams params() const;

private:
    void updateEstimate();
    const ClothMesh& m_mesh;
    QRadioButton* m_byLength;
    QDoubleSpinBox* m_length;
    QSpinBox* m_faces;
    QSpinBox* m_iterations;
    QCheckBox* m_keepCreases;
    QDoubleSpinBox* m_creaseAngle;
    QCheckBox* m_adaptive;
    QLabel* m_estimate;
};

class SmoothDialog : public QDialog {
    Q_OBJECT
public:
    explicit SmoothDialog(QWidget* parent = nullptr);
    SmoothParams params() const;

private:
    QSpinBox* m_iterations;
    QDoubleSpinBox* m_lambda;
    QDoubleSpinBox* m_mu;
    QComboBox* m_weights;
};

}  // namespace drapery
