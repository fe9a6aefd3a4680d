#include "app/console/runassembler.h"

#include "app/console/rigview.h"
#include "engine/corrections.h"
#include "engine/knowledgebase.h"
#include "engine/loopworker.h"
#include "engine/modulestack.h"
#include "engine/operatorgate.h"
#include "engine/session/sessionwriter.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/promptlibrary.h"
#include "robot/rig.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/perceptionnoise.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedcamera.h"
#include "widgets/consolemodel.h"
#include "widgets/consolesettings.h"

#include <QDateTime>
#include <QDir>

#include <map>
#include <stdexcept>

namespace evlm::console {

AssembledRun::AssembledRun() = default;
AssembledRun::~AssembledRun() = default;

std::unique_ptr<AssembledRun> RunAssembler::assemble(const RunInputs& in) {
    auto run = std::make_unique<AssembledRun>();
    run->rig = in.rig;
    const widgets::ConsoleSettings& settings = in.settings;
    const robot::Simulation* sim = in.rig->simulation();
    run->client = std::make_unique<vlm::ChatClient>(settings.endpoint());
    run->prompts = std::make_unique<vlm::PromptLibrary>(vlm::builtInPromptDir(),
                                                        settings.promptDir.toStdString());
    ModuleOptions options;
    options.graphFormat = settings.graphFormat;
    options.offlinePlanner.maxRepeatedFailures = settings.giveUpAfter;
    run->modules = std::make_unique<ModuleStack>(
        settings.backends, KnowledgeBase::builtIn(),
        sim ? std::map<std::string, FormalGoal>{{sim->scene().goal, sim->scene().formalGoal}}
            : std::map<std::string, FormalGoal>{},
        run->client.get(), run->prompts.get(), options);
    LoopParts parts;
    parts.camera = &in.rig->camera();
    parts.detector = &in.rig->detector();
    parts.robot = &in.robot;
    parts.gate = &in.gate;
    parts.corrections = &in.corrections;
    run->modules->fill(parts);
    parts.twin = in.twin;
    LoopConfig config;
    config.maxSteps = settings.maxSteps;
    run->modules->adjust(config);
    run->worker = std::make_unique<LoopWorker>(parts, config);
    if (!settings.sessionDir.isEmpty()) {
        record(*run, settings);
    }
    return run;
}

void RunAssembler::record(AssembledRun& run, const widgets::ConsoleSettings& settings) {
    robot::Simulation* sim = run.rig->simulation();
    const std::string name = sim ? sim->scene().name : std::string("rig");
    const QString folder =
        QDir(settings.sessionDir)
            .filePath(QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss")) +
                      QLatin1Char('-') + QString::fromStdString(name));
    try {
        run.recorder = std::make_unique<session::SessionWriter>(folder.toStdString());
        run.recorder->scene(
            {sim ? sim->scene().name : std::string(), sim ? sim->scene().file : std::string(),
             std::nullopt, settings.rig.failureRate, settings.backends.describe(),
             run.rig->describe(),
             sim ? sim::toJson(run.rig->simulation()->simulatedCamera().noise()) : nlohmann::json(),
             sim && run.rig->simulation()->simulatedArm()
                 ? sim::toJson(sim::loadFailureProfile(settings.rig.failureProfile))
                 : nlohmann::json()});
        run.worker->addObserver(run.recorder.get());
        run.sessionFolder = folder.toStdString();
    } catch (const std::exception& e) {
        run.recordError = tr("The session cannot be recorded (%1); the run goes on unrecorded. "
                             "Choose another session folder in Settings.")
                              .arg(QString::fromUtf8(e.what()));
        run.recorder.reset();
    }
}

void RunAssembler::showIn(AssembledRun& run, widgets::ConsoleModel* model,
                          const widgets::ConsoleSettings& settings,
                          std::shared_ptr<VlmUsage> usage) {
    LoopWorker* worker = run.worker.get();
    QObject::connect(worker, &LoopWorker::frameCaptured, model, &widgets::ConsoleModel::setFrame);
    // The scene graph panel shows what the loop believes: remembered objects drawn apart.
    QObject::connect(worker, &LoopWorker::graphBelieved, model,
                     &widgets::ConsoleModel::setPerceived);
    QObject::connect(worker, &LoopWorker::planUpdated, model, &widgets::ConsoleModel::setPlan);
    QObject::connect(worker, &LoopWorker::stepProposed, model, &widgets::ConsoleModel::setProposal);
    QObject::connect(worker, &LoopWorker::stepExecuted, model, &widgets::ConsoleModel::addExecuted);
    vlm::VlmSession* s = run.modules->session();
    if (!s) {
        return;
    }
    const double promptPrice = settings.promptPricePerMillion / 1e6;
    const double completionPrice = settings.completionPricePerMillion / 1e6;
    s->setCallStartObserver([model](const std::string& module) {
        const QString m = QString::fromStdString(module);
        QMetaObject::invokeMethod(
            model, [model, m] { model->setVlmInFlight(m); }, Qt::QueuedConnection);
    });
    session::SessionWriter* recorder = run.recorder.get();
    s->setCallObserver(
        [model, recorder, usage, promptPrice, completionPrice](const vlm::VlmCall& c) {
            if (recorder) {
                recorder->vlmCall(c);
            }
            const long calls = ++usage->calls;
            const long p = usage->promptTokens += c.usage.prompt;
            const long q = usage->completionTokens += c.usage.completion;
            const double cost = p * promptPrice + q * completionPrice;
            QMetaObject::invokeMethod(
                model,
                [model, calls, p, q, cost] {
                    model->setVlmIdle();
                    model->setVlmUsage(calls, p, q, cost);
                },
                Qt::QueuedConnection);
        });
}

} // namespace evlm::console
