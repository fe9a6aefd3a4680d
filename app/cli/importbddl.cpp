// import-bddl: BDDL problem files (LIBERO's dialect) as scene files the simulator runs.

#include "app/cli/commands.h"
#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/rig.h"
#include "robot/sim/bddl.h"

#include <QDir>
#include <QFileInfo>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace evlm::cli {

namespace {

bool readText(const std::string& path, std::string& text) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return false;
    }
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
    return true;
}

bool writeScene(const std::string& path, const nlohmann::json& scene) {
    const std::string part = path + ".part";
    {
        std::ofstream out(part, std::ios::binary);
        out << scene.dump(2) << "\n";
        if (!out.flush()) {
            return false;
        }
    }
    std::error_code ec;
    std::filesystem::rename(part, path, ec);
    return !ec;
}

} // namespace

int runImportBddl(const QStringList& arguments) {
    const QString name = QStringLiteral("import-bddl");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Imports BDDL problem files (the dialect LIBERO and robosuite tasks are published in) as "
        "scene files: fixtures become the simulator's furniture, objects knowledge-base "
        "categories, (:regions ...) and (:init ...) say where they start, (:goal ...) becomes "
        "the formal goal. Placement is deterministic and checked with the simulated arm. What "
        "the simulator cannot express is refused by name. Give one file and --out FILE.json, or "
        "several and --out DIR. Run the result with: explorevlm-cli run --scene FILE.json\n"
        "Exit codes: 0 every file imported, 1 some were refused (each is named), 2 usage error, "
        "3 bad input."));
    parser.addPositionalArgument(QStringLiteral("files"), QStringLiteral("BDDL problem files."),
                                 QStringLiteral("FILE.bddl..."));
    const QCommandLineOption out(QStringLiteral("out"),
                                 QStringLiteral("The scene file to write, or with several "
                                                "files a folder (made if missing)."),
                                 QStringLiteral("path"));
    const QCommandLineOption explore(
        QStringLiteral("explore"),
        QStringLiteral("Hide the object the goal moves inside a closed container, so the "
                       "planner must explore to find it."));
    const QCommandLineOption types(QStringLiteral("types"),
                                   QStringLiteral("The type table (default: "
                                                  "resources/bddl/types.json)."),
                                   QStringLiteral("file"));
    const QCommandLineOption sceneName(QStringLiteral("name"),
                                       QStringLiteral("The scene's name (one file only; "
                                                      "default: bddl_ and the file's stem)."),
                                       QStringLiteral("name"));
    const QCommandLineOption quiet(QStringLiteral("quiet"),
                                   QStringLiteral("Do not print what was approximated."));
    parser.addOptions({out, explore, types, sceneName, quiet});
    parser.setOptionsAfterPositionalArgumentsMode(QCommandLineParser::ParseAsOptions);
    if (const auto code = parseCommand(parser, arguments, name, {&out}, {}, true)) {
        return *code;
    }
    const QStringList files = parser.positionalArguments();
    if (files.isEmpty()) {
        return usageError(name, QStringLiteral("give the BDDL files to import"));
    }
    if (files.size() > 1 && parser.isSet(sceneName)) {
        return usageError(name, QStringLiteral("--name names one scene; give one file with it"));
    }
    const std::string outPath = parser.value(out).toStdString();
    const bool toFolder = files.size() > 1 || QFileInfo(parser.value(out)).isDir();
    if (toFolder && !QDir().mkpath(parser.value(out))) {
        return inputError(name, QStringLiteral("cannot make the folder %1").arg(parser.value(out)));
    }
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    sim::BddlTypes table;
    try {
        table = parser.isSet(types) ? sim::BddlTypes::load(parser.value(types).toStdString(), kb)
                                    : sim::BddlTypes::shipped();
    } catch (const JsonError& e) {
        return inputError(name, QString::fromStdString(e.what()));
    }
    sim::BddlOptions options;
    options.explore = parser.isSet(explore);
    options.name = parser.value(sceneName).toStdString();
    int imported = 0;
    std::vector<std::string> refused;
    for (const QString& f : files) {
        const std::string path = f.toStdString();
        std::string text;
        if (!readText(path, text)) {
            refused.push_back(path + ": cannot be read; check the path");
            std::fprintf(stderr, "explorevlm-cli import-bddl: %s\n", refused.back().c_str());
            continue;
        }
        try {
            const sim::BddlImport result =
                sim::importBddl(text, path, table, kb, robot::ur5ArmModel(), options);
            const std::string target = toFolder
                                           ? (std::filesystem::path(outPath) /
                                              (result.scene["name"].get<std::string>() + ".json"))
                                                 .string()
                                           : outPath;
            if (!writeScene(target, result.scene)) {
                return inputError(
                    name, QStringLiteral("cannot write %1").arg(QString::fromStdString(target)));
            }
            ++imported;
            std::printf("%s -> %s\n  goal: %s\n", path.c_str(), target.c_str(),
                        result.scene["formal_goal"].get<std::string>().c_str());
            if (!parser.isSet(quiet)) {
                for (const auto& n : result.notes) {
                    std::printf("  note: %s\n", n.c_str());
                }
            }
        } catch (const sim::BddlError& e) {
            refused.push_back(e.what());
            std::fprintf(stderr, "explorevlm-cli import-bddl: refused %s\n", e.what());
        }
    }
    if (files.size() > 1) {
        std::printf("imported %d of %lld files\n", imported, static_cast<long long>(files.size()));
    }
    return refused.empty() ? ExitOk : (files.size() == 1 ? ExitInput : ExitFindings);
}

} // namespace evlm::cli
