#include "engine/twin.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace evlm {

std::vector<std::string> TwinForecast::problems() const {
    std::vector<std::string> out;
    if (!ran) {
        out.push_back("the twin could not play this step: " + error);
        return out;
    }
    if (!reachable) {
        out.push_back("unreachable: " + message);
    } else if (!succeeds) {
        out.push_back("the twin expects it to fail: " + message);
    }
    for (const TwinCollision& c : collisions) {
        char at[32];
        std::snprintf(at, sizeof at, "%.1f", c.time);
        out.push_back("collision: the " + c.part + " would hit " + c.object + " at " + at + " s");
    }
    return out;
}

bool tallyTwin(TwinTally& tally, const TwinForecast& forecast, bool happened) {
    ++tally.previewed;
    if (!forecast.ran) {
        ++tally.errors;
        return false;
    }
    tally.unreachable += forecast.reachable ? 0 : 1;
    tally.collisions += forecast.collisions.empty() ? 0 : 1;
    if (forecast.succeeds == happened) {
        ++tally.matched;
        return true;
    }
    (forecast.succeeds ? tally.missed : tally.falseAlarms) += 1;
    return false;
}

void to_json(nlohmann::json& j, const TwinCollision& collision) {
    j = {{"part", collision.part}, {"object", collision.object}, {"time", collision.time}};
}

void to_json(nlohmann::json& j, const TwinForecast& f) {
    j = {{"ran", f.ran},         {"succeeds", f.succeeds},     {"reachable", f.reachable},
         {"message", f.message}, {"collisions", f.collisions}, {"holds_after", f.holdsAfter}};
    if (!f.error.empty()) {
        j["error"] = f.error;
    }
    if (f.placedAt) {
        j["placed_at"] = {f.placedAt->x, f.placedAt->y, f.placedAt->z};
    }
}

void to_json(nlohmann::json& j, const TwinTally& t) {
    j = {{"previewed", t.previewed},      {"matched", t.matched}, {"missed", t.missed},
         {"false_alarms", t.falseAlarms}, {"errors", t.errors},   {"unreachable", t.unreachable},
         {"collisions", t.collisions}};
}

} // namespace evlm
