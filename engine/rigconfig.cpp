#include "engine/rigconfig.h"

#include <QSettings>
#include <QString>

#include <algorithm>
#include <type_traits>
#include <variant>
#include <vector>

namespace evlm {

namespace {

/// One field of the description and the key it is saved under; numbers with their range.
struct Field {
    const char* key;
    std::variant<std::string RigConfig::*, double RigConfig::*, int RigConfig::*, bool RigConfig::*>
        member;
    double min = 0.0;
    double max = 0.0;
};

/// Every saved field, once. The API key and the seed are not among them.
const std::vector<Field>& fields() {
    static const std::vector<Field> f{
        {"robot/kind", &RigConfig::robot},
        {"robot/address", &RigConfig::robotAddress},
        {"robot/portOffset", &RigConfig::robotPortOffset, 0, 65535 - 63352},
        {"robot/speed", &RigConfig::robotSpeed, 0.01, 1.0},
        {"robot/powerOn", &RigConfig::robotPowerOn},
        {"robot/silenceLimit", &RigConfig::robotSilenceLimit, 0.02, 5.0},
        {"robot/watchdog", &RigConfig::robotWatchdog, 0.1, 30.0},
        {"camera/kind", &RigConfig::camera},
        {"camera/device", &RigConfig::cameraDevice},
        {"camera/calibration", &RigConfig::calibrationFile},
        {"camera/perceptionNoise", &RigConfig::perceptionNoise},
        {"detector/kind", &RigConfig::detector},
        {"detector/url", &RigConfig::detectorEndpoint},
        {"detector/model", &RigConfig::detectorModel},
        {"detector/grounding", &RigConfig::detectorGrounding},
        {"detector/keyEnv", &RigConfig::detectorKeyEnv},
        {"detector/boxThreshold", &RigConfig::detectorBoxThreshold, 0.0, 1.0},
        {"detector/textThreshold", &RigConfig::detectorTextThreshold, 0.0, 1.0},
        {"scene/file", &RigConfig::scene},
        {"sim/failureRate", &RigConfig::failureRate, 0.0, 1.0},
        {"sim/failureProfile", &RigConfig::failureProfile},
        {"sim/timeScale", &RigConfig::timeScale, 0.0, 10.0},
    };
    return f;
}

/// The console saved its kinds in words of its own before the description was one.
std::string kindSpoken(const std::string& kind) {
    if (kind == "simulated") {
        return "sim";
    }
    if (kind == "ur5") {
        return "ur";
    }
    return kind;
}

} // namespace

bool RigConfig::sameDevices(const RigConfig& other) const {
    RigConfig a = *this;
    a.timeScale = other.timeScale;
    a.failureRate = other.failureRate;
    a.seed = other.seed;
    a.robotSpeed = other.robotSpeed;
    return a == other;
}

RigConfig loadRigConfig(const QSettings& s, const RigConfig& defaults) {
    RigConfig c = defaults;
    for (const Field& f : fields()) {
        const QString key = QString::fromLatin1(f.key);
        if (!s.contains(key)) {
            continue;
        }
        const QVariant v = s.value(key);
        std::visit(
            [&](auto member) {
                using T = std::remove_reference_t<decltype(c.*member)>;
                if constexpr (std::is_same_v<T, std::string>) {
                    c.*member = v.toString().trimmed().toStdString();
                } else if constexpr (std::is_same_v<T, bool>) {
                    c.*member = v.toBool();
                } else {
                    bool ok = false;
                    const double d = v.toDouble(&ok);
                    if (ok) {
                        c.*member = static_cast<T>(std::clamp(d, f.min, f.max));
                    }
                }
            },
            f.member);
    }
    c.robot = kindSpoken(c.robot);
    c.camera = kindSpoken(c.camera);
    c.detector = kindSpoken(c.detector);
    // An empty kind, profile or scene is no choice: the default's.
    for (std::string RigConfig::*m :
         {&RigConfig::robot, &RigConfig::camera, &RigConfig::detector, &RigConfig::failureProfile,
          &RigConfig::perceptionNoise, &RigConfig::scene, &RigConfig::detectorGrounding}) {
        if ((c.*m).empty()) {
            c.*m = defaults.*m;
        }
    }
    return c;
}

void saveRigConfig(QSettings& s, const RigConfig& c) {
    for (const Field& f : fields()) {
        std::visit(
            [&](auto member) {
                const auto& value = c.*member;
                using T = std::remove_cvref_t<decltype(value)>;
                if constexpr (std::is_same_v<T, std::string>) {
                    s.setValue(QString::fromLatin1(f.key), QString::fromStdString(value));
                } else {
                    s.setValue(QString::fromLatin1(f.key), value);
                }
            },
            f.member);
    }
}

} // namespace evlm
