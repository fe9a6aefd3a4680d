#include "widgets/settingsdialog.h"

#include "engine/knowledgebase.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTabWidget>
#include <QVBoxLayout>

#include <cmath>

namespace evlm::widgets {

namespace {

QString q(std::string_view s) {
    return QString::fromStdString(std::string(s));
}

QWidget* withBrowse(QLineEdit* edit, QWidget* parent, bool directory) {
    auto* box = new QWidget(parent);
    auto* row = new QHBoxLayout(box);
    row->setContentsMargins(0, 0, 0, 0);
    auto* browse = new QPushButton(QObject::tr("Browse…"), box);
    row->addWidget(edit, 1);
    row->addWidget(browse);
    QObject::connect(browse, &QPushButton::clicked, box, [edit, box, directory] {
        const QString path = directory
                                 ? QFileDialog::getExistingDirectory(box, QString(), edit->text())
                                 : QFileDialog::getOpenFileName(box, QString(), edit->text(),
                                                                QObject::tr("Scenes (*.json)"));
        if (!path.isEmpty()) {
            edit->setText(path);
        }
    });
    return box;
}

} // namespace

SettingsDialog::SettingsDialog(const ConsoleSettings& s, QWidget* parent)
    : QDialog(parent)
    , m_initial(s) {
    setObjectName(QStringLiteral("settingsDialog"));
    setWindowTitle(tr("Settings"));
    auto* layout = new QVBoxLayout(this);
    auto* tabs = new QTabWidget;
    layout->addWidget(tabs);

    // Robot, camera and scene.
    auto* world = new QWidget;
    auto* wf = new QFormLayout(world);
    m_robot = new QComboBox;
    m_robot->addItem(tr("Simulated UR5 with Robotiq 2F-85"), QStringLiteral("sim"));
    m_robot->addItem(tr("UR5 (CB3 or e-Series) with Robotiq 2F-85 at an address"),
                     QStringLiteral("ur"));
    m_robotAddress = new QLineEdit(q(s.rig.robotAddress));
    m_robotAddress->setPlaceholderText(QStringLiteral("192.168.1.10"));
    m_robotAddress->setToolTip(tr("The controller's address; 127.0.0.1 for explorevlm-cli "
                                  "ur-emulator on this machine"));
    m_robotPortOffset = new QSpinBox;
    m_robotPortOffset->setRange(0, 65535 - 63352);
    m_robotPortOffset->setValue(s.rig.robotPortOffset);
    m_robotPortOffset->setToolTip(tr("Added to every port of the controller (RTDE 30004, "
                                     "dashboard 29999, ...): 0 for a real UR5, the emulator's "
                                     "--port-offset otherwise"));
    m_robotSpeed = new QSpinBox;
    m_robotSpeed->setRange(1, 100);
    m_robotSpeed->setSuffix(QStringLiteral(" %"));
    m_robotSpeed->setValue(static_cast<int>(std::lround(s.rig.robotSpeed * 100)));
    m_robotSpeed->setToolTip(tr("The speed slider when the console connects; the robot panel "
                                "changes it while the arm runs"));
    m_robotPowerOn = new QCheckBox(tr("Power on and release the brakes after connecting"));
    m_robotPowerOn->setChecked(s.rig.robotPowerOn);
    m_camera = new QComboBox;
    m_camera->setObjectName(QStringLiteral("cameraKind"));
    m_camera->addItem(tr("Simulated RealSense D435"), QStringLiteral("sim"));
    m_camera->addItem(tr("RealSense D435 through V4L2 (colour and depth)"),
                      QStringLiteral("realsense"));
    m_camera->addItem(tr("USB webcam (colour only, no depth)"), QStringLiteral("uvc"));
    m_camera->addItem(tr("Recorded frames in a folder"), QStringLiteral("folder"));
    m_cameraDevice = new QLineEdit(q(s.rig.cameraDevice));
    m_cameraDevice->setPlaceholderText(tr("empty: the D435 or webcam found (explorevlm-cli "
                                          "cameras lists them)"));
    m_cameraDevice->setToolTip(tr("RealSense: COLOUR,DEPTH device nodes (/dev/video4,/dev/video2); "
                                  "webcam: its node; recorded frames: the folder render or a "
                                  "session wrote"));
    m_calibrationFile = new QLineEdit(q(s.rig.calibrationFile));
    m_calibrationFile->setPlaceholderText(tr("none: typical D435 values, the camera's pose "
                                             "unknown"));
    m_calibrationFile->setToolTip(tr("Tools › Calibrate camera writes it; a UR does not move on "
                                     "what a real camera sees until its pose is measured"));
    m_perceptionNoise = new QComboBox;
    m_perceptionNoise->setObjectName(QStringLiteral("perceptionNoise"));
    m_perceptionNoise->setEditable(true);
    m_perceptionNoise->addItem(QStringLiteral("none"));
    m_perceptionNoise->addItem(QStringLiteral("d435"));
    m_perceptionNoise->addItem(QStringLiteral("harsh"));
    m_perceptionNoise->setCurrentText(q(s.rig.perceptionNoise));
    m_perceptionNoise->setToolTip(
        tr("The simulated camera's and detector's imperfections: none (exact), d435 (a "
           "RealSense D435 and GroundedSAM2 as a lab sees them), harsh, or the path of a JSON "
           "profile (resources/noise/README.md)"));
    m_detector = new QComboBox;
    m_detector->setObjectName(QStringLiteral("detectorKind"));
    m_detector->addItem(tr("Simulated (the simulated camera's instance masks)"),
                        QStringLiteral("sim"));
    m_detector->addItem(tr("GroundedSAM2-style server"), QStringLiteral("groundedsam2"));
    m_detector->addItem(tr("Roboflow Inference: Grounding DINO + SAM 2"),
                        QStringLiteral("roboflow"));
    m_detector->addItem(tr("Roboflow Inference: YOLO-World + SAM 2"),
                        QStringLiteral("roboflow-yolo-world"));
    m_detector->addItem(tr("VLM grounding (boxes; masks from box and depth)"),
                        QStringLiteral("vlm"));
    m_detectorUrl = new QLineEdit(q(s.rig.detectorEndpoint));
    m_detectorUrl->setObjectName(QStringLiteral("detectorUrl"));
    m_detectorModel = new QLineEdit(q(s.rig.detectorModel));
    m_detectorModel->setPlaceholderText(QStringLiteral("Qwen/Qwen2.5-VL-7B-Instruct"));
    m_detectorGrounding = new QComboBox;
    m_detectorGrounding->addItem(tr("Qwen2.5-VL: pixels of the image as the model resized it"),
                                 QStringLiteral("qwen2.5-vl"));
    m_detectorGrounding->addItem(tr("Qwen2-VL: 0 to 1000 on both axes"),
                                 QStringLiteral("qwen2-vl"));
    m_detectorGrounding->addItem(tr("Qwen3-VL: 0 to 1000 on both axes"),
                                 QStringLiteral("qwen3-vl"));
    m_detectorKeyEnv = new QLineEdit(q(s.rig.detectorKeyEnv));
    m_detectorKeyEnv->setPlaceholderText(QStringLiteral("ROBOFLOW_API_KEY"));
    m_detectorKeyEnv->setToolTip(tr("The environment variable that holds the detector server's "
                                    "API key; the key itself is never stored"));
    m_boxThreshold = new QDoubleSpinBox;
    m_boxThreshold->setRange(0, 1);
    m_boxThreshold->setSingleStep(0.05);
    m_boxThreshold->setValue(s.rig.detectorBoxThreshold);
    m_textThreshold = new QDoubleSpinBox;
    m_textThreshold->setRange(0, 1);
    m_textThreshold->setSingleStep(0.05);
    m_textThreshold->setValue(s.rig.detectorTextThreshold);
    m_scene = new QComboBox;
    m_scene->setEditable(true);
    const QDir scenes(QString::fromStdString(resourceDir() + "/scenes"));
    for (const QString& f : scenes.entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name)) {
        m_scene->addItem(QFileInfo(f).completeBaseName());
    }
    m_failureRate = new QDoubleSpinBox;
    m_failureRate->setRange(0, 1);
    m_failureRate->setSingleStep(0.1);
    m_failureRate->setDecimals(2);
    m_failureRate->setToolTip(tr("Probability that a GRASP or OPEN fails in the simulator "
                                 "(the paper's experiments use 0.5)"));
    m_failureProfile = new QComboBox;
    m_failureProfile->setObjectName(QStringLiteral("failureProfile"));
    m_failureProfile->setEditable(true);
    m_failureProfile->addItem(QStringLiteral("paper"));
    m_failureProfile->addItem(QStringLiteral("lab"));
    m_failureProfile->addItem(QStringLiteral("harsh"));
    m_failureProfile->setCurrentText(q(s.rig.failureProfile));
    m_failureProfile->setToolTip(
        tr("Which failures the simulator injects: paper (a GRASP or OPEN fails at the rate "
           "above and nothing moves), lab (also objects dropped on the way that land where "
           "they fall, places off the spot, the neighbour taken, doors that swing shut, bottles "
           "knocked over), "
           "harsh, or the path of a JSON profile (resources/failures/README.md)"));
    m_timeScale = new QDoubleSpinBox;
    m_timeScale->setRange(0, 2);
    m_timeScale->setSingleStep(0.05);
    m_timeScale->setDecimals(2);
    m_timeScale->setToolTip(tr("0 runs primitives instantly; 1 is real time; 0.25 four times "
                               "faster"));
    m_maxSteps = new QSpinBox;
    m_maxSteps->setRange(1, 500);
    wf->addRow(tr("Robot"), m_robot);
    wf->addRow(tr("UR5 address"), m_robotAddress);
    wf->addRow(tr("UR5 port offset"), m_robotPortOffset);
    wf->addRow(tr("Speed slider at connect"), m_robotSpeed);
    wf->addRow(QString(), m_robotPowerOn);
    wf->addRow(tr("Scene"), m_scene);
    wf->addRow(tr("Failure injection"), m_failureRate);
    wf->addRow(tr("Failure profile"), m_failureProfile);
    wf->addRow(tr("Time scale"), m_timeScale);
    wf->addRow(tr("Step limit"), m_maxSteps);
    m_giveUpAfter = new QSpinBox;
    m_giveUpAfter->setRange(0, 10000);
    m_giveUpAfter->setSpecialValueText(tr("never"));
    m_giveUpAfter->setToolTip(tr("The offline planner gives up when one step fails this many "
                                 "times in a row (the run ends as gave_up, not impossible)"));
    wf->addRow(tr("Give up on a step after"), m_giveUpAfter);
    tabs->addTab(world, tr("Robot and scene"));

    auto* eyes = new QWidget;
    auto* cf = new QFormLayout(eyes);
    cf->addRow(tr("Camera"), m_camera);
    cf->addRow(tr("Device or folder"), m_cameraDevice);
    cf->addRow(tr("Calibration file"), m_calibrationFile);
    cf->addRow(tr("Perception noise"), m_perceptionNoise);
    cf->addRow(tr("Detector"), m_detector);
    cf->addRow(tr("Detector URL"), m_detectorUrl);
    cf->addRow(tr("Grounding model"), m_detectorModel);
    cf->addRow(tr("Box format"), m_detectorGrounding);
    cf->addRow(tr("Key variable"), m_detectorKeyEnv);
    cf->addRow(tr("Box threshold"), m_boxThreshold);
    cf->addRow(tr("Text threshold"), m_textThreshold);
    tabs->addTab(eyes, tr("Camera and detector"));

    // Each module's backend.
    auto* modules = new QWidget;
    auto* mf = new QFormLayout(modules);
    m_perception = new QComboBox;
    m_perception->setObjectName(QStringLiteral("perceptionBackend"));
    m_perception->addItem(tr("Offline: geometry from masks and depth"), QStringLiteral("offline"));
    m_perception->addItem(tr("VLM: annotated image and detections"), QStringLiteral("vlm"));
    m_planner = new QComboBox;
    m_planner->setObjectName(QStringLiteral("plannerBackend"));
    m_planner->addItem(tr("Offline: symbolic dual-stage planner"), QStringLiteral("offline"));
    m_planner->addItem(tr("VLM: dual-stage planner with self-reflection"), QStringLiteral("vlm"));
    m_planner->addItem(tr("VLM baseline: VILA-like"), QStringLiteral("vila"));
    m_planner->addItem(tr("VLM baseline: ReplanVLM-like"), QStringLiteral("replanvlm"));
    m_validator = new QComboBox;
    m_validator->setObjectName(QStringLiteral("validatorBackend"));
    m_validator->addItem(tr("Offline: graph comparison"), QStringLiteral("offline"));
    m_validator->addItem(tr("VLM: execution validator"), QStringLiteral("vlm"));
    m_graphFormat = new QComboBox;
    m_graphFormat->addItem(tr("JSON"), QStringLiteral("json"));
    m_graphFormat->addItem(tr("Compact text (fewer tokens)"), QStringLiteral("compact"));
    mf->addRow(tr("Scene perception"), m_perception);
    mf->addRow(tr("Task planner"), m_planner);
    mf->addRow(tr("Execution validator"), m_validator);
    mf->addRow(tr("Graph in prompts"), m_graphFormat);
    tabs->addTab(modules, tr("Modules"));

    // The VLM endpoint.
    auto* endpoint = new QWidget;
    auto* ef = new QFormLayout(endpoint);
    m_server = new QComboBox;
    for (const char* k : {"openai", "azure", "vllm", "ollama", "llamacpp", "lmstudio"}) {
        m_server->addItem(QLatin1String(k), QLatin1String(k));
    }
    m_url = new QLineEdit(s.baseUrl);
    m_model = new QLineEdit(s.model);
    m_apiKey = new QLineEdit(s.apiKey);
    m_apiKey->setObjectName(QStringLiteral("apiKey"));
    m_apiKey->setEchoMode(QLineEdit::Password);
    m_apiKey->setPlaceholderText(tr("empty: read from the environment variable below"));
    m_showKey = new QCheckBox(tr("Show"));
    auto* keyRow = new QWidget;
    auto* kr = new QHBoxLayout(keyRow);
    kr->setContentsMargins(0, 0, 0, 0);
    kr->addWidget(m_apiKey, 1);
    kr->addWidget(m_showKey);
    connect(m_showKey, &QCheckBox::toggled, this, [this](bool on) {
        m_apiKey->setEchoMode(on ? QLineEdit::Normal : QLineEdit::Password);
    });
    m_apiKeyEnv = new QLineEdit(s.apiKeyEnv);
    m_promptPrice = new QDoubleSpinBox;
    m_promptPrice->setRange(0, 1000);
    m_promptPrice->setDecimals(3);
    m_promptPrice->setPrefix(QStringLiteral("$"));
    m_completionPrice = new QDoubleSpinBox;
    m_completionPrice->setRange(0, 1000);
    m_completionPrice->setDecimals(3);
    m_completionPrice->setPrefix(QStringLiteral("$"));
    auto* examples = new QLabel(
        tr("GPT-4o: server openai, URL empty, model gpt-4o, key from platform.openai.com.<br>"
           "vLLM: server vllm, URL http://127.0.0.1:8000/v1, the served model's name.<br>"
           "Ollama: server ollama, URL http://127.0.0.1:11434/v1, e.g. qwen2.5vl.<br>"
           "The key is kept in your settings file (readable by you only), never in sessions "
           "or logs."));
    examples->setWordWrap(true);
    ef->addRow(tr("Server"), m_server);
    ef->addRow(tr("Base URL"), m_url);
    ef->addRow(tr("Model"), m_model);
    ef->addRow(tr("API key"), keyRow);
    ef->addRow(tr("Key variable"), m_apiKeyEnv);
    ef->addRow(tr("Price per million prompt tokens"), m_promptPrice);
    ef->addRow(tr("Price per million completion tokens"), m_completionPrice);
    ef->addRow(examples);
    tabs->addTab(endpoint, tr("VLM endpoint"));

    // Interface and storage.
    auto* other = new QWidget;
    auto* of = new QFormLayout(other);
    m_language = new QComboBox;
    m_language->addItem(tr("The system's language"), QString());
    m_language->addItem(QStringLiteral("English"), QStringLiteral("en"));
    m_language->addItem(QStringLiteral("简体中文"), QStringLiteral("zh_CN"));
    m_promptDir = new QLineEdit(s.promptDir);
    m_sessionDir = new QLineEdit(s.sessionDir);
    m_sessionDir->setPlaceholderText(tr("empty: runs are not recorded"));
    of->addRow(tr("Language (at the next start)"), m_language);
    of->addRow(tr("Your prompts"), withBrowse(m_promptDir, other, true));
    of->addRow(tr("Sessions"), withBrowse(m_sessionDir, other, true));
    tabs->addTab(other, tr("Interface and files"));

    m_status = new QLabel;
    m_status->setObjectName(QStringLiteral("settingsStatus"));
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);

    auto select = [](QComboBox* box, const QString& value) {
        const int i = box->findData(value);
        box->setCurrentIndex(i >= 0 ? i : 0);
    };
    select(m_robot, q(s.rig.robot));
    select(m_camera, q(s.rig.camera));
    select(m_detector, q(s.rig.detector));
    select(m_detectorGrounding, q(s.rig.detectorGrounding));
    m_scene->setCurrentText(q(s.rig.scene));
    select(m_perception, q(nameOf(s.backends.perception)));
    select(m_planner, q(nameOf(s.backends.planner)));
    select(m_validator, q(nameOf(s.backends.validator)));
    select(m_graphFormat, q(vlm::nameOf(s.graphFormat)));
    select(m_server, q(vlm::nameOf(s.server)));
    select(m_language, s.language);
    m_failureRate->setValue(s.rig.failureRate);
    m_failureProfile->setCurrentText(q(s.rig.failureProfile));
    m_timeScale->setValue(s.rig.timeScale);
    m_maxSteps->setValue(s.maxSteps);
    m_giveUpAfter->setValue(s.giveUpAfter);
    m_promptPrice->setValue(s.promptPricePerMillion);
    m_completionPrice->setValue(s.completionPricePerMillion);
    for (QComboBox* box :
         {m_perception, m_planner, m_validator, m_server, m_robot, m_camera, m_detector}) {
        connect(box, &QComboBox::currentIndexChanged, this, &SettingsDialog::refresh);
    }
    connect(m_robotPortOffset, &QSpinBox::valueChanged, this, &SettingsDialog::refresh);
    for (QLineEdit* edit : {m_url, m_model, m_apiKey, m_apiKeyEnv, m_robotAddress, m_cameraDevice,
                            m_detectorUrl, m_detectorModel}) {
        connect(edit, &QLineEdit::textChanged, this, &SettingsDialog::refresh);
    }
    refresh();
}

ConsoleSettings SettingsDialog::settings() const {
    ConsoleSettings s = m_initial;
    s.rig.robot = m_robot->currentData().toString().toStdString();
    s.rig.robotAddress = m_robotAddress->text().trimmed().toStdString();
    s.rig.robotPortOffset = m_robotPortOffset->value();
    s.rig.robotSpeed = m_robotSpeed->value() / 100.0;
    s.rig.robotPowerOn = m_robotPowerOn->isChecked();
    s.rig.camera = m_camera->currentData().toString().toStdString();
    s.rig.cameraDevice = m_cameraDevice->text().trimmed().toStdString();
    s.rig.calibrationFile = m_calibrationFile->text().trimmed().toStdString();
    s.rig.perceptionNoise = m_perceptionNoise->currentText().trimmed().toStdString();
    if (s.rig.perceptionNoise.empty()) {
        s.rig.perceptionNoise = "none";
    }
    s.rig.detector = m_detector->currentData().toString().toStdString();
    s.rig.detectorEndpoint = m_detectorUrl->text().trimmed().toStdString();
    s.rig.detectorModel = m_detectorModel->text().trimmed().toStdString();
    s.rig.detectorGrounding = m_detectorGrounding->currentData().toString().toStdString();
    s.rig.detectorKeyEnv = m_detectorKeyEnv->text().trimmed().toStdString();
    s.rig.detectorBoxThreshold = m_boxThreshold->value();
    s.rig.detectorTextThreshold = m_textThreshold->value();
    s.rig.scene = m_scene->currentText().trimmed().toStdString();
    s.backends.perception =
        *perceptionBackendFromString(m_perception->currentData().toString().toStdString());
    s.backends.planner =
        *plannerBackendFromString(m_planner->currentData().toString().toStdString());
    s.backends.validator =
        *validatorBackendFromString(m_validator->currentData().toString().toStdString());
    s.graphFormat =
        *vlm::graphFormatFromString(m_graphFormat->currentData().toString().toStdString());
    s.server = *vlm::serverKindFromString(m_server->currentData().toString().toStdString());
    s.baseUrl = m_url->text().trimmed();
    s.model = m_model->text().trimmed();
    s.apiKey = m_apiKey->text().trimmed();
    s.apiKeyEnv = m_apiKeyEnv->text().trimmed();
    s.promptPricePerMillion = m_promptPrice->value();
    s.completionPricePerMillion = m_completionPrice->value();
    s.rig.failureRate = m_failureRate->value();
    s.rig.failureProfile = m_failureProfile->currentText().trimmed().toStdString();
    if (s.rig.failureProfile.empty()) {
        s.rig.failureProfile = "paper";
    }
    s.rig.timeScale = m_timeScale->value();
    s.maxSteps = m_maxSteps->value();
    s.giveUpAfter = m_giveUpAfter->value();
    s.language = m_language->currentData().toString();
    s.promptDir = m_promptDir->text().trimmed();
    s.sessionDir = m_sessionDir->text().trimmed();
    return s;
}

void SettingsDialog::refresh() {
    const ConsoleSettings s = settings();
    const auto e = s.endpoint();
    m_url->setPlaceholderText(
        QString::fromStdString(vlm::EndpointConfig::forKind(s.server).baseUrl));
    m_model->setPlaceholderText(
        QString::fromStdString(vlm::EndpointConfig::forKind(s.server).model));
    m_validator->setEnabled(s.backends.usesValidator());
    QStringList lines;
    lines << tr("Modules: %1.").arg(QString::fromStdString(s.backends.describe()));
    const bool ur = s.rig.robot == "ur";
    for (QWidget* w : std::initializer_list<QWidget*>{m_robotAddress, m_robotPortOffset,
                                                      m_robotSpeed, m_robotPowerOn}) {
        w->setEnabled(ur);
    }
    if (ur && s.rig.robotAddress.empty()) {
        lines << tr("Give the UR5's address (127.0.0.1 for explorevlm-cli ur-emulator).");
    } else if (ur && s.rig.camera == "sim") {
        lines << tr("The UR5 at %1 (ports +%2), watched by the simulated camera: an emulated "
                    "UR's scene (explorevlm-cli ur-emulator --scene).")
                     .arg(q(s.rig.robotAddress))
                     .arg(s.rig.robotPortOffset);
    } else if (ur) {
        lines << tr("The UR5 at %1 (ports +%2) with the lab's camera; it needs the calibration "
                    "file with the camera's measured pose.")
                     .arg(q(s.rig.robotAddress))
                     .arg(s.rig.robotPortOffset);
    }
    const bool simulatedDetector = s.rig.detector == "sim";
    const bool vlmDetector = s.rig.detector == "vlm";
    m_cameraDevice->setEnabled(s.rig.camera != "sim");
    m_calibrationFile->setEnabled(s.rig.camera != "sim" && s.rig.camera != "folder");
    m_perceptionNoise->setEnabled(s.rig.camera == "sim");
    if (s.rig.camera == "sim" && s.rig.perceptionNoise != "none") {
        lines << tr("The simulated camera and detector make a lab's mistakes (%1).")
                     .arg(q(s.rig.perceptionNoise));
    }
    m_detectorUrl->setEnabled(!simulatedDetector);
    m_detectorKeyEnv->setEnabled(!simulatedDetector);
    m_boxThreshold->setEnabled(!simulatedDetector);
    m_textThreshold->setEnabled(!simulatedDetector);
    m_detectorModel->setEnabled(vlmDetector);
    m_detectorGrounding->setEnabled(vlmDetector);
    m_detectorUrl->setPlaceholderText(vlmDetector ? QStringLiteral("http://gpu-box:8000/v1")
                                      : s.rig.detector.rfind("roboflow", 0) == 0
                                          ? QStringLiteral("http://gpu-box:9001")
                                          : QStringLiteral("http://gpu-box:8000/detect"));
    if (s.rig.camera != "sim" && simulatedDetector) {
        lines << tr("The simulated detector sees only the simulated camera's images: choose a "
                    "detector server for this camera.");
    } else if (!simulatedDetector && s.rig.detectorEndpoint.empty()) {
        lines << tr("Give the detector server's URL.");
    }
    if (s.backends.usesVlm()) {
        const QString problem = s.vlmProblem();
        lines << (problem.isEmpty()
                      ? tr("VLM: %1 at %2, key %3.")
                            .arg(QString::fromStdString(e.model), QString::fromStdString(e.baseUrl),
                                 ConsoleSettings::maskedKey(QString::fromStdString(e.apiKey)))
                      : tr("VLM not usable yet: %1.").arg(problem));
    }
    m_status->setText(lines.join(QLatin1Char(' ')));
}

} // namespace evlm::widgets
