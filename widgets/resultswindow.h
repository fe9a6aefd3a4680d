#pragma once

// The tables of a `bench tables` folder for a researcher: the Markdown tables beside the
// paper's figures, the bar charts, and each cell's numbers, read from the folder as the runner
// wrote it. Opening another folder replaces them; a folder still missing trials says so.

#include <QWidget>

class QLabel;
class QTableWidget;
class QTextBrowser;

namespace evlm::widgets {

class ResultsWindow : public QWidget {
    Q_OBJECT

public:
    explicit ResultsWindow(QWidget* parent = nullptr);

    /// Shows the tables of `folder`; false (and the reason in the window) when it holds no
    /// tables.md and tables.json written by bench tables.
    bool open(const QString& folder);
    QString problem() const { return m_problem; }

    QTextBrowser* tablesView() const { return m_tables; }
    QTableWidget* cellsView() const { return m_cells; }

private:
    QLabel* m_status;
    QTextBrowser* m_tables;
    QTableWidget* m_cells;
    QString m_problem;
};

} // namespace evlm::widgets
