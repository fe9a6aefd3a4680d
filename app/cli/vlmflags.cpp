#include "app/cli/vlmflags.h"

#include "app/cli/commands.h"

namespace evlm::cli {

VlmFlags::VlmFlags()
    : perception(QStringLiteral("perception"),
                 QStringLiteral("offline (default; geometry from the detector's masks and depth) "
                                "or vlm (the annotated image and the detections' summary to a "
                                "VLM)."),
                 QStringLiteral("backend"), QStringLiteral("offline"))
    , planner(QStringLiteral("planner"),
              QStringLiteral("offline (default), vlm (ExploreVLM's dual-stage planner on a VLM), "
                             "vila or replanvlm (the paper's baselines; they run without a "
                             "validator)."),
              QStringLiteral("backend"), QStringLiteral("offline"))
    , validator(QStringLiteral("validator"), QStringLiteral("offline (default) or vlm."),
                QStringLiteral("backend"), QStringLiteral("offline"))
    , graphFormat(QStringLiteral("graph-format"),
                  QStringLiteral("How the VLM prompts write the scene graph: json (default) or "
                                 "compact."),
                  QStringLiteral("format"), QStringLiteral("json"))
    , vlmUrl(QStringLiteral("vlm-url"),
             QStringLiteral("Base URL of an OpenAI-compatible endpoint (default $EVLM_VLM_URL, "
                            "else https://api.openai.com/v1)."),
             QStringLiteral("url"))
    , model(QStringLiteral("model"),
            QStringLiteral("Model or Azure deployment (default $EVLM_VLM_MODEL, else gpt-4o)."),
            QStringLiteral("name"))
    , server(QStringLiteral("server"),
             QStringLiteral("openai (default), azure, vllm, ollama, llamacpp or lmstudio: how to "
                            "shape requests."),
             QStringLiteral("kind"), QStringLiteral("openai"))
    , apiKeyEnv(QStringLiteral("api-key-env"),
                QStringLiteral("The environment variable that holds the API key (default "
                               "OPENAI_API_KEY); the key itself never goes on the command line."),
                QStringLiteral("name"), QStringLiteral("OPENAI_API_KEY"))
    , replay(QStringLiteral("replay"),
             QStringLiteral("Answer the VLM modules from a recording instead of an endpoint: a "
                            "session folder (trial_N) or a JSON file of exchanges."),
             QStringLiteral("path"))
    , pricePrompt(QStringLiteral("price-prompt"),
                  QStringLiteral("USD per million prompt tokens, for the cost the tables show "
                                 "(default 0: not priced)."),
                  QStringLiteral("usd"), QStringLiteral("0"))
    , priceCompletion(QStringLiteral("price-completion"),
                      QStringLiteral("USD per million completion tokens (default 0)."),
                      QStringLiteral("usd"), QStringLiteral("0")) {}

void VlmFlags::addTo(QCommandLineParser& parser) const {
    parser.addOptions({perception, planner, validator, graphFormat, vlmUrl, model, server,
                       apiKeyEnv, replay, pricePrompt, priceCompletion});
}

std::optional<int> VlmFlags::read(const QCommandLineParser& parser, const QString& name,
                                  Choice& out) const {
    const auto p = perceptionBackendFromString(parser.value(perception).toStdString());
    const auto l = plannerBackendFromString(parser.value(planner).toStdString());
    const auto v = validatorBackendFromString(parser.value(validator).toStdString());
    if (!p) {
        return usageError(name, QStringLiteral("--perception '%1' is unknown; use offline or vlm")
                                    .arg(parser.value(perception)));
    }
    if (!l) {
        return usageError(name, QStringLiteral("--planner '%1' is unknown; use offline, vlm, vila "
                                               "or replanvlm")
                                    .arg(parser.value(planner)));
    }
    if (!v) {
        return usageError(name, QStringLiteral("--validator '%1' is unknown; use offline or vlm")
                                    .arg(parser.value(validator)));
    }
    out.backends = {*p, *l, *v};
    const auto format = vlm::graphFormatFromString(parser.value(graphFormat).toStdString());
    if (!format) {
        return usageError(name, QStringLiteral("--graph-format '%1' is unknown; use json or "
                                               "compact")
                                    .arg(parser.value(graphFormat)));
    }
    out.format = *format;
    const auto kind = vlm::serverKindFromString(parser.value(server).toStdString());
    if (!kind) {
        return usageError(name, QStringLiteral("--server '%1' is unknown; use openai, azure, vllm, "
                                               "ollama, llamacpp or lmstudio")
                                    .arg(parser.value(server)));
    }
    out.endpoint = vlm::EndpointConfig::forKind(*kind);
    if (parser.isSet(vlmUrl)) {
        out.endpoint.baseUrl = parser.value(vlmUrl).toStdString();
    } else if (qEnvironmentVariableIsSet("EVLM_VLM_URL")) {
        out.endpoint.baseUrl = qEnvironmentVariable("EVLM_VLM_URL").toStdString();
    }
    if (out.backends.usesVlm() && !parser.isSet(replay)) {
        if (const std::string problem = vlm::baseUrlProblem(out.endpoint.baseUrl);
            !problem.empty()) {
            return usageError(name, (parser.isSet(vlmUrl) ? QStringLiteral("--vlm-url: ")
                                                          : QStringLiteral("$EVLM_VLM_URL: ")) +
                                        QString::fromStdString(problem));
        }
    }
    if (parser.isSet(model)) {
        out.endpoint.model = parser.value(model).toStdString();
    } else if (qEnvironmentVariableIsSet("EVLM_VLM_MODEL")) {
        out.endpoint.model = qEnvironmentVariable("EVLM_VLM_MODEL").toStdString();
    }
    out.endpoint.apiKey =
        qEnvironmentVariable(parser.value(apiKeyEnv).toUtf8().constData()).toStdString();
    if (parser.isSet(replay)) {
        try {
            out.recorded = vlm::ReplayBackend::load(parser.value(replay).toStdString());
        } catch (const std::runtime_error& e) {
            return inputError(name, QString::fromUtf8(e.what()));
        }
    }
    if (out.backends.usesVlm() && !out.recorded && out.endpoint.apiKey.empty() &&
        *kind == vlm::ServerKind::OpenAI) {
        return usageError(name, QStringLiteral("the VLM backends need an API key in $%1 (or name "
                                               "another variable with --api-key-env; local servers "
                                               "such as vLLM or Ollama need none: --server vllm)")
                                    .arg(parser.value(apiKeyEnv)));
    }
    for (const auto* price : {&pricePrompt, &priceCompletion}) {
        bool ok = false;
        const double value = parser.value(*price).toDouble(&ok);
        if (!ok || !(value >= 0 && value <= 10000)) {
            return usageError(name, QStringLiteral("--%1 takes USD per million tokens from 0 to "
                                                   "10000, not '%2'")
                                        .arg(price->names().constFirst(), parser.value(*price)));
        }
        (price == &pricePrompt ? out.pricePrompt : out.priceCompletion) = value;
    }
    return std::nullopt;
}

} // namespace evlm::cli
