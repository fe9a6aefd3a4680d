#pragma once

// The flags of the commands that choose the modules' backends and reach a VLM: --perception,
// --planner, --validator, --graph-format, --vlm-url, --model, --server, --api-key-env, --replay,
// and the token prices that turn tokens into cost. `run` and `bench tables` take the same ones,
// read here and nowhere else.

#include "engine/modulestack.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/replaybackend.h"

#include <QCommandLineOption>
#include <QCommandLineParser>

#include <memory>
#include <optional>

namespace evlm::cli {

struct VlmFlags {
    VlmFlags();
    QCommandLineOption perception;
    QCommandLineOption planner;
    QCommandLineOption validator;
    QCommandLineOption graphFormat;
    QCommandLineOption vlmUrl;
    QCommandLineOption model;
    QCommandLineOption server;
    QCommandLineOption apiKeyEnv;
    QCommandLineOption replay;
    QCommandLineOption pricePrompt;
    QCommandLineOption priceCompletion;

    void addTo(QCommandLineParser& parser) const;

    struct Choice {
        BackendChoice backends;
        vlm::GraphFormat format = vlm::GraphFormat::Json;
        vlm::EndpointConfig endpoint;
        std::unique_ptr<vlm::ReplayBackend> recorded; ///< --replay
        double pricePrompt = 0.0;                     ///< USD per million prompt tokens
        double priceCompletion = 0.0;                 ///< USD per million completion tokens
    };
    /// Reads and checks the flags: an unknown backend, server or format, a bad URL, a missing
    /// API key for OpenAI, a recording that cannot be read. Returns the exit code when the
    /// command should end here.
    std::optional<int> read(const QCommandLineParser& parser, const QString& command,
                            Choice& out) const;
};

} // namespace evlm::cli
