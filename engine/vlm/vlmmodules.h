#pragma once

// The VLM backends of the planner (with self-reflection) and the validator, behind the same
// interfaces as the offline ones. Every answer is checked against its schema and the scene: a
// bad answer is asked again once with the error spelled out; still bad, the call fails with a
// message for the operator, and nothing it said reaches the robot.

#include "engine/modules.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/promptlibrary.h"

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace evlm::vlm {

/// One exchange with the endpoint, for the session record and the token counts.
struct VlmCall {
    std::string module; ///< "planner", "reflection", "validator"
    std::string templateHash;
    std::string prompt;  ///< as sent (text parts)
    std::string answer;  ///< raw
    std::string problem; ///< why the answer was refused; empty when it was used
    TokenUsage usage;
    int attempts = 0;
    double seconds = 0.0;
};

/// How the prompts write a scene graph: JSON as the data model has it, or the compact text form
/// (engine/scenegraph.h, compactText), which keeps everything a planner reasons with.
enum class GraphFormat { Json, Compact };

std::string_view nameOf(GraphFormat format);
std::optional<GraphFormat> graphFormatFromString(std::string_view text);

/// The exchange as a session records it ("vlm_call" events): everything but the key, which
/// the call never sees.
void to_json(nlohmann::json& j, const VlmCall& call);

/// Shared by the VLM modules: a client, the prompts, a log of calls and a cancel flag.
class VlmSession {
public:
    VlmSession(ChatBackend& client, PromptLibrary& prompts);

    /// Renders `name` with `values`, asks, and passes the answer to `accept`, which returns an
    /// empty string for a usable answer or the problem. A refused answer is asked again once
    /// with the problem; throws std::runtime_error when the second is refused too, or on a
    /// ChatError.
    std::string ask(const std::string& name, const std::map<std::string, std::string>& values,
                    const std::vector<ImagePart>& images,
                    const std::function<std::string(const std::string&)>& accept);

    const std::vector<VlmCall>& calls() const { return m_calls; }
    /// Called on the loop's thread after every exchange: the session recorder keeps prompts as
    /// sent, raw answers, template hashes and token usage.
    void setCallObserver(std::function<void(const VlmCall&)> observer) {
        m_observer = std::move(observer);
    }
    std::atomic<bool>& cancelFlag() { return m_cancel; }
    /// Ends the exchange in flight, and every later one, from any thread: the module's call
    /// fails with a message. For stopping a run; a new run gets a new session.
    void cancel() { m_cancel.store(true); }
    /// Lets calls go out again (a new run on the same session).
    void resume() { m_cancel.store(false); }
    /// Called on the loop's thread when an exchange starts (the console shows it in flight).
    void setCallStartObserver(std::function<void(const std::string& module)> observer) {
        m_startObserver = std::move(observer);
    }

    void setGraphFormat(GraphFormat format) { m_format.store(format); }
    GraphFormat graphFormat() const { return m_format.load(); }
    /// The graph as the prompts write it, and the note that tells the model how to read it.
    std::string graphText(const SceneGraph& graph) const;
    std::string graphFormatNote() const;

private:
    ChatBackend& m_client;
    PromptLibrary& m_prompts;
    void keep(VlmCall call);

    std::vector<VlmCall> m_calls;
    std::function<void(const VlmCall&)> m_observer;
    std::function<void(const std::string&)> m_startObserver;
    std::atomic<bool> m_cancel{false}; // set by stop from any thread; checked by the client
    std::atomic<GraphFormat> m_format{GraphFormat::Json};
};

class VlmValidator : public ExecutionValidator {
public:
    explicit VlmValidator(VlmSession& session);
    Feedback validate(const ValidationInput& input) override;

private:
    VlmSession& m_session;
};

class VlmPlanner : public TaskPlanner {
public:
    explicit VlmPlanner(VlmSession& session);
    /// Throws std::runtime_error when no valid plan came back after self-reflection.
    PlannerOutput plan(const PlannerInput& input) override;

private:
    VlmSession& m_session;
};

/// Reads a planner or self-reflection answer; the problem, if any, names the field.
std::string readPlannerAnswer(const std::string& answer, PlannerOutput& out);

} // namespace evlm::vlm
