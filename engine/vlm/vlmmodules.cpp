#include "engine/vlm/vlmmodules.h"

#include "engine/jsonerror.h"
#include "engine/logging.h"
#include "engine/planverifier.h"
#include "engine/utf8.h"

#include <stdexcept>

namespace evlm::vlm {

void to_json(nlohmann::json& j, const VlmCall& c) {
    j = {{"module", c.module},
         {"template_hash", c.templateHash},
         {"prompt", c.prompt},
         {"answer", c.answer},
         {"problem", c.problem},
         {"prompt_tokens", c.usage.prompt},
         {"completion_tokens", c.usage.completion},
         {"attempts", c.attempts},
         {"seconds", c.seconds}};
}

std::string_view nameOf(GraphFormat format) {
    return format == GraphFormat::Json ? "json" : "compact";
}

std::optional<GraphFormat> graphFormatFromString(std::string_view text) {
    if (text == "json") {
        return GraphFormat::Json;
    }
    if (text == "compact") {
        return GraphFormat::Compact;
    }
    return std::nullopt;
}

std::string VlmSession::graphText(const SceneGraph& graph) const {
    return graphFormat() == GraphFormat::Json ? nlohmann::json(graph).dump() : compactText(graph);
}

std::string VlmSession::graphFormatNote() const {
    return graphFormat() == GraphFormat::Json
               ? "JSON; an edge {\"from\": a, \"relation\": r, \"to\": b} reads \"a is r b\"; "
                 "front is nearer the robot"
               : "one line per object \"id: category, colour, state, attributes\", then one line "
                 "per relation \"a r b\", read \"a is r b\"; front is nearer the robot";
}

VlmSession::VlmSession(ChatBackend& client, PromptLibrary& prompts)
    : m_client(client)
    , m_prompts(prompts) {}

std::string VlmSession::ask(const std::string& name,
                            const std::map<std::string, std::string>& values,
                            const std::vector<ImagePart>& images,
                            const std::function<std::string(const std::string&)>& accept) {
    const PromptTemplate t = m_prompts.get(name);
    const std::string prompt = PromptLibrary::render(t.text, values);
    ChatRequest request;
    request.messages = {{"user", prompt, images}};
    request.schema = t.schema;
    request.schemaName = name;
    std::string problem;
    for (int round = 0; round < 2; ++round) {
        if (round == 1) {
            request.messages.push_back({"user",
                                        "Your answer could not be used: " + problem +
                                            ". Answer again, following the JSON schema exactly "
                                            "and naming only objects of the scene graph.",
                                        {}});
        }
        ChatResponse r;
        if (m_startObserver) {
            m_startObserver(name);
        }
        try {
            r = m_client.complete(request, &m_cancel);
        } catch (const std::exception& e) {
            // Whatever a backend throws stays here, as a message without the key.
            const std::string what = validUtf8(m_client.scrub(e.what()));
            keep({name, t.hash, prompt, {}, what, {}, 0, 0});
            qCWarning(lcVlm, "the %s call failed: %s", name.c_str(), what.c_str());
            throw std::runtime_error("the VLM " + name + " call failed: " + what);
        }
        // A server may echo the key back, in an answer or a refusal: it goes no further.
        r.content = validUtf8(m_client.scrub(std::move(r.content)));
        r.refusal = validUtf8(m_client.scrub(std::move(r.refusal)));
        const std::string answer = r.refusal.empty() ? r.content : std::string();
        try {
            problem = r.refusal.empty() ? accept(answer) : "the model refused: " + r.refusal;
        } catch (const std::exception& e) {
            // A reader that throws (a value the JSON library will not convert) refuses the
            // answer like any other problem: it is asked again, never let out of the module.
            problem = std::string("the answer could not be read: ") + e.what();
        }
        problem = validUtf8(m_client.scrub(std::move(problem)));
        keep({name, t.hash, prompt, r.content, problem, r.usage, r.attempts, r.seconds});
        if (problem.empty()) {
            qCInfo(lcVlm, "%s answered in %.1f s (%d prompt, %d completion tokens)", name.c_str(),
                   r.seconds, r.usage.prompt, r.usage.completion);
            return answer;
        }
        qCInfo(lcVlm, "%s answer refused: %s", name.c_str(), problem.c_str());
        request.messages.push_back({"assistant", r.content, {}});
    }
    throw std::runtime_error("the VLM " + name + " answered badly twice; last problem: " + problem +
                             ". Nothing was executed; check the model and the prompt");
}

void VlmSession::keep(VlmCall call) {
    m_calls.push_back(std::move(call));
    if (m_observer) {
        m_observer(m_calls.back());
    }
}

VlmValidator::VlmValidator(VlmSession& session)
    : m_session(session) {}

Feedback VlmValidator::validate(const ValidationInput& in) {
    std::string remaining;
    for (const auto& s : in.remaining) {
        remaining += (remaining.empty() ? "" : "; ") + toText(s);
    }
    Feedback out;
    try {
        m_session.ask("validator",
                      {{"step", toText(in.step)},
                       {"sub_goal", in.subGoal},
                       {"remaining", remaining.empty() ? "none" : remaining},
                       {"gripper", !in.holdingAfter   ? "unknown"
                                   : *in.holdingAfter ? "it holds an object"
                                                      : "it holds nothing"},
                       {"robot", !in.robotSucceeded   ? std::string("unknown")
                                 : *in.robotSucceeded ? std::string("it ran to its end")
                                                      : "it failed: " + in.robotReport},
                       {"graph_before", m_session.graphText(in.before)},
                       {"graph_after", m_session.graphText(in.after)},
                       {"graph_format", m_session.graphFormatNote()},
                       {"diff", diffGraphs(in.before, in.after).describe()}},
                      {}, [&](const std::string& answer) -> std::string {
                          const auto j = nlohmann::json::parse(answer, nullptr, false);
                          if (j.is_discarded()) {
                              return "the answer is not JSON";
                          }
                          try {
                              out = j.get<Feedback>();
                          } catch (const JsonError& e) {
                              return e.what();
                          }
                          return {};
                      });
    } catch (const std::exception& e) {
        // No usable judgement is no judgement: neither a yes nor a no the planner could act on.
        // The loop ends the run before the next motion.
        throw std::runtime_error("the validator could not judge " + toText(in.step) + ": " +
                                 e.what());
    }
    return out;
}

std::string readPlannerAnswer(const std::string& answer, PlannerOutput& out) {
    auto j = nlohmann::json::parse(answer, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
        return "the answer is not a JSON object";
    }
    out = {};
    if (j.contains("impossible") && j["impossible"].is_string() &&
        !j["impossible"].get<std::string>().empty()) {
        out.impossible = true;
        out.impossibleReason = j["impossible"].get<std::string>();
    }
    nlohmann::json plan = nlohmann::json::object();
    for (const char* key : {"reasoning", "explore", "complete"}) {
        if (j.contains(key)) {
            plan[key] = j[key];
        }
    }
    try {
        out.plan = plan.get<DualStagePlan>();
    } catch (const JsonError& e) {
        return e.what();
    }
    return {};
}

VlmPlanner::VlmPlanner(VlmSession& session)
    : m_session(session) {}

PlannerOutput VlmPlanner::plan(const PlannerInput& input) {
    // What the gripper holds is often out of the camera's view; plans may still name it.
    PlannerInput in = input;
    in.graph = withHeldObject(std::move(in.graph), in.held);
    const std::string graph = m_session.graphText(in.graph);
    const std::string held = in.held.empty() ? "nothing" : in.held;
    std::string feedback = "none (first step)";
    if (in.feedback && in.lastStep) {
        feedback = toText(*in.lastStep) + " -> " + nlohmann::json(*in.feedback).dump();
    }
    PlannerOutput out;
    // Ids must exist; the rest is the plan verifier's (criteria b and c) in self-reflection.
    auto accept = [&](const std::string& answer) -> std::string {
        if (auto problem = readPlannerAnswer(answer, out); !problem.empty()) {
            return problem;
        }
        for (StageKind kind : {StageKind::Explore, StageKind::Complete}) {
            if (const StagePlan* s = out.plan.stage(kind)) {
                for (const auto& step : s->steps) {
                    for (const ObjectRef* ref : {&step.object, &step.target}) {
                        if (!ref->isEmpty() && !ref->isPlaceholder() &&
                            !in.graph.contains(ref->id)) {
                            return std::string(nameOf(kind)) + " step " + toText(step) +
                                   " names \"" + ref->id + "\", which is not in the scene graph";
                        }
                    }
                }
            }
        }
        return {};
    };
    m_session.ask("planner",
                  {{"goal", in.goal},
                   {"held", held},
                   {"feedback", feedback},
                   {"operator", in.operatorNote.empty() ? "nothing" : in.operatorNote},
                   {"graph", graph},
                   {"graph_format", m_session.graphFormatNote()}},
                  {}, accept);
    auto findings = verifyPlan(in.graph, in.held, out.plan);
    if (findings.empty() || out.impossible) {
        return out;
    }
    // Self-reflection: the model revises its plan with the verifier's findings.
    m_session.ask("reflection",
                  {{"findings", describeFindings(findings)},
                   {"goal", in.goal},
                   {"held", held},
                   {"plan", nlohmann::json(out.plan).dump()},
                   {"graph", graph},
                   {"graph_format", m_session.graphFormatNote()}},
                  {}, [&](const std::string& answer) -> std::string {
                      if (auto problem = accept(answer); !problem.empty()) {
                          return problem;
                      }
                      const auto left = verifyPlan(in.graph, in.held, out.plan);
                      return left.empty()
                                 ? std::string()
                                 : "the revised plan still breaks rules: " + describeFindings(left);
                  });
    return out;
}

} // namespace evlm::vlm
