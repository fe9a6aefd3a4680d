#pragma once

// Which mishaps the simulated arm (and the emulated UR's world) injects, and how often, as a
// named profile. The paper injects one kind: a GRASP or an OPEN fails and nothing moves. A lab
// sees more, and each is applied with its physical aftermath: a held object slips from the
// fingers on the way to its target and lands wherever it falls (robot/sim/landing.h); a PLACE
// lets go a few centimetres off and what overhangs its support falls off it; the fingers close
// on the neighbour of the object asked for; a door opened and let go swings shut again.
//
// Profiles: "paper" (the default: only the paper's kind, at the run's --failure-rate), "lab"
// (the paper's kind plus the lab's mishaps at rates a careful lab sees), "harsh" (all of them,
// often), or a JSON file of one's own (see resources/failures/README.md). Every draw is
// seeded; the lab's mishaps draw from a generator of their own, so the paper's draws, and so
// Table II, do not change with the profile.

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::sim {

enum class FailureKind {
    GraspMiss,      ///< the paper's: the fingers close on nothing; the object stays
    HandleSlip,     ///< the paper's: the handle slips; the drawer or door stays closed
    Drop,           ///< the held object slips out on the way and lands where it falls
    PlaceOffset,    ///< let go off the spot; what overhangs its support falls off
    WrongObject,    ///< the fingers close on a neighbour of the object asked for
    DoorSwingsBack, ///< a door opened and let go swings shut again
    KnockedOver,    ///< the hand brushes a standing neighbour on its way and knocks it over
    DrawerStuck,    ///< a drawer pulled sticks part way out
};

/// The lab's mishaps draw from a stream of their own (the run's seed xor this): the paper's
/// draws of a seed stay as they were under every profile.
constexpr unsigned long long kMishapStream = 0x6d69736861707321ULL;

/// "grasp_miss", "handle_slip", "drop", "place_offset", "wrong_object", "door_swings_back",
/// "knocked_over", "drawer_stuck".
std::string_view nameOf(FailureKind kind);
const std::vector<FailureKind>& failureKinds();

/// The lab's mishaps, each a probability per primitive that could suffer it.
struct Mishaps {
    double drop = 0.0;           ///< per PLACE: the object slips out before it arrives
    double placeOffset = 0.0;    ///< per PLACE that arrives: it is let go off the spot
    double wrongObject = 0.0;    ///< per GRASP with a neighbour within `neighbourReach`
    double doorSwingsBack = 0.0; ///< per OPEN of a door that opened
    /// Per GRASP with a neighbour that topples (a bottle, a can) within `neighbourReach`: the
    /// hand knocks it over, and the GRASP goes on.
    double knockOver = 0.0;
    /// Per OPEN of a drawer: it sticks between `stuckMin` and `stuckMax` of its travel.
    double drawerSticks = 0.0;
    double stuckMin = 0.25;
    double stuckMax = 0.6;
    double offsetMin = 0.03;      ///< m: how far off a PLACE lets go, at least...
    double offsetMax = 0.07;      ///< ...and at most
    double dropMin = 0.05;        ///< m: how far short of its target a dropped object falls...
    double dropMax = 0.25;        ///< ...at most
    double neighbourReach = 0.10; ///< m: a neighbour this near (box to box) can be taken instead

    bool any() const {
        return drop > 0 || placeOffset > 0 || wrongObject > 0 || doorSwingsBack > 0 ||
               knockOver > 0 || drawerSticks > 0;
    }
    bool operator==(const Mishaps&) const = default;
};

struct FailureProfile {
    std::string name = "paper"; ///< the profile's name, or the file's
    /// The paper's GRASP and OPEN failures; unset: the run's --failure-rate.
    std::optional<double> graspMiss;
    std::optional<double> handleSlip;
    Mishaps mishaps;

    bool operator==(const FailureProfile&) const = default;
};

/// The shipped profiles, in order of severity: paper, lab, harsh.
const std::vector<std::string>& failureProfiles();

/// A shipped profile; std::invalid_argument lists the profiles for another name.
FailureProfile failureProfile(std::string_view name);

/// A profile as JSON: {"name", "base" (a shipped profile to start from), "grasp_miss",
/// "handle_slip", "drop", "place_offset", "wrong_object", "door_swings_back", "knock_over",
/// "drawer_sticks" (rates 0..1), "stuck_travel": [least, most] (fractions of a drawer's travel),
/// "offset_cm": [min, max], "drop_cm": [min, max], "neighbour_cm"}. A JsonError names the field
/// at fault and what it takes.
FailureProfile readFailureProfile(const nlohmann::json& j);

/// A shipped profile's name or a JSON file; a JsonError names the file and the field, or says
/// that the name is neither a profile nor a file.
FailureProfile loadFailureProfile(const std::string& nameOrFile);

nlohmann::json toJson(const FailureProfile& profile);

} // namespace evlm::sim
