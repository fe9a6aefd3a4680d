#include "widgets/resultswindow.h"

#include <QDir>
#include <QFile>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QTabWidget>
#include <QTableWidget>
#include <QTextBrowser>
#include <QTextDocument>
#include <QUrl>
#include <QVBoxLayout>

namespace evlm::widgets {

ResultsWindow::ResultsWindow(QWidget* parent)
    : QWidget(parent, Qt::Window) {
    setObjectName(QStringLiteral("resultsWindow"));
    setWindowTitle(tr("Benchmark results"));
    resize(1000, 760);
    auto* layout = new QVBoxLayout(this);
    m_status = new QLabel;
    m_status->setObjectName(QStringLiteral("resultsStatus"));
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    auto* tabs = new QTabWidget;
    m_tables = new QTextBrowser;
    m_tables->setObjectName(QStringLiteral("resultsTables"));
    m_tables->setOpenLinks(false);
    tabs->addTab(m_tables, tr("Tables and charts"));
    m_cells = new QTableWidget;
    m_cells->setObjectName(QStringLiteral("resultsCells"));
    m_cells->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_cells->setSortingEnabled(true);
    tabs->addTab(m_cells, tr("Every cell"));
    layout->addWidget(tabs);
}

bool ResultsWindow::open(const QString& folder) {
    const QDir dir(folder);
    QFile md(dir.filePath(QStringLiteral("tables.md")));
    QFile json(dir.filePath(QStringLiteral("tables.json")));
    if (!md.open(QIODevice::ReadOnly) || !json.open(QIODevice::ReadOnly)) {
        m_problem = tr("%1 holds no tables.md and tables.json: open the folder that "
                       "explorevlm-cli bench tables --out wrote (or bench merge --out).")
                        .arg(QDir::toNativeSeparators(folder));
        m_status->setText(m_problem);
        return false;
    }
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(json.readAll(), &error);
    if (doc.isNull() || !doc.object().value(QStringLiteral("cells")).isArray()) {
        m_problem = tr("%1 cannot be read (%2): run bench tables again to rewrite it.")
                        .arg(QDir::toNativeSeparators(json.fileName()),
                             error.error == QJsonParseError::NoError ? tr("no cells")
                                                                     : error.errorString());
        m_status->setText(m_problem);
        return false;
    }
    m_problem.clear();
    // The charts are files beside the Markdown that names them.
    m_tables->setSearchPaths({dir.absolutePath()});
    m_tables->document()->setMetaInformation(
        QTextDocument::DocumentUrl, QUrl::fromLocalFile(dir.absolutePath() + "/").toString());
    m_tables->setMarkdown(QString::fromUtf8(md.readAll()));
    const QJsonObject root = doc.object();
    const QJsonArray cells = root.value(QStringLiteral("cells")).toArray();
    const QStringList columns = {tr("table"),      tr("task"),          tr("method"),
                                 tr("ablation"),   tr("trials"),        tr("success"),
                                 tr("95 % low"),   tr("95 % high"),     tr("paper"),
                                 tr("mean steps"), tr("planner calls"), tr("validator calls"),
                                 tr("s per trial")};
    const char* keys[] = {
        "table", "task",  "method",     "ablation",      "trials",          "success_rate",    "",
        "",      "paper", "mean_steps", "planner_calls", "validator_calls", "wall_s_per_trial"};
    m_cells->setSortingEnabled(false);
    m_cells->clear();
    m_cells->setColumnCount(static_cast<int>(columns.size()));
    m_cells->setHorizontalHeaderLabels(columns);
    m_cells->setRowCount(static_cast<int>(cells.size()));
    for (int r = 0; r < cells.size(); ++r) {
        const QJsonObject c = cells[r].toObject();
        const QJsonArray interval = c.value(QStringLiteral("interval95")).toArray();
        for (int k = 0; k < columns.size(); ++k) {
            QJsonValue v = k == 6   ? interval.at(0)
                           : k == 7 ? interval.at(1)
                                    : c.value(QLatin1String(keys[k]));
            auto* item = new QTableWidgetItem;
            if (v.isDouble()) {
                item->setData(Qt::DisplayRole, v.toDouble());
            } else {
                item->setText(v.isNull() || v.isUndefined() ? QStringLiteral("—") : v.toString());
            }
            m_cells->setItem(r, k, item);
        }
    }
    m_cells->setSortingEnabled(true);
    m_cells->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    const int missing = root.value(QStringLiteral("missing_trials")).toInt();
    const QString settings =
        QString::fromUtf8(QJsonDocument(root.value(QStringLiteral("settings")).toObject())
                              .toJson(QJsonDocument::Compact));
    m_status->setText(missing > 0 ? tr("%1: %2 trials are still missing (other shards); the "
                                       "figures count the trials done. Settings: %3")
                                        .arg(QDir::toNativeSeparators(folder))
                                        .arg(missing)
                                        .arg(settings)
                                  : tr("%1: every trial done. Settings: %2")
                                        .arg(QDir::toNativeSeparators(folder), settings));
    setWindowTitle(tr("Benchmark results: %1").arg(dir.dirName()));
    return true;
}

} // namespace evlm::widgets
