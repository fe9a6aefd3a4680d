#include "widgets/consolesettings.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QSettings>
#include <QStandardPaths>

#include <algorithm>

namespace evlm::widgets {

ConsoleSettings ConsoleSettings::load(QSettings& s) {
    ConsoleSettings c;
    c.promptDir = QDir(QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation))
                      .filePath(QStringLiteral("prompts"));
    c.sessionDir = QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
                       .filePath(QStringLiteral("sessions"));
    c.robot = s.value(QStringLiteral("robot/kind"), c.robot).toString();
    c.robotAddress = s.value(QStringLiteral("robot/address")).toString();
    c.robotPortOffset = s.value(QStringLiteral("robot/portOffset"), 0).toInt();
    c.robotSpeed =
        std::clamp(s.value(QStringLiteral("robot/speed"), c.robotSpeed).toDouble(), 0.01, 1.0);
    c.robotPowerOn = s.value(QStringLiteral("robot/powerOn"), false).toBool();
    c.camera = s.value(QStringLiteral("camera/kind"), c.camera).toString();
    c.cameraDevice = s.value(QStringLiteral("camera/device")).toString();
    c.calibrationFile = s.value(QStringLiteral("camera/calibration")).toString();
    c.perceptionNoise =
        s.value(QStringLiteral("camera/perceptionNoise"), c.perceptionNoise).toString();
    c.detector = s.value(QStringLiteral("detector/kind"), c.detector).toString();
    c.detectorUrl = s.value(QStringLiteral("detector/url")).toString();
    c.detectorModel = s.value(QStringLiteral("detector/model")).toString();
    c.detectorGrounding =
        s.value(QStringLiteral("detector/grounding"), c.detectorGrounding).toString();
    c.detectorKeyEnv = s.value(QStringLiteral("detector/keyEnv")).toString();
    c.boxThreshold = std::clamp(
        s.value(QStringLiteral("detector/boxThreshold"), c.boxThreshold).toDouble(), 0.0, 1.0);
    c.textThreshold = std::clamp(
        s.value(QStringLiteral("detector/textThreshold"), c.textThreshold).toDouble(), 0.0, 1.0);
    c.scene = s.value(QStringLiteral("scene/file"), c.scene).toString();
    if (auto p = perceptionBackendFromString(
            s.value(QStringLiteral("backends/perception")).toString().toStdString())) {
        c.backends.perception = *p;
    }
    if (auto p = plannerBackendFromString(
            s.value(QStringLiteral("backends/planner")).toString().toStdString())) {
        c.backends.planner = *p;
    }
    if (auto v = validatorBackendFromString(
            s.value(QStringLiteral("backends/validator")).toString().toStdString())) {
        c.backends.validator = *v;
    }
    if (auto k = vlm::serverKindFromString(
            s.value(QStringLiteral("vlm/server")).toString().toStdString())) {
        c.server = *k;
    }
    c.baseUrl = s.value(QStringLiteral("vlm/url")).toString();
    c.model = s.value(QStringLiteral("vlm/model")).toString();
    c.apiKey = s.value(QStringLiteral("vlm/apiKey")).toString();
    c.apiKeyEnv = s.value(QStringLiteral("vlm/apiKeyEnv"), c.apiKeyEnv).toString();
    if (auto f = vlm::graphFormatFromString(
            s.value(QStringLiteral("vlm/graphFormat")).toString().toStdString())) {
        c.graphFormat = *f;
    }
    c.failureRate = s.value(QStringLiteral("sim/failureRate"), c.failureRate).toDouble();
    c.failureProfile =
        s.value(QStringLiteral("sim/failureProfile"), c.failureProfile).toString().trimmed();
    if (c.failureProfile.isEmpty()) {
        c.failureProfile = QStringLiteral("paper");
    }
    c.timeScale = s.value(QStringLiteral("sim/timeScale"), c.timeScale).toDouble();
    c.maxSteps = s.value(QStringLiteral("loop/maxSteps"), c.maxSteps).toInt();
    c.giveUpAfter =
        std::clamp(s.value(QStringLiteral("loop/giveUpAfter"), c.giveUpAfter).toInt(), 0, 10000);
    c.language = s.value(QStringLiteral("ui/language")).toString();
    c.promptPricePerMillion =
        s.value(QStringLiteral("vlm/promptPrice"), c.promptPricePerMillion).toDouble();
    c.completionPricePerMillion =
        s.value(QStringLiteral("vlm/completionPrice"), c.completionPricePerMillion).toDouble();
    c.promptDir = s.value(QStringLiteral("prompts/dir"), c.promptDir).toString();
    c.sessionDir = s.value(QStringLiteral("sessions/dir"), c.sessionDir).toString();
    return c;
}

void ConsoleSettings::save(QSettings& s) const {
    s.setValue(QStringLiteral("robot/kind"), robot);
    s.setValue(QStringLiteral("robot/address"), robotAddress);
    s.setValue(QStringLiteral("robot/portOffset"), robotPortOffset);
    s.setValue(QStringLiteral("robot/speed"), robotSpeed);
    s.setValue(QStringLiteral("robot/powerOn"), robotPowerOn);
    s.setValue(QStringLiteral("camera/kind"), camera);
    s.setValue(QStringLiteral("camera/device"), cameraDevice);
    s.setValue(QStringLiteral("camera/calibration"), calibrationFile);
    s.setValue(QStringLiteral("camera/perceptionNoise"), perceptionNoise);
    s.setValue(QStringLiteral("detector/kind"), detector);
    s.setValue(QStringLiteral("detector/url"), detectorUrl);
    s.setValue(QStringLiteral("detector/model"), detectorModel);
    s.setValue(QStringLiteral("detector/grounding"), detectorGrounding);
    s.setValue(QStringLiteral("detector/keyEnv"), detectorKeyEnv);
    s.setValue(QStringLiteral("detector/boxThreshold"), boxThreshold);
    s.setValue(QStringLiteral("detector/textThreshold"), textThreshold);
    s.setValue(QStringLiteral("scene/file"), scene);
    s.setValue(QStringLiteral("backends/perception"),
               QString::fromStdString(std::string(nameOf(backends.perception))));
    s.setValue(QStringLiteral("backends/planner"),
               QString::fromStdString(std::string(nameOf(backends.planner))));
    s.setValue(QStringLiteral("backends/validator"),
               QString::fromStdString(std::string(nameOf(backends.validator))));
    s.setValue(QStringLiteral("vlm/server"),
               QString::fromStdString(std::string(vlm::nameOf(server))));
    s.setValue(QStringLiteral("vlm/url"), baseUrl);
    s.setValue(QStringLiteral("vlm/model"), model);
    s.setValue(QStringLiteral("vlm/apiKey"), apiKey);
    s.setValue(QStringLiteral("vlm/apiKeyEnv"), apiKeyEnv);
    s.setValue(QStringLiteral("vlm/graphFormat"),
               QString::fromStdString(std::string(vlm::nameOf(graphFormat))));
    s.setValue(QStringLiteral("sim/failureRate"), failureRate);
    s.setValue(QStringLiteral("sim/failureProfile"), failureProfile);
    s.setValue(QStringLiteral("sim/timeScale"), timeScale);
    s.setValue(QStringLiteral("loop/maxSteps"), maxSteps);
    s.setValue(QStringLiteral("loop/giveUpAfter"), giveUpAfter);
    s.setValue(QStringLiteral("ui/language"), language);
    s.setValue(QStringLiteral("vlm/promptPrice"), promptPricePerMillion);
    s.setValue(QStringLiteral("vlm/completionPrice"), completionPricePerMillion);
    s.setValue(QStringLiteral("prompts/dir"), promptDir);
    s.setValue(QStringLiteral("sessions/dir"), sessionDir);
    s.sync();
    // The file holds the API key: only its owner may read it.
    QFile::setPermissions(s.fileName(), QFileDevice::ReadOwner | QFileDevice::WriteOwner);
}

vlm::EndpointConfig ConsoleSettings::endpoint() const {
    vlm::EndpointConfig e = vlm::EndpointConfig::forKind(server);
    if (!baseUrl.trimmed().isEmpty()) {
        e.baseUrl = baseUrl.trimmed().toStdString();
    }
    if (!model.trimmed().isEmpty()) {
        e.model = model.trimmed().toStdString();
    }
    e.apiKey = apiKey.isEmpty() ? qEnvironmentVariable(apiKeyEnv.toUtf8().constData()).toStdString()
                                : apiKey.toStdString();
    return e;
}

QString ConsoleSettings::vlmProblem() const {
    if (!backends.usesVlm()) {
        return {};
    }
    const auto e = endpoint();
    if (e.baseUrl.empty()) {
        return QCoreApplication::translate("ConsoleSettings",
                                           "no VLM endpoint URL is set; enter one in Settings");
    }
    if (const std::string problem = vlm::baseUrlProblem(e.baseUrl); !problem.empty()) {
        return QString::fromStdString(problem);
    }
    if (e.apiKey.empty() &&
        (server == vlm::ServerKind::OpenAI || server == vlm::ServerKind::Azure)) {
        return QCoreApplication::translate("ConsoleSettings",
                                           "the %1 endpoint needs an API key: enter it in "
                                           "Settings or set $%2")
            .arg(QString::fromStdString(std::string(vlm::nameOf(server))), apiKeyEnv);
    }
    return {};
}

QString ConsoleSettings::maskedKey(const QString& key) {
    if (key.isEmpty()) {
        return QCoreApplication::translate("ConsoleSettings", "(none)");
    }
    return key.left(3) + QStringLiteral("…") + key.right(std::min<qsizetype>(4, key.size() / 4));
}

} // namespace evlm::widgets
