#pragma once

// One run, assembled from the console's settings and the rig: the chat client and prompts, the
// module stack, the loop's worker, the session writer and the VLM usage counters, owned
// together and ended in the safe order (the loop's thread first). The run holds its own share
// of the rig, so the loop's thread never drives devices that are gone.

#include <QCoreApplication>
#include <QString>

#include <atomic>
#include <memory>
#include <string>

namespace evlm {
class CorrectionList;
class DigitalTwin;
class LoopWorker;
class ModuleStack;
class OperatorGate;
} // namespace evlm
namespace evlm::robot {
class Rig;
}
namespace evlm::session {
class SessionWriter;
}
namespace evlm::vlm {
class ChatClient;
class PromptLibrary;
} // namespace evlm::vlm
namespace evlm::widgets {
class ConsoleModel;
struct ConsoleSettings;
} // namespace evlm::widgets

namespace evlm::console {

class RobotTap;

/// VLM usage across the console's runs, counted on the loop's thread.
struct VlmUsage {
    std::atomic<long> calls{0};
    std::atomic<long> promptTokens{0};
    std::atomic<long> completionTokens{0};
};

struct AssembledRun {
    AssembledRun();
    ~AssembledRun();
    std::shared_ptr<robot::Rig> rig;
    std::unique_ptr<vlm::ChatClient> client;
    std::unique_ptr<vlm::PromptLibrary> prompts;
    std::unique_ptr<ModuleStack> modules;
    std::unique_ptr<session::SessionWriter> recorder;
    std::unique_ptr<LoopWorker> worker; ///< declared last: it ends first
    std::string sessionFolder;          ///< empty when the run is not recorded
    QString recordError;                ///< why it is not, when it should have been
};

/// What a run is assembled from; the references outlive the run.
struct RunInputs {
    const widgets::ConsoleSettings& settings;
    std::shared_ptr<robot::Rig> rig;
    RobotTap& robot;
    OperatorGate& gate;
    const CorrectionList& corrections;
    DigitalTwin* twin = nullptr;
};

class RunAssembler {
    Q_DECLARE_TR_FUNCTIONS(RunAssembler)

public:
    /// The run's parts, its worker not started; std::runtime_error with the text for the
    /// banner when a module cannot be built. A session that cannot be recorded leaves the run
    /// unrecorded, with recordError saying why.
    static std::unique_ptr<AssembledRun> assemble(const RunInputs& in);
    /// The model hears the run: frames, the believed graph, plans, proposals, steps, and the
    /// VLM's calls with their usage and cost (added to `usage`).
    static void showIn(AssembledRun& run, widgets::ConsoleModel* model,
                       const widgets::ConsoleSettings& settings, std::shared_ptr<VlmUsage> usage);

private:
    static void record(AssembledRun& run, const widgets::ConsoleSettings& settings);
};

} // namespace evlm::console
