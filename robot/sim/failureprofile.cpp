#include "robot/sim/failureprofile.h"

#include "engine/jsonreader.h"
#include "engine/jsontext.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace evlm::sim {

namespace {

using detail::JsonReader;
using nlohmann::json;

FailureProfile lab() {
    FailureProfile p;
    p.name = "lab";
    // A careful lab with a 2F-85 and household objects: one PLACE in twenty loses its object
    // on the way, one in ten lands off its spot, one GRASP in a dozen among close neighbours
    // takes the wrong one, one door in seven is let go before its detent holds it, one GRASP
    // in twenty beside a bottle or a can knocks it over.
    p.mishaps.drop = 0.05;
    p.mishaps.placeOffset = 0.10;
    p.mishaps.wrongObject = 0.08;
    p.mishaps.doorSwingsBack = 0.15;
    p.mishaps.knockOver = 0.05;
    p.mishaps.drawerSticks = 0.05; // one drawer in twenty catches on its runners
    return p;
}

FailureProfile harsh() {
    FailureProfile p;
    p.name = "harsh";
    p.mishaps.drop = 0.12;
    p.mishaps.placeOffset = 0.25;
    p.mishaps.wrongObject = 0.20;
    p.mishaps.doorSwingsBack = 0.30;
    p.mishaps.knockOver = 0.12;
    p.mishaps.drawerSticks = 0.15;
    p.mishaps.offsetMax = 0.10;
    p.mishaps.dropMax = 0.35;
    p.mishaps.neighbourReach = 0.12;
    return p;
}

double readRate(const JsonReader& in, std::string_view key, double current) {
    const auto f = in.optionalField(key);
    if (!f) {
        return current;
    }
    const double v = f->number();
    if (!std::isfinite(v) || v < 0 || v > 1) {
        f->fail("a probability from 0 to 1, not " + f->value().dump());
    }
    return v;
}

/// A [min, max] pair of centimetres, 0 <= min <= max <= most.
void readRange(const JsonReader& in, std::string_view key, double& lo, double& hi, double most) {
    const auto f = in.optionalField(key);
    if (!f) {
        return;
    }
    f->expectArray();
    if (f->size() != 2) {
        f->fail("two numbers of centimetres, [least, most]");
    }
    const double a = f->element(0).number();
    const double b = f->element(1).number();
    if (!std::isfinite(a) || !std::isfinite(b) || a < 0 || b < a || b > most) {
        f->fail("[least, most] centimetres with 0 <= least <= most <= " +
                std::to_string(static_cast<int>(most)));
    }
    lo = a / 100;
    hi = b / 100;
}

} // namespace

std::string_view nameOf(FailureKind kind) {
    switch (kind) {
    case FailureKind::GraspMiss:
        return "grasp_miss";
    case FailureKind::HandleSlip:
        return "handle_slip";
    case FailureKind::Drop:
        return "drop";
    case FailureKind::PlaceOffset:
        return "place_offset";
    case FailureKind::WrongObject:
        return "wrong_object";
    case FailureKind::DoorSwingsBack:
        return "door_swings_back";
    case FailureKind::KnockedOver:
        return "knocked_over";
    case FailureKind::DrawerStuck:
        return "drawer_stuck";
    }
    return "unknown";
}

const std::vector<FailureKind>& failureKinds() {
    static const std::vector<FailureKind> kinds = {
        FailureKind::GraspMiss,   FailureKind::HandleSlip,  FailureKind::Drop,
        FailureKind::PlaceOffset, FailureKind::WrongObject, FailureKind::DoorSwingsBack,
        FailureKind::KnockedOver, FailureKind::DrawerStuck};
    return kinds;
}

const std::vector<std::string>& failureProfiles() {
    static const std::vector<std::string> names = {"paper", "lab", "harsh"};
    return names;
}

FailureProfile failureProfile(std::string_view name) {
    if (name == "paper") {
        return {};
    }
    if (name == "lab") {
        return lab();
    }
    if (name == "harsh") {
        return harsh();
    }
    throw std::invalid_argument("\"" + std::string(name) +
                                "\" is not a failure profile; use paper, lab, harsh or a JSON "
                                "file");
}

FailureProfile readFailureProfile(const nlohmann::json& j) {
    const JsonReader in(j, "");
    in.expectObject({"name", "base", "grasp_miss", "handle_slip", "drop", "place_offset",
                     "wrong_object", "door_swings_back", "knock_over", "drawer_sticks",
                     "stuck_travel", "offset_cm", "drop_cm", "neighbour_cm"});
    FailureProfile p;
    if (const auto base = in.optionalField("base")) {
        const std::string name = base->string();
        try {
            p = failureProfile(name);
        } catch (const std::invalid_argument&) {
            base->fail("\"" + name + "\" is not a shipped profile; use paper, lab or harsh");
        }
    }
    p.name = in.has("name") ? in.requiredString("name") : std::string("custom");
    if (p.name.empty() || p.name.size() > 64) {
        in.failAt("name", "a name of 1 to 64 characters");
    }
    if (in.has("grasp_miss")) {
        p.graspMiss = readRate(in, "grasp_miss", 0.0);
    }
    if (in.has("handle_slip")) {
        p.handleSlip = readRate(in, "handle_slip", 0.0);
    }
    Mishaps& m = p.mishaps;
    m.drop = readRate(in, "drop", m.drop);
    m.placeOffset = readRate(in, "place_offset", m.placeOffset);
    m.wrongObject = readRate(in, "wrong_object", m.wrongObject);
    m.doorSwingsBack = readRate(in, "door_swings_back", m.doorSwingsBack);
    m.knockOver = readRate(in, "knock_over", m.knockOver);
    m.drawerSticks = readRate(in, "drawer_sticks", m.drawerSticks);
    if (const auto f = in.optionalField("stuck_travel")) {
        f->expectArray();
        const double a = f->size() == 2 ? f->element(0).number() : NAN;
        const double b = f->size() == 2 ? f->element(1).number() : NAN;
        if (!(a >= 0.05 && b >= a && b <= 0.95)) {
            f->fail("[least, most] fractions of a drawer's travel, 0.05 <= least <= most <= 0.95");
        }
        m.stuckMin = a;
        m.stuckMax = b;
    }
    readRange(in, "offset_cm", m.offsetMin, m.offsetMax, 30);
    readRange(in, "drop_cm", m.dropMin, m.dropMax, 60);
    if (const auto f = in.optionalField("neighbour_cm")) {
        const double v = f->number();
        if (!std::isfinite(v) || v < 0 || v > 30) {
            f->fail("centimetres from 0 to 30, not " + f->value().dump());
        }
        m.neighbourReach = v / 100;
    }
    return p;
}

FailureProfile loadFailureProfile(const std::string& nameOrFile) {
    const auto& names = failureProfiles();
    if (std::find(names.begin(), names.end(), nameOrFile) != names.end()) {
        return failureProfile(nameOrFile);
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(nameOrFile, ec)) {
        throw JsonError(nameOrFile, "neither a failure profile (paper, lab, harsh) nor a file; "
                                    "give a profile's name or a JSON file's path");
    }
    return readJsonFileWith(nameOrFile, [](const json& j) { return readFailureProfile(j); });
}

nlohmann::json toJson(const FailureProfile& p) {
    const Mishaps& m = p.mishaps;
    json j = {{"name", p.name},
              {"drop", m.drop},
              {"place_offset", m.placeOffset},
              {"wrong_object", m.wrongObject},
              {"door_swings_back", m.doorSwingsBack},
              {"knock_over", m.knockOver},
              {"drawer_sticks", m.drawerSticks},
              {"stuck_travel", {m.stuckMin, m.stuckMax}},
              {"offset_cm", {m.offsetMin * 100, m.offsetMax * 100}},
              {"drop_cm", {m.dropMin * 100, m.dropMax * 100}},
              {"neighbour_cm", m.neighbourReach * 100}};
    if (p.graspMiss) {
        j["grasp_miss"] = *p.graspMiss;
    }
    if (p.handleSlip) {
        j["handle_slip"] = *p.handleSlip;
    }
    return j;
}

} // namespace evlm::sim
