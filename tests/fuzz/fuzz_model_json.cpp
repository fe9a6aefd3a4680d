// The data model's JSON forms (scene graph, dual-stage plan, feedback, action, correction,
// plan finding, and the text form of steps) on arbitrary bytes: the first byte picks the type;
// only JsonError (and std::invalid_argument from the text form) may leave.

#include "engine/action.h"
#include "engine/belief.h"
#include "engine/corrections.h"
#include "engine/feedback.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/plan.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        switch (data[0] % 7) {
        case 0: {
            const auto g = evlm::fromJsonText<evlm::SceneGraph>(text);
            (void)evlm::compactText(g);
            // The belief takes any graph (a VLM's, an operator's) and throws nothing: twice, so
            // that what the second frame lacks is remembered, with depth that shows nothing.
            {
                evlm::Belief belief(evlm::KnowledgeBase::builtIn());
                evlm::Frame frame;
                frame.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(1.0f));
                belief.observe(g, frame, g.nodes.empty() ? "" : g.nodes.front().id);
                belief.observe(evlm::SceneGraph{}, frame, "");
                const evlm::SceneGraph believed = belief.graph();
                for (const auto& n : believed.nodes) {
                    (void)evlm::Belief::lastSeenOf(n);
                }
                if (!believed.problems().empty() && g.problems().empty()) {
                    __builtin_trap(); // a sound graph's belief is sound
                }
            }
            // Places on its surfaces: the nodes' size attributes are read as numbers.
            if (g.nodes.size() >= 2) {
                const std::string& a = g.nodes[0].id;
                const std::string& b = g.nodes[1].id;
                (void)evlm::aimPoint(evlm::PlaceSpot::in("front_left"), g, a, b);
                (void)evlm::aimPoint(evlm::PlaceSpot::beside(evlm::Side::Behind, b), g, a, b);
                (void)evlm::spotHolds(evlm::PlaceSpot::in("middle"), g, a, b);
            }
            break;
        }
        case 1: {
            const auto p = evlm::fromJsonText<evlm::DualStagePlan>(text);
            (void)evlm::verifyPlan(evlm::SceneGraph{}, "", p);
            break;
        }
        case 2:
            (void)evlm::fromJsonText<evlm::Feedback>(text);
            break;
        case 3:
            (void)evlm::toText(evlm::fromJsonText<evlm::Action>(text));
            break;
        case 4:
            (void)evlm::fromJsonText<evlm::GraphCorrection>(text);
            break;
        case 5:
            (void)evlm::fromJsonText<evlm::PlanFinding>(text);
            break;
        default:
            // The steps an operator types or edits: "PLACE apple on table left of plate".
            try {
                for (const auto& a : evlm::parseActions(text)) {
                    (void)evlm::toText(a);
                }
            } catch (const std::invalid_argument&) {
            }
            break;
        }
    } catch (const evlm::JsonError&) {
    }
    return 0;
}
