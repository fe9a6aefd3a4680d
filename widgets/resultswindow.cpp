#include "widgets/resultswindow.h"

#include "widgets/resultcells.h"

#include <QDir>
#include <QFile>
#include <QHeaderView>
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
    const ResultCells cells = readResultCells(json.readAll());
    if (!cells.problem.isEmpty()) {
        m_problem = tr("%1 cannot be read (%2): run bench tables again to rewrite it.")
                        .arg(QDir::toNativeSeparators(json.fileName()), cells.problem);
        m_status->setText(m_problem);
        return false;
    }
    m_problem.clear();
    // The charts are files beside the Markdown that names them.
    m_tables->setSearchPaths({dir.absolutePath()});
    m_tables->document()->setMetaInformation(
        QTextDocument::DocumentUrl, QUrl::fromLocalFile(dir.absolutePath() + "/").toString());
    m_tables->setMarkdown(QString::fromUtf8(md.readAll()));
    const QStringList columns = {tr("table"),         tr("task"),          tr("method"),
                                 tr("ablation"),      tr("trials"),        tr("success"),
                                 tr("95 % low"),      tr("95 % high"),     tr("paper"),
                                 tr("mean steps"),    tr("planner calls"), tr("validator calls"),
                                 tr("USD per trial"), tr("s per trial")};
    m_cells->setSortingEnabled(false);
    m_cells->clear();
    m_cells->setColumnCount(static_cast<int>(columns.size()));
    m_cells->setHorizontalHeaderLabels(columns);
    m_cells->setRowCount(static_cast<int>(cells.rows.size()));
    for (int r = 0; r < cells.rows.size(); ++r) {
        for (int k = 0; k < cells.rows[r].size() && k < columns.size(); ++k) {
            const QVariant& v = cells.rows[r][k];
            auto* item = new QTableWidgetItem;
            if (v.typeId() == QMetaType::Double) {
                item->setData(Qt::DisplayRole, v.toDouble());
            } else {
                item->setText(v.isValid() ? v.toString() : QStringLiteral("—"));
            }
            m_cells->setItem(r, k, item);
        }
    }
    m_cells->setSortingEnabled(true);
    m_cells->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    const int missing = cells.missingTrials;
    const QString& settings = cells.settings;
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
