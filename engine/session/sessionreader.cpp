#include "engine/session/sessionreader.h"

#include "engine/jsonreader.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace evlm::session {

namespace {

using detail::JsonReader;
using nlohmann::json;

// Spellings read back; the enums' nameOf() is the one spelling written.
template <typename E>
E parseName(const JsonReader& r, std::initializer_list<E> values) {
    const std::string text = r.string();
    std::string choices;
    for (E v : values) {
        if (nameOf(v) == text) {
            return v;
        }
        choices += (choices.empty() ? "" : ", ") + std::string(nameOf(v));
    }
    r.fail("unknown value \"" + text + "\"; expected one of " + choices);
}

StageKind stage(const JsonReader& r) {
    return parseName(r, {StageKind::Explore, StageKind::Complete});
}

/// A value of a type with its own from_json, with errors under the event's field.
template <typename T>
T typed(const JsonReader& r) {
    try {
        return r.value().get<T>();
    } catch (const JsonError& e) {
        throw JsonError(r.path() + (e.path().empty() ? "" : "." + e.path()), e.problem());
    } catch (const json::exception& e) {
        r.fail(e.what());
    }
}

std::string optionalText(const JsonReader& r, std::string_view key) {
    return r.optionalString(key);
}

double optionalNumber(const JsonReader& r, std::string_view key, double fallback = 0.0) {
    auto f = r.optionalField(key);
    return f ? f->number() : fallback;
}

int optionalInt(const JsonReader& r, std::string_view key, int fallback = 0) {
    auto f = r.optionalField(key);
    return f ? f->integer() : fallback;
}

bool optionalBool(const JsonReader& r, std::string_view key, bool fallback = false) {
    auto f = r.optionalField(key);
    return f ? f->boolean() : fallback;
}

std::vector<PlanFinding> findings(const JsonReader& r) {
    auto f = r.optionalField("findings");
    return f ? typed<std::vector<PlanFinding>>(*f) : std::vector<PlanFinding>{};
}

StepProposal proposal(const JsonReader& r) {
    StepProposal p;
    p.index = r.field("index").integer();
    p.step = typed<Action>(r.field("step"));
    p.stage = stage(r.field("stage"));
    p.subGoal = optionalText(r, "sub_goal");
    p.findings = findings(r);
    return p;
}

EventData decodeScene(const JsonReader& r) {
    SceneEvent e;
    e.scene = optionalText(r, "scene");
    e.file = optionalText(r, "file");
    if (auto s = r.optionalField("seed")) {
        if (!s->value().is_number_unsigned()) {
            s->fail("expected a whole number, found " + detail::describeType(s->value()));
        }
        e.seed = s->value().get<std::uint64_t>();
    }
    e.failureRate = optionalNumber(r, "failure_rate");
    e.backends = optionalText(r, "backends");
    e.rig = optionalText(r, "rig");
    if (auto n = r.optionalField("perception_noise")) {
        n->expectMap();
        e.perceptionNoise = n->value();
    }
    if (auto f = r.optionalField("failure_profile")) {
        f->expectMap();
        e.failureProfile = f->value();
    }
    return e;
}

EventData decodeStarted(const JsonReader& r) {
    StartedEvent e;
    e.goal = r.requiredString("goal");
    e.maxSteps = optionalInt(r, "max_steps");
    e.timeLimitSeconds = optionalNumber(r, "time_limit_s");
    if (auto a = r.optionalField("approval")) {
        e.approval = parseName(
            *a, {ApprovalMode::Autonomous, ApprovalMode::EveryStep, ApprovalMode::MarkedObjects});
    }
    if (auto p = r.optionalField("replan")) {
        e.replan = parseName(*p, {ReplanPolicy::EveryStep, ReplanPolicy::OnChange});
    }
    e.selfReflection = optionalBool(r, "self_reflection", true);
    e.validator = optionalBool(r, "validator", true);
    return e;
}

EventData decodeFrame(const JsonReader& r) {
    FrameEvent e;
    e.sequence = r.field("sequence").integer();
    e.file = optionalText(r, "file");
    if (auto list = r.optionalField("detections")) {
        list->expectArray();
        for (std::size_t i = 0; i < list->size(); ++i) {
            const JsonReader d = list->element(i);
            RecordedDetection det;
            det.label = d.optionalString("label");
            det.score = optionalNumber(d, "score", 1.0);
            if (auto b = d.optionalField("box")) {
                b->expectArray();
                if (b->size() != 4) {
                    b->fail("expected [x, y, width, height]");
                }
                det.box = {b->element(0).integer(), b->element(1).integer(),
                           b->element(2).integer(), b->element(3).integer()};
            }
            det.maskFile = d.optionalString("mask");
            e.detections.push_back(std::move(det));
        }
    }
    return e;
}

EventData decodeGraph(const JsonReader& r) {
    return GraphEvent{typed<SceneGraph>(r.field("graph"))};
}

EventData decodePlan(const JsonReader& r) {
    PlanEvent e;
    e.output.plan = typed<DualStagePlan>(r.field("plan"));
    e.output.impossible = optionalBool(r, "impossible");
    e.output.impossibleReason = optionalText(r, "impossible_reason");
    e.output.gaveUp = optionalBool(r, "gave_up");
    e.findings = findings(r);
    return e;
}

EventData decodeProposal(const JsonReader& r) {
    return ProposalEvent{proposal(r)};
}

EventData decodeDecision(const JsonReader& r) {
    DecisionEvent e{proposal(r), {}};
    e.decision.kind =
        parseName(r.field("decision"),
                  {Decision::Kind::Approve, Decision::Kind::Edit, Decision::Kind::Replace,
                   Decision::Kind::Skip, Decision::Kind::Insert, Decision::Kind::Stop});
    e.decision.note = optionalText(r, "note");
    e.decision.automatic = optionalBool(r, "automatic");
    if (auto a = r.optionalField("action")) {
        e.decision.action = typed<Action>(*a);
    }
    return e;
}

EventData decodeExecuted(const JsonReader& r) {
    StepRecord s;
    s.index = r.field("index").integer();
    s.step = typed<Action>(r.field("step"));
    s.stage = stage(r.field("stage"));
    s.subGoal = optionalText(r, "sub_goal");
    if (auto d = r.optionalField("decision")) {
        s.decision = parseName(*d, {StepDecision::Autonomous, StepDecision::Approve,
                                    StepDecision::Edit, StepDecision::Replace, StepDecision::Skip,
                                    StepDecision::Insert, StepDecision::Refused});
    }
    s.result.outcome =
        parseName(r.field("outcome"), {PrimitiveOutcome::Succeeded, PrimitiveOutcome::Failed,
                                       PrimitiveOutcome::Stopped, PrimitiveOutcome::Fault});
    s.result.message = optionalText(r, "message");
    s.result.seconds = optionalNumber(r, "seconds");
    s.result.injectedFailure = optionalBool(r, "injected_failure");
    s.result.injectedKind = optionalText(r, "injected_kind");
    s.result.injectedDetail = optionalText(r, "injected_detail");
    s.result.injectedHarmless = optionalBool(r, "injected_harmless");
    if (auto f = r.optionalField("stopped_at")) {
        s.result.stoppedAt = typed<std::array<double, 6>>(*f);
        s.result.contactDetail = optionalText(r, "contact_detail");
    }
    if (auto f = r.optionalField("feedback")) {
        s.feedback = typed<Feedback>(*f);
    }
    return ExecutedEvent{std::move(s)};
}

EventData decodeFeedback(const JsonReader& r) {
    return FeedbackEvent{typed<Feedback>(r.field("feedback"))};
}

EventData decodeFinished(const JsonReader& r) {
    RunResult res;
    res.outcome =
        parseName(r.field("outcome"),
                  {RunOutcome::Success, RunOutcome::Impossible, RunOutcome::StepLimit,
                   RunOutcome::TimeLimit, RunOutcome::Stopped, RunOutcome::RobotFault,
                   RunOutcome::PlannerError, RunOutcome::PerceptionError,
                   RunOutcome::ValidatorError, RunOutcome::GaveUp, RunOutcome::Uncertain});
    res.message = optionalText(r, "message");
    res.steps = optionalInt(r, "steps");
    res.plannerCalls = optionalInt(r, "planner_calls");
    res.validatorCalls = optionalInt(r, "validator_calls");
    res.perceptionCalls = optionalInt(r, "perception_calls");
    res.seconds = optionalNumber(r, "seconds");
    return FinishedEvent{std::move(res)};
}

EventData decodeCorrections(const JsonReader& r) {
    return CorrectionsEvent{typed<std::vector<GraphCorrection>>(r.field("corrections"))};
}

EventData decodeVlmCall(const JsonReader& r) {
    vlm::VlmCall c;
    c.module = r.requiredString("module");
    c.templateHash = optionalText(r, "template_hash");
    c.prompt = optionalText(r, "prompt");
    c.answer = optionalText(r, "answer");
    c.problem = optionalText(r, "problem");
    c.usage.prompt = optionalInt(r, "prompt_tokens");
    c.usage.completion = optionalInt(r, "completion_tokens");
    c.usage.total = c.usage.prompt + c.usage.completion;
    c.attempts = optionalInt(r, "attempts");
    c.seconds = optionalNumber(r, "seconds");
    return VlmCallEvent{std::move(c)};
}

EventData decodeJudged(const JsonReader& r) {
    return JudgedEvent{r.requiredBool("goal_reached")};
}

EventData decodeQuestion(const JsonReader& r, const std::string& type) {
    QuestionEvent e;
    e.question.index = optionalInt(r, "index");
    e.question.step = typed<Action>(r.field("step"));
    e.question.subGoal = optionalText(r, "sub_goal");
    e.question.question = optionalText(r, "question");
    e.question.why = optionalText(r, "why");
    e.question.looks = optionalInt(r, "looks");
    if (auto objects = r.optionalField("objects")) {
        objects->expectArray();
        for (std::size_t i = 0; i < objects->size(); ++i) {
            e.question.objects.push_back(objects->element(i).string());
        }
    }
    if (type == "operator_verdict") {
        e.answer = parseName(r.field("verdict"),
                             {OperatorVerdict::Yes, OperatorVerdict::No, OperatorVerdict::Unsure});
    }
    return e;
}

EventData decode(const std::string& type, const JsonReader& r, int& version) {
    if (type == "session") {
        version = r.field("version").integer();
        if (version > kFormatVersion) {
            r.failAt("version", "the session was written in format version " +
                                    std::to_string(version) + "; this build reads up to " +
                                    std::to_string(kFormatVersion) +
                                    ": open it with a newer console");
        }
        return HeaderEvent{version};
    }
    if (type == "question" || type == "operator_verdict") {
        return decodeQuestion(r, type);
    }
    static const std::pair<std::string_view, EventData (*)(const JsonReader&)> kDecoders[] = {
        {"scene", decodeScene},
        {"started", decodeStarted},
        {"frame", decodeFrame},
        {"graph", decodeGraph},
        {"plan", decodePlan},
        {"proposal", decodeProposal},
        {"decision", decodeDecision},
        {"executed", decodeExecuted},
        {"feedback", decodeFeedback},
        {"finished", decodeFinished},
        {"corrections", decodeCorrections},
        {"vlm_call", decodeVlmCall},
        {"judged", decodeJudged},
    };
    for (const auto& [name, decoder] : kDecoders) {
        if (type == name) {
            return decoder(r);
        }
    }
    r.failAt("event", "unknown event \"" + type +
                          "\"; this build knows session, scene, started, frame, graph, plan, "
                          "proposal, decision, executed, feedback, finished, corrections, "
                          "vlm_call, judged, question and operator_verdict");
}

Event parse(const std::string& line, const std::string& where, int& version) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded()) {
        throw SessionError(where + ": not a JSON object (a damaged line)");
    }
    try {
        const JsonReader r(j, "");
        r.expectMap();
        Event e;
        e.t = optionalNumber(r, "t");
        e.data = decode(r.requiredString("event"), r, version);
        return e;
    } catch (const JsonError& e) {
        throw SessionError(where + ": " + e.what());
    } catch (const json::exception& e) {
        throw SessionError(where + ": " + e.what());
    }
}

} // namespace

bool SessionReader::isSession(const std::string& folder) {
    std::error_code ec;
    return std::filesystem::is_regular_file(std::filesystem::path(folder) / "events.jsonl", ec);
}

Event SessionReader::parseLine(const std::string& line, const std::string& where) {
    int version = kFormatVersion;
    return parse(line, where, version);
}

Session SessionReader::read(const std::string& folder) {
    namespace fs = std::filesystem;
    const fs::path file = fs::path(folder) / "events.jsonl";
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        if (!fs::is_directory(folder, ec)) {
            throw SessionError(folder + ": no such folder; name a session folder (one with an "
                                        "events.jsonl)");
        }
        std::vector<std::string> trials;
        for (const auto& entry : fs::directory_iterator(folder, ec)) {
            if (entry.is_directory() && fs::is_regular_file(entry.path() / "events.jsonl", ec)) {
                trials.push_back(entry.path().filename().string());
            }
        }
        std::sort(trials.begin(), trials.end());
        if (!trials.empty()) {
            throw SessionError(
                folder + " holds " + std::to_string(trials.size()) + " sessions, not one (" +
                trials.front() + (trials.size() > 1 ? ", ..." : "") +
                "); name one of them: " + (fs::path(folder) / trials.front()).string());
        }
        throw SessionError(folder + " is not a recorded session: it has no events.jsonl");
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw SessionError(file.string() + ": cannot be read");
    }
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        lines.push_back(std::move(line));
    }
    while (!lines.empty() && lines.back().empty()) {
        lines.pop_back();
    }
    Session s;
    s.folder = folder;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        if (lines[i].empty()) {
            continue;
        }
        const int number = static_cast<int>(i) + 1;
        if (i + 1 == lines.size() && !json::accept(lines[i])) {
            s.cutShort = true; // a crash only ever cuts the last line short
            break;
        }
        int version = s.version;
        Event e = parse(lines[i], file.string() + ":" + std::to_string(number), version);
        e.line = number;
        if (e.as<HeaderEvent>()) {
            s.version = version;
        }
        s.events.push_back(std::move(e));
    }
    return s;
}

} // namespace evlm::session
