// bench tables / bench merge: the paper's Table I (tasks x methods) and Table II (task 5 x the
// ablations) with one command. Every trial is an independent seeded run whose record is kept in
// its own file under OUT/trials/, so a batch scheduler can fan trials out over machines
// (--shard i/n), a rerun skips what is done, and `bench merge` gathers shards into one folder.
// The tables come as Markdown (beside the paper's figures), CSV, JSON and PNG bar charts.

#include "app/cli/commands.h"
#include "app/cli/trialrecord.h"
#include "app/cli/trials.h"
#include "app/cli/vlmflags.h"
#include "app/cli/workers.h"
#include "robot/sim/perceptionnoise.h"
#include "robot/sim/renderer.h"

#include <QCommandLineParser>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QThread>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>

namespace evlm::cli {

namespace {

const std::vector<std::string> kTasks = {"task1_carton_towel", "task2_bread_plate",
                                         "task3_pepsi_fridge", "task4_refrigerate",
                                         "task5_fruit_drawer"};

/// The paper's figures (GPT-4o on the real robot), for the tables' comparison columns.
int paperTable1(const std::string& method, std::size_t task) {
    static const std::map<std::string, std::array<int, 5>> figures = {
        {"replanvlm", {50, 50, 10, 0, 0}},
        {"vila", {60, 30, 50, 10, 0}},
        {"explorevlm", {100, 100, 100, 90, 80}}};
    const auto it = figures.find(method);
    return it == figures.end() || task >= 5 ? -1 : it->second[task];
}

int paperTable2(const std::string& ablation) {
    static const std::map<std::string, int> figures = {
        {"none", 80}, {"no-graph", 30}, {"no-dual-stage", 10}, {"no-validator", 0}};
    const auto it = figures.find(ablation);
    return it == figures.end() ? -1 : it->second;
}

std::string methodTitle(const std::string& m) {
    return m == "explorevlm" ? "ExploreVLM" : m == "vila" ? "VILA-like" : "ReplanVLM-like";
}

std::string ablationTitle(const std::string& a) {
    if (a == "none") {
        return "ExploreVLM";
    }
    if (a == "no-graph") {
        return "w/o object-centric spatial relation graph";
    }
    if (a == "no-dual-stage") {
        return "w/o dual-stage planner with self-reflection";
    }
    if (a == "no-validator") {
        return "w/o execution validator";
    }
    return "w/o execution validator, planning again when a plan has run";
}

/// One cell of a table: a task run by a method, or task 5 under an ablation.
struct Cell {
    std::string table; ///< "table1" or "table2"
    std::string task;
    std::string method = "explorevlm";
    std::string ablation = "none";
    std::string key() const {
        return table + "__" + task + "__" + (table == "table1" ? method : ablation);
    }
};

CellFigures readCell(const QString& folder, int trials) {
    CellFigures f;
    for (int seed = 1; seed <= trials; ++seed) {
        QFile file(QDir(folder).filePath(QStringLiteral("%1.json").arg(seed)));
        if (!file.open(QIODevice::ReadOnly)) {
            continue;
        }
        // A record that does not read (cut short while writing, or edited by hand into another
        // shape) counts as not run: the trial is run again, and the tables say it is missing.
        std::string problem;
        if (const auto one = readTrialRecord(file.readAll().toStdString(), problem)) {
            f.add(*one);
        } else {
            std::fprintf(stderr,
                         "explorevlm-cli bench: %s does not read (%s); it counts as not run\n",
                         qPrintable(file.fileName()), problem.c_str());
        }
    }
    return f;
}

/// Whether a trial's record is there and reads as one: a record cut short or of another shape
/// is run again.
bool trialRecorded(const QString& path) {
    QFile file(path);
    return file.open(QIODevice::ReadOnly) && isTrialRecord(file.readAll().toStdString());
}

std::string percent(double v) {
    char b[16];
    std::snprintf(b, sizeof b, "%.0f %%", 100 * v);
    return b;
}

std::string cellText(const CellFigures& f) {
    const auto [lo, hi] = wilson(f.successes, f.trials);
    char b[64];
    std::snprintf(b, sizeof b, "%.0f %% [%.0f–%.0f]", 100 * f.rate(), 100 * lo, 100 * hi);
    return b;
}

nlohmann::json injectedJson(const CellFigures& f) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [kind, n] : f.injected) {
        out[kind] = {{"injected", n.injected}, {"caught", n.caught}, {"harmless", n.harmless}};
    }
    return out;
}

/// The failures the simulator injected in each cell, by kind, and how many of them the
/// validator caught on the step they happened: what the success rates were measured against.
std::string injectedSection(const std::vector<Cell>& cells,
                            const std::map<std::string, CellFigures>& figures) {
    std::string md;
    for (const Cell& c : cells) {
        const CellFigures& f = figures.at(c.key());
        if (f.injected.empty()) {
            continue;
        }
        if (md.empty()) {
            md = "\n## Failures injected\n\nBy kind, over each cell's trials: injected (caught: "
                 "the validator said no on the step they happened; harmless: the step's effect "
                 "held all the same, as for a cup dropped onto the table it was going to, so a "
                 "yes was right).\n\n| Cell | Failures |\n|---|---|\n";
        }
        std::string row;
        for (const auto& [kind, n] : f.injected) {
            row += (row.empty() ? "" : ", ") + kind + " " + std::to_string(n.injected) + " (" +
                   std::to_string(n.caught) + " caught, " + std::to_string(n.harmless) +
                   " harmless)";
        }
        md += "| " + c.key() + " | " + row + " |\n";
    }
    return md;
}

struct Bar {
    std::string label;
    double value = 0, lo = 0, hi = 0;
    int paper = -1;
};

/// A bar chart of success rates with 95 % intervals as whiskers and the paper's figure as a
/// tick, in groups (tasks) of bars (methods).
void drawChart(const QString& file, const QString& title, const std::vector<std::string>& groups,
               const std::vector<std::string>& series, const std::vector<std::vector<Bar>>& bars) {
    const int width = std::max(640, 120 + static_cast<int>(groups.size() * series.size()) * 46 +
                                        static_cast<int>(groups.size()) * 30);
    const int height = 420;
    QImage image(width, height, QImage::Format_RGB32);
    image.fill(Qt::white);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing);
    const QRect plot(70, 50, width - 90, height - 150);
    p.setPen(Qt::black);
    QFont font = p.font();
    font.setPixelSize(16);
    p.setFont(font);
    p.drawText(QRect(0, 10, width, 30), Qt::AlignCenter, title);
    font.setPixelSize(12);
    p.setFont(font);
    for (int pct = 0; pct <= 100; pct += 20) {
        const int y = plot.bottom() - plot.height() * pct / 100;
        p.setPen(QColor(220, 220, 220));
        p.drawLine(plot.left(), y, plot.right(), y);
        p.setPen(Qt::black);
        p.drawText(QRect(10, y - 8, 55, 16), Qt::AlignRight | Qt::AlignVCenter,
                   QStringLiteral("%1 %").arg(pct));
    }
    const QColor colours[] = {QColor(46, 125, 197), QColor(230, 140, 40), QColor(90, 170, 90),
                              QColor(180, 70, 70), QColor(130, 100, 180)};
    const double groupWidth = double(plot.width()) / std::max<std::size_t>(1, groups.size());
    const double barWidth = groupWidth * 0.8 / std::max<std::size_t>(1, series.size());
    auto yOf = [&](double v) {
        return plot.bottom() - plot.height() * v;
    };
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const double x0 = plot.left() + g * groupWidth + groupWidth * 0.1;
        for (std::size_t s = 0; s < series.size() && s < bars[g].size(); ++s) {
            const Bar& b = bars[g][s];
            const QRectF r(x0 + s * barWidth, yOf(b.value), barWidth * 0.9,
                           plot.bottom() - yOf(b.value));
            p.fillRect(r, colours[s % 5]);
            const double cx = r.center().x();
            p.setPen(QPen(Qt::black, 1.5));
            p.drawLine(QPointF(cx, yOf(b.lo)), QPointF(cx, yOf(b.hi)));
            p.drawLine(QPointF(cx - 5, yOf(b.lo)), QPointF(cx + 5, yOf(b.lo)));
            p.drawLine(QPointF(cx - 5, yOf(b.hi)), QPointF(cx + 5, yOf(b.hi)));
            if (b.paper >= 0) {
                p.setPen(QPen(Qt::black, 2, Qt::DashLine));
                p.drawLine(QPointF(r.left(), yOf(b.paper / 100.0)),
                           QPointF(r.right(), yOf(b.paper / 100.0)));
            }
        }
        p.setPen(Qt::black);
        p.drawText(QRectF(plot.left() + g * groupWidth, plot.bottom() + 4, groupWidth, 36),
                   Qt::AlignHCenter | Qt::AlignTop | Qt::TextWordWrap,
                   QString::fromStdString(groups[g]));
    }
    p.drawLine(plot.bottomLeft(), plot.bottomRight());
    // Legend.
    int lx = plot.left();
    const int ly = height - 50;
    for (std::size_t s = 0; s < series.size(); ++s) {
        p.fillRect(QRect(lx, ly, 14, 14), colours[s % 5]);
        const QString text = QString::fromStdString(series[s]);
        p.drawText(QPoint(lx + 20, ly + 12), text);
        lx += 30 + p.fontMetrics().horizontalAdvance(text);
    }
    p.setPen(QPen(Qt::black, 2, Qt::DashLine));
    p.drawLine(lx, ly + 7, lx + 20, ly + 7);
    p.setPen(Qt::black);
    p.drawText(QPoint(lx + 26, ly + 12), QStringLiteral("the paper (GPT-4o, real robot)"));
    p.drawText(QRect(0, height - 28, width, 20), Qt::AlignCenter,
               QStringLiteral("whiskers: 95 % Wilson interval"));
    p.end();
    image.save(file);
}

/// Writes tables.md, tables.csv, tables.json, table1.png and table2.png from the trial files;
/// returns how many trials are still missing.
int renderTables(const QString& out, const std::vector<Cell>& cells, int trials,
                 const nlohmann::json& settings) {
    std::map<std::string, CellFigures> figures;
    int missing = 0;
    // USD per trial from the token prices the run was given (0 when it was not priced).
    const double pricePrompt = settings.value("price_prompt_usd_per_mtok", 0.0);
    const double priceCompletion = settings.value("price_completion_usd_per_mtok", 0.0);
    auto cost = [&](const CellFigures& f) {
        const double n = std::max(1, f.trials);
        return (f.tokensIn * pricePrompt + f.tokensOut * priceCompletion) / 1e6 / n;
    };
    for (const Cell& c : cells) {
        figures[c.key()] = readCell(
            QDir(out).filePath(QStringLiteral("trials/") + QString::fromStdString(c.key())),
            trials);
        missing += trials - figures[c.key()].trials;
    }
    std::vector<std::string> tasks1, methods, ablations;
    for (const Cell& c : cells) {
        auto add = [](std::vector<std::string>& v, const std::string& x) {
            if (std::find(v.begin(), v.end(), x) == v.end()) {
                v.push_back(x);
            }
        };
        if (c.table == "table1") {
            add(tasks1, c.task);
            add(methods, c.method);
        } else {
            add(ablations, c.ablation);
        }
    }
    auto taskIndex = [](const std::string& t) {
        return static_cast<std::size_t>(std::find(kTasks.begin(), kTasks.end(), t) -
                                        kTasks.begin());
    };
    std::string md = "# ExploreVLM: the paper's tables, measured\n\n";
    md += "Settings: " + settings.dump() + "\n\n";
    md += "Each cell: success over the trials, with the 95 % Wilson interval in brackets; the "
          "paper's figure (GPT-4o on the real robot, 10 trials) in parentheses.\n\n";
    std::string csv =
        "table,task,method,ablation,trials,successes,success_rate,ci_low,ci_high,"
        "paper,false_successes,mean_steps,planner_calls,validator_calls,"
        "perception_calls,vlm_calls,prompt_tokens,completion_tokens,cost_usd,wall_s\n";
    nlohmann::json json = {{"settings", settings}, {"cells", nlohmann::json::array()}};
    for (const Cell& c : cells) {
        const CellFigures& f = figures[c.key()];
        const auto [lo, hi] = wilson(f.successes, f.trials);
        const int paper = c.table == "table1" ? paperTable1(c.method, taskIndex(c.task))
                                              : paperTable2(c.ablation);
        const double n = std::max(1, f.trials);
        char line[512];
        std::snprintf(line, sizeof line,
                      "%s,%s,%s,%s,%d,%d,%.4f,%.4f,%.4f,%s,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%.0f,%.0f,"
                      "%.5f,%.3f\n",
                      c.table.c_str(), c.task.c_str(), c.method.c_str(), c.ablation.c_str(),
                      f.trials, f.successes, f.rate(), lo, hi,
                      paper >= 0 ? std::to_string(paper / 100.0).c_str() : "", f.falseSuccesses,
                      f.steps / n, f.planner / n, f.validator / n, f.perception / n, f.vlmCalls / n,
                      f.tokensIn / n, f.tokensOut / n, cost(f), f.wall / n);
        csv += line;
        json["cells"].push_back({{"table", c.table},
                                 {"task", c.task},
                                 {"method", c.method},
                                 {"ablation", c.ablation},
                                 {"trials", f.trials},
                                 {"successes", f.successes},
                                 {"success_rate", f.rate()},
                                 {"interval95", {lo, hi}},
                                 {"paper", paper >= 0 ? nlohmann::json(paper / 100.0) : nullptr},
                                 {"false_successes", f.falseSuccesses},
                                 {"mean_steps", f.steps / n},
                                 {"planner_calls", f.planner / n},
                                 {"validator_calls", f.validator / n},
                                 {"perception_calls", f.perception / n},
                                 {"vlm_calls", f.vlmCalls / n},
                                 {"prompt_tokens", f.tokensIn / n},
                                 {"completion_tokens", f.tokensOut / n},
                                 {"cost_usd_per_trial", cost(f)},
                                 {"wall_s_per_trial", f.wall / n},
                                 {"injected", injectedJson(f)}});
    }
    std::vector<std::vector<Bar>> bars1, bars2;
    if (!tasks1.empty()) {
        md += "## Table I: results of comparative studies\n\n| Task |";
        for (const auto& m : methods) {
            md += " " + methodTitle(m) + " |";
        }
        md += "\n|---|";
        for (std::size_t i = 0; i < methods.size(); ++i) {
            md += "---|";
        }
        md += "\n";
        std::map<std::string, std::pair<int, int>> average;
        for (const auto& t : tasks1) {
            md += "| " + t + " |";
            bars1.emplace_back();
            for (const auto& m : methods) {
                const CellFigures& f = figures[Cell{"table1", t, m, "none"}.key()];
                const int paper = paperTable1(m, taskIndex(t));
                md += " " + cellText(f) + (paper >= 0 ? " (" + std::to_string(paper) + " %)" : "") +
                      " |";
                average[m].first += f.successes;
                average[m].second += f.trials;
                const auto [lo, hi] = wilson(f.successes, f.trials);
                bars1.back().push_back({m, f.rate(), lo, hi, paper});
            }
            md += "\n";
        }
        md += "| Average |";
        for (const auto& m : methods) {
            const auto [k, n] = average[m];
            md += " " + percent(n ? double(k) / n : 0) + " |";
        }
        md += "\n\n| Task | Method | mean steps | planner calls | validator calls | perception "
              "calls | VLM calls | tokens in / out | USD per trial | s per trial |\n|---|---|---|"
              "---|---|---|---|---|---|---|\n";
        for (const auto& t : tasks1) {
            for (const auto& m : methods) {
                const CellFigures& f = figures[Cell{"table1", t, m, "none"}.key()];
                const double n = std::max(1, f.trials);
                char row[256];
                std::snprintf(
                    row, sizeof row,
                    "| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.0f / %.0f | %.4f | %.2f |\n",
                    t.c_str(), methodTitle(m).c_str(), f.steps / n, f.planner / n, f.validator / n,
                    f.perception / n, f.vlmCalls / n, f.tokensIn / n, f.tokensOut / n, cost(f),
                    f.wall / n);
                md += row;
            }
        }
        md += "\n![Table I](table1.png)\n\n";
        std::vector<std::string> titles;
        for (const auto& m : methods) {
            titles.push_back(methodTitle(m));
        }
        drawChart(QDir(out).filePath(QStringLiteral("table1.png")),
                  QStringLiteral("Table I: success per task and method"), tasks1, titles, bars1);
    }
    if (!ablations.empty()) {
        md += "## Table II: results of ablation studies (task 5)\n\n| Method | Success | Paper | "
              "mean steps | planner calls | validator calls | tokens in / out | USD per trial "
              "|\n|---|---|---|---|---|---|---|---|\n";
        std::vector<std::string> groups;
        for (const auto& a : ablations) {
            const CellFigures& f = figures[Cell{"table2", kTasks[4], "explorevlm", a}.key()];
            const int paper = paperTable2(a);
            const double n = std::max(1, f.trials);
            char row[256];
            std::snprintf(row, sizeof row, " | %.1f | %.1f | %.1f | %.0f / %.0f | %.4f |\n",
                          f.steps / n, f.planner / n, f.validator / n, f.tokensIn / n,
                          f.tokensOut / n, cost(f));
            md += "| " + ablationTitle(a) + " | " + cellText(f) + " | " +
                  (paper >= 0 ? std::to_string(paper) + " %" : std::string("—")) + row;
            const auto [lo, hi] = wilson(f.successes, f.trials);
            bars2.push_back({{a, f.rate(), lo, hi, paper}});
            groups.push_back(ablationTitle(a));
        }
        md += "\n![Table II](table2.png)\n";
        drawChart(QDir(out).filePath(QStringLiteral("table2.png")),
                  QStringLiteral("Table II: task 5 under each ablation"), groups, {"success"},
                  bars2);
    }
    md += injectedSection(cells, figures);
    if (missing > 0) {
        md += "\n**Incomplete:** " + std::to_string(missing) +
              " trials are not done yet (run the remaining shards, then bench merge).\n";
    }
    json["missing_trials"] = missing;
    std::ofstream(QDir(out).filePath(QStringLiteral("tables.md")).toStdString()) << md;
    std::ofstream(QDir(out).filePath(QStringLiteral("tables.csv")).toStdString()) << csv;
    std::ofstream(QDir(out).filePath(QStringLiteral("tables.json")).toStdString())
        << json.dump(2) << "\n";
    return missing;
}

/// The modules' backends as the settings record them: "offline", or each module's backend
/// with the VLM it asks (never the key).
nlohmann::json backendsJson(const VlmFlags::Choice& vlm) {
    if (!vlm.backends.usesVlm()) {
        return "offline";
    }
    return {{"perception", std::string(nameOf(vlm.backends.perception))},
            {"planner", std::string(nameOf(vlm.backends.planner))},
            {"validator", std::string(nameOf(vlm.backends.validator))},
            {"graph_format", std::string(vlm::nameOf(vlm.format))},
            {"server", std::string(vlm::nameOf(vlm.endpoint.kind))},
            {"model", vlm.endpoint.model},
            {"url", vlm.recorded ? std::string("replay") : vlm.endpoint.baseUrl}};
}

std::vector<std::string> splitList(const QString& value) {
    std::vector<std::string> out;
    for (const QString& part : value.split(QLatin1Char(','), Qt::SkipEmptyParts)) {
        out.push_back(part.trimmed().toStdString());
    }
    return out;
}

/// The cells a settings object names.
std::vector<Cell> cellsOf(const nlohmann::json& settings) {
    std::vector<Cell> cells;
    for (const auto& t : settings["tasks"]) {
        for (const auto& m : settings["methods"]) {
            cells.push_back({"table1", t.get<std::string>(), m.get<std::string>(), "none"});
        }
    }
    for (const auto& a : settings["ablations"]) {
        cells.push_back({"table2", kTasks[4], "explorevlm", a.get<std::string>()});
    }
    return cells;
}

/// bench tables' own options (the VLM's come from VlmFlags).
struct TablesOptions {
    QCommandLineOption tasks{QStringLiteral("tasks"),
                             QStringLiteral("Comma-separated tasks (default: the five)."),
                             QStringLiteral("list")};
    QCommandLineOption methods{
        QStringLiteral("methods"),
        QStringLiteral("Comma-separated Table I methods: explorevlm, vila, replanvlm (default: "
                       "all; 'none' for no Table I)."),
        QStringLiteral("list")};
    QCommandLineOption ablations{
        QStringLiteral("ablations"),
        QStringLiteral("Comma-separated Table II rows: none, no-graph, no-dual-stage, "
                       "no-validator (the paper's), no-validator-replan (default: all; 'skip' "
                       "for no Table II)."),
        QStringLiteral("list")};
    QCommandLineOption trials{
        QStringLiteral("trials"),
        QStringLiteral("Trials per cell (default 100; 10 when a VLM answers)."),
        QStringLiteral("N"), QStringLiteral("100")};
    QCommandLineOption noise{QStringLiteral("noise"),
                             QStringLiteral("Perception noise: none (default), d435, harsh or a "
                                            "profile file."),
                             QStringLiteral("profile"), QStringLiteral("none")};
    QCommandLineOption failureRate{QStringLiteral("failure-rate"),
                                   QStringLiteral("Injected GRASP and OPEN failures (default "
                                                  "0.5, as in the paper)."),
                                   QStringLiteral("p"), QStringLiteral("0.5")};
    QCommandLineOption maxSteps{QStringLiteral("max-steps"),
                                QStringLiteral("Step limit per trial (default 40)."),
                                QStringLiteral("k"), QStringLiteral("40")};
    QCommandLineOption shard{QStringLiteral("shard"),
                             QStringLiteral("Run only the trials k with k mod n = i - 1 "
                                            "(1 <= i <= n): one job of an array."),
                             QStringLiteral("i/n"), QStringLiteral("1/1")};
    QCommandLineOption jobs{
        QStringLiteral("jobs"),
        QStringLiteral("Run the trials in N worker processes side by side, with the same "
                       "records as one (default: the machine's cores offline, 1 when a VLM "
                       "answers; a recording's answers are replayed in order, by one)."),
        QStringLiteral("N")};
    QCommandLineOption worker{QStringLiteral("worker"),
                              QStringLiteral("One of --jobs' workers: runs its shard and "
                                             "leaves the tables to the caller.")};
    QCommandLineOption out{QStringLiteral("out"),
                           QStringLiteral("The output folder (default bench-tables)."),
                           QStringLiteral("dir"), QStringLiteral("bench-tables")};
    QCommandLineOption failureProfile = failureProfileOption();

    TablesOptions() { worker.setFlags(QCommandLineOption::HiddenFromHelp); }
    void addTo(QCommandLineParser& parser) const {
        parser.addOptions({tasks, methods, ablations, trials, noise, failureRate, failureProfile,
                           maxSteps, shard, jobs, worker, out});
    }
};

/// What bench tables was asked for, its flags read and checked.
struct TablesSettings {
    int trials = 100;
    double rate = 0.5;
    int stepLimit = 40;
    Shard shard;
    int jobs = 1;
    std::vector<std::string> tasks, methods, ablations;
    std::string noise;
    std::string failures;
};

/// A comma-separated list of known names (`all` when not given; `empty` for none).
std::optional<int> readNames(const QCommandLineParser& parser, const QCommandLineOption& option,
                             const std::vector<std::string>& known, const char* empty,
                             const QString& name, const QString& problem,
                             std::vector<std::string>& out) {
    out = parser.isSet(option) ? splitList(parser.value(option)) : known;
    if (empty && out == std::vector<std::string>{empty}) {
        out.clear();
    }
    for (const auto& n : out) {
        if (std::find(known.begin(), known.end(), n) == known.end()) {
            return usageError(name, problem.arg(QString::fromStdString(n)));
        }
    }
    return std::nullopt;
}

std::optional<int> readShard(const QCommandLineParser& parser, const QCommandLineOption& option,
                             const QString& name, Shard& shard) {
    const QStringList parts = parser.value(option).split(QLatin1Char('/'));
    bool ok = parts.size() == 2;
    if (ok) {
        shard.index = parts[0].toInt(&ok);
    }
    if (ok) {
        shard.count = parts[1].toInt(&ok);
    }
    if (!ok || shard.count < 1 || shard.index < 1 || shard.index > shard.count) {
        return usageError(name, QStringLiteral("--shard takes i/n with 1 <= i <= n (2/8: the "
                                               "second of eight jobs), not '%1'")
                                    .arg(parser.value(option)));
    }
    return std::nullopt;
}

/// --jobs: the cores offline, one when a VLM answers; never more than one on a recording.
std::optional<int> readJobs(const QCommandLineParser& parser, const TablesOptions& o,
                            const VlmFlags::Choice& vlm, const QString& name, int& jobs) {
    bool ok = true;
    jobs = parser.isSet(o.jobs)     ? parser.value(o.jobs).toInt(&ok)
           : vlm.backends.usesVlm() ? 1
                                    : std::max(1, QThread::idealThreadCount());
    if (!ok || jobs < 1 || jobs > 64) {
        return usageError(name, QStringLiteral("--jobs takes a whole number from 1 to 64, not "
                                               "'%1'")
                                    .arg(parser.value(o.jobs)));
    }
    if (parser.isSet(o.worker)) {
        jobs = 1;
    }
    if (jobs > 1 && vlm.recorded) {
        return usageError(name, QStringLiteral("--jobs %1 with recorded answers: a recording "
                                               "replays its answers in the order they came, so "
                                               "one job replays it (give --jobs 1)")
                                    .arg(jobs));
    }
    return std::nullopt;
}

std::optional<int> readTablesSettings(const QCommandLineParser& parser, const TablesOptions& o,
                                      const VlmFlags::Choice& vlm, const QString& name,
                                      TablesSettings& s) {
    bool ok = false;
    // 100 trials a cell offline (intervals of a few points); 10 when a VLM answers (the
    // paper's count, and what an API budget allows).
    s.trials = parser.isSet(o.trials) ? parser.value(o.trials).toInt(&ok)
                                      : (ok = true, vlm.backends.usesVlm() ? 10 : 100);
    if (!ok || s.trials < 1 || s.trials > 100000) {
        return usageError(name, QStringLiteral("--trials takes a whole number from 1 to 100000, "
                                               "not '%1'")
                                    .arg(parser.value(o.trials)));
    }
    s.rate = parser.value(o.failureRate).toDouble(&ok);
    if (!ok || !(s.rate >= 0 && s.rate <= 1)) {
        return usageError(name, QStringLiteral("--failure-rate takes a probability from 0 to 1, "
                                               "not '%1'")
                                    .arg(parser.value(o.failureRate)));
    }
    s.stepLimit = parser.value(o.maxSteps).toInt(&ok);
    if (!ok || s.stepLimit < 1) {
        return usageError(name, QStringLiteral("--max-steps takes a positive whole number, not "
                                               "'%1'")
                                    .arg(parser.value(o.maxSteps)));
    }
    std::optional<int> bad = readShard(parser, o.shard, name, s.shard);
    bad = bad ? bad : readJobs(parser, o, vlm, name, s.jobs);
    bad = bad ? bad
              : readNames(parser, o.tasks, kTasks, nullptr, name,
                          QStringLiteral("--tasks: '%1' is not one of the paper's tasks "
                                         "(task1_carton_towel, task2_bread_plate, "
                                         "task3_pepsi_fridge, task4_refrigerate, "
                                         "task5_fruit_drawer)"),
                          s.tasks);
    bad = bad ? bad
              : readNames(parser, o.methods, methodNames(), "none", name,
                          QStringLiteral("--methods: '%1' is unknown; use explorevlm, vila or "
                                         "replanvlm"),
                          s.methods);
    bad = bad ? bad
              : readNames(parser, o.ablations, ablationNames(), "skip", name,
                          QStringLiteral("--ablations: '%1' is unknown; use none, no-graph, "
                                         "no-dual-stage, no-validator or no-validator-replan"),
                          s.ablations);
    if (bad) {
        return bad;
    }
    s.noise = parser.value(o.noise).toStdString();
    try {
        (void)sim::loadPerceptionNoise(s.noise);
    } catch (const std::exception& e) {
        return inputError(name, QStringLiteral("--noise: %1").arg(e.what()));
    }
    return readFailureProfileFlag(parser, o.failureProfile, name, s.failures);
}

nlohmann::json settingsJson(const TablesSettings& s, const VlmFlags::Choice& vlm) {
    nlohmann::json settings = {{"tasks", s.tasks},
                               {"methods", s.methods},
                               {"ablations", s.ablations},
                               {"trials", s.trials},
                               {"noise", s.noise},
                               {"failure_rate", s.rate},
                               {"max_steps", s.stepLimit},
                               {"backends", backendsJson(vlm)},
                               {"price_prompt_usd_per_mtok", vlm.pricePrompt},
                               {"price_completion_usd_per_mtok", vlm.priceCompletion}};
    if (s.failures != "paper") { // a folder of the paper's profile reads as before
        settings["failure_profile"] = s.failures;
    }
    return settings;
}

/// A folder holds one experiment: its settings written, or checked against the trials
/// already there; the exit code of a mismatch, or nullopt.
std::optional<int> prepareFolder(const QString& outDir, const nlohmann::json& settings,
                                 const QString& name) {
    if (!QDir().mkpath(QDir(outDir).filePath(QStringLiteral("trials")))) {
        return inputError(name, QStringLiteral("cannot make the folder %1").arg(outDir));
    }
    const QString settingsFile = QDir(outDir).filePath(QStringLiteral("settings.json"));
    if (QFileInfo::exists(settingsFile)) {
        QFile f(settingsFile);
        nlohmann::json before;
        if (f.open(QIODevice::ReadOnly)) {
            before = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
        }
        if (before != settings) {
            return usageError(name, QStringLiteral("%1 holds trials of other settings (%2); use "
                                                   "another --out folder")
                                        .arg(outDir, QString::fromStdString(before.dump())));
        }
    } else {
        std::ofstream(settingsFile.toStdString()) << settings.dump(2) << "\n";
    }
    return std::nullopt;
}

QString trialFile(const QString& outDir, const Cell& c, int seed) {
    return QDir(outDir).filePath(
        QStringLiteral("trials/%1/%2.json").arg(QString::fromStdString(c.key())).arg(seed));
}

/// The trials of the whole experiment already recorded.
int recordedTrials(const QString& outDir, const std::vector<Cell>& cells, int trials) {
    int n = 0;
    for (const Cell& c : cells) {
        for (int seed = 1; seed <= trials; ++seed) {
            n += trialRecorded(trialFile(outDir, c, seed)) ? 1 : 0;
        }
    }
    return n;
}

/// Runs this shard's trials not yet recorded, cell by cell, each written whole; counts them.
void runCells(const QString& outDir, const std::vector<Cell>& cells, const TablesSettings& s,
              const VlmFlags::Choice& vlm, int& ran, int& skipped) {
    for (const Cell& c : cells) {
        QDir().mkpath(QFileInfo(trialFile(outDir, c, 1)).path());
        TrialSetup setup{.choice = vlm.backends,
                         .method = c.method,
                         .ablation = c.ablation,
                         .maxSteps = s.stepLimit,
                         .graphFormat = vlm.format,
                         .endpoint = &vlm.endpoint,
                         .recorded = vlm.recorded.get()};
        setup.rig.scene = c.task;
        setup.rig.failureRate = s.rate;
        setup.rig.failureProfile = s.failures;
        setup.rig.perceptionNoise = s.noise;
        int successes = 0, done = 0;
        for (int k = 0; k < s.trials; ++k) {
            if (k % s.shard.count != s.shard.index - 1) {
                continue;
            }
            const int seed = k + 1;
            const QString file = trialFile(outDir, c, seed);
            if (trialRecorded(file)) {
                ++skipped;
                continue;
            }
            const TrialResult r = runTrial(setup, static_cast<std::uint64_t>(seed));
            // Written whole, then renamed: a killed job leaves no half record behind.
            const QString part = file + QStringLiteral(".part");
            std::ofstream(part.toStdString()) << trialJson(r, false).dump() << "\n";
            QFile::remove(file); // a record that did not read is replaced (rename keeps it)
            if (!QFile::rename(part, file)) {
                throw std::runtime_error("cannot write " + file.toStdString());
            }
            ++ran;
            ++done;
            successes += r.success() ? 1 : 0;
        }
        if (done > 0) {
            std::printf("%-50s %d/%d successes in this run\n", c.key().c_str(), successes, done);
            std::fflush(stdout);
        }
    }
}

int runTables(const QStringList& arguments) {
    const QString name = QStringLiteral("bench tables");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures the paper's Table I (the five tasks x ExploreVLM, VILA-like and "
        "ReplanVLM-like) and Table II (task 5 x the ablations) on the simulated scenes, with the "
        "offline modules or, through the same flags as 'run', a VLM's (--planner vlm: ExploreVLM "
        "and both baselines on it). Each trial is a seeded run (seeds 1..N) written to "
        "OUT/trials/<cell>/<seed>.json; trials already there are skipped, so a rerun resumes and "
        "shards (--shard i/n) can run on other machines and be merged with 'bench merge'. When "
        "every trial is done it writes OUT/tables.md (beside the paper's figures), tables.csv, "
        "tables.json, table1.png and table2.png."));
    const TablesOptions o;
    o.addTo(parser);
    const VlmFlags vlmFlags;
    vlmFlags.addTo(parser);
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    VlmFlags::Choice vlm;
    if (const auto code = vlmFlags.read(parser, name, vlm)) {
        return *code;
    }
    if (vlm.backends.planner == PlannerBackend::Vila ||
        vlm.backends.planner == PlannerBackend::ReplanVlm) {
        return usageError(name, QStringLiteral("--planner vila and replanvlm are Table I's "
                                               "methods; give --planner vlm and the tables run "
                                               "ExploreVLM and both baselines on the VLM"));
    }
    TablesSettings s;
    if (const auto code = readTablesSettings(parser, o, vlm, name, s)) {
        return *code;
    }
    const QString outDir = parser.value(o.out);
    const nlohmann::json settings = settingsJson(s, vlm);
    if (const auto code = prepareFolder(outDir, settings, name)) {
        return *code;
    }
    const std::vector<Cell> cells = cellsOf(settings);
    const auto start = std::chrono::steady_clock::now();
    int ran = 0, skipped = 0;
    if (s.jobs > 1) {
        const int before = recordedTrials(outDir, cells, s.trials);
        if (const int failed = runWorkers({QStringLiteral("bench"), QStringLiteral("tables")},
                                          arguments.mid(1), s.jobs, s.shard)) {
            return failed;
        }
        ran = recordedTrials(outDir, cells, s.trials) - before;
        skipped = before;
    } else {
        try {
            runCells(outDir, cells, s, vlm, ran, skipped);
        } catch (const sim::RenderError& e) {
            std::fprintf(stderr, "explorevlm-cli %s: %s\n", qPrintable(name), e.what());
            return 4;
        } catch (const std::exception& e) {
            return inputError(name, QString::fromUtf8(e.what()));
        }
    }
    if (parser.isSet(o.worker)) {
        return ExitOk; // the caller renders the tables
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%d trials run in %.1f s by %d job%s (%d already done)\n", ran, seconds, s.jobs,
                s.jobs == 1 ? "" : "s", skipped);
    const int missing = renderTables(outDir, cells, s.trials, settings);
    if (missing > 0) {
        std::printf("%d trials of other shards are still missing; when they are done, gather "
                    "them with: explorevlm-cli bench merge --out %s SHARD_FOLDERS...\n",
                    missing, qPrintable(outDir));
    } else {
        std::printf("wrote %s/tables.md, tables.csv, tables.json, table1.png, table2.png\n",
                    qPrintable(outDir));
    }
    return ExitOk;
}

int runMerge(const QStringList& arguments) {
    const QString name = QStringLiteral("bench merge");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Gathers the trials of 'bench tables' shards (folders of the same settings) into one "
        "folder and writes the tables from them."));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("The merged folder."),
                                 QStringLiteral("dir"));
    parser.addOptions({out});
    parser.addPositionalArgument(QStringLiteral("shards"), QStringLiteral("The shards' folders."),
                                 QStringLiteral("FOLDER..."));
    parser.addHelpOption();
    if (!parser.parse(arguments)) {
        return usageError(name, parser.errorText());
    }
    if (parser.isSet(QStringLiteral("help"))) {
        std::printf("%s", qPrintable(parser.helpText()));
        return ExitOk;
    }
    if (!parser.isSet(out) || parser.positionalArguments().isEmpty()) {
        return usageError(name, QStringLiteral("give --out DIR and at least one shard folder"));
    }
    const QString outDir = parser.value(out);
    nlohmann::json settings;
    for (const QString& shardDir : parser.positionalArguments()) {
        QFile f(QDir(shardDir).filePath(QStringLiteral("settings.json")));
        if (!f.open(QIODevice::ReadOnly)) {
            return inputError(name, QStringLiteral("%1 has no settings.json: is it a bench "
                                                   "tables folder?")
                                        .arg(shardDir));
        }
        const nlohmann::json s = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
        if (s.is_discarded() || !s.is_object() || !s.contains("tasks")) {
            return inputError(name,
                              QStringLiteral("%1/settings.json cannot be read").arg(shardDir));
        }
        if (!settings.is_null() && s != settings) {
            return inputError(name, QStringLiteral("%1 was run with other settings than the "
                                                   "first shard (%2)")
                                        .arg(shardDir, QString::fromStdString(s.dump())));
        }
        settings = s;
    }
    QDir().mkpath(QDir(outDir).filePath(QStringLiteral("trials")));
    std::ofstream(QDir(outDir).filePath(QStringLiteral("settings.json")).toStdString())
        << settings.dump(2) << "\n";
    int copied = 0;
    for (const QString& shardDir : parser.positionalArguments()) {
        const QDir trialsDir(QDir(shardDir).filePath(QStringLiteral("trials")));
        for (const QString& cell : trialsDir.entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
            const QDir from(trialsDir.filePath(cell));
            const QString to = QDir(outDir).filePath(QStringLiteral("trials/") + cell);
            QDir().mkpath(to);
            for (const QString& file : from.entryList({QStringLiteral("*.json")}, QDir::Files)) {
                const QString target = QDir(to).filePath(file);
                if (!QFileInfo::exists(target) && QFile::copy(from.filePath(file), target)) {
                    ++copied;
                }
            }
        }
    }
    int missing = 0;
    try {
        missing = renderTables(outDir, cellsOf(settings), settings.value("trials", 0), settings);
    } catch (const nlohmann::json::exception& e) {
        return inputError(name, QStringLiteral("settings.json: %1").arg(e.what()));
    }
    std::printf("merged %d trial files into %s; %d trials missing\n", copied, qPrintable(outDir),
                missing);
    return ExitOk;
}

} // namespace

int runBench(const QStringList& arguments) {
    const QString sub = arguments.size() > 1 ? arguments[1] : QString();
    QStringList rest = arguments.mid(1);
    if (sub == QLatin1String("tables")) {
        rest[0] = QStringLiteral("explorevlm-cli bench tables");
        return runTables(rest);
    }
    if (sub == QLatin1String("merge")) {
        rest[0] = QStringLiteral("explorevlm-cli bench merge");
        return runMerge(rest);
    }
    if (sub == QLatin1String("--help") || sub == QLatin1String("-h")) {
        std::printf("Usage: explorevlm-cli bench tables|merge [options]\n\n"
                    "  tables  Measure the paper's Tables I and II (try bench tables --help).\n"
                    "  merge   Gather the shards of bench tables into one folder.\n");
        return ExitOk;
    }
    return usageError(QStringLiteral("bench"),
                      sub.isEmpty() ? QStringLiteral("name what to do: bench tables or bench merge")
                                    : QStringLiteral("'%1' is not tables or merge").arg(sub));
}

} // namespace evlm::cli
