#pragma once

// The settings dialog: robot and camera, scene, each module's backend, the VLM endpoint (the
// API key shown masked), failure injection and speed, language, where prompts and sessions go.

#include "widgets/consolesettings.h"

#include <QDialog>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace evlm::widgets {

class SettingsDialog : public QDialog {
    Q_OBJECT

public:
    explicit SettingsDialog(const ConsoleSettings& settings, QWidget* parent = nullptr);

    ConsoleSettings settings() const;
    QLineEdit* apiKeyEdit() const { return m_apiKey; }
    QComboBox* plannerBox() const { return m_planner; }
    QComboBox* perceptionBox() const { return m_perception; }
    QComboBox* validatorBox() const { return m_validator; }
    QComboBox* sceneBox() const { return m_scene; }
    QComboBox* robotBox() const { return m_robot; }
    QComboBox* cameraBox() const { return m_camera; }
    QComboBox* detectorBox() const { return m_detector; }
    QLineEdit* detectorUrlEdit() const { return m_detectorUrl; }
    QLineEdit* robotAddressEdit() const { return m_robotAddress; }
    QSpinBox* robotPortOffsetBox() const { return m_robotPortOffset; }
    QComboBox* serverBox() const { return m_server; }
    QLineEdit* urlEdit() const { return m_url; }
    QLineEdit* modelEdit() const { return m_model; }

private:
    void refresh();

    ConsoleSettings m_initial;
    QComboBox* m_robot;
    QLineEdit* m_robotAddress;
    QSpinBox* m_robotPortOffset;
    QSpinBox* m_robotSpeed;
    QCheckBox* m_robotPowerOn;
    QComboBox* m_camera;
    QLineEdit* m_cameraDevice;
    QLineEdit* m_calibrationFile;
    QComboBox* m_perceptionNoise;
    QComboBox* m_detector;
    QLineEdit* m_detectorUrl;
    QLineEdit* m_detectorModel;
    QComboBox* m_detectorGrounding;
    QLineEdit* m_detectorKeyEnv;
    QDoubleSpinBox* m_boxThreshold;
    QDoubleSpinBox* m_textThreshold;
    QComboBox* m_scene;
    QComboBox* m_perception;
    QComboBox* m_planner;
    QComboBox* m_validator;
    QComboBox* m_graphFormat;
    QComboBox* m_server;
    QLineEdit* m_url;
    QLineEdit* m_model;
    QLineEdit* m_apiKey;
    QCheckBox* m_showKey;
    QLineEdit* m_apiKeyEnv;
    QDoubleSpinBox* m_promptPrice;
    QDoubleSpinBox* m_completionPrice;
    QDoubleSpinBox* m_failureRate;
    QComboBox* m_failureProfile;
    QDoubleSpinBox* m_timeScale;
    QSpinBox* m_maxSteps;
    QSpinBox* m_giveUpAfter;
    QComboBox* m_language;
    QLineEdit* m_promptDir;
    QLineEdit* m_sessionDir;
    QLabel* m_status;
};

} // namespace evlm::widgets
