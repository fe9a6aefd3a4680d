#pragma once

// The events of a session folder as typed values: what SessionWriter writes and SessionReader
// gives back. The format itself (one JSON object a line in events.jsonl, frames and masks as
// PNG) is described in engine/session/README.md, with its version.

#include "engine/taskloop.h"
#include "engine/vlm/vlmmodules.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace evlm::session {

/// The version SessionWriter writes in the "session" header line; the reader reads this one
/// and version 0 (sessions from before the header, which had the same events).
inline constexpr int kFormatVersion = 1;

/// "session": the first line of every session written since version 1.
struct HeaderEvent {
    int version = kFormatVersion;
};

/// "scene": what the run was done on. The simulator's scene, or a real rig's description.
struct SceneEvent {
    std::string scene; ///< a scene's name: "task5_fruit_drawer"
    std::string file;
    std::optional<std::uint64_t> seed; ///< of the injected failures, when the runner set one
    double failureRate = 0.0;
    std::string backends; ///< "perception offline, planner vlm, validator offline"
    std::string rig;      ///< "simulated UR5 with Robotiq 2F-85; simulated RealSense D435"
    /// The simulated camera's and detector's noise profile, as its JSON (name and every
    /// figure); null when the run did not say (a real rig, sessions before it was recorded).
    nlohmann::json perceptionNoise;
    /// The simulator's failure profile, as its JSON; null when the run did not say (a real rig,
    /// sessions before it was recorded: the paper's injection alone).
    nlohmann::json failureProfile;
};

/// "started"
struct StartedEvent {
    std::string goal;
    int maxSteps = 0;
    double timeLimitSeconds = 0.0;
    ApprovalMode approval = ApprovalMode::Autonomous;
    ReplanPolicy replan = ReplanPolicy::EveryStep;
    bool selfReflection = true;
    bool validator = true;
};

/// One detection of a recorded frame: its box and, since version 1, its mask's PNG.
struct RecordedDetection {
    std::string label;
    double score = 1.0;
    ImageBox box;
    std::string maskFile; ///< relative to the session folder; empty when not recorded
};

/// "frame": the camera frame as PNG and what the detector found in it.
struct FrameEvent {
    std::int64_t sequence = 0;
    std::string file; ///< relative to the session folder: "frames/000003.png"
    std::vector<RecordedDetection> detections;
};

/// "graph": the scene graph the planner and validator saw (the perceived one, corrected).
struct GraphEvent {
    SceneGraph graph;
};

/// "plan": the planner's answer and the plan verifier's findings.
struct PlanEvent {
    PlannerOutput output;
    std::vector<PlanFinding> findings;
};

/// "proposal": a step offered to the approval gate.
struct ProposalEvent {
    StepProposal proposal;
};

/// "decision": what the gate (the operator, or no one when none was due) decided.
struct DecisionEvent {
    StepProposal proposal;
    Decision decision;
};

/// "executed": a step that ran, or was skipped or refused, with its feedback.
struct ExecutedEvent {
    StepRecord record;
};

/// "feedback"
struct FeedbackEvent {
    Feedback feedback;
};

/// "finished": how the run ended (history is in the executed events).
struct FinishedEvent {
    RunResult result;
};

/// "corrections": the operator's corrections as they stand from now on.
struct CorrectionsEvent {
    std::vector<GraphCorrection> corrections;
};

/// "vlm_call": one exchange with a VLM, everything but the key.
struct VlmCallEvent {
    vlm::VlmCall call;
};

/// "judged": what the simulator's true state says about the goal after the run.
struct JudgedEvent {
    bool goalReached = false;
};

/// "question": the validator could not tell whether a step worked, and the operator is asked;
/// "answer" is set when the operator's verdict came ("yes", "no", "not_sure"), in an event of
/// its own ("operator_verdict").
struct QuestionEvent {
    VerdictQuestion question;
    std::optional<OperatorVerdict> answer;
};

using EventData =
    std::variant<HeaderEvent, SceneEvent, StartedEvent, FrameEvent, GraphEvent, PlanEvent,
                 ProposalEvent, DecisionEvent, ExecutedEvent, FeedbackEvent, FinishedEvent,
                 CorrectionsEvent, VlmCallEvent, JudgedEvent, QuestionEvent>;

struct Event {
    double t = 0.0; ///< seconds since the session was opened
    int line = 0;   ///< in events.jsonl, from 1
    EventData data;

    /// The event's name in the file: "session", "scene", "frame", ...
    std::string_view type() const;
    template <typename T>
    const T* as() const {
        return std::get_if<T>(&data);
    }
};

/// The name each event type has in the file.
std::string_view typeName(const EventData& data);

/// The JSON line of an event (without "t"), as the writer writes it.
nlohmann::json toJson(const EventData& data);

/// Spellings of the enums the events carry, shared by the writer and the reader.
std::string_view nameOf(ApprovalMode mode); ///< "autonomous", "every_step", "marked_objects"
std::optional<ApprovalMode> approvalModeFromString(std::string_view text);
std::string_view nameOf(ReplanPolicy policy); ///< "every_step", "on_change"
std::optional<ReplanPolicy> replanPolicyFromString(std::string_view text);

} // namespace evlm::session
