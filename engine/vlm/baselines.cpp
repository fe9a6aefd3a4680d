#include "engine/vlm/baselines.h"

#include "engine/jsonerror.h"
#include "engine/vlm/annotatedview.h"

#include <nlohmann/json.hpp>

#include <algorithm>

namespace evlm::vlm {

namespace {

/// The ids the plan may name: the detected objects, and what the gripper holds.
std::vector<std::string> knownIds(const PlannerInput& in) {
    std::vector<std::string> ids = in.graph.ids();
    if (!in.held.empty() && std::find(ids.begin(), ids.end(), in.held) == ids.end()) {
        ids.push_back(in.held);
    }
    return ids;
}

/// "- banana: banana" per object: the id and the detector's label, nothing of the graph.
std::string objectList(const PlannerInput& in) {
    const auto byDetection = idsByDetection(in.graph, in.detections.size());
    std::string out;
    for (const auto& n : in.graph.nodes) {
        std::string label = n.category;
        for (std::size_t i = 0; i < byDetection.size(); ++i) {
            if (byDetection[i] == n.id) {
                label = in.detections[i].label;
            }
        }
        out += "- " + n.id + ": " + label + "\n";
    }
    if (!in.held.empty() && !in.graph.contains(in.held)) {
        out += "- " + in.held + ": (in the gripper)\n";
    }
    return out;
}

std::vector<ImagePart> annotatedImage(const PlannerInput& in) {
    if (in.frame.rgb.empty()) {
        return {};
    }
    return {pngPart(annotateDetections(in.frame.rgb, in.detections,
                                       idsByDetection(in.graph, in.detections.size())))};
}

std::string stepsText(const DualStagePlan& plan) {
    std::string out;
    if (plan.complete) {
        for (const auto& s : plan.complete->steps) {
            out += (out.empty() ? "" : "; ") + toText(s);
        }
    }
    return out;
}

} // namespace

std::string readStepListAnswer(const std::string& answer, const char* flag,
                               const std::vector<std::string>& known, const std::string& goal,
                               PlannerOutput& out) {
    const auto j = nlohmann::json::parse(answer, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
        return "the answer is not a JSON object";
    }
    out = {};
    if (j.contains("reasoning") && j["reasoning"].is_string()) {
        out.plan.reasoning = j["reasoning"].get<std::string>();
    } else if (j.contains("reasoning") && !j["reasoning"].is_null()) {
        return "\"reasoning\" must be text";
    }
    if (!j.contains(flag) || !j[flag].is_boolean()) {
        return std::string("\"") + flag + "\" must be true or false";
    }
    if (j[flag].get<bool>()) {
        return {}; // no stage: the goal is reached
    }
    if (!j.contains("steps") || !j["steps"].is_array() || j["steps"].empty()) {
        return std::string("\"") + flag + "\" is false but \"steps\" lists no step";
    }
    StagePlan stage{goal, {}};
    for (std::size_t i = 0; i < j["steps"].size(); ++i) {
        const std::string where = "steps[" + std::to_string(i) + "]";
        Action a;
        try {
            a = j["steps"][i].get<Action>();
        } catch (const JsonError& e) {
            return where + ": " + e.what();
        }
        for (const ObjectRef* ref : {&a.object, &a.target}) {
            if (ref->isPlaceholder()) {
                return where + " has a placeholder; name every object by its id";
            }
            if (!ref->isEmpty() && std::find(known.begin(), known.end(), ref->id) == known.end()) {
                return where + " (" + toText(a) + ") names \"" + ref->id +
                       "\", which is not one of the detected objects";
            }
        }
        if (const auto problems = a.problems(); !problems.empty()) {
            return where + " (" + toText(a) + "): " + problems.front();
        }
        stage.steps.push_back(std::move(a));
    }
    out.plan.complete = std::move(stage);
    return {};
}

VilaPlanner::VilaPlanner(VlmSession& session)
    : m_session(session) {}

PlannerOutput VilaPlanner::plan(const PlannerInput& in) {
    if (in.lastStep) {
        m_history.push_back(toText(*in.lastStep));
    }
    std::string history;
    for (const auto& h : m_history) {
        history += (history.empty() ? "" : "; ") + h;
    }
    const auto known = knownIds(in);
    PlannerOutput out;
    m_session.ask("vila",
                  {{"goal", in.goal},
                   {"held", in.held.empty() ? "nothing" : in.held},
                   {"history", history.empty() ? "none" : history},
                   {"operator", in.operatorNote.empty() ? "nothing" : in.operatorNote},
                   {"objects", objectList(in)}},
                  annotatedImage(in), [&](const std::string& answer) {
                      return readStepListAnswer(answer, "done", known, in.goal, out);
                  });
    return out;
}

ReplanVlmPlanner::ReplanVlmPlanner(VlmSession& session)
    : m_session(session) {}

PlannerOutput ReplanVlmPlanner::plan(const PlannerInput& in) {
    const auto known = knownIds(in);
    PlannerOutput out;
    m_session.ask("replanvlm",
                  {{"goal", in.goal},
                   {"held", in.held.empty() ? "nothing" : in.held},
                   {"previous_plan", m_previous.empty() ? "none (first plan)" : m_previous},
                   {"operator", in.operatorNote.empty() ? "nothing" : in.operatorNote},
                   {"objects", objectList(in)}},
                  annotatedImage(in), [&](const std::string& answer) {
                      return readStepListAnswer(answer, "goal_reached", known, in.goal, out);
                  });
    m_previous = stepsText(out.plan);
    return out;
}

} // namespace evlm::vlm
