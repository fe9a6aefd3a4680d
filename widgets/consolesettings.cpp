#include "widgets/consolesettings.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QSettings>
#include <QStandardPaths>

#include <algorithm>

namespace evlm::widgets {

RigConfig ConsoleSettings::consoleRig() {
    RigConfig r;
    r.timeScale = 0.3;
    return r;
}

ConsoleSettings ConsoleSettings::load(QSettings& s) {
    ConsoleSettings c;
    c.promptDir = QDir(QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation))
                      .filePath(QStringLiteral("prompts"));
    c.sessionDir = QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
                       .filePath(QStringLiteral("sessions"));
    c.rig = loadRigConfig(s, c.rig);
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
    saveRigConfig(s, rig);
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
